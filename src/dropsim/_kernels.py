"""Numba kernels: touchdown-bearing contact force with its analytic tangent, and the
HHT-alpha time loop with Newton on the contact DOFs.

Conventions: every kernel is ``@njit(cache=True, fastmath=False)``: one cold start per
machine (the cache survives processes), float64 arrays only, no Python objects, no allocation
inside the time loop (work arrays are allocated once per chunk call). Kernels never raise:
they return a status code and the step where they stopped; ``dropsim.solver`` maps it to a
``ConvergenceError``. This module imports only math, numpy and numba (import-linter contract).

Bearing parameter rows (``bp[b]``), SI units:
    0 R_journal  1 R_ring  2 clearance  3 Kc  4 exponent n  5 lambda  6 mu  7 v_tol
    8 T_drag  9 w_drag  10 c_drag
Contact DOFs of a bearing (``S[5 b : 5 b + 5]``): journal y, z; inner ring y, z; ring angle.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

N_BP = 11

STATUS_OK = 0
STATUS_NEWTON = 1
STATUS_PENETRATION = 2
STATUS_NAN = 3


@njit(cache=True, fastmath=False)
def bearing_force(q, v, bp, spin, f, Kt, Ct):
    """Contact force and tangent of one bearing.

    q, v: the bearing's 5 contact DOFs and their rates (journal y, z; ring y, z; ring angle /
    ring speed). Writes the generalised force f (5: force on journal y, z; on ring y, z; net
    torque on the ring T_f - T_res) and its derivatives Kt = df/dq, Ct = df/dv (5 x 5).
    Returns (Fn, Ft, delta). Finite everywhere: out of contact only the drag torque acts, and
    contact needs |d| > c > 0, so n = d/|d| is never 0/0; tanh is smooth at zero slip.
    """
    Rr = bp[0]
    Rin = bp[1]
    c = bp[2]
    Kc = bp[3]
    p = bp[4]
    lam = bp[5]
    mu = bp[6]
    vtol = bp[7]
    for i in range(5):
        f[i] = 0.0
        for j in range(5):
            Kt[i, j] = 0.0
            Ct[i, j] = 0.0
    w = v[4]
    th = math.tanh(w / bp[9])
    f[4] = -(bp[8] * th + bp[10] * w)
    Ct[4, 4] = -(bp[8] * (1.0 - th * th) / bp[9] + bp[10])
    dy = q[0] - q[2]
    dz = q[1] - q[3]
    r = math.sqrt(dy * dy + dz * dz)
    delta = r - c
    if delta <= 0.0:
        return 0.0, 0.0, delta
    ny = dy / r
    nz = dz / r
    ty = -nz
    tz = ny
    ddy = v[0] - v[2]
    ddz = v[1] - v[3]
    ddot = ny * ddy + nz * ddz  # Eq. 3 rate: normal approach speed
    dp = delta**p
    Fn = Kc * dp * (1.0 + 1.5 * lam * ddot)  # Eq. 4, b = 1.5 lambda Kc
    if Fn <= 0.0:
        return 0.0, 0.0, delta
    # Projector (I - n n^T) / r and its 90-degree rotation give dn/dd and dt/dd.
    P00 = (1.0 - ny * ny) / r
    P01 = -ny * nz / r
    P11 = (1.0 - nz * nz) / r
    # d(ddot)/dd = ddot_vec^T P
    g0 = ddy * P00 + ddz * P01
    g1 = ddy * P01 + ddz * P11
    dFn_d0 = Kc * p * delta ** (p - 1.0) * (1.0 + 1.5 * lam * ddot) * ny + Kc * dp * 1.5 * lam * g0
    dFn_d1 = Kc * p * delta ** (p - 1.0) * (1.0 + 1.5 * lam * ddot) * nz + Kc * dp * 1.5 * lam * g1
    dFn_v0 = Kc * dp * 1.5 * lam * ny
    dFn_v1 = Kc * dp * 1.5 * lam * nz
    # Eq. 5 slip: relative whirl + journal surface - ring surface speed, along t = e_x x n
    vt = ty * ddy + tz * ddz + spin * Rr - w * Rin
    s = math.tanh(vt / vtol)
    ds = (1.0 - s * s) / vtol
    # dt/dd = R90 P: rows (-P1., P0.)
    T00 = -P01
    T01 = -P11
    T10 = P00
    T11 = P01
    dvt_d0 = ddy * T00 + ddz * T10
    dvt_d1 = ddy * T01 + ddz * T11
    Ft = -mu * Fn * s
    dFt_d0 = -mu * (s * dFn_d0 + Fn * ds * dvt_d0)
    dFt_d1 = -mu * (s * dFn_d1 + Fn * ds * dvt_d1)
    dFt_v0 = -mu * (s * dFn_v0 + Fn * ds * ty)
    dFt_v1 = -mu * (s * dFn_v1 + Fn * ds * tz)
    dFt_w = -mu * Fn * ds * (-Rin)
    # Force on the journal: Fj = -Fn n + Ft t
    Fy = -Fn * ny + Ft * ty
    Fz = -Fn * nz + Ft * tz
    # dFj/dd = -n dFn/dd - Fn P + t dFt/dd + Ft R90 P
    J00 = -ny * dFn_d0 - Fn * P00 + ty * dFt_d0 + Ft * T00
    J01 = -ny * dFn_d1 - Fn * P01 + ty * dFt_d1 + Ft * T01
    J10 = -nz * dFn_d0 - Fn * P01 + tz * dFt_d0 + Ft * T10
    J11 = -nz * dFn_d1 - Fn * P11 + tz * dFt_d1 + Ft * T11
    V00 = -ny * dFn_v0 + ty * dFt_v0
    V01 = -ny * dFn_v1 + ty * dFt_v1
    V10 = -nz * dFn_v0 + tz * dFt_v0
    V11 = -nz * dFn_v1 + tz * dFt_v1
    f[0] = Fy
    f[1] = Fz
    f[2] = -Fy
    f[3] = -Fz
    # Ring torque: friction on the ring is -Ft t at radius R_in: T_f = -Ft R_in (Eq. 6)
    f[4] += -Ft * Rin
    # d = q_journal - q_ring: d/dq_journal = +d/dd, d/dq_ring = -d/dd
    Jd = ((J00, J01), (J10, J11))
    Vd = ((V00, V01), (V10, V11))
    for i in range(2):
        for j in range(2):
            Kt[i, j] = Jd[i][j]
            Kt[i, j + 2] = -Jd[i][j]
            Kt[i + 2, j] = -Jd[i][j]
            Kt[i + 2, j + 2] = Jd[i][j]
            Ct[i, j] = Vd[i][j]
            Ct[i, j + 2] = -Vd[i][j]
            Ct[i + 2, j] = -Vd[i][j]
            Ct[i + 2, j + 2] = Vd[i][j]
    dT_d = (-Rin * dFt_d0, -Rin * dFt_d1)
    dT_v = (-Rin * dFt_v0, -Rin * dFt_v1)
    for j in range(2):
        Kt[4, j] = dT_d[j]
        Kt[4, j + 2] = -dT_d[j]
        Ct[4, j] = dT_v[j]
        Ct[4, j + 2] = -dT_v[j]
    Ct[4, 4] += -Rin * dFt_w
    Ct[0, 4] = ty * dFt_w
    Ct[1, 4] = tz * dFt_w
    Ct[2, 4] = -ty * dFt_w
    Ct[3, 4] = -tz * dFt_w
    return Fn, Ft, delta


@njit(cache=True, fastmath=False)
def all_bearing_forces(uS, vS, bp, spin, f, Kt, Ct, out):
    """Forces of every bearing on the stacked contact DOFs; out[b] = (Fn, Ft, delta)."""
    nb = bp.shape[0]
    for b in range(nb):
        k = 5 * b
        Fn, Ft, dl = bearing_force(
            uS[k : k + 5], vS[k : k + 5], bp[b], spin, f[k : k + 5], Kt[b], Ct[b]
        )
        out[b, 0] = Fn
        out[b, 1] = Ft
        out[b, 2] = dl


@njit(cache=True, fastmath=False)
def solve_dense(A, b, x, piv_work):
    """Solve A x = b by Gaussian elimination with partial pivoting (A, b overwritten)."""
    n = b.size
    for k in range(n):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > amax:
                amax = abs(A[i, k])
                p = i
        if amax == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        for i in range(k + 1, n):
            m = A[i, k] / A[k, k]
            if m != 0.0:
                for j in range(k, n):
                    A[i, j] -= m * A[k, j]
                b[i] -= m * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * x[j]
        x[i] = s / A[i, i]
    return True


@njit(cache=True, fastmath=False)
def _interp_row(grid, t, dt_grid, out):
    """Linear interpolation of the profile coefficient grid (rows at k dt_grid) at time t."""
    ng = grid.shape[0]
    nc = grid.shape[1]
    if nc == 0:
        return
    x = t / dt_grid
    k = int(math.floor(x))
    if k < 0:
        k = 0
        x = 0.0
    if k >= ng - 1:
        for j in range(nc):
            out[j] = grid[ng - 1, j]
        return
    w = x - k
    for j in range(nc):
        out[j] = (1.0 - w) * grid[k, j] + w * grid[k + 1, j]


@njit(cache=True, fastmath=False)
def _maneuver_force(Cm, Km, cc, ck, u, v, g):
    """g = -(sum_k cc_k Cm_k v + sum_j ck_j Km_j u): the state-dependent maneuver terms."""
    n = u.size
    for i in range(n):
        g[i] = 0.0
    for k in range(Cm.shape[0]):
        c = cc[k]
        if c != 0.0:
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += Cm[k, i, j] * v[j]
                g[i] -= c * s
    for k in range(Km.shape[0]):
        c = ck[k]
        if c != 0.0:
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += Km[k, i, j] * u[j]
                g[i] -= c * s


@njit(cache=True, fastmath=False)
def run_chunk(
    n_steps,
    state,
    fstate,
    istate,
    P3,
    AinvS,
    AinvF,
    Ainv,
    Cm,
    Km,
    gridF,
    gridC,
    gridK,
    S,
    bp,
    consts,
    dts,
    hist,
    peaks,
    counts,
):
    """Advance the HHT-alpha solution by ``n_steps`` base steps.

    state (6, n): rows u, v, a at the current time, the previous step's contact force on S
    (row 3, first nS entries), the previous maneuver force g (row 4), the running Fn
    maximum of the current stored interval (row 5, first nb entries).
    fstate: [residual at failure]. istate: [step, hist row, status, substeps used, newton
    iterations total, fail step]. P3 (L, n, 3n), AinvS (L, n, nS), AinvF (L, n, nF + 2),
    Ainv (L, n, n) per dt level l (dt = dts[l]): the predictor, contact, load and full inverse
    of the HHT effective matrix A = a0 M + (1 + alpha)(a1 C + K). Cm (nC, n, n), Km (nK, n, n):
    maneuver damping / stiffness matrices; gridF (ng, nF), gridC, gridK their time functions on
    the base grid (row k at t = k dts[0]). consts: [alpha, beta, gamma, Omega, newton_tol,
    newton_maxit, max_penetration, decimation, store_every_offset]. hist rows:
    t, u (n), v (n), then per bearing Fn, Ft, delta, window-peak Fn. peaks (nb, 5): max Fn,
    t at max Fn, max delta, max |Ft|, max ring speed. counts (nb, 2): steps in contact, first
    contact step (-1 none).
    """
    n = state.shape[1]
    nS = S.size
    nb = bp.shape[0]
    nF = AinvF.shape[2]
    nFp = gridF.shape[1]
    L = dts.size
    alpha = consts[0]
    beta = consts[1]
    gamma = consts[2]
    Omega = consts[3]
    tol = consts[4]
    maxit = int(consts[5])
    max_pen = consts[6]
    dec = int(consts[7])
    dt0 = dts[0]
    maneuver = Cm.shape[0] + Km.shape[0] > 0

    u = state[0]
    v = state[1]
    a = state[2]
    fc_prev = state[3]
    g_prev = state[4]

    # work arrays, allocated once per chunk
    x3 = np.empty(3 * n)
    ulin = np.empty(n)
    w = np.empty(n)
    u1 = np.empty(n)
    v1 = np.empty(n)
    a1 = np.empty(n)
    g1 = np.empty(n)
    gnew = np.empty(n)
    dg = np.empty(n)
    coef0 = np.empty(nF)
    coef1 = np.empty(nF)
    cc = np.empty(Cm.shape[0])
    ck = np.empty(Km.shape[0])
    uS = np.empty(nS)
    vS = np.empty(nS)
    vtil = np.empty(nS)
    wS = np.empty(nS)
    fS = np.empty(nS)
    R = np.empty(nS)
    dU = np.empty(nS)
    Jm = np.empty((nS, nS))
    Kt = np.empty((nb, 5, 5))
    Ct = np.empty((nb, 5, 5))
    D = np.empty((nb, 5, 5))
    piv = np.empty(nS, dtype=np.int64)
    outb = np.empty((nb, 3))
    save = np.empty((5, n))
    # running maximum of Fn in the current stored interval: kept in the state (row 5) so a
    # window that straddles two chunk calls keeps its peak
    win_peak = state[5]
    psave = np.empty((nb, 5))
    wsave = np.empty(nb)
    last_out = np.zeros((nb, 3))

    for _ in range(n_steps):
        step = istate[0]
        t_base = step * dt0
        for r in range(5):
            for i in range(n):
                save[r, i] = state[r, i]
        for b in range(nb):
            wsave[b] = win_peak[b]
            for j in range(5):
                psave[b, j] = peaks[b, j]
        ok = False
        for lvl in range(L):
            nsub = 1
            for _k in range(lvl):
                nsub *= 4
            dt = dts[lvl]
            a0c = 1.0 / (beta * dt * dt)
            a1c = gamma / (beta * dt)
            if lvl > 0:
                # retry from the saved state; peaks of the discarded attempt are dropped too
                for r in range(5):
                    for i in range(n):
                        state[r, i] = save[r, i]
                for b in range(nb):
                    win_peak[b] = wsave[b]
                    for j in range(5):
                        peaks[b, j] = psave[b, j]
                istate[3] += 1
            status = STATUS_OK
            for sub in range(nsub):
                t0 = t_base + sub * dt
                t1 = t0 + dt
                # ---- loads at t0 and t1 (profile grid + unbalance)
                _interp_row(gridF, t0, dt0, coef0)
                _interp_row(gridF, t1, dt0, coef1)
                coef0[nFp] = Omega * Omega * math.cos(Omega * t0)
                coef0[nFp + 1] = Omega * Omega * math.sin(Omega * t0)
                coef1[nFp] = Omega * Omega * math.cos(Omega * t1)
                coef1[nFp + 1] = Omega * Omega * math.sin(Omega * t1)
                # ---- linear predictor
                for i in range(n):
                    x3[i] = u[i]
                    x3[n + i] = v[i]
                    x3[2 * n + i] = a[i]
                for j in range(nF):  # HHT-weighted load coefficients, once per step
                    coef1[j] = (1.0 + alpha) * coef1[j] - alpha * coef0[j]
                for i in range(n):
                    s = 0.0
                    for j in range(3 * n):
                        s += P3[lvl, i, j] * x3[j]
                    for j in range(nF):
                        s += AinvF[lvl, i, j] * coef1[j]
                    for j in range(nS):
                        s -= alpha * AinvS[lvl, i, j] * fc_prev[j]
                    ulin[i] = s
                if maneuver:
                    for i in range(n):
                        s = 0.0
                        for j in range(n):
                            s += Ainv[lvl, i, j] * g_prev[j]
                        ulin[i] -= alpha * s
                    _interp_row(gridC, t1, dt0, cc)
                    _interp_row(gridK, t1, dt0, ck)
                    for i in range(n):
                        g1[i] = g_prev[i]
                else:
                    for i in range(n):
                        g1[i] = 0.0
                # v(u) = a1c u + vtil on the contact DOFs
                for k in range(nS):
                    i = S[k]
                    vtil[k] = (
                        v[i]
                        + dt * (1.0 - gamma) * a[i]
                        - a1c * (u[i] + dt * v[i])
                        - gamma * dt * (1.0 / (2.0 * beta) - 1.0) * a[i]
                    )
                fp_iter = 0
                while True:
                    # w = ulin + (1 + alpha) A^-1 g1
                    if maneuver:
                        for i in range(n):
                            s = 0.0
                            for j in range(n):
                                s += Ainv[lvl, i, j] * g1[j]
                            w[i] = ulin[i] + (1.0 + alpha) * s
                    else:
                        for i in range(n):
                            w[i] = ulin[i]
                    # ---- Newton on the contact DOFs: uS = wS + (1+alpha) P_SS f(uS, vS)
                    for k in range(nS):
                        wS[k] = w[S[k]]
                    if fp_iter == 0:  # later passes start from the previous pass's solution
                        for k in range(nS):
                            s = wS[k]
                            for m in range(nS):
                                s += (1.0 + alpha) * AinvS[lvl, S[k], m] * fc_prev[m]
                            uS[k] = s
                    converged = False
                    res = 0.0
                    for _it in range(maxit):
                        for k in range(nS):
                            vS[k] = a1c * uS[k] + vtil[k]
                        all_bearing_forces(uS, vS, bp, Omega, fS, Kt, Ct, outb)
                        istate[4] += 1
                        for k in range(nS):
                            s = uS[k] - wS[k]
                            for m in range(nS):
                                s -= (1.0 + alpha) * AinvS[lvl, S[k], m] * fS[m]
                            R[k] = -s
                        for b in range(nb):
                            for i in range(5):
                                for j in range(5):
                                    D[b, i, j] = Kt[b, i, j] + a1c * Ct[b, i, j]
                        for k in range(nS):
                            for m in range(nS):
                                bm = m // 5
                                jm = m % 5
                                s = 0.0
                                for i in range(5):
                                    s += AinvS[lvl, S[k], 5 * bm + i] * D[bm, i, jm]
                                Jm[k, m] = -(1.0 + alpha) * s
                            Jm[k, k] += 1.0
                        res = 0.0
                        for k in range(nS):
                            if abs(R[k]) > res:
                                res = abs(R[k])
                        if not solve_dense(Jm, R, dU, piv):
                            break
                        du = 0.0
                        for k in range(nS):
                            uS[k] += dU[k]
                            if abs(dU[k]) > du:
                                du = abs(dU[k])
                        if not (du == du):
                            break
                        if du <= tol:
                            converged = True
                            break
                    if not converged:
                        status = STATUS_NEWTON
                        fstate[0] = res
                        break
                    for k in range(nS):
                        vS[k] = a1c * uS[k] + vtil[k]
                    all_bearing_forces(uS, vS, bp, Omega, fS, Kt, Ct, outb)
                    # ---- full update u1 = w + (1 + alpha) A^-1[:, S] f
                    for i in range(n):
                        s = w[i]
                        for m in range(nS):
                            s += (1.0 + alpha) * AinvS[lvl, i, m] * fS[m]
                        u1[i] = s
                    for i in range(n):
                        a1[i] = a0c * (u1[i] - u[i] - dt * v[i]) - (1.0 / (2.0 * beta) - 1.0) * a[i]
                        v1[i] = v[i] + dt * ((1.0 - gamma) * a[i] + gamma * a1[i])
                    if not maneuver:
                        break
                    _maneuver_force(Cm, Km, cc, ck, u1, v1, gnew)
                    for i in range(n):
                        dg[i] = gnew[i] - g1[i]
                        g1[i] = gnew[i]
                    corr = 0.0
                    for i in range(n):
                        s = 0.0
                        for j in range(n):
                            s += Ainv[lvl, i, j] * dg[j]
                        s = abs((1.0 + alpha) * s)
                        if s > corr:
                            corr = s
                    fp_iter += 1
                    # at least two passes: the accepted u1 must be solved with g evaluated at
                    # the step's own end state (a lagged g would make the scheme 1st order)
                    if corr <= tol and fp_iter >= 2:
                        break
                    if fp_iter >= maxit:
                        # the maneuver-term iteration did not settle: report, never accept
                        status = STATUS_NEWTON
                        fstate[0] = corr
                        break
                if status != STATUS_OK:
                    break
                # ---- checks and accept
                bad = False
                for i in range(n):
                    if not (u1[i] == u1[i]) or not (v1[i] == v1[i]):
                        bad = True
                if bad:
                    status = STATUS_NAN
                    fstate[0] = np.nan
                    break
                pen = False
                for b in range(nb):
                    if outb[b, 2] > max_pen:
                        pen = True
                        fstate[0] = outb[b, 2]
                if pen:
                    status = STATUS_PENETRATION
                    break
                for i in range(n):
                    u[i] = u1[i]
                    v[i] = v1[i]
                    a[i] = a1[i]
                for k in range(nS):
                    fc_prev[k] = fS[k]
                if maneuver:
                    for i in range(n):
                        g_prev[i] = g1[i]
                # ring angles carry no stiffness and no force depends on them: re-zero so the
                # angle keeps full float64 resolution
                for b in range(nb):
                    u[S[5 * b + 4]] = 0.0
                for b in range(nb):
                    Fn = outb[b, 0]
                    if Fn > peaks[b, 0]:
                        peaks[b, 0] = Fn
                        peaks[b, 1] = t1
                    if outb[b, 2] > peaks[b, 2]:
                        peaks[b, 2] = outb[b, 2]
                    if abs(outb[b, 1]) > peaks[b, 3]:
                        peaks[b, 3] = abs(outb[b, 1])
                    wr = v[S[5 * b + 4]]
                    if abs(wr) > abs(peaks[b, 4]):
                        peaks[b, 4] = wr
                    if Fn > win_peak[b]:
                        win_peak[b] = Fn
                    last_out[b, 0] = outb[b, 0]
                    last_out[b, 1] = outb[b, 1]
                    last_out[b, 2] = outb[b, 2]
            if status == STATUS_OK:
                ok = True
                break
            if status == STATUS_PENETRATION or status == STATUS_NAN:
                break
        if not ok:
            istate[2] = status
            istate[5] = step
            return
        step += 1
        istate[0] = step
        for b in range(nb):
            if last_out[b, 0] > 0.0:
                counts[b, 0] += 1
                if counts[b, 1] < 0:
                    counts[b, 1] = step
        if step % dec == 0:
            row = istate[1]
            if row < hist.shape[0]:
                hist[row, 0] = step * dt0
                for i in range(n):
                    hist[row, 1 + i] = u[i]
                    hist[row, 1 + n + i] = v[i]
                for b in range(nb):
                    k = 1 + 2 * n + 4 * b
                    hist[row, k] = last_out[b, 0]
                    hist[row, k + 1] = last_out[b, 1]
                    hist[row, k + 2] = last_out[b, 2]
                    hist[row, k + 3] = win_peak[b]
                    win_peak[b] = 0.0
                istate[1] = row + 1
    istate[2] = STATUS_OK
