"""The whole drop solver (HHT-alpha + condensed Newton + ring spin) against an independent
integration of the same equations: scipy's Radau with a contact law written out here again
from the paper's Eq. 3-6 (not the kernel's function), over the first impacts."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from dropsim.solver import simulate


def _contact(u, v, s, spin):
    """Eq. 3-6 written independently: journal/ring forces and ring torques."""
    f = np.zeros_like(u)
    fn = []
    for b, brg in enumerate(s.bearings):
        jy, jz, iy, iz, sp = s.contact_dofs[b]
        d = np.array([u[jy] - u[iy], u[jz] - u[iz]])
        dd = np.array([v[jy] - v[iy], v[jz] - v[iz]])
        w = v[sp]
        torque = -(brg.T_drag * math.tanh(w / brg.w_drag) + brg.c_drag * w)
        r = math.hypot(*d)
        Fn = 0.0
        if r > brg.clearance:
            n = d / r
            t = np.array([-n[1], n[0]])
            delta = r - brg.clearance
            Fn = max(brg.Kc * delta**brg.exponent * (1 + 1.5 * brg.lam * (n @ dd)), 0.0)
            slip = t @ dd + spin * brg.journal_radius - w * brg.ring_radius
            Ft = -brg.mu * Fn * math.tanh(slip / brg.v_tol)
            Fj = -Fn * n + Ft * t
            f[[jy, jz]] += Fj
            f[[iy, iz]] -= Fj
            torque += -Ft * brg.ring_radius
        f[sp] += torque
        fn.append(Fn)
    return f, fn


def test_drop_matches_radau_over_the_first_impacts(baseline):
    p = baseline.replace(**{"solver.duration_s": 0.010, "solver.decimation": 1})
    r = simulate(p)
    s = r.system
    spin = p.rotor.speed_rad_s
    C = s.C + spin * s.G
    Minv = np.linalg.inv(s.M)
    F_g = s.specific_force_load("z") * p.load.gravity_m_s2
    n = s.n_dof

    def rhs(t, y):
        u, v = y[:n], y[n:]
        fc, _ = _contact(u, v, s, spin)
        F = F_g + spin**2 * (
            math.cos(spin * t) * s.unbalance_cos + math.sin(spin * t) * s.unbalance_sin
        )
        return np.concatenate([v, Minv @ (F + fc - C @ v - s.K @ u)])

    k0 = int(round(0.006 / p.solver.dt_s))
    y0 = np.concatenate([r.u[k0], r.v[k0]])
    sol = solve_ivp(
        rhs,
        (r.t[k0], r.t[-1]),
        y0,
        method="Radau",
        rtol=1e-9,
        atol=np.concatenate([np.full(n, 1e-13), np.full(n, 1e-9)]),
        t_eval=r.t[k0:],
    )
    assert sol.success
    ring_angles = s.contact_dofs[:, 4]
    keep = np.concatenate(
        [s.contact_dofs[:, :4].ravel(), [d for b in range(2) for d in s.outer_dofs(b)]]
    )
    diff = np.abs(sol.y[:n][keep, -1] - r.u[-1, keep]).max()
    assert r.contact_steps.min() > 50, "the window must contain impacts"
    # HHT truncation error at dt = 1e-5 is ~0.03 um here (second order, benchmarks/README.md)
    assert diff < 1e-7, f"journal/ring displacement differs by {diff * 1e6:.3f} um at 10 ms"
    fn_ref = np.array([_contact(sol.y[:n, i], sol.y[n:, i], s, spin)[1] for i in range(sol.t.size)])
    np.testing.assert_allclose(fn_ref.max(axis=0), r.peaks[:, 0], rtol=5e-3)
    np.testing.assert_allclose(sol.y[n + ring_angles, -1], r.v[-1, ring_angles], rtol=1e-3)
