"""drop-sim: AMB rotor drop on touchdown bearings under flight maneuvers.

Modules and packages, one concept each (``tests/test_docs.py`` checks the table names every
one of them):

======================  =====================================================================
Describing a drop
``params``              package: the parameter file as typed, frozen models ([amb] and [thermal]
                        sections included), loaded in layers
``validation``          declared input: StrictModel, one TOML reader, one error format, key paths
``errors``              the error hierarchy; every user-facing error is a ``DropSimError``
``_version``            the package version, read by run folders and summaries
``case``                one drop described once (``Case``) and resolved (``resolve``)
The machine
``rotor``               Timoshenko shaft elements, rigid disks, assembly: M, K, G, unbalance
``bearings``            touchdown-bearing geometry, ring masses, Palmgren Kc, Hunt-Crossley lambda
``system``              the assembled rotor + touchdown-bearing system and its DOF map
``modes``               natural frequencies, whirl direction, Campbell data, critical speeds
``ross_import``         ROSS rotors (objects, ``Rotor.save`` files) as machines: ``rotor_from_ross``
The casing motion
``maneuver``            ManeuverProfile in the casing frame B, engine-point and mount transforms
``maneuver_terms``      Eq. 8 element terms (derived in scripts/derive_maneuver_terms.py)
``maneuver_loads``      Eq. 8 on the assembled system: matrices and their time functions per run
``profiles_io``         package: idealised maneuver TOML, recorded profiles, JSBSim CSV
``flight``              package, the only jsbsim importer: aircraft, installation, fly scripts
Solving a drop
``solver``              runs a drop: initial state, the HHT kernel in chunks, status codes to errors
``kernel_problem``      the kernel's inputs and outputs: banded matrices, HHT operators, rows
``_kernels``            the numba kernels' index and re-exports (conventions in its docstring)
``_kernel_layout``      the one table of names for the arrays crossing the numba boundary
``_kernel_cache``       numba's kernel cache: cleared when a kernel source changed, loaded lean
``_contact_kernels``    numba: contact force and its analytic tangent (Eqs. 3-6)
``_linalg_kernels``     numba: banded and dense products, LU inverse, small dense solve
``_operator_kernels``   numba: the HHT operators of one sub-step level, refactored on drift
``_hht_kernels``        numba: the HHT-alpha time loop with Newton on the contact DOFs
``_maneuver_kernels``   numba: the maneuver iteration: Eq. 8 drift force and its correction
``_record_kernels``     numba: what the time loop records: peaks, history rows, retry snapshot
AMB, heat, coast-down
``amb``                 AMBs: sizing rules, capacity, saturation load factor, the event's setup
``amb_linear``          levitated rotor: closed-loop eigenvalues, unbalance response, sensitivity
``_amb_kernels``        numba: magnet force with flux cap, coil current and amplifier, digital PID
``thermal``             touchdown-bearing lumped thermal network and its integrator
``_thermal_kernels``    numba: the thermal network's theta-step and the heat split
``coastdown``           rotor speed after the failure: closed forms, energy ledger
``_coastdown_kernels``  numba: the spin equation's torques and the energy-balance terms
``event``               the whole event in one run: levitation, AMB failure, drop, coast-down, heat
``_event_kernels``      numba: the event parts of the time loop (AMB, spin state, heat, energy)
Results and output
``results``             drop results, summary metrics, whirl regimes
``history``             a drop's stored history as a stream: Parquet row groups, bounded memory
``whirl_windows``       whirl ratio, contact fraction and regime per window, as rows come
``figure_history``      a drop's bounded figure data: min/max bins, orbits, first impact
``runfolder``           run folders that cannot lose data: claim, atomic completion, replace
``fsio``                atomic, fsynced file writes (text, bytes, JSON, Parquet)
``run_writer``          a run folder's contents: streamed history, summary, figures, report
``pipeline``            one drop end to end: a ``Case`` in, a complete run folder out
``summary_view``        margins, verdicts and the case from a summary, shared by every view
``report_html``         the self-contained one-page ``report.html`` of a run folder
``plots``               package: matplotlib figures of drops, flights and studies
``plots_sweep``         matplotlib figures of sweeps and envelope maps
``figure_worker``       a run folder's figures drawn in a helper process beside the solve
Many drops
``parallel``            the one runner: this process, a local pool (workers die with it), Dask
``sweeps``              package: sweep spec, plan (through ``case``), run, dataset, maps, envelope
``studies``             the paper's overload, roll and turn studies (``drop-sim reproduce``)
``study_analysis``      the paper's figures beside ours: accessors, claims, hand estimates, gaps
``study_report``        REPORT.md, CSVs and figures of ``drop-sim reproduce``
Command line
``cli``                 package: the typer app ``drop-sim`` (runs, tools, sweep commands)
======================  =====================================================================

Importing the package does no work beyond that check and imports no jsbsim, matplotlib,
typer or ross.
"""

from ._kernel_cache import refresh as _refresh_kernel_cache
from ._version import __version__

# numba's cache would keep a time loop compiled from an older inlined kernel: clear it when any
# kernel source changed (a digest read at import, about a millisecond)
_refresh_kernel_cache()

__all__ = ["__version__", "rotor_from_ross"]


def __getattr__(name: str) -> object:
    # rotor_from_ross on first use: importing dropsim imports neither ross_import nor ross
    if name == "rotor_from_ross":
        from .ross_import import rotor_from_ross

        return rotor_from_ross
    raise AttributeError(f"module 'dropsim' has no attribute {name!r}")
