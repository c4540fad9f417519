"""Numba kernels: touchdown-bearing contact force with its analytic tangent (Eq. 3-6).

Conventions as in ``dropsim._kernels``: ``@njit(cache=True, fastmath=False)``, float64
arrays, no allocation, never raise. The functions the time loop calls are inlined into it
and index the stacked arrays in place: a slice or view costs two atomic reference-count
updates. The bearing parameter row ``bp`` is read by the names of ``dropsim._kernel_layout``
(``BP_*``); the 5 contact DOFs of a bearing are journal y, z; inner ring y, z; ring angle
(``CD_*``). Imports only math and numba.
"""

from __future__ import annotations

import math

from numba import njit

from ._kernel_cache import lean_loading
from ._kernel_layout import (
    BP_C_DRAG,
    BP_CLEARANCE,
    BP_EXPONENT,
    BP_JOURNAL_RADIUS,
    BP_KC,
    BP_LAMBDA,
    BP_MU,
    BP_RING_RADIUS,
    BP_T_DRAG,
    BP_V_TOL,
    BP_W_DRAG,
    CD_JOURNAL_Y,
    CD_JOURNAL_Z,
    CD_RING_ANGLE,
    CD_RING_Y,
    CD_RING_Z,
    HB_DELTA,
    HB_FN,
    HB_FT,
    N_CONTACT_DOF,
)

lean_loading()  # numba loads the cached kernels without its compiler's refresh


@njit(cache=True, fastmath=False, inline="always")
def bearing_force_at(q, v, k, bp, b, spin, f, Kt, Ct):
    """Contact force and tangent of bearing b, whose 5 contact DOFs are q[k : k + 5].

    q, v: stacked contact DOFs and their rates (per bearing: journal y, z; ring y, z; ring
    angle / ring speed). Writes the generalised force f[k : k + 5] (force on journal y, z; on
    ring y, z; net torque on the ring T_f - T_res) and its derivatives Kt[b] = df/dq,
    Ct[b] = df/dv (5 x 5); bp[b] is the bearing's parameter row. Everything is indexed in
    place (no views: module docstring). ``spin`` is the signed rotor speed Omega (rad/s;
    negative for the negative spin sense). Returns (Fn, Ft, delta). Finite everywhere: out
    of contact only the drag torque acts, and contact needs |d| > c > 0, so n = d/|d| is
    never 0/0; tanh is smooth at zero slip.
    """
    Rr = bp[b, BP_JOURNAL_RADIUS]
    Rin = bp[b, BP_RING_RADIUS]
    c = bp[b, BP_CLEARANCE]
    Kc = bp[b, BP_KC]
    p = bp[b, BP_EXPONENT]
    lam = bp[b, BP_LAMBDA]
    mu = bp[b, BP_MU]
    vtol = bp[b, BP_V_TOL]
    w_drag = bp[b, BP_W_DRAG]
    for i in range(N_CONTACT_DOF):
        f[k + i] = 0.0
        for j in range(N_CONTACT_DOF):
            Kt[b, i, j] = 0.0
            Ct[b, i, j] = 0.0
    # ring drag torque T_res (Eq. 6), odd in the ring speed w: valid for either sense
    w = v[k + CD_RING_ANGLE]
    th = math.tanh(w / w_drag)
    f[k + CD_RING_ANGLE] = -(bp[b, BP_T_DRAG] * th + bp[b, BP_C_DRAG] * w)
    Ct[b, 4, 4] = -(bp[b, BP_T_DRAG] * (1.0 - th * th) / w_drag + bp[b, BP_C_DRAG])
    dy = q[k + CD_JOURNAL_Y] - q[k + CD_RING_Y]
    dz = q[k + CD_JOURNAL_Z] - q[k + CD_RING_Z]
    r = math.sqrt(dy * dy + dz * dz)
    delta = r - c
    if delta <= 0.0:
        return 0.0, 0.0, delta
    ny = dy / r
    nz = dz / r
    ty = -nz
    tz = ny
    ddy = v[k + CD_JOURNAL_Y] - v[k + CD_RING_Y]
    ddz = v[k + CD_JOURNAL_Z] - v[k + CD_RING_Z]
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
    # d(Kc delta^p)/d delta = p Kc delta^p / delta (delta > 0 here): one power, not two
    dstat = Kc * p * (dp / delta) * (1.0 + 1.5 * lam * ddot)
    ddamp = Kc * dp * 1.5 * lam
    dFn_d0 = dstat * ny + ddamp * g0
    dFn_d1 = dstat * nz + ddamp * g1
    dFn_v0 = ddamp * ny
    dFn_v1 = ddamp * nz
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
    f[k + CD_JOURNAL_Y] = Fy
    f[k + CD_JOURNAL_Z] = Fz
    f[k + CD_RING_Y] = -Fy
    f[k + CD_RING_Z] = -Fz
    # Ring torque: friction on the ring is -Ft t at radius R_in: T_f = -Ft R_in (Eq. 6)
    f[k + CD_RING_ANGLE] += -Ft * Rin
    # d = q_journal - q_ring: d/dq_journal = +d/dd, d/dq_ring = -d/dd. Rows and columns of
    # Kt[b], Ct[b] are the contact DOFs in CONTACT_DOF_FIELDS order (CD_*).
    Kt[b, 0, 0] = J00
    Kt[b, 0, 1] = J01
    Kt[b, 1, 0] = J10
    Kt[b, 1, 1] = J11
    Ct[b, 0, 0] = V00
    Ct[b, 0, 1] = V01
    Ct[b, 1, 0] = V10
    Ct[b, 1, 1] = V11
    for i in range(2):
        for j in range(2):
            Kt[b, i, j + 2] = -Kt[b, i, j]
            Kt[b, i + 2, j] = -Kt[b, i, j]
            Kt[b, i + 2, j + 2] = Kt[b, i, j]
            Ct[b, i, j + 2] = -Ct[b, i, j]
            Ct[b, i + 2, j] = -Ct[b, i, j]
            Ct[b, i + 2, j + 2] = Ct[b, i, j]
    Kt[b, 4, 0] = -Rin * dFt_d0
    Kt[b, 4, 1] = -Rin * dFt_d1
    Kt[b, 4, 2] = Rin * dFt_d0
    Kt[b, 4, 3] = Rin * dFt_d1
    Ct[b, 4, 0] = -Rin * dFt_v0
    Ct[b, 4, 1] = -Rin * dFt_v1
    Ct[b, 4, 2] = Rin * dFt_v0
    Ct[b, 4, 3] = Rin * dFt_v1
    Ct[b, 4, 4] += -Rin * dFt_w
    Ct[b, 0, 4] = ty * dFt_w
    Ct[b, 1, 4] = tz * dFt_w
    Ct[b, 2, 4] = -ty * dFt_w
    Ct[b, 3, 4] = -tz * dFt_w
    return Fn, Ft, delta


@njit(cache=True, fastmath=False)
def bearing_force(q, v, bp, spin, f, Kt, Ct):
    """Contact force and tangent of one bearing.

    q, v: the bearing's 5 contact DOFs and their rates (journal y, z; ring y, z; ring angle /
    ring speed). Writes the generalised force f (5: force on journal y, z; on ring y, z; net
    torque on the ring T_f - T_res) and its derivatives Kt = df/dq, Ct = df/dv (5 x 5).
    ``spin`` is the signed rotor speed Omega (rad/s; negative for the negative spin sense).
    Returns (Fn, Ft, delta): ``bearing_force_at`` for a single bearing row ``bp``.
    """
    return bearing_force_at(
        q, v, 0, bp.reshape(1, bp.size), 0, spin, f, Kt.reshape(1, 5, 5), Ct.reshape(1, 5, 5)
    )


@njit(cache=True, fastmath=False, inline="always")
def all_bearing_forces(uS, vS, bp, spin, f, Kt, Ct, out):
    """Forces of every bearing on the stacked contact DOFs; out[b, HB_FN / HB_FT / HB_DELTA]
    = Fn, Ft, delta (N, N, m)."""
    for b in range(bp.shape[0]):
        Fn, Ft, dl = bearing_force_at(uS, vS, N_CONTACT_DOF * b, bp, b, spin, f, Kt, Ct)
        out[b, HB_FN] = Fn
        out[b, HB_FT] = Ft
        out[b, HB_DELTA] = dl


@njit(cache=True, fastmath=False, inline="always")
def contact_powers_at(u, v, S, k, bp, b, spin, Ft):
    """Powers (W) leaving the mechanical system at bearing b, whose contact DOFs are the
    system DOFs S[k : k + 5] of the state (u, v): the journal-ring friction -Ft v_t (>= 0
    for the tanh law; Ft the tangential force on the journal of that state), the ring drag
    T_res w (Eq. 6) and the Hunt-Crossley dissipation of Eq. 4 (Kc delta^n 1.5 lambda
    ddot^2; all of -Kc delta^n ddot while the force is clipped at zero). Returns (friction,
    drag, contact damping)."""
    w = v[S[k + CD_RING_ANGLE]]
    drag = (bp[b, BP_T_DRAG] * math.tanh(w / bp[b, BP_W_DRAG]) + bp[b, BP_C_DRAG] * w) * w
    dy = u[S[k + CD_JOURNAL_Y]] - u[S[k + CD_RING_Y]]
    dz = u[S[k + CD_JOURNAL_Z]] - u[S[k + CD_RING_Z]]
    r = math.sqrt(dy * dy + dz * dz)
    delta = r - bp[b, BP_CLEARANCE]
    if delta <= 0.0:
        return 0.0, drag, 0.0
    ny = dy / r
    nz = dz / r
    ddy = v[S[k + CD_JOURNAL_Y]] - v[S[k + CD_RING_Y]]
    ddz = v[S[k + CD_JOURNAL_Z]] - v[S[k + CD_RING_Z]]
    ddot = ny * ddy + nz * ddz
    vt = -nz * ddy + ny * ddz + spin * bp[b, BP_JOURNAL_RADIUS] - w * bp[b, BP_RING_RADIUS]
    fe = bp[b, BP_KC] * delta ** bp[b, BP_EXPONENT]
    lam = bp[b, BP_LAMBDA]
    if fe * (1.0 + 1.5 * lam * ddot) <= 0.0:
        hc = -fe * ddot
    else:
        hc = fe * 1.5 * lam * ddot * ddot
    return -Ft * vt, drag, hc
