"""drop-sim: AMB rotor drop on touchdown bearings under flight maneuvers.

Modules, one concept each:

=================  ==========================================================================
``params``         frozen dataclasses + TOML loading and validation (``data/*.toml``)
``rotor``          Timoshenko shaft elements, rigid disks, assembly: M, K, G, unbalance
``bearings``       touchdown-bearing geometry, Hertz/Palmgren stiffness, Hunt-Crossley lambda
``maneuver``       ManeuverProfile in the casing frame B, idealised maneuvers, mount transform
``solver``         builds kernel inputs, runs the HHT kernel, maps status codes to errors
``_kernels``       numba: contact force + analytic tangent, HHT-alpha step with Newton
``modes``          natural frequencies, whirl direction, Campbell diagram data, critical speeds
``results``        DropResult, summary metrics, atomic run folders (Parquet, JSON)
``plots``          matplotlib figures from a DropResult (the only matplotlib importer)
``cli``            the typer app ``drop-sim`` (the only typer importer)
=================  ==========================================================================

Importing the package does no work and imports no jsbsim, matplotlib or typer.
"""

__version__ = "0.1.0"
