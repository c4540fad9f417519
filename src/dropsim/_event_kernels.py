"""Numba kernels: the event parts of the time loop (AMB levitation and its failure, the rotor
spin as a state, the energy and heat bookkeeping), called by ``_hht_kernels``.

Conventions as in ``dropsim._kernels``. These functions take plain arrays (the fields of
``_kernel_layout.Event`` and of the drop's tuples), never the tuples themselves, so that
the inlined calls cost no reference counting (``_hht_kernels`` module docstring). Imports
only math, numpy and numba.

AMB in the step (``_amb_kernels`` for the physics): the controller is sampled at the start
of every ``steps_per_sample``-th base step from the sensor nodes' displacements and its
current references are held until the next sample (zero-order hold); the coil currents
follow their references exactly over each (sub)step (``coil_current_step``), so the
currents at the end of a step are known before its Newton iteration, and the AMB force at
the AMB node is a function of that node's displacement alone: its two DOFs join the
contact DOFs in the Newton set S (``amb_forces``, tangent ``amb_newton_columns``).

Spin (``_coastdown_kernels``): Ip dOmega/dt = sum_b R_b Ft_b + T_drive - c1 Omega -
c2 Omega |Omega|, trapezoidal in time (``spin_rate``); the unbalance load follows the
integrated phase phi: force of a mass m at eccentricity e, m e (Omega^2 cos phi +
Omega_dot sin phi, Omega^2 sin phi - Omega_dot cos phi) in the rotating basis
(``unbalance_functions``).
"""

from __future__ import annotations

import math

from numba import njit

from ._amb_kernels import (
    AP_L,
    AP_R,
    AP_VDIS,
    AP_VMAX,
    AP_WAMP,
    amb_force_at,
    amb_sample,
    amb_saturation_at,
    coil_current_step,
)
from ._contact_kernels import contact_powers_at
from ._kernel_layout import (
    AD_SENSOR_Y,
    AD_SENSOR_Z,
    AD_Y,
    AD_Z,
    AK_CURRENT,
    AK_FORCE,
    AK_FORCE_LEVITATED,
    AK_FY_LEVITATED,
    AK_FZ_LEVITATED,
    AK_T_FORCE,
    BP_JOURNAL_RADIUS,
    CAUSE_CONTROLLER,
    CAUSE_POWER_LOSS,
    CAUSE_SATURATION,
    CAUSE_UNEXPLAINED,
    EC_FAIL_MODE,
    EC_FAIL_STEP,
    EC_RELEVITATE,
    EC_SPIN_STATE,
    EC_STEPS_PER_SAMPLE,
    EI_CAUSE,
    EI_FAILURE,
    EI_FLAGS_AT_TOUCHDOWN,
    EI_FREE_STEP,
    EI_LAST_CONTACT,
    EI_MODE,
    EI_SATURATED_SINCE,
    EI_SPIN_FREE,
    EI_TOUCHDOWN,
    EP_C1,
    EP_C2,
    EP_DRIVE,
    EP_IP,
    EP_MIN_SPEED,
    HB_FN,
    HB_FT,
    HT_DRAG,
    HT_DRAG_WIN,
    HT_FRICTION,
    HT_FRICTION_WIN,
    HT_P_DRAG,
    HT_P_FRICTION,
    LG_P_AMB,
    LG_P_CONTACT_DAMPING,
    LG_P_DAMPING,
    LG_P_DRIVE,
    LG_P_EXTERNAL,
    LM_DAMPING,
    LM_DC,
    LM_DK,
    LM_K,
    MODE_NORMAL,
    MODE_POWER_LOSS,
    N_CONTACT_DOF,
    N_LEDGER,
    SS_OMEGA,
    SS_OMEGA_DOT,
    SS_PHASE,
    X_DAMPING,
)
from ._linalg_kernels import band_matvec_add_row, band_matvec_add_row_r


@njit(cache=True, fastmath=False)
def amb_sample_all(ap, dofs, u, pid, ref, mode):
    """Controller sample of every AMB from the sensor displacements in u (m); updates the
    PID states and the held current references in place."""
    for a in range(ap.shape[0]):
        amb_sample(ap[a], u[dofs[a, AD_SENSOR_Y]], u[dofs[a, AD_SENSOR_Z]], pid[a], ref[a], mode)


@njit(cache=True, fastmath=False, inline="always")
def advance_currents(ap, cur, cur1, ref, h, mode):
    """cur1 = the coil currents after h (s) from cur with the references ref held (exact
    for any h); after a power loss the coils discharge (L/R or through V_dis)."""
    amp = MODE_POWER_LOSS if mode == MODE_POWER_LOSS else 0
    for a in range(ap.shape[0]):
        R = ap[a, AP_R]
        L = ap[a, AP_L]
        lw = L * ap[a, AP_WAMP]
        vmax = ap[a, AP_VMAX]
        # the linear regime of the current loop, the usual case, costs one exp per AMB
        decay = math.exp(-ap[a, AP_WAMP] * h)
        for j in range(4):
            i = cur[a, j]
            r = ref[a, j]
            if amp == 0 and r >= 0.0 and abs(R * i + lw * (r - i)) <= vmax:
                cur1[a, j] = r + (i - r) * decay
            else:
                cur1[a, j] = coil_current_step(
                    i, r, h, R, L, vmax, ap[a, AP_WAMP], ap[a, AP_VDIS], amp
                )


@njit(cache=True, fastmath=False, inline="always")
def amb_forces(ap, uS, k0, cur1, fS, Kt):
    """AMB forces on S[k0 + 2a : k0 + 2a + 2] (the AMB nodes' y, z) at the trial uS with the
    trial currents, and their tangents Kt[a]. An AMB whose four currents are 0 (coils
    discharged after a power loss) pulls with 0 force and 0 stiffness, what the force law
    gives: not evaluated."""
    for a in range(ap.shape[0]):
        if cur1[a, 0] == 0.0 and cur1[a, 1] == 0.0 and cur1[a, 2] == 0.0 and cur1[a, 3] == 0.0:
            k = k0 + 2 * a
            fS[k] = 0.0
            fS[k + 1] = 0.0
            for i in range(2):
                for j in range(2):
                    Kt[a, i, j] = 0.0
        else:
            amb_force_at(ap, a, uS, k0 + 2 * a, cur1, fS, Kt)


@njit(cache=True, fastmath=False, inline="always")
def newton_size(cur1, nSc, nS):
    """The Newton set of a step: all nS DOFs of S, or its contact part S[:nSc] while no AMB
    coil carries current (after a power loss): the AMB nodes' force is then 0 whatever
    their displacement, so their rows are no unknowns (the same contact forces, half the
    work of the 14 x 14 Newton)."""
    for a in range(cur1.shape[0]):
        for j in range(4):
            if cur1[a, j] != 0.0:
                return nS
    return nSc


@njit(cache=True, fastmath=False, inline="always")
def amb_newton_columns(Pss, lvl, Kt, k0, alpha, Jm):
    """The AMB columns of the Newton matrix, Jm[:, k0 + 2a + j] = -(1 + alpha) (P_SS D)[:, .]
    with D the AMB's 2 x 2 force tangent (no velocity dependence)."""
    nS = Jm.shape[0]
    for a in range(Kt.shape[0]):
        base = k0 + 2 * a
        for jm in range(2):
            for k in range(nS):
                s = Pss[lvl, k, base] * Kt[a, 0, jm] + Pss[lvl, k, base + 1] * Kt[a, 1, jm]
                Jm[k, base + jm] = -(1.0 + alpha) * s


@njit(cache=True, fastmath=False, inline="always")
def unbalance_functions(om, phase, om_dot):
    """Time functions of the unbalance vectors (U_c, U_s) for a rotor at spin om (rad/s),
    phase phi (rad) and spin acceleration om_dot (rad/s^2) (module docstring)."""
    c = math.cos(phase)
    s = math.sin(phase)
    return om * om * c + om_dot * s, om * om * s - om_dot * c


@njit(cache=True, fastmath=False, inline="always")
def spin_rate(outb, bp, par, om):
    """dOmega/dt (rad/s^2) from the tangential contact forces outb[:, HB_FT] (N, on the
    journals along t = e_x x n: moment R Ft about +x), the drive and the windage at om."""
    T = par[EP_DRIVE] - par[EP_C1] * om - par[EP_C2] * om * abs(om)
    for b in range(bp.shape[0]):
        T += bp[b, BP_JOURNAL_RADIUS] * outb[b, HB_FT]
    return T / par[EP_IP]


@njit(cache=True, fastmath=False, inline="always")
def dot4_row(Y, r, y):
    """Y[r] . y (row r of Y indexed in place) with four partial sums (a power of the
    ledger, not a reference result: the order of summation is free, and four chains keep
    the adder busy)."""
    n = y.size
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    i = 0
    while i + 4 <= n:
        s0 += Y[r, i] * y[i]
        s1 += Y[r, i + 1] * y[i + 1]
        s2 += Y[r, i + 2] * y[i + 2]
        s3 += Y[r, i + 3] * y[i + 3]
        i += 4
    while i < n:
        s0 += Y[r, i] * y[i]
        i += 1
    return (s0 + s1) + (s2 + s3)


@njit(cache=True, fastmath=False, inline="always")
def event_powers(
    offsets, S, bp, u, v, last_out, om, spin_free, par, F, cF, ua, ub, X, X_kind, x_power,
    cX, lmats, lmats_power, g, amb_dofs, amb_out, led, heat, wvec, by_operators, led_dk,
    lm_rng,
):  # fmt: skip
    """Powers (W) at the state (u, v), spin om, into led[LG_P_*] and heat[:, HT_P_*]:
    friction and drag per bearing, Hunt-Crossley, damping v^T C_d v, AMB F . v, external
    (the loads sum_j cF_j F_j and the unbalance ua U_c + ub U_s, F's last two rows, and the
    maneuver and gyroscopic matrices taken as forces: -(dC v + dK u + sum_k c_k X_k x) + g,
    g the drift force; matrices that do no work are skipped) and the drive: while the spin
    is held, the power that holds it against the friction torques; once free, (drive -
    windage torque) Omega. The forces are summed into wvec (axpy loops) and dotted once.
    With ``by_operators`` >= 1 (many X_k doing work) the matrices' force is taken through the
    step's operators instead, -(C_r - C_d) v - (K_r - K) u + g (C_r, K_r at the reference
    coefficients, g the drift from them; the caller leaves -(C_r v + K_r u) in wvec[2]):
    three more banded products whatever the number of X_k; with ``by_operators`` = 2 (no
    damping-like term does work: C_r - C_d skew or zero, so v . (C_r - C_d) v = 0 is not
    computed) one, -(K_r - K) u with ``led_dk`` = K_r - K (``ledger_stiffness``).
    ``lm_rng``: the nonzero range of each diagonal of lmats[0..3] and led_dk (4), by
    ``_linalg_kernels.band_ranges``: the products skip only zeros."""
    nb = bp.shape[0]
    hc = 0.0
    torque = 0.0
    for b in range(nb):
        pf, pd, ph = contact_powers_at(u, v, S, N_CONTACT_DOF * b, bp, b, om, last_out[b, HB_FT])
        heat[b, HT_P_FRICTION] = pf
        heat[b, HT_P_DRAG] = pd
        hc += ph
        torque += bp[b, BP_JOURNAL_RADIUS] * last_out[b, HB_FT]
    led[LG_P_CONTACT_DAMPING] = hc
    # wvec's rows are indexed in place, never taken as views (a view costs reference
    # counting and kept the loops below from vectorising: 0.2 us a step, measured)
    n = u.size
    for i in range(n):
        wvec[0, i] = 0.0
    band_matvec_add_row_r(offsets, lmats, LM_DAMPING, v, 1.0, wvec, 0, lm_rng, LM_DAMPING)
    led[LG_P_DAMPING] = dot4_row(wvec, 0, v)
    pa = 0.0
    for a in range(amb_dofs.shape[0]):
        pa += amb_out[a, 0] * v[amb_dofs[a, AD_Y]] + amb_out[a, 1] * v[amb_dofs[a, AD_Z]]
    led[LG_P_AMB] = pa
    nF = cF.size
    for i in range(n):
        wvec[1, i] = g[i] + ua * F[nF, i] + ub * F[nF + 1, i]
    for j in range(nF):
        c = cF[j]
        if c != 0.0:
            for i in range(n):
                wvec[1, i] += c * F[j, i]
    if by_operators == 2:
        band_matvec_add_row_r(offsets, led_dk, 0, u, -1.0, wvec, 1, lm_rng, 4)
    elif by_operators == 1:
        for i in range(n):
            wvec[1, i] += wvec[2, i] + wvec[0, i]
        band_matvec_add_row_r(offsets, lmats, LM_K, u, 1.0, wvec, 1, lm_rng, LM_K)
    else:
        if lmats_power[LM_DC] == 1:
            band_matvec_add_row(offsets, lmats, LM_DC, v, -1.0, wvec, 1)
        if lmats_power[LM_DK] == 1:
            band_matvec_add_row(offsets, lmats, LM_DK, u, -1.0, wvec, 1)
        for k in range(X.shape[0]):
            if x_power[k] == 1 and cX[k] != 0.0:
                if X_kind[k] == X_DAMPING:
                    band_matvec_add_row(offsets, X, k, v, -cX[k], wvec, 1)
                else:
                    band_matvec_add_row(offsets, X, k, u, -cX[k], wvec, 1)
    led[LG_P_EXTERNAL] = dot4_row(wvec, 1, v)
    if spin_free:
        led[LG_P_DRIVE] = (par[EP_DRIVE] - par[EP_C1] * om - par[EP_C2] * om * abs(om)) * om
    else:
        led[LG_P_DRIVE] = -torque * om


@njit(cache=True, fastmath=False, inline="always")
def ledger_stiffness(Kr, lvl, lmats, out):
    """out[0] = Kr[lvl] - lmats[LM_K]: the stiffness at the operators' reference
    coefficients less the elastic K (banded, the same diagonals)."""
    for d in range(Kr.shape[1]):
        for i in range(Kr.shape[2]):
            out[0, d, i] = Kr[lvl, d, i] - lmats[LM_K, d, i]


@njit(cache=True, fastmath=False, inline="always")
def damping_does_work(lmats_power, x_power, X_kind):
    """Whether any damping-like ledger term does work: C - C_d (lmats_power[LM_DC]) or a
    damping-like X_k (x_power; skew ones do none)."""
    if lmats_power[LM_DC] == 1:
        return True
    for k in range(x_power.size):
        if x_power[k] == 1 and X_kind[k] == X_DAMPING:
            return True
    return False


@njit(cache=True, fastmath=False, inline="always")
def ledger_mode_of(by_operators_cfg, lmats_power, x_power, X_kind):
    """``event_powers``' by_operators: the matrices' power directly (0), through the
    operators (1: the configuration asks for it) or, with no damping-like term doing work,
    as -(K_r - K) u alone (2)."""
    if by_operators_cfg != 1:
        return 0
    return 1 if damping_does_work(lmats_power, x_power, X_kind) else 2


# ------------------------------------------------------------------ before / after a step
@njit(cache=True, fastmath=False, inline="always")
def free_spin(iv, sv, spin, step, t):
    """From base step ``step`` (time t) on, the spin follows its torques: the phase goes on
    from Omega t, the rate starts from 0 (no contact torque acted on the held spin)."""
    if iv[EI_SPIN_FREE] == 0:
        iv[EI_SPIN_FREE] = 1
        iv[EI_FREE_STEP] = step
        sv[SS_OMEGA] = spin
        sv[SS_PHASE] = spin * t
        sv[SS_OMEGA_DOT] = 0.0


@njit(cache=True, fastmath=False, inline="always")
def event_before_step(step, t, cfg, iv, sv, spin, ap, dofs, u, pid, ref):
    """At the start of base step ``step`` (time t): the timed failure (``EC_FAIL_STEP``: the
    AMBs switch to ``EC_FAIL_MODE``; the spin of a coast-down is free from here) and the
    controller sample every ``EC_STEPS_PER_SAMPLE`` steps."""
    if step == cfg[EC_FAIL_STEP] and iv[EI_MODE] == MODE_NORMAL:
        iv[EI_MODE] = cfg[EC_FAIL_MODE]
        if iv[EI_FAILURE] < 0:
            iv[EI_FAILURE] = step
            iv[EI_CAUSE] = (
                CAUSE_POWER_LOSS if cfg[EC_FAIL_MODE] == MODE_POWER_LOSS else CAUSE_CONTROLLER
            )
        if cfg[EC_SPIN_STATE] == 1:
            free_spin(iv, sv, spin, step, t)
    if ap.shape[0] > 0 and step % cfg[EC_STEPS_PER_SAMPLE] == 0:
        amb_sample_all(ap, dofs, u, pid, ref, iv[EI_MODE])


@njit(cache=True, fastmath=False, inline="always")
def accumulate(led, heat, prev, h):
    """Trapezoidal sums of the powers over a step of h (s): prev holds the powers at its
    start (led[LG_P_*] then heat[:, HT_P_*]), led and heat those at its end. The sums and
    their powers are in the same order (LG_DAMPING.. / LG_P_DAMPING.., HT_FRICTION,
    HT_DRAG / HT_P_FRICTION, HT_P_DRAG)."""
    for j in range(5):
        led[j] += 0.5 * h * (prev[j] + led[5 + j])
    for b in range(heat.shape[0]):
        ef = 0.5 * h * (prev[N_LEDGER + 2 * b] + heat[b, 4])
        ed = 0.5 * h * (prev[N_LEDGER + 2 * b + 1] + heat[b, 5])
        heat[b, HT_FRICTION] += ef
        heat[b, HT_DRAG] += ed
        heat[b, HT_FRICTION_WIN] += ef
        heat[b, HT_DRAG_WIN] += ed


@njit(cache=True, fastmath=False, inline="always")
def keep_powers(led, heat, prev):
    """prev = the current powers (led[LG_P_*], heat[:, HT_P_*]) before they are replaced."""
    for j in range(5):
        prev[j] = led[5 + j]
    for b in range(heat.shape[0]):
        prev[N_LEDGER + 2 * b] = heat[b, 4]
        prev[N_LEDGER + 2 * b + 1] = heat[b, 5]


@njit(cache=True, fastmath=False, inline="always")
def event_after_step(step, t, last_out, u, cfg, iv, sv, ap, dofs, cur, ref, pid, amb_out,
                     peaks, flags, spin, par):  # fmt: skip
    """After base step ``step`` (the steps done; time t): AMB peaks and limits, the
    touchdown (its cause; without recovery the AMB protection switches the AMBs off, as a
    power loss; a coast-down's spin is free from here), the last contact. Returns True when
    a free spin fell below the minimum speed (the run stops)."""
    na = ap.shape[0]
    contact = False
    for b in range(last_out.shape[0]):
        if last_out[b, HB_FN] > 0.0:
            contact = True
    levitated = iv[EI_FAILURE] < 0
    any_flags = 0
    for a in range(na):
        y = u[dofs[a, AD_Y]]
        z = u[dofs[a, AD_Z]]
        fl = amb_saturation_at(ap, a, cur, ref, pid, y, z)
        if iv[EI_MODE] == MODE_NORMAL:
            flags[a] |= fl
            any_flags |= fl
        f = math.sqrt(amb_out[a, 0] ** 2 + amb_out[a, 1] ** 2)
        if f > peaks[a, AK_FORCE]:
            peaks[a, AK_FORCE] = f
            peaks[a, AK_T_FORCE] = t
        if levitated and f > peaks[a, AK_FORCE_LEVITATED]:
            peaks[a, AK_FORCE_LEVITATED] = f
            peaks[a, AK_FY_LEVITATED] = amb_out[a, 0]
            peaks[a, AK_FZ_LEVITATED] = amb_out[a, 1]
        for j in range(4):
            if cur[a, j] > peaks[a, AK_CURRENT]:
                peaks[a, AK_CURRENT] = cur[a, j]
    if iv[EI_TOUCHDOWN] < 0 and iv[EI_MODE] == MODE_NORMAL:
        if any_flags != 0:
            if iv[EI_SATURATED_SINCE] < 0:
                iv[EI_SATURATED_SINCE] = step
        else:
            iv[EI_SATURATED_SINCE] = -1
    if contact:
        if iv[EI_TOUCHDOWN] < 0:
            iv[EI_TOUCHDOWN] = step
            seen = 0
            for a in range(na):
                seen |= flags[a]
            iv[EI_FLAGS_AT_TOUCHDOWN] = seen
            if iv[EI_FAILURE] < 0 and na > 0:
                # levitation lost without a timed failure: by a limit of the AMB, else a
                # disturbance beyond what the loop could hold
                iv[EI_CAUSE] = CAUSE_SATURATION if seen != 0 else CAUSE_UNEXPLAINED
                since = iv[EI_SATURATED_SINCE]
                iv[EI_FAILURE] = since if since >= 0 else step
                if cfg[EC_RELEVITATE] == 0:
                    iv[EI_MODE] = MODE_POWER_LOSS
            if cfg[EC_SPIN_STATE] == 1:
                free_spin(iv, sv, spin, step, t)
        iv[EI_LAST_CONTACT] = step
    if iv[EI_SPIN_FREE] == 1 and abs(sv[SS_OMEGA]) < par[EP_MIN_SPEED]:
        return True
    return False
