"""Drop solver: builds the kernel inputs, runs the HHT-alpha kernel, maps status to errors.

HHT-alpha (Hilber, Hughes & Taylor 1977), alpha in [-1/3, 0], beta = (1 - alpha)^2 / 4,
gamma = (1 - 2 alpha) / 2:
    M a1 + (1 + alpha)(C v1 + K u1) - alpha (C v0 + K u0) = (1 + alpha) F1 - alpha F0
with Newmark's u1, v1 in terms of a1. The kernel solves it in acceleration form (its module
docstring): one banded product with C and K, one dense product with the inverse of the
constant A' = M + (1 + alpha)(gamma dt C + beta dt^2 K), inverted once per dt level, and a
Newton iteration on the contact DOFs only (5 per bearing): the same answer as a full Newton
on the nonlinear residual, to round-off.

Time-varying maneuver matrices (Eq. 8) sit in A' at reference coefficients r. Their drift
c(t) - r enters as a force iterated to the Newton tolerance inside the step; A' is rebuilt
in the kernel when the drift makes that iteration contract slower than ``DRIFT_TOL``
(``drift_tol=0``: rebuilt every step, the exact per-step solution), and a term whose drift
changes the step operator by less than ``NEGLECT_TOL`` is left out. Kernel inputs are the
named tuples of ``dropsim._kernel_layout``, built by ``dropsim.kernel_problem`` (whose
names this module re-exports: ``kernel_problem``, ``bearing_param_rows``, ``HistoryChunk``,
``EventInputs``, ``RawRun``, the band helpers).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _hht_kernels as hk
from . import _kernel_layout as lay
from ._amb_kernels import AMB_FIELDS, amb_force
from ._contact_kernels import all_bearing_forces
from ._record_kernels import store_row
from .errors import ConvergenceError
from .kernel_problem import (
    EventInputs,
    HistoryChunk,
    HistorySink,
    KernelProblem,
    ProgressFn,
    RawRun,
    _chunk_of,
    band_offsets,
    bearing_param_rows,
    does_work,
    from_band,
    kernel_problem,
    newmark_constants,
    to_band,
)
from .maneuver import ManeuverProfile
from .maneuver_loads import TimeTable, grid_table, maneuver_schedule
from .params import Params, SolverParams
from .results import DropResult
from .system import SystemModel, build_system

if TYPE_CHECKING:
    from .event import EventOptions

#: Contraction bound of the maneuver-term iteration above which the kernel rebuilds its
#: operators at the current coefficients. Each pass shrinks the iteration error by this
#: factor, so at 1e-4 one pass usually meets the 1e-12 m Newton tolerance; the answer is
#: the converged one whatever this value (it sets speed, not accuracy).
DRIFT_TOL = 1e-4
#: A time-varying term whose drift from the reference changes the step operator by less
#: than this (relative; the same contraction measure, |c_k - r_k| rho_k) is left out of the
#: step. Measured against the exact per-step solution (tests/test_maneuver_iteration.py):
#: on the flown 3 g turn and on a fast synthetic maneuver the peak Fn moves by < 1e-6 N and
#: the contact DOFs by < 1e-12 m at this value, against an HHT truncation error of ~1 N and
#: ~1e-7 m; at 1e-10 the synthetic maneuver moved by 4e-4 N / 4e-10 m.
NEGLECT_TOL = 1e-12

_STATUS_TEXT = {
    lay.STATUS_CONTACT_NEWTON: (
        "the Newton iteration on the contact DOFs did not converge, even with sub-steps "
        "(solver.newton_max_iterations, solver.newton_tolerance_m)"
    ),
    lay.STATUS_MANEUVER_ITERATION: (
        "the iteration on the time-varying maneuver terms did not settle, even with "
        "sub-steps (the casing motion changes too fast for the step solver.dt_s)"
    ),
    lay.STATUS_PENETRATION: "contact penetration beyond solver.max_penetration_m",
    lay.STATUS_NAN: "non-finite state (NaN or inf)",
}

#: What ``run_event_chunk``'s stop status means: not an error, the run's end.
_ENDS_RUN = (lay.STATUS_OK, lay.STATUS_STOPPED)


def unbalance_orbit(system: SystemModel, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """Rotor displacement and velocity at t = 0 on its steady synchronous unbalance orbit:
    q = Re(U e^{i Omega t}) with (K + i Omega (C + Omega G) - Omega^2 M) U
    = Omega^2 (U_c - i U_s). Omega is signed (spin direction), so either sense works."""
    p = system.params
    r = system.rotor
    Om = p.rotor.spin_rad_s  # signed: spin direction included
    if mode == "rest" or Om == 0.0:
        return np.zeros(r.n_dof), np.zeros(r.n_dof)
    K = r.K.astype(complex)
    C = r.C + Om * r.G
    if mode == "amb_orbit":
        for b in range(len(system.bearings)):
            for i in system.dofs.journal(b):
                K[i, i] += p.initial.amb_stiffness_N_m
                C[i, i] += p.initial.amb_damping_N_s_m
    Z = K + 1j * Om * C - Om**2 * r.M
    U = np.linalg.solve(Z, Om**2 * (r.unbalance_cos - 1j * r.unbalance_sin))
    return U.real.copy(), (1j * Om * U).real.copy()


def static_reactions(
    system: SystemModel, load: np.ndarray, K_full: np.ndarray | None = None
) -> np.ndarray:
    """Linear static reactions (N) of the rotor pinned at the TDB nodes under ``load`` (rotor
    DOFs): force each support exerts on the rotor, rows (y, z) per bearing. ``K_full``
    (system DOFs) adds constant maneuver stiffness terms to the rotor's K."""
    r = system.rotor
    nr = r.n_dof
    cons = np.array([i for b in range(len(system.bearings)) for i in system.dofs.journal(b)])
    free = np.setdiff1d(np.arange(nr), cons)
    K = r.K if K_full is None else K_full[:nr, :nr]
    uf = np.linalg.solve(K[np.ix_(free, free)], load[free])
    reac = K[np.ix_(cons, free)] @ uf - load[cons]
    return reac.reshape(len(system.bearings), 2)


def integrate(
    M: np.ndarray,
    C: np.ndarray,
    K: np.ndarray,
    Fb: np.ndarray,
    gridF: np.ndarray | None,
    S: np.ndarray,
    bp: np.ndarray,
    u0: np.ndarray,
    v0: np.ndarray,
    *,
    dt: float,
    n_steps: int,
    alpha: float,
    spin: float = 0.0,
    levels: int = 2,
    tol: float = 1e-12,
    maxit: int = 30,
    max_pen: float = np.inf,
    decimation: int = 1,
    Cm: np.ndarray | None = None,
    Km: np.ndarray | None = None,
    gridC: np.ndarray | None = None,
    gridK: np.ndarray | None = None,
    progress: ProgressFn | None = None,
    chunk_steps: int = 2000,
    drift_tol: float = DRIFT_TOL,
    neglect_tol: float = NEGLECT_TOL,
    sink: HistorySink | None = None,
    keep_history: bool = True,
    table: TimeTable | None = None,
    event: EventInputs | None = None,
) -> RawRun:
    """Integrate M a + C v + K u = F(t) + f_contact + g_maneuver with the HHT kernel.

    Fb: (nF + 2, n) load basis; the last two rows are the unbalance vectors (time functions
    Omega^2 cos, Omega^2 sin of Omega t, computed in the kernel), the others have time
    functions ``gridF`` (ng, nF) on the grid t_k = k dt. S, bp: contact DOFs and bearing rows
    (may be empty). C includes Omega G. Cm / Km: time-varying damping / stiffness matrices
    with coefficients gridC / gridK on the same grid (``drift_tol``: module docstring).
    ``table`` (a ``maneuver_loads.TimeTable``) gives every time function instead of the
    grids (gridF, gridC, gridK are then ignored). ``event``: AMBs, spin state, ledger
    (``EventInputs``); a coast-down may stop before n_steps (``RawRun.stopped``).
    ``sink`` receives the t = 0 row, then each chunk's stored rows as they are computed
    (``HistoryChunk``: together the whole stored history);
    with ``keep_history=False`` the result keeps only the first and last rows (bounded
    memory for long runs). Raises ConvergenceError on solver trouble.
    """
    n = M.shape[0]
    nb = bp.shape[0]
    Cm = np.zeros((0, n, n)) if Cm is None else np.asarray(Cm, float)
    Km = np.zeros((0, n, n)) if Km is None else np.asarray(Km, float)
    X = np.concatenate([Cm, Km]).reshape(-1, n, n)
    X_kind = np.array([lay.X_DAMPING] * Cm.shape[0] + [lay.X_STIFFNESS] * Km.shape[0], np.int64)
    if table is None:
        assert gridF is not None
        ng = gridF.shape[0]
        gridC = np.zeros((ng, 0)) if gridC is None else np.asarray(gridC, float)
        gridK = np.zeros((ng, 0)) if gridK is None else np.asarray(gridK, float)
        table = grid_table(np.asarray(gridF, float), np.hstack([gridC, gridK]), dt)
    S = np.ascontiguousarray(S, dtype=np.int64)
    nSc = S.size
    if event is not None:
        S = np.concatenate([S, event.amb_S]).astype(np.int64)
    band_with = () if event is None else (event.Cd, event.dC, event.dK)
    prob = kernel_problem(
        M, C, K, Fb, None, S, bp, X, X_kind, None,
        dt=dt, alpha=alpha, spin=spin, levels=levels, tol=tol, maxit=maxit,
        max_pen=max_pen, decimation=decimation, drift_tol=drift_tol, neglect_tol=neglect_tol,
        table=table, band_with=band_with,
    )  # fmt: skip
    offs = prob.model.offsets
    if event is None:
        ev = lay.make_event(n, nb, 0, offs.size, X.shape[0], len(AMB_FIELDS), 4)
        names: tuple[str, ...] = ()
    else:
        mats = (event.Cd, event.dC, event.dK, K - event.dK)  # the last: elastic K
        ev = event.kernel._replace(lmats=np.stack([to_band(m, offs) for m in mats]))
        ev.lmats_power[:] = [
            does_work(m, d) for m, d in zip(mats, (True, True, False, False), strict=True)
        ]
        # the matrices' power directly (one banded product per matrix doing work) or
        # through the step's operators (three), whichever is fewer
        direct = int(ev.lmats_power[lay.LM_DC] + ev.lmats_power[lay.LM_DK] + ev.x_power.sum())
        ev.cfg[lay.EC_LEDGER_BY_OPERATORS] = int(direct > 3)
        names = event.names
    na = ev.amb_p.shape[0]
    extra = bool(ev.cfg[lay.EC_EXTRA_COLUMNS])
    # initial contact and AMB forces and acceleration (operators at the t = 0 coefficients)
    fS = np.zeros(S.size)
    Kt = np.zeros((nb, 5, 5))
    Ct = np.zeros_like(Kt)
    outb = np.zeros((nb, 3))
    all_bearing_forces(u0[S[:nSc]], v0[S[:nSc]], prob.model.bp, spin, fS, Kt, Ct, outb)
    for a in range(na):
        j = nSc + 2 * a
        f2 = np.zeros(2)
        amb_force(ev.amb_p[a], u0[S[j]], u0[S[j + 1]], ev.amb_cur[a], f2, np.zeros((2, 2)))
        fS[j : j + 2] = f2
        ev.amb_out[a] = f2
    cF0, c0 = table.coefficients(0.0, spin)
    C0 = C + np.tensordot(c0 * (X_kind == lay.X_DAMPING), X, axes=1)
    K0 = K + np.tensordot(c0 * (X_kind == lay.X_STIFFNESS), X, axes=1)
    F0 = Fb.T @ np.concatenate([cF0, [spin**2, 0.0]])
    fc_full = np.zeros(n)
    fc_full[S] = fS
    st = lay.RunState(
        u=np.array(u0, dtype=float),
        v=np.array(v0, dtype=float),
        a=np.linalg.solve(M, F0 + fc_full - C0 @ v0 - K0 @ u0),
        fc=fS.copy(),
        g=np.zeros(n),  # the drift from the t = 0 coefficients the operators hold
        g_old=np.zeros(n),
        win_peak=np.zeros(nb),
        counters=np.zeros(lay.N_COUNTERS, dtype=np.int64),
        residual=np.zeros(1),
    )
    prob.work.fc_old[:] = fS  # the Newton start extrapolates fc: constant at the start
    st.counters[lay.CNT_G_EPOCH] = prob.ops.epoch[0]
    st.counters[lay.CNT_G_OLD_EPOCH] = -1
    st.counters[lay.CNT_REFACTORISATIONS] = prob.ops.epoch.max()
    # the t = 0 row, laid out by the kernel's own store_row (its Python: nothing to compile)
    width = lay.history_width(n, nb, na, extra)
    w = 1 + 2 * n + lay.N_HISTORY_BEARING * nb
    row0 = np.zeros((1, width))
    last0 = np.zeros((nb, 3))
    last0[:, lay.HB_DELTA] = outb[:, lay.HB_DELTA]
    store_row.py_func(
        0.0, row0, np.zeros(lay.N_COUNTERS, np.int64), st.u, st.v, last0, np.zeros(nb), extra,
        ev.cfg[lay.EC_SPIN_STATE] == 1, spin, ev.sv, ev.amb_out, ev.amb_cur, ev.amb_dofs,
        ev.heat.copy(),
    )  # fmt: skip
    first = row0[:, 1 + 2 * n : w].reshape(1, nb, lay.N_HISTORY_BEARING)
    first_extra = row0[:, w:]
    if sink is not None:  # the sink gets the whole history: the t = 0 row first
        sink(
            HistoryChunk(
                np.zeros(1),
                st.u[None, :].copy(),
                st.v[None, :].copy(),
                first.copy(),
                {name: first_extra[:, j].copy() for j, name in enumerate(names)},
            )
        )
    rows_per_chunk = chunk_steps // decimation + 1
    buffer = np.zeros((rows_per_chunk, width))
    kept: list[np.ndarray] = []
    last = np.zeros((0, width))
    peaks = np.zeros((nb, lay.N_PEAKS))
    counts = np.zeros((nb, 2), dtype=np.int64)
    counts[:, lay.CC_FIRST] = -1
    t_start = time.perf_counter()
    done = 0
    status = lay.STATUS_OK
    while done < n_steps:
        k = min(chunk_steps, n_steps - done)
        st.counters[lay.CNT_HIST_ROW] = 0
        out = lay.Output(hist=buffer, peaks=peaks, counts=counts)
        hk.run_event_chunk(
            k, prob.model, prob.sched, prob.settings, prob.ops, st, out, prob.work, ev
        )
        status = int(st.counters[lay.CNT_STATUS])
        if status not in _ENDS_RUN:
            step = int(st.counters[lay.CNT_FAIL_STEP])
            raise ConvergenceError(
                _STATUS_TEXT.get(int(st.counters[lay.CNT_STATUS]), "unknown failure"),
                step * dt,
                step,
                float(st.residual[0]),
            )
        rows = buffer[: st.counters[lay.CNT_HIST_ROW]]
        if rows.shape[0]:
            if sink is not None:
                sink(_chunk_of(rows, n, nb, names))
            if keep_history:
                kept.append(rows.copy())
            last = rows[-1:].copy()
        done = int(st.counters[lay.CNT_STEP])
        if progress is not None:
            progress(done, n_steps)
        if status == lay.STATUS_STOPPED:
            break
    wall = time.perf_counter() - t_start
    hist = np.concatenate(kept) if keep_history and kept else last
    cnt = {name: int(st.counters[i]) for i, name in enumerate(lay.COUNTER_FIELDS)}
    cnt["refactorisations"] = cnt["refactorisations"] - (levels + 1)  # the initial ones
    cnt["spin_passes"] = int(ev.iv[lay.EI_SPIN_PASSES])
    return RawRun(
        t=np.concatenate([[0.0], hist[:, 0]]),
        u=np.vstack([u0, hist[:, 1 : 1 + n]]),
        v=np.vstack([v0, hist[:, 1 + n : 1 + 2 * n]]),
        bearing_rows=np.concatenate(
            [first, hist[:, 1 + 2 * n : w].reshape(hist.shape[0], nb, lay.N_HISTORY_BEARING)]
        ),
        peaks=peaks,
        counts=counts,
        newton_iterations=cnt["newton_iterations"],
        substep_retries=cnt["substep_retries"],
        wall_s=wall,
        counters=cnt,
        extra=np.vstack([first_extra, hist[:, w:]]) if extra else np.zeros((hist.shape[0] + 1, 0)),
        event=ev if event is not None else None,
        stopped=status == lay.STATUS_STOPPED,
    )


def step_options(sp: SolverParams) -> dict[str, Any]:
    """``integrate``'s step settings from the parameters' ``[solver]`` table: HHT alpha,
    sub-step levels, Newton tolerance (m) and iterations, penetration limit (m), decimation."""
    return {
        "alpha": sp.hht_alpha,
        "levels": sp.substep_levels,
        "tol": sp.newton_tolerance_m,
        "maxit": sp.newton_max_iterations,
        "max_pen": sp.max_penetration_m,
        "decimation": sp.decimation,
    }


def initial_state(
    system: SystemModel, f0: np.ndarray, mode: str, K_full: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """State at the AMB release: rotor on its unbalance orbit (``mode``), rings in static
    equilibrium under their own share of the load ``f0`` (no contact yet), rings not spinning."""
    n = system.n_dof
    u0 = np.zeros(n)
    v0 = np.zeros(n)
    ur, vr = unbalance_orbit(system, mode)
    u0[: system.n_rotor] = ur
    v0[: system.n_rotor] = vr
    dofs = system.dofs
    ring = np.sort(
        [i for b in range(dofs.n_bearings) for i in (*dofs.inner(b), *dofs.outer(b))]
    ).astype(np.int64)
    K = system.K if K_full is None else K_full
    if ring.size:
        u0[ring] = np.linalg.solve(K[np.ix_(ring, ring)], f0[ring])
    return u0, v0


def simulate(
    params: Params,
    profile: ManeuverProfile | None = None,
    *,
    event: EventOptions | None = None,
    system: SystemModel | None = None,
    progress: ProgressFn | None = None,
    chunk_steps: int = 2000,
    drift_tol: float = DRIFT_TOL,
    neglect_tol: float = NEGLECT_TOL,
    sink: HistorySink | None = None,
    keep_history: bool = True,
) -> DropResult:
    """Run one drop. ``profile`` defaults to the fixed base with params.load. ``event``
    (``dropsim.event.EventOptions``): AMB-levitated start, failure, coast-down, heat and
    energy (``DropResult.event``, ``.extra``; t = 0 at the start of the levitated phase).
    ``drift_tol``, ``sink`` and ``keep_history``: see ``integrate``."""
    sp = params.solver
    system = system or build_system(params)
    n_steps = sp.n_steps
    dt = sp.dt_s
    if profile is None:
        profile = ManeuverProfile.fixed_base(
            params.load.load_factor, params.load.gravity_m_s2, sp.duration_s
        )
    opts = event if event is not None and event.active else None
    spin_varies = opts is not None and opts.coast_down
    # the profile's own samples on [0, n_steps dt]: memory scales with the profile
    loads = maneuver_schedule(system, profile, n_steps * dt, spin_varies=spin_varies)
    spin = params.rotor.spin_rad_s  # signed Omega about +x_B (spin direction)
    S = system.contact_dofs.reshape(-1)
    bp = bearing_param_rows(system)
    Fb = np.vstack([loads.F, system.unbalance_cos, system.unbalance_sin])
    f0 = loads.f0
    K_eff = system.K + loads.K_const
    C_eff = system.C + loads.C_const + (0.0 if spin_varies else spin * system.G)
    u0, v0 = initial_state(system, f0, params.initial.state, K_eff)
    run = None
    inputs = None
    if opts is not None:
        from .event import prepare_event

        X = np.concatenate([loads.Cm, loads.Km]).reshape(-1, system.n_dof, system.n_dof)
        kinds = [lay.X_DAMPING] * loads.Cm.shape[0] + [lay.X_STIFFNESS] * loads.Km.shape[0]
        run = prepare_event(
            system, params, opts, C_model=C_eff, K_model=K_eff, f0=f0, X=X,
            X_kind=np.array(kinds, np.int64), n_steps=n_steps, u_plain=u0, v_plain=v0,
        )  # fmt: skip
        u0, v0, inputs = run.u0, run.v0, run.inputs
        sink = run.wrap_sink(sink)
    raw = integrate(
        system.M, C_eff, K_eff, Fb, None, S, bp, u0, v0,
        dt=dt, n_steps=n_steps, spin=spin, Cm=loads.Cm, Km=loads.Km, table=loads.table,
        progress=progress, chunk_steps=chunk_steps, drift_tol=drift_tol,
        neglect_tol=neglect_tol, sink=sink, keep_history=keep_history, event=inputs,
        **step_options(sp),
    )  # fmt: skip
    br = raw.bearing_rows
    summary: dict = {}
    extra: dict = {}
    if run is not None:
        summary = run.summary(raw, dt, bp, S)
        extra = run.figure_history()
    return DropResult(
        system=system,
        profile=profile,
        t=raw.t,
        u=raw.u,
        v=raw.v,
        Fn=br[:, :, lay.HB_FN],
        Ft=br[:, :, lay.HB_FT],
        delta=br[:, :, lay.HB_DELTA],
        Fn_window_peak=br[:, :, lay.HB_WINDOW_PEAK],
        peaks=raw.peaks,
        contact_steps=raw.counts[:, lay.CC_STEPS].copy(),
        first_contact_step=raw.counts[:, lay.CC_FIRST].copy(),
        n_steps=int(raw.counters["step"]),
        newton_iterations=raw.newton_iterations,
        substep_retries=raw.substep_retries,
        wall_s=raw.wall_s,
        static_reactions_N=static_reactions(system, f0[: system.n_rotor], K_eff),
        solver_counts=raw.counters,
        event=summary,
        extra=extra,
    )


__all__ = [
    "DRIFT_TOL",
    "NEGLECT_TOL",
    "EventInputs",
    "HistoryChunk",
    "HistorySink",
    "KernelProblem",
    "ProgressFn",
    "RawRun",
    "band_offsets",
    "bearing_param_rows",
    "from_band",
    "initial_state",
    "integrate",
    "kernel_problem",
    "newmark_constants",
    "simulate",
    "static_reactions",
    "step_options",
    "to_band",
    "unbalance_orbit",
]
