"""Numba kernels: the HHT-alpha time loop with Newton on the contact DOFs and the
time-varying (maneuver) terms brought in as a right-hand-side correction.

HHT in acceleration form: with Newmark's predictors ut = u0 + h v0 + h^2 (1/2 - beta) a0 and
vt = v0 + h (1 - gamma) a0, u1 = ut + beta h^2 a1 and v1 = vt + gamma h a1, and

    A' a1 = F_w - C_r y - K_r z + (1 + alpha) fc1 - alpha fc0 + (1 + alpha) g1 - alpha g0,
    A' = M + (1 + alpha)(gamma h C_r + beta h^2 K_r),
    y = (1 + alpha) vt - alpha v0,  z = (1 + alpha) ut - alpha u0,
    F_w = sum_j ((1 + alpha) p_j(t1) - alpha p_j(t0)) F_j,

C_r, K_r the damping and stiffness at the reference coefficients r of the time-varying
matrices X_k, g(t, u, v) = -sum_k (c_k(t) - r_k) X_k (v or u) their drift. One step of size h:

1. predictor: two banded products (C_r y, K_r z) and one dense product with A'^-1 give the
   acceleration a_lin without the step's contact force;
2. contact Newton on the contact DOFs: uS = wS + (1 + alpha) P_SS f(uS, a1 uS + vtil) with
   wS = ut_S + beta h^2 a_lin_S and P_SS = beta h^2 A'^-1_SS (= A^-1_SS of the displacement
   form A = A' / (beta h^2));
3. a1 = a_lin + (1 + alpha) A'^-1[:, S] f, then u1 and v1;
4. maneuver iteration (only with time-varying X_k; ``_maneuver_kernels``): the operators
   rebuilt at r = c(t1) when the iteration's contraction bound exceeds
   ``Settings.drift_tol``, negligible terms left out, the drift force at the end state
   corrects a_lin, the end state, or starts another pass (2.);
5. accept: checks (NaN, penetration), peaks, ring angles re-zeroed.

A failed step is retried with SUBSTEP_FACTOR**l sub-steps, l = 1, 2, ... from the saved
state (``_record_kernels.snapshot``); every ``decimation``-th step is stored
(``_record_kernels.store_row``). Every named array comes from ``dropsim._kernel_layout``.
numba's cache keys the loop on this file alone; ``dropsim._kernel_cache`` clears it at import
when any kernel source changed.

The loop is compiled without numba's reference counting (``_kernel_cache.no_refcount``): it
allocates nothing (an allocation would not compile), only borrows its tuples' arrays, and
counting cost an atomic increment and decrement per array handed to an inlined building
block, a third of the step (6.6 -> 4.6 us after a power loss, 2.0 -> 1.4 on the fixed base).
The phases are inner functions of ``run_event_chunk``, inlined into the loop, that read the
named tuples (``wk.u1[i]``, ``ops.AaccT[lvl, j, i]``) and take no slices; the blocks below
(``_linalg_kernels``, ``_contact_kernels``, ``_maneuver_kernels``, ``_record_kernels``,
``_event_kernels``) take plain arrays. Imports only math, numpy, numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._amb_kernels import AMB_FIELDS, PID_FIELDS
from ._contact_kernels import all_bearing_forces
from ._event_kernels import (
    accumulate,
    advance_currents,
    amb_forces,
    amb_newton_columns,
    event_after_step,
    event_before_step,
    event_powers,
    keep_powers,
    ledger_mode_of,
    ledger_stiffness,
    newton_size,
    spin_rate,
    unbalance_functions,
)
from ._kernel_cache import no_refcount
from ._kernel_layout import (
    CC_FIRST,
    CC_STEPS,
    CD_RING_ANGLE,
    CNT_FAIL_STEP,
    CNT_G_EPOCH,
    CNT_G_OLD_EPOCH,
    CNT_LINEAR_SOLVES,
    CNT_MANEUVER_PASSES,
    CNT_NEWTON_ITERATIONS,
    CNT_STATUS,
    CNT_STEP,
    CNT_SUBSTEP_RETRIES,
    EC_EXTRA_COLUMNS,
    EC_LEDGER,
    EC_LEDGER_BY_OPERATORS,
    EC_SPIN_STATE,
    EI_MODE,
    EI_POWERS_READY,
    EI_SPIN_FREE,
    EI_SPIN_PASSES,
    EP_R_MAX,
    HB_DELTA,
    HB_FN,
    N_CONTACT_DOF,
    SS_OMEGA,
    SS_OMEGA1,
    SS_OMEGA_DOT,
    SS_OMEGA_DOT1,
    SS_PHASE,
    STATUS_CONTACT_NEWTON,
    STATUS_MANEUVER_ITERATION,
    STATUS_NAN,
    STATUS_OK,
    STATUS_PENETRATION,
    STATUS_STOPPED,
    SUBSTEP_FACTOR,
    make_event,
)
from ._linalg_kernels import (
    band_matvec2_neg,
    band_matvec2_neg_r,
    band_ranges,
    band_ranges_all,
    column_axpy,
    column_ranges,
    dense_matvec_t_cols,
    drift_force,
    eq8_coefficients,
    interp_table,
    solve_sparse_columns,
)
from ._maneuver_kernels import contraction_bound, maneuver_update, take_terms
from ._operator_kernels import factor_level
from ._record_kernels import record_bearings, store_row
from ._record_kernels import snapshot as snapshot_state


# ----------------------------------------------------------------------------- the loop
def run_chunk(n_steps, model, sched, settings, ops, st, out, wk):
    """``run_event_chunk`` of a plain drop (no AMB, constant spin, no ledger)."""
    n = st.u.size
    nd = model.offsets.size
    ev = make_event(n, model.bp.shape[0], 0, nd, model.X.shape[0], len(AMB_FIELDS), len(PID_FIELDS))
    run_event_chunk(n_steps, model, sched, settings, ops, st, out, wk, ev)


@njit(cache=True, fastmath=False, **no_refcount())
def run_event_chunk(n_steps, model, sched, settings, ops, st, out, wk, ev):
    """Advance the solution by ``n_steps`` base steps of dts[0] (module docstring). Stops at
    the first base step that fails at every sub-step level: counters[CNT_STATUS] and
    counters[CNT_FAIL_STEP] say why and where, st.residual[0] the residual; or, in a
    coast-down, with STATUS_STOPPED when the spin fell below the minimum speed. ``ev``:
    the AMBs, the spin state and the bookkeeping (``_kernel_layout.Event``)."""
    alpha = settings.alpha
    beta = settings.beta
    gamma = settings.gamma
    tol = settings.newton_tol
    n = st.u.size
    nS = model.S.size
    nb = model.bp.shape[0]
    nX = model.X.shape[0]
    nFp = sched.fmap.size
    maneuver = nX > 0
    exact = settings.drift_tol <= 0.0
    profile = sched.profile == 1
    na = ev.amb_p.shape[0]
    nSc = N_CONTACT_DOF * nb  # contact part of S; the AMB nodes' y, z follow
    spin_state = ev.cfg[EC_SPIN_STATE] == 1
    ledger = ev.cfg[EC_LEDGER] == 1
    extra = ev.cfg[EC_EXTRA_COLUMNS] == 1
    # a plain drop skips the event's per-step work altogether
    eventful = na > 0 or spin_state or ledger or extra
    # the ledger's matrix power (event_powers' by_operators)
    ledger_mode = ledger_mode_of(ev.cfg[EC_LEDGER_BY_OPERATORS], ev.lmats_power, ev.x_power,
                                 model.X_kind)  # fmt: skip

    def time_functions(t, spin, cF, cX):
        """Load time functions cF (nF) and matrix coefficients cX (nX) at time t: the
        schedule table interpolated at t and, in profile mode, the Eq. 8 products of the
        casing motion and the spin Omega."""
        interp_table(sched.tab_t, sched.tab, t, wk.cur, wk.row)
        if profile:
            eq8_coefficients(wk.row, spin, wk.coefv)
            for j in range(nFp):
                cF[j] = wk.coefv[sched.fmap[j]]
            for k in range(nX):
                cX[k] = wk.coefv[sched.xmap[k]]
        else:
            for j in range(nFp):
                cF[j] = wk.row[sched.fmap[j]]
            for k in range(nX):
                cX[k] = wk.row[sched.xmap[k]]

    def predictor(lvl, t0, h, active, free, nN):
        """Step 1: a_lin = A'^-1 b, the end acceleration without the step's contact force;
        wS, vtil and the Newton start uS on S[:nN]. ``free``: the spin follows its torques."""
        a1c = gamma / (beta * h)
        bh2 = beta * h * h
        t1 = t0 + h
        cu = h * h * (0.5 - beta)
        cv = h * (1.0 - gamma)
        for i in range(n):
            wk.ut[i] = st.u[i] + h * st.v[i] + cu * st.a[i]
            wk.vt[i] = st.v[i] + cv * st.a[i]
            wk.y[i] = (1.0 + alpha) * wk.vt[i] - alpha * st.v[i]
            wk.z[i] = (1.0 + alpha) * wk.ut[i] - alpha * st.u[i]
        band_matvec2_neg_r(model.offsets, ops.Cr, ops.Kr, lvl, wk.y, wk.z, wk.b, wk.op_rng)
        # loads at t0 and t1 (wk.c0, wk.c1: hht_step), HHT-weighted once per step
        for j in range(nFp):
            wk.coef[j] = (1.0 + alpha) * wk.c1[j] - alpha * wk.c0[j]
        if free:
            # unbalance at the integrated phase, with the spin's acceleration
            om0 = ev.sv[SS_OMEGA]
            om1 = ev.sv[SS_OMEGA1]
            ph0 = ev.sv[SS_PHASE]
            if om0 == wk.unb[0] and ph0 == wk.unb[1] and ev.sv[SS_OMEGA_DOT] == wk.unb[2]:
                ua0, ub0 = wk.unb[3], wk.unb[4]  # the ledger's, at this very state
            else:
                ua0, ub0 = unbalance_functions(om0, ph0, ev.sv[SS_OMEGA_DOT])
            ua1, ub1 = unbalance_functions(om1, ph0 + 0.5 * h * (om0 + om1), ev.sv[SS_OMEGA_DOT])
            wk.coef[nFp] = (1.0 + alpha) * ua1 - alpha * ua0
            wk.coef[nFp + 1] = (1.0 + alpha) * ub1 - alpha * ub0
        else:
            # unbalance: Omega^2 (cos, sin)(Omega t), valid for either spin sense
            Om = settings.spin
            Om2 = Om * Om
            wk.coef[nFp] = (1.0 + alpha) * (Om2 * math.cos(Om * t1)) - alpha * (
                Om2 * math.cos(Om * t0)
            )
            wk.coef[nFp + 1] = (1.0 + alpha) * (Om2 * math.sin(Om * t1)) - alpha * (
                Om2 * math.sin(Om * t0)
            )
        for j in range(nFp + 2):
            q = wk.coef[j]
            if q != 0.0:
                for i in range(n):
                    wk.b[i] += q * model.F[j, i]
        for k in range(nS):
            wk.b[model.S[k]] -= alpha * st.fc[k]
        if maneuver:
            # the drift force at t1 is 0 when no term is taken (negligible drift, or the
            # operators were just factored at c(t1): drift_tol = 0, exact, no iteration),
            # else it starts extrapolated from the two previous steps when they were taken
            # with these operators, else from g(t0)
            extrapolate = st.counters[CNT_G_OLD_EPOCH] == ops.epoch[lvl]
            for i in range(n):
                if not active:
                    wk.g1[i] = 0.0
                elif extrapolate:
                    wk.g1[i] = 2.0 * st.g[i] - st.g_old[i]
                else:
                    wk.g1[i] = st.g[i]
                wk.b[i] += (1.0 + alpha) * wk.g1[i] - alpha * st.g[i]
        dense_matvec_t_cols(ops.AaccT, lvl, wk.b, wk.alin, wk.col_lo, wk.col_hi)
        for k in range(nN):
            i = model.S[k]
            wk.wS[k] = wk.ut[i] + bh2 * wk.alin[i]
            # v(u) = a1 u + vtil on the contact DOFs
            wk.vtil[k] = wk.vt[i] - a1c * wk.ut[i]
        # Newton starts from the contact force extrapolated from the two previous steps
        # (column by column of P_SS, skipping zero forces: the same sums, term for term)
        for k in range(nN):
            wk.uS[k] = wk.wS[k]
        for m in range(nN):
            x = 2.0 * st.fc[m] - wk.fc_old[m]
            if x != 0.0:
                for k in range(nN):
                    wk.uS[k] += (1.0 + alpha) * ops.PssT[lvl, m, k] * x
        for k in range(nN, nS):
            wk.fS[k] = 0.0  # AMBs without current: no force
        if nN > nSc:
            # the AMB forces with the step's (known) coil currents at the start, not
            # extrapolated: their change at a controller sample is a kink, and the force hardly
            # depends on the position, so Newton usually converges at its first evaluation
            amb_forces(ev.amb_p, wk.uS, nSc, ev.amb_cur1, wk.fS, ev.amb_K)
            for m in range(nSc, nS):
                x = wk.fS[m] - (2.0 * st.fc[m] - wk.fc_old[m])
                if x != 0.0:
                    for k in range(nS):
                        wk.uS[k] += (1.0 + alpha) * ops.PssT[lvl, m, k] * x

    def newton_matrix(lvl, nN):
        """Jm = I - (1 + alpha) P_SS D on S[:nN], D block-diagonal per bearing; out of
        contact only its ring-speed entry D[4, 4] (drag torque): other columns 0."""
        for k in range(nN):
            for m in range(nN):
                wk.Jm[k, m] = 0.0
        for bm in range(nb):
            base = N_CONTACT_DOF * bm
            if wk.outb[bm, HB_FN] > 0.0:
                for jm in range(N_CONTACT_DOF):
                    for k in range(nN):
                        s = 0.0
                        for i in range(N_CONTACT_DOF):
                            s += ops.Pss[lvl, k, base + i] * wk.D[bm, i, jm]
                        wk.Jm[k, base + jm] = -(1.0 + alpha) * s
            else:
                jm = base + CD_RING_ANGLE
                d = wk.D[bm, CD_RING_ANGLE, CD_RING_ANGLE]
                for k in range(nN):
                    wk.Jm[k, jm] = -(1.0 + alpha) * (ops.Pss[lvl, k, jm] * d)
        if nN > nSc:
            amb_newton_columns(ops.Pss, lvl, ev.amb_K, nSc, alpha, wk.Jm)
        for k in range(nN):
            wk.Jm[k, k] += 1.0

    def contact_newton(lvl, a1c, spin, nN):
        """Step 2: Newton on S[:nN] (contact DOFs, AMB nodes), uS = wS + (1 + alpha) P_SS
        f(uS, a1 uS + vtil), from wk.uS; converged when the residual is below the tolerance
        (wk.fS, wk.outb: those of the returned uS). ``spin``: Omega at the step's end."""
        res = 0.0
        for _it in range(settings.newton_maxit):
            for k in range(nN):
                wk.vS[k] = a1c * wk.uS[k] + wk.vtil[k]
            all_bearing_forces(wk.uS, wk.vS, model.bp, spin, wk.fS, wk.Kt, wk.Ct, wk.outb)
            if nN > nSc:
                amb_forces(ev.amb_p, wk.uS, nSc, ev.amb_cur1, wk.fS, ev.amb_K)
            st.counters[CNT_NEWTON_ITERATIONS] += 1
            res = 0.0
            # residual column by column of P_SS (zero forces skipped: the same sums)
            for k in range(nN):
                wk.R[k] = wk.uS[k] - wk.wS[k]
            for m in range(nN):
                fm = wk.fS[m]
                if fm != 0.0:
                    for k in range(nN):
                        wk.R[k] -= (1.0 + alpha) * ops.PssT[lvl, m, k] * fm
            for k in range(nN):
                a = abs(wk.R[k])
                wk.R[k] = -wk.R[k]
                if a > res or a != a:
                    res = a
            if res <= tol:
                return STATUS_OK, res
            if res != res:
                break
            for b in range(nb):
                for i in range(N_CONTACT_DOF):
                    for j in range(N_CONTACT_DOF):
                        wk.D[b, i, j] = wk.Kt[b, i, j] + a1c * wk.Ct[b, i, j]
            newton_matrix(lvl, nN)
            if not solve_sparse_columns(wk.Jm, wk.R, wk.dU, wk.idx, wk.Jsub, wk.Rsub, wk.xsub, nN):
                break
            st.counters[CNT_LINEAR_SOLVES] += 1
            for k in range(nN):
                wk.uS[k] += wk.dU[k]
        return STATUS_CONTACT_NEWTON, res

    def end_state(lvl, h):
        """Step 3: a1 = a_lin + (1 + alpha) A'^-1[:, S] f, u1 = ut + beta h^2 a1,
        v1 = vt + gamma h a1."""
        bh2 = beta * h * h
        gh = gamma * h
        for i in range(n):
            wk.a1[i] = wk.alin[i]
        for m in range(nS):
            c = (1.0 + alpha) * wk.fS[m]
            if c != 0.0:
                column_axpy(ops.AaccT, lvl, model.S[m], c, wk.a1, wk.col_lo, wk.col_hi)
        for i in range(n):
            wk.u1[i] = wk.ut[i] + bh2 * wk.a1[i]
            wk.v1[i] = wk.vt[i] + gh * wk.a1[i]

    def prepare_maneuver(lvl, t0, h):
        """With the coefficients at t0, t1 (wk.cX0, wk.cX1): the operators rebuilt when they
        drifted (Settings.drift_tol);
        the step's drift matrices from the terms whose drift is not negligible (contraction
        above Settings.neglect_tol); g(t0) re-expressed when the operators changed. Returns
        (ok, active): ok False for a singular operator, active False when no term is taken
        (the step then runs as with constant matrices)."""
        refactor = False
        if exact:
            for k in range(nX):
                if wk.cX1[k] != ops.ref[lvl, k]:
                    refactor = True
        else:
            bound = contraction_bound(wk.cX1, ops.ref, ops.rho, lvl)
            refactor = bound > settings.drift_tol
        if refactor and not factor_level(
            model, sched, settings, ops, lvl, wk.cX1, wk, st.counters, False
        ):
            return False, False
        if st.counters[CNT_G_EPOCH] != ops.epoch[lvl]:
            drift_force(
                model.offsets, model.X, model.X_kind, ops.ref, lvl, wk.cX0, st.u, st.v, st.g
            )
            st.counters[CNT_G_EPOCH] = ops.epoch[lvl]
            st.counters[CNT_G_OLD_EPOCH] = -1
        if exact:
            return True, False
        # the terms whose drift is not negligible, with their drift c_k(t1) - r_k
        return True, take_terms(wk.cX1, ops.ref, ops.rho, lvl, settings.neglect_tol, wk.dX)

    def hht_step(lvl, t0):
        """One HHT step of size dts[lvl] from t0 (steps 1-4); the trial end state is left in
        wk (u1, v1, a1, fS, gnew, outb). Returns a STATUS_* code (st.residual[0]: why)."""
        h = sched.dts[lvl]
        a1c = gamma / (beta * h)
        active = False
        free = spin_state and ev.iv[EI_SPIN_FREE] == 1
        om0 = settings.spin
        om1 = settings.spin
        if spin_state:
            # the spin at the step's end: predicted from its rate, then iterated with the
            # contact Newton (below) until the trapezoidal rule holds to the tolerance
            om0 = ev.sv[SS_OMEGA]
            om1 = om0 + h * ev.sv[SS_OMEGA_DOT] if free else om0
            ev.sv[SS_OMEGA1] = om1
            ev.sv[SS_OMEGA_DOT1] = ev.sv[SS_OMEGA_DOT] if free else 0.0
        time_functions(t0, om0, wk.c0, wk.cX0)
        time_functions(t0 + h, om1, wk.c1, wk.cX1)
        nN = nSc  # the Newton set's size (``newton_size``)
        if na > 0:
            advance_currents(ev.amb_p, ev.amb_cur, ev.amb_cur1, ev.amb_ref, h, ev.iv[EI_MODE])
            nN = newton_size(ev.amb_cur1, nSc, nS)
        if maneuver:
            ok, active = prepare_maneuver(lvl, t0, h)
            if not ok:
                st.residual[0] = np.nan
                return STATUS_NAN
        if wk.col_stamp[0] != lvl or wk.col_stamp[1] != ops.epoch[lvl]:
            column_ranges(ops.AaccT, lvl, wk.col_lo, wk.col_hi)
            band_ranges(model.offsets, ops.Cr, lvl, n, wk.op_rng, ops.Kr)
            wk.col_stamp[0] = lvl
            wk.col_stamp[1] = ops.epoch[lvl]
        predictor(lvl, t0, h, active, free, nN)
        passes = 0
        spin_passes = 0
        # the spin's tolerance: its error times R_max h, a displacement, below the Newton's
        spin_tol = tol / (ev.par[EP_R_MAX] * h) if free else 0.0
        while True:
            status, res = contact_newton(lvl, a1c, om1, nN)
            if status != STATUS_OK:
                st.residual[0] = res
                return status
            if free:
                rate1 = spin_rate(wk.outb, model.bp, ev.par, om1)
                om_new = om0 + 0.5 * h * (ev.sv[SS_OMEGA_DOT] + rate1)
                ev.sv[SS_OMEGA_DOT1] = rate1
                moved = abs(om_new - om1) > spin_tol
                om1 = om_new
                ev.sv[SS_OMEGA1] = om1
                if moved and spin_passes < settings.newton_maxit:
                    spin_passes += 1
                    continue
            end_state(lvl, h)
            if not active:
                if maneuver:
                    for i in range(n):
                        wk.gnew[i] = 0.0
                break
            passes += 1
            size = maneuver_update(
                model.offsets, model.X, model.X_kind, wk.x_rng, wk.dX, model.S, ops.col_gain,
                ops.AaccT, wk.col_lo, wk.col_hi, lvl, alpha, beta * h * h, gamma * h, tol,
                wk.ut, wk.u1, wk.v1, wk.a1, wk.alin, wk.wS, wk.g1, wk.gnew, wk.dg, wk.corr,
            )  # fmt: skip
            if size <= tol:
                break
            if passes >= settings.newton_maxit:
                st.residual[0] = size
                st.counters[CNT_MANEUVER_PASSES] += passes
                return STATUS_MANEUVER_ITERATION
        st.counters[CNT_MANEUVER_PASSES] += passes
        ev.iv[EI_SPIN_PASSES] += spin_passes
        for i in range(n):
            if not (wk.u1[i] == wk.u1[i]) or not (wk.v1[i] == wk.v1[i]):
                st.residual[0] = np.nan
                return STATUS_NAN
        for b in range(nb):
            if wk.outb[b, HB_DELTA] > settings.max_penetration:
                st.residual[0] = wk.outb[b, HB_DELTA]
                return STATUS_PENETRATION
        return STATUS_OK

    def accept(t1, h):
        """Step 5: take the trial end state, contact and drift force, the spin and the coil
        currents; peaks."""
        for i in range(n):
            st.u[i] = wk.u1[i]
            st.v[i] = wk.v1[i]
            st.a[i] = wk.a1[i]
        if spin_state and ev.iv[EI_SPIN_FREE] == 1:
            om0 = ev.sv[SS_OMEGA]
            om1 = ev.sv[SS_OMEGA1]
            ev.sv[SS_PHASE] += 0.5 * h * (om0 + om1)
            ev.sv[SS_OMEGA] = om1
            ev.sv[SS_OMEGA_DOT] = ev.sv[SS_OMEGA_DOT1]
        for a in range(na):
            for j in range(4):
                ev.amb_cur[a, j] = ev.amb_cur1[a, j]
            ev.amb_out[a, 0] = wk.fS[nSc + 2 * a]
            ev.amb_out[a, 1] = wk.fS[nSc + 2 * a + 1]
        for k in range(nS):
            wk.fc_old[k] = st.fc[k]
            st.fc[k] = wk.fS[k]
        if maneuver:
            for i in range(n):
                st.g_old[i] = st.g[i]
                st.g[i] = wk.gnew[i]
            st.counters[CNT_G_OLD_EPOCH] = st.counters[CNT_G_EPOCH]
        record_bearings(t1, wk.outb, model.S, st.u, st.v, out.peaks, st.win_peak, wk.last_out)

    def snapshot(restore):
        """Save (restore=False) or restore the state a retried base step starts from."""
        snapshot_state(
            restore, st.u, st.v, st.a, st.g, st.g_old, st.fc, wk.fc_old, st.win_peak,
            out.peaks, wk.last_out, st.counters, spin_state, ev.sv, ev.amb_cur, ev.amb_out,
            wk.save_u, wk.save_v, wk.save_a, wk.save_g, wk.save_g_old, wk.save_fc,
            wk.save_fc_old, wk.save_win, wk.save_peaks, wk.save_last, wk.save_epoch,
            ev.amb_save, nSc,
        )  # fmt: skip

    def powers(t, lvl):
        """The ledger's powers at the current state (time t; wk.c1, wk.cX1 hold the time
        functions at t; lvl: the sub-step level whose operators the drift force st.g
        refers to)."""
        free = spin_state and ev.iv[EI_SPIN_FREE] == 1
        om = ev.sv[SS_OMEGA] if spin_state else settings.spin
        if ledger_mode == 2 and (wk.led_stamp[0] != lvl or wk.led_stamp[1] != ops.epoch[lvl]):
            ledger_stiffness(ops.Kr, lvl, ev.lmats, wk.led_dk)
            band_ranges(model.offsets, wk.led_dk, 0, n, wk.lm_rng[4], wk.led_dk)
            wk.led_stamp[0] = lvl
            wk.led_stamp[1] = ops.epoch[lvl]
        if free:
            ua, ub = unbalance_functions(om, ev.sv[SS_PHASE], ev.sv[SS_OMEGA_DOT])
            # the next step starts from this state: its predictor reuses them
            wk.unb[0], wk.unb[1], wk.unb[2] = om, ev.sv[SS_PHASE], ev.sv[SS_OMEGA_DOT]
            wk.unb[3], wk.unb[4] = ua, ub
        else:
            ua = om * om * math.cos(om * t)
            ub = om * om * math.sin(om * t)
        if ledger_mode == 1:
            band_matvec2_neg(model.offsets, ops.Cr, ops.Kr, lvl, st.v, st.u, ev.wvec[2])
        event_powers(
            model.offsets, model.S, model.bp, st.u, st.v, wk.last_out, om, free, ev.par,
            model.F, wk.c1, ua, ub, model.X, model.X_kind, ev.x_power, wk.cX1, ev.lmats,
            ev.lmats_power, st.g, ev.amb_dofs, ev.amb_out, ev.led, ev.heat, ev.wvec,
            ledger_mode, wk.led_dk, wk.lm_rng,
        )  # fmt: skip

    band_ranges_all(model.offsets, model.X, n, wk.x_rng)  # constant matrices: once a chunk
    band_ranges_all(model.offsets, ev.lmats, n, wk.lm_rng)
    L = sched.dts.size
    dt0 = sched.dts[0]
    if ledger and ev.iv[EI_POWERS_READY] == 0:
        t_start = st.counters[CNT_STEP] * dt0
        om_start = ev.sv[SS_OMEGA] if spin_state else settings.spin
        time_functions(t_start, om_start, wk.c1, wk.cX1)
        powers(t_start, 0)
        ev.iv[EI_POWERS_READY] = 1
    for _ in range(n_steps):
        step = st.counters[CNT_STEP]
        t_base = step * dt0
        if eventful:
            event_before_step(
                step, t_base, ev.cfg, ev.iv, ev.sv, settings.spin, ev.amb_p, ev.amb_dofs,
                st.u, ev.amb_pid, ev.amb_ref,
            )  # fmt: skip
        status = STATUS_OK
        nsub = 1
        lvl_done = 0
        for lvl in range(L):
            lvl_done = lvl
            if lvl == 1:
                # a failed level-0 attempt accepted nothing: the state is the step's start
                snapshot(False)
            if lvl >= 1:
                st.counters[CNT_SUBSTEP_RETRIES] += 1
                if lvl >= 2:
                    snapshot(True)
                nsub *= SUBSTEP_FACTOR
            h = sched.dts[lvl]
            for sub in range(nsub):
                t0 = t_base + sub * h
                status = hht_step(lvl, t0)
                if status != STATUS_OK:
                    break
                accept(t0 + h, h)
            if status == STATUS_OK or status == STATUS_PENETRATION or status == STATUS_NAN:
                break
        if status != STATUS_OK:
            st.counters[CNT_STATUS] = status
            st.counters[CNT_FAIL_STEP] = step
            return
        step += 1
        st.counters[CNT_STEP] = step
        for b in range(nb):
            if wk.last_out[b, HB_FN] > 0.0:
                out.counts[b, CC_STEPS] += 1
                if out.counts[b, CC_FIRST] < 0:
                    out.counts[b, CC_FIRST] = step
        stop = False
        if eventful:
            stop = event_after_step(
                step, step * dt0, wk.last_out, st.u, ev.cfg, ev.iv, ev.sv, ev.amb_p,
                ev.amb_dofs, ev.amb_cur, ev.amb_ref, ev.amb_pid, ev.amb_out, ev.amb_peaks,
                ev.amb_flags, settings.spin, ev.par,
            )  # fmt: skip
        if ledger:
            keep_powers(ev.led, ev.heat, ev.prev)
            powers(step * dt0, lvl_done)
            accumulate(ev.led, ev.heat, ev.prev, dt0)
        if step % settings.decimation == 0:
            store_row(
                step * dt0, out.hist, st.counters, st.u, st.v, wk.last_out, st.win_peak, extra,
                spin_state, settings.spin, ev.sv, ev.amb_out, ev.amb_cur, ev.amb_dofs, ev.heat,
            )  # fmt: skip
        if stop:
            st.counters[CNT_STATUS] = STATUS_STOPPED
            return
    st.counters[CNT_STATUS] = STATUS_OK
