"""Axisymmetry: the rotor-bearing system is invariant under a rotation about the rotor axis.

Rotating the load direction (gravity) and the unbalance phases by the same angle theta about
x_B must rotate the whole response: every (y, z) and (thy, thz) pair turns by theta, forces
and ring speeds are unchanged. A property of the physics (isotropic bearings, gyroscopic and
friction terms that commute with rotations), checked with hypothesis over theta.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dropsim.maneuver import ManeuverProfile
from dropsim.solver import simulate

DURATION = 0.012  # release, free fall, first impacts (before chaos amplifies round-off)


def _run(baseline, theta):
    g = baseline.load.gravity_m_s2
    disks = baseline.to_dict()["rotor"]["disks"]
    for d in disks:
        d["unbalance_phase_deg"] = d["unbalance_phase_deg"] + math.degrees(theta)
    p = baseline.replace(
        **{"solver.duration_s": DURATION, "solver.decimation": 1, "rotor.disks": disks}
    )
    f = (0.0, -g * math.sin(theta), g * math.cos(theta))  # (0, 0, g) turned by theta
    return simulate(p, ManeuverProfile.constant(f, duration_s=DURATION))


def _rotate_pairs(u, s, theta):
    c, sn = math.cos(theta), math.sin(theta)
    out = u.copy()
    pairs = [(4 * i, 4 * i + 1) for i in range(s.rotor.n_nodes)]
    pairs += [(4 * i + 2, 4 * i + 3) for i in range(s.rotor.n_nodes)]
    for b in range(len(s.bearings)):
        pairs += [s.inner_dofs(b), s.outer_dofs(b)]
    for a, b in pairs:
        out[:, a] = c * u[:, a] - sn * u[:, b]
        out[:, b] = sn * u[:, a] + c * u[:, b]
    return out


_REF = {}


@settings(max_examples=6, deadline=None)
@given(theta=st.floats(-math.pi, math.pi))
def test_response_rotates_with_load_and_unbalance(baseline, theta):
    if "r" not in _REF:
        _REF["r"] = _run(baseline, 0.0)
    ref = _REF["r"]
    r = _run(baseline, theta)
    s = r.system
    clearance = s.bearings[0].clearance
    expect = _rotate_pairs(ref.u, s, theta)
    trans = [i for i in range(s.n_dof) if i not in s.contact_dofs[:, 4]]
    err = np.abs(r.u[:, trans] - expect[:, trans]).max()
    assert err < 1e-6 * clearance, f"theta = {theta:.3f}: response differs by {err:.2e} m"
    np.testing.assert_allclose(r.Fn, ref.Fn, rtol=1e-5, atol=1e-3 * ref.Fn.max())
    np.testing.assert_allclose(r.peaks[:, 0], ref.peaks[:, 0], rtol=1e-5)
    spin = s.contact_dofs[:, 4]
    np.testing.assert_allclose(r.v[:, spin], ref.v[:, spin], rtol=1e-5, atol=1e-3)
