"""Numba kernels of the coast-down: rotor spin as a state, and energy-balance terms.

Conventions as in ``dropsim._kernels``: ``@njit(cache=True, fastmath=False)``, float64,
no allocation, never raise. Imports only math, numpy and numba. SI, frame B.

Rotor spin Omega (rad/s, signed about +x_B) after the failure:

    Ip dOmega/dt = sum_b R_journal,b Ft_b + T_drive - c1 Omega - c2 Omega |Omega|,

with Ft_b the tangential contact force on the journal along t = e_x x n (the contact
kernel's Eq. 5 law Ft = -mu Fn tanh(v_t / v_tol), v_t = whirl part + Omega R_journal -
w R_ring): a force Ft t at the journal surface point R n has the moment R n x Ft t =
R Ft e_x about the journal centre. c1, c2: optional linear and quadratic windage.
"""

from __future__ import annotations

import math

from numba import njit

from ._kernel_cache import lean_loading

lean_loading()  # numba loads the cached kernels without its compiler's refresh


@njit(cache=True, fastmath=False)
def tangential_force(fn, vt, mu, v_tol):
    """Eq. 5 friction on the journal, Ft = -mu Fn tanh(vt / v_tol) (N), and dFt/dvt."""
    s = math.tanh(vt / v_tol)
    return -mu * fn * s, -mu * fn * (1.0 - s * s) / v_tol


@njit(cache=True, fastmath=False)
def spin_torque(ft, dft_dvt, r_journal):
    """Spin torque of one contact on the rotor (N m) and its derivative with respect to
    Omega (N m s): v_t contains Omega R_journal, so dT/dOmega = R^2 dFt/dvt."""
    return r_journal * ft, r_journal * r_journal * dft_dvt


@njit(cache=True, fastmath=False)
def windage_torque(spin, drive, c1, c2):
    """Drive minus windage torque (N m) at spin Omega and its derivative (N m s)."""
    return drive - c1 * spin - c2 * spin * abs(spin), -c1 - 2.0 * c2 * abs(spin)


@njit(cache=True, fastmath=False)
def spin_acceleration(ip, contact_torque, drive, c1, c2, spin):
    """dOmega/dt (rad/s^2) from the summed contact spin torque (N m) and drive/windage."""
    t, _ = windage_torque(spin, drive, c1, c2)
    return (contact_torque + t) / ip


@njit(cache=True, fastmath=False)
def below_speed(spin, min_speed):
    """The stopping rule: |Omega| below the threshold (rad/s)."""
    return abs(spin) < min_speed


# ------------------------------------------------------------------------ energy terms
@njit(cache=True, fastmath=False)
def quadratic_form(A, x):
    """x^T A x for a square A (a mass, stiffness or damping matrix)."""
    n = x.shape[0]
    s = 0.0
    for i in range(n):
        r = 0.0
        for j in range(n):
            r += A[i, j] * x[j]
        s += x[i] * r
    return s


@njit(cache=True, fastmath=False)
def kinetic_energy(M, v):
    """Translational/vibrational kinetic energy 1/2 v^T M v (J)."""
    return 0.5 * quadratic_form(M, v)


@njit(cache=True, fastmath=False)
def spin_energy(ip, spin):
    """Spin kinetic energy 1/2 Ip Omega^2 (J) (also for a ring: its J and speed)."""
    return 0.5 * ip * spin * spin


@njit(cache=True, fastmath=False)
def damping_power(C, v):
    """Power dissipated by a damping matrix, v^T C v (W, >= 0 for C >= 0)."""
    return quadratic_form(C, v)


@njit(cache=True, fastmath=False)
def friction_power(ft, vt):
    """Power dissipated at a contact by its friction force, -Ft v_t (W, >= 0 for the tanh
    law): it leaves the mechanical system as heat."""
    return -ft * vt


@njit(cache=True, fastmath=False)
def contact_potential(kc, delta, exponent):
    """Elastic energy of the Hertz contact Kc delta^n: Kc delta^(n+1) / (n+1) (J)."""
    if delta <= 0.0:
        return 0.0
    return kc * delta ** (exponent + 1.0) / (exponent + 1.0)


@njit(cache=True, fastmath=False)
def contact_damping_power(kc, delta, exponent, lam, delta_dot):
    """Power dissipated by the Hunt-Crossley term of Eq. 4, Kc delta^n 1.5 lambda ddot^2 (W);
    zero out of contact and where the total normal force would be negative (no pull)."""
    if delta <= 0.0:
        return 0.0
    fe = kc * delta**exponent
    if fe * (1.0 + 1.5 * lam * delta_dot) <= 0.0:
        return -fe * delta_dot  # the force is clipped at zero: all of -fe ddot is lost
    return fe * 1.5 * lam * delta_dot * delta_dot


@njit(cache=True, fastmath=False)
def force_power(fy, fz, vy, vz):
    """Power of a force (N) on a node moving at (vy, vz) (m/s): an AMB's work rate."""
    return fy * vy + fz * vz


@njit(cache=True, fastmath=False)
def trapezoid(acc, p_prev, p_now, h):
    """acc + h (p_prev + p_now) / 2: an energy term integrated step by step (J)."""
    return acc + 0.5 * h * (p_prev + p_now)
