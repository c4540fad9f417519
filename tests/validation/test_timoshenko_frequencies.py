"""Shaft elements against closed-form beam frequencies.

Sources: Timoshenko beam, simply supported, mode k with alpha = k pi / L: from
EI psi'' + kGA (w' - psi) - rho I psi_tt = 0 and kGA (w'' - psi') - rho A w_tt = 0 with
w = W sin(alpha x), psi = Psi cos(alpha x):
(rho A w^2 - kGA alpha^2)(rho I w^2 - EI alpha^2 - kGA) - (kGA alpha)^2 = 0
(Timoshenko 1921; Han, Benaroya & Wei, J. Sound Vib. 225, 1999, Eq. 63). Euler-Bernoulli:
w_k = (k pi / L)^2 sqrt(EI / rho A) (simply supported), beta_k L = 4.7300, 7.8532, 10.9956
(free-free).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dropsim.modes import modes_at_speed
from dropsim.rotor import assemble_shaft, cowper_shear_coefficient, section_properties

E, NU, RHO = 2.1e11, 0.3, 7850.0


def _pinned(M, K, n_nodes):
    keep = [
        i for i in range(4 * n_nodes) if i not in (0, 1, 4 * (n_nodes - 1), 4 * (n_nodes - 1) + 1)
    ]
    return M[np.ix_(keep, keep)], K[np.ix_(keep, keep)]


def _fem_freqs(L, D, n_el, support="pinned"):
    M, K, G, x, _ = assemble_shaft(RHO, E, NU, [L / n_el] * n_el, [D] * n_el, [0.0] * n_el)
    if support == "pinned":
        M, K = _pinned(M, K, n_el + 1)
    f, _, _ = modes_at_speed(M, K, np.zeros_like(M), 0.0)
    # bending modes come in (y, z) pairs: keep one of each pair
    return f[::2]


def timoshenko_pinned(L, D, k):
    A, I = section_properties(D, 0.0)
    kappa = cowper_shear_coefficient(NU)
    kGA = kappa * E / (2 * (1 + NU)) * A
    al = k * math.pi / L
    a = RHO * A * RHO * I
    b = -(RHO * A * (E * I * al**2 + kGA) + kGA * al**2 * RHO * I)
    c = kGA * E * I * al**4
    w2 = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_stubby_shaft_matches_timoshenko_closed_form(k):
    L, D = 0.4, 0.062  # slenderness of the paper's rotor: shear and rotary inertia matter
    fem = _fem_freqs(L, D, 24)[k - 1]
    ref = timoshenko_pinned(L, D, k)
    A, I = section_properties(D, 0.0)
    eb = (k * math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi)
    assert abs(fem / ref - 1) < 0.005, f"mode {k}: FEM {fem:.2f} Hz vs Timoshenko {ref:.2f} Hz"
    # and the case is one where Timoshenko differs from Euler-Bernoulli noticeably
    assert ref < eb * (0.99 if k == 1 else 0.95)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_slender_shaft_matches_euler_bernoulli_pinned(k):
    L, D = 2.0, 0.02
    fem = _fem_freqs(L, D, 20)[k - 1]
    A, I = section_properties(D, 0.0)
    ref = (k * math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi)
    assert abs(fem / ref - 1) < 0.005, f"mode {k}: FEM {fem:.3f} Hz vs Euler-Bernoulli {ref:.3f} Hz"


@pytest.mark.parametrize("k,bl", [(1, 4.730041), (2, 7.853205), (3, 10.995608)])
def test_slender_shaft_free_free_euler_bernoulli(k, bl):
    L, D = 2.0, 0.02
    fem = _fem_freqs(L, D, 20, support="free")[k - 1]
    A, I = section_properties(D, 0.0)
    ref = (bl / L) ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi)
    assert abs(fem / ref - 1) < 0.005, f"free-free mode {k}: FEM {fem:.3f} vs EB {ref:.3f} Hz"


def test_cowper_solid_circle():
    # Cowper (1966), solid circle: k = 6 (1 + nu) / (7 + 6 nu) = 0.8864 at nu = 0.3
    assert cowper_shear_coefficient(0.3) == pytest.approx(6 * 1.3 / 8.8, rel=1e-12)
