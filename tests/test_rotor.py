"""Rotor assembly against hand calculations (Table 1 geometry, steel 7850 kg/m^3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dropsim.rotor import build_rotor, disk_properties
from dropsim.solver import static_reactions
from dropsim.system import build_system


def hand_mass():
    rho = 7850.0
    lengths = [25, 48, 100, 82, 80, 47, 30]
    dias = [34.5, 62, 62, 62, 62, 62, 39.5]
    shaft = sum(
        rho * math.pi / 4 * (d * 1e-3) ** 2 * L * 1e-3 for d, L in zip(dias, lengths, strict=True)
    )
    d1 = rho * math.pi / 4 * (0.210**2 - 0.035**2) * 0.014
    d2 = rho * math.pi / 4 * (0.200**2 - 0.080**2) * 0.020
    return shaft + d1 + d2


def test_total_mass_matches_hand_value(baseline):
    r = build_rotor(baseline)
    assert r.total_mass == pytest.approx(hand_mass(), rel=1e-3)
    # the assembled mass matrix carries the same mass in each lateral direction
    for ax in ("y", "z"):
        e = r.translation(ax)
        assert e @ r.M @ e == pytest.approx(hand_mass(), rel=1e-3)


def test_static_reactions_sum_to_weight(baseline):
    s = build_system(baseline)
    g = baseline.load.gravity_m_s2
    reac = static_reactions(s, s.specific_force_load("z")[: s.n_rotor] * g)
    assert reac[:, 1].sum() == pytest.approx(hand_mass() * g, rel=1e-3)
    assert np.abs(reac[:, 0]).max() < 1e-9
    # lever rule about TDB1 (x = 0) for the rigid-body weight distribution
    r = s.rotor
    x2 = r.node_x[baseline.bearings[1].node]
    assert reac[1, 1] == pytest.approx(r.total_mass * g * r.mass_centre_x / x2, rel=1e-6)


def test_matrix_symmetries(baseline):
    s = build_system(baseline)
    for name in ("M", "K", "C"):
        A = getattr(s, name)
        assert np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max(), f"{name} symmetric"
    assert np.abs(s.G + s.G.T).max() == 0.0, "G skew-symmetric"
    assert np.all(np.linalg.eigvalsh(s.M) > 0), "M positive definite"
    ev = np.linalg.eigvalsh(s.K)
    assert ev.min() > -1e-6 * ev.max(), "K positive semi-definite"


def test_disk_inertia_formulas():
    m, idiam, ip = disk_properties(7850.0, 0.2, 0.0, 0.01)
    assert ip == pytest.approx(m * 0.1**2 / 2)  # solid disk: m R^2 / 2
    assert idiam == pytest.approx(m * 0.1**2 / 4 + m * 0.01**2 / 12)
