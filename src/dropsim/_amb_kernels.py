"""Numba kernels of the active magnetic bearing (AMB): magnet force, coil current, digital PID.

Conventions as in ``dropsim._kernels``: ``@njit(cache=True, fastmath=False)``, float64
scalars and arrays, no allocation, never raise; every formula is finite for every input
(a gap at or below zero saturates the magnet instead of dividing by zero). Imports only
math, numpy and numba. SI units throughout.

One AMB axis is a differential pair of electromagnets. Axis coordinate x (m) is the rotor's
displacement along the axis unit vector e; magnet "+" sits on the +e side (its gap is
g0 - x), magnet "-" on the -e side (gap g0 + x). A magnet with coil current i >= 0 and gap g
pulls the rotor towards itself with

    f(i, g) = min(k i^2 / g^2, F_sat),   k = mu0 N^2 A cos(theta) / 4,
    F_sat = B_sat^2 A cos(theta) / mu0,

i.e. the gap flux density B = mu0 N i / (2 g) (ideal iron, no leakage, two gaps in series) is
capped at B_sat and the force is B^2 A cos(theta) / mu0 of the capped B (two pole faces of
area A at half-angle theta). The axis force along +e is F = f(i+, g0 - x) - f(i-, g0 + x);
at the bias point (i+ = i- = i0, x = 0) its linearisation is F = kx x + ki ic with
ki = 4 k i0 / g0^2 and kx = 4 k i0^2 / g0^3 (a negative stiffness: kx > 0 pushes away).

Coil current of one magnet: the amplifier is a current loop of bandwidth wa driving the coil
(resistance R, inductance L) with a voltage limited to +-V_max:
V = clip(R i + L wa (i_ref - i), -V_max, V_max), L di/dt = V - R i, i >= 0 (unipolar).
``coil_current_step`` solves this exactly over a step of constant i_ref (at most one switch
from the voltage limit to the linear regime; it cannot switch back while i_ref is held, since
R i_ref <= V_max). Power loss: the coil discharges through a voltage V_dis >= 0 (0: the
coil's own L/R): L di/dt = -V_dis - R i until i = 0.

Digital PID per axis, sampled at period T, zero-order hold: error e_k = -x_sensor,k,
I_k = I_{k-1} + Ki T e_k (conditional integration: frozen while the output is clipped and
the error drives it further out), D_k = (tau D_{k-1} + Kd (e_k - e_{k-1})) / (tau + T)
(backward-Euler derivative with a first-order filter of time constant tau),
u_k = clip(Kp e_k + I_k + D_k, -u_max, u_max); the magnet references are i0 +- u_k.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._kernel_cache import lean_loading

lean_loading()  # numba loads the cached kernels without its compiler's refresh

#: operating modes of an AMB axis (what the kernel passes as ``mode``)
MODE_NORMAL = 0  # controller and amplifier working
MODE_POWER_LOSS = 1  # amplifier supply lost: coils discharge (L/R, or through V_dis)
MODE_FROZEN = 2  # controller fault: the last output is held, the amplifier keeps tracking it
MODE_ZERO = 3  # controller fault: output zero, the amplifier holds the bias currents

#: Per-AMB parameter row (SI); the names are ``dropsim.amb.AmbUnit`` attributes.
AMB_FIELDS: tuple[str, ...] = (
    "k_force",  # N m^2 / A^2, k = mu0 N^2 A cos(theta) / 4
    "f_sat",  # N, one magnet's force at B = B_sat
    "gap",  # m, nominal gap g0
    "bias",  # A, i0
    "i_max",  # A, amplifier current limit (per magnet)
    "u_max",  # A, controller output limit (keeps both currents in 0..i_max)
    "resistance",  # ohm
    "inductance",  # H
    "v_max",  # V, amplifier voltage limit
    "w_amp",  # rad/s, amplifier current-loop bandwidth
    "v_discharge",  # V, discharge voltage after power loss (0: L/R decay)
    "kp",  # A/m
    "ki",  # A/(m s)
    "kd",  # A s/m
    "tau_d",  # s, derivative filter time constant
    "period",  # s, controller sampling period T
    "cos_axis",  # cos of axis 1's angle from +y towards +z
    "sin_axis",  # sin of it (axis 2 is axis 1 turned by +90 degrees)
)
(
    AP_K,
    AP_FSAT,
    AP_GAP,
    AP_BIAS,
    AP_IMAX,
    AP_UMAX,
    AP_R,
    AP_L,
    AP_VMAX,
    AP_WAMP,
    AP_VDIS,
    AP_KP,
    AP_KI,
    AP_KD,
    AP_TAU,
    AP_T,
    AP_COS,
    AP_SIN,
) = range(len(AMB_FIELDS))

#: Per-axis controller state row: integrator, filtered derivative, last error, output.
PID_FIELDS: tuple[str, ...] = ("integral", "derivative", "error", "output")
PS_I, PS_D, PS_E, PS_U = range(len(PID_FIELDS))

#: saturation flags of an axis (bit mask, ``axis_saturation``): the controller output at its
#: current limit, a magnet at the flux cap, an amplifier at its voltage (slew) limit
SAT_CURRENT = 1
SAT_FLUX = 2
SAT_SLEW = 4

#: smallest gap used in the force law (m); below it the magnet is saturated anyway
_GAP_FLOOR = 1e-12


@njit(cache=True, fastmath=False)
def magnet_force(k, f_sat, i, g):
    """Pull (N) of one magnet with current i (A) across gap g (m) and its derivatives
    (df/di in N/A, df/dg in N/m); saturated: F_sat and zero derivatives."""
    gg = g if g > _GAP_FLOOR else _GAP_FLOOR
    f = k * i * i / (gg * gg)
    if f >= f_sat or g <= _GAP_FLOOR:
        return f_sat, 0.0, 0.0
    return f, 2.0 * k * i / (gg * gg), -2.0 * f / gg


@njit(cache=True, fastmath=False)
def axis_force(k, f_sat, g0, i_plus, i_minus, x):
    """Net force (N) along the axis of a differential pair at displacement x (m) with magnet
    currents i_plus, i_minus (A); returns (F, dF/dx, dF/di_plus, dF/di_minus)."""
    fp, dfp_di, dfp_dg = magnet_force(k, f_sat, i_plus, g0 - x)
    fm, dfm_di, dfm_dg = magnet_force(k, f_sat, i_minus, g0 + x)
    return fp - fm, -dfp_dg - dfm_dg, dfp_di, -dfm_di


@njit(cache=True, fastmath=False)
def amb_force(ap, y, z, currents, out_f, out_k):
    """Force of one AMB on the rotor at its node and the tangent.

    ``ap``: the AMB row (``AP_*``); (y, z): rotor displacement at the AMB node (m, frame B);
    ``currents``: (i+ axis 1, i- axis 1, i+ axis 2, i- axis 2) in A. Writes out_f = (F_y,
    F_z) in N and out_k = d(F_y, F_z)/d(y, z) (2 x 2, N/m)."""
    c = ap[AP_COS]
    s = ap[AP_SIN]
    x1 = c * y + s * z
    x2 = -s * y + c * z
    f1, k1, _, _ = axis_force(ap[AP_K], ap[AP_FSAT], ap[AP_GAP], currents[0], currents[1], x1)
    f2, k2, _, _ = axis_force(ap[AP_K], ap[AP_FSAT], ap[AP_GAP], currents[2], currents[3], x2)
    out_f[0] = c * f1 - s * f2
    out_f[1] = s * f1 + c * f2
    out_k[0, 0] = c * c * k1 + s * s * k2
    out_k[0, 1] = c * s * (k1 - k2)
    out_k[1, 0] = out_k[0, 1]
    out_k[1, 1] = s * s * k1 + c * c * k2


@njit(cache=True, fastmath=False)
def _relax(i, target, rate, h):
    """i(h) of di/dt = rate (target - i) from i(0) = i."""
    return target + (i - target) * math.exp(-rate * h)


@njit(cache=True, fastmath=False)
def coil_current_step(i, i_ref, h, R, L, v_max, w_amp, v_dis, mode):
    """Coil current (A) after a step h (s) from current i with the reference i_ref held.

    MODE_POWER_LOSS: discharge L di/dt = -v_dis - R i, stopping at 0. Otherwise the voltage-
    limited current loop of the module docstring, solved exactly (i_ref clipped to >= 0)."""
    tau_c = L / R
    if mode == MODE_POWER_LOSS:
        if i <= 0.0:
            return 0.0
        i_inf = -v_dis / R
        i_new = _relax(i, i_inf, 1.0 / tau_c, h)
        return i_new if i_new > 0.0 else 0.0
    ref = i_ref if i_ref > 0.0 else 0.0
    demand = R * i + L * w_amp * (ref - i)
    if abs(demand) <= v_max:
        return _relax(i, ref, w_amp, h)
    v = v_max if demand > 0.0 else -v_max
    i_inf = v / R
    # current at which the demanded voltage comes back inside the limit
    den = R - L * w_amp
    if den == 0.0:  # demand independent of i: stays saturated for the whole step
        i_new = _relax(i, i_inf, 1.0 / tau_c, h)
        return i_new if i_new > 0.0 else 0.0
    i_sw = (v - L * w_amp * ref) / den
    a = i - i_inf
    b = i_sw - i_inf
    if a != 0.0 and b / a > 0.0 and b / a < 1.0:
        t_sw = tau_c * math.log(a / b)
        if t_sw < h:
            i_new = _relax(i_sw, ref, w_amp, h - t_sw)
            return i_new if i_new > 0.0 else 0.0
    i_new = _relax(i, i_inf, 1.0 / tau_c, h)
    return i_new if i_new > 0.0 else 0.0


@njit(cache=True, fastmath=False)
def pid_step(state, x_sensor, kp, ki, kd, tau, T, u_max, mode):
    """One sample of the digital PID of an axis (module docstring); updates ``state``
    (``PS_*``) in place and returns the held output u (A, the control current ic).

    MODE_FROZEN keeps the previous output; MODE_ZERO and MODE_POWER_LOSS output 0 (the
    controller state is then left as it was)."""
    if mode == MODE_FROZEN:
        return state[PS_U]
    if mode != MODE_NORMAL:
        state[PS_U] = 0.0
        return 0.0
    e = -x_sensor
    d = (tau * state[PS_D] + kd * (e - state[PS_E])) / (tau + T)
    i_trial = state[PS_I] + ki * T * e
    v = kp * e + i_trial + d
    integ = i_trial
    if (v > u_max and e > 0.0) or (v < -u_max and e < 0.0):
        integ = state[PS_I]  # conditional integration (anti-windup)
        v = kp * e + integ + d
    u = v
    if u > u_max:
        u = u_max
    elif u < -u_max:
        u = -u_max
    state[PS_I] = integ
    state[PS_D] = d
    state[PS_E] = e
    state[PS_U] = u
    return u


@njit(cache=True, fastmath=False)
def magnet_references(bias, u, i_max):
    """Coil current references (i+, i-) of a pair for control current u: i0 +- u in 0..i_max."""
    ip = bias + u
    im = bias - u
    ip = 0.0 if ip < 0.0 else (i_max if ip > i_max else ip)
    im = 0.0 if im < 0.0 else (i_max if im > i_max else im)
    return ip, im


@njit(cache=True, fastmath=False)
def amb_sample(ap, ys, zs, pid_states, refs, mode):
    """Controller sample of one AMB: sensor displacement (ys, zs) at the sensor node (m);
    ``pid_states`` (2 x len(PID_FIELDS)) updated in place; writes the four current
    references (i+ 1, i- 1, i+ 2, i- 2) into ``refs``."""
    c = ap[AP_COS]
    s = ap[AP_SIN]
    xs = (c * ys + s * zs, -s * ys + c * zs)
    for a in range(2):
        u = pid_step(
            pid_states[a],
            xs[a],
            ap[AP_KP],
            ap[AP_KI],
            ap[AP_KD],
            ap[AP_TAU],
            ap[AP_T],
            ap[AP_UMAX],
            mode,
        )
        ip, im = magnet_references(ap[AP_BIAS], u, ap[AP_IMAX])
        refs[2 * a] = ip
        refs[2 * a + 1] = im


@njit(cache=True, fastmath=False)
def amb_currents_step(ap, currents, refs, h, mode):
    """Advance the four coil currents of one AMB by h (s) in place (references held)."""
    amp_mode = MODE_POWER_LOSS if mode == MODE_POWER_LOSS else MODE_NORMAL
    for j in range(4):
        currents[j] = coil_current_step(
            currents[j],
            refs[j],
            h,
            ap[AP_R],
            ap[AP_L],
            ap[AP_VMAX],
            ap[AP_WAMP],
            ap[AP_VDIS],
            amp_mode,
        )


@njit(cache=True, fastmath=False)
def axis_saturation(ap, i_plus, i_minus, ref_plus, ref_minus, u, x):
    """Which limits an axis is at (``SAT_*`` bit mask): |u| at u_max, a magnet's flux at
    B_sat at displacement x, or a coil whose demanded voltage exceeds V_max."""
    flags = 0
    if abs(u) >= ap[AP_UMAX]:
        flags |= SAT_CURRENT
    g = ap[AP_GAP]
    k = ap[AP_K]
    fs = ap[AP_FSAT]
    gp = g - x
    gm = g + x
    if gp <= _GAP_FLOOR or k * i_plus * i_plus >= fs * gp * gp:
        flags |= SAT_FLUX
    if gm <= _GAP_FLOOR or k * i_minus * i_minus >= fs * gm * gm:
        flags |= SAT_FLUX
    R = ap[AP_R]
    lw = ap[AP_L] * ap[AP_WAMP]
    if abs(R * i_plus + lw * (ref_plus - i_plus)) > ap[AP_VMAX]:
        flags |= SAT_SLEW
    if abs(R * i_minus + lw * (ref_minus - i_minus)) > ap[AP_VMAX]:
        flags |= SAT_SLEW
    return flags


def empty_pid_states(n_amb: int) -> np.ndarray:
    """Zeroed controller states, shape (n_amb, 2, len(PID_FIELDS))."""
    return np.zeros((n_amb, 2, len(PID_FIELDS)))


# ------------------------------------------------------------ in place, for the time loop
@njit(cache=True, fastmath=False, inline="always")
def amb_force_at(ap, a, q, k, cur, f, Kt):
    """``amb_force`` of AMB a indexed in place (no views; the time loop inlines it): row
    ap[a], node displacement (q[k], q[k + 1]), currents cur[a, 0:4]; writes f[k], f[k + 1]
    (N) and Kt[a] (2 x 2, N/m)."""
    c = ap[a, AP_COS]
    s = ap[a, AP_SIN]
    y = q[k]
    z = q[k + 1]
    x1 = c * y + s * z
    x2 = -s * y + c * z
    kf = ap[a, AP_K]
    fs = ap[a, AP_FSAT]
    g0 = ap[a, AP_GAP]
    f1, k1, _, _ = axis_force(kf, fs, g0, cur[a, 0], cur[a, 1], x1)
    f2, k2, _, _ = axis_force(kf, fs, g0, cur[a, 2], cur[a, 3], x2)
    f[k] = c * f1 - s * f2
    f[k + 1] = s * f1 + c * f2
    Kt[a, 0, 0] = c * c * k1 + s * s * k2
    Kt[a, 0, 1] = c * s * (k1 - k2)
    Kt[a, 1, 0] = c * s * (k1 - k2)
    Kt[a, 1, 1] = s * s * k1 + c * c * k2


@njit(cache=True, fastmath=False, inline="always")
def amb_saturation_at(ap, a, cur, ref, pid, y, z):
    """OR of ``axis_saturation`` over both axes of AMB a (row ap[a], currents cur[a],
    references ref[a], controller outputs pid[a, axis, PS_U]) at node displacement (y, z)."""
    c = ap[a, AP_COS]
    s = ap[a, AP_SIN]
    flags = 0
    for ax in range(2):
        x = c * y + s * z if ax == 0 else -s * y + c * z
        u = pid[a, ax, PS_U]
        ip = cur[a, 2 * ax]
        im = cur[a, 2 * ax + 1]
        rp = ref[a, 2 * ax]
        rm = ref[a, 2 * ax + 1]
        if abs(u) >= ap[a, AP_UMAX]:
            flags |= SAT_CURRENT
        g = ap[a, AP_GAP]
        kf = ap[a, AP_K]
        fs = ap[a, AP_FSAT]
        gp = g - x
        gm = g + x
        if gp <= _GAP_FLOOR or kf * ip * ip >= fs * gp * gp:
            flags |= SAT_FLUX
        if gm <= _GAP_FLOOR or kf * im * im >= fs * gm * gm:
            flags |= SAT_FLUX
        R = ap[a, AP_R]
        lw = ap[a, AP_L] * ap[a, AP_WAMP]
        if abs(R * ip + lw * (rp - ip)) > ap[a, AP_VMAX]:
            flags |= SAT_SLEW
        if abs(R * im + lw * (rm - im)) > ap[a, AP_VMAX]:
            flags |= SAT_SLEW
    return flags
