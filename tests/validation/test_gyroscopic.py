"""Gyroscopic splitting of forward and backward whirl against a hand result.

Rigid disk (m, Id, Ip) at the tip of a massless Timoshenko cantilever (Friswell et al.,
*Dynamics of Rotating Machines*, Sec. 3.6 / Example 5.9.x set-up). Tip flexibility:
w = F L^3/(3EI) + F L/(kGA) + M L^2/(2EI), psi = F L^2/(2EI) + M L/(EI); K_tip = inverse.
With r = y + i z and psi = dy/dx + i dz/dx the disk obeys
m r'' + k11 r + k12 psi = 0 and Id psi'' - i Ip Omega psi' + k21 r + k22 psi = 0, so a whirl
e^{i w t} (w > 0 forward, w < 0 backward) solves
(k11 - m w^2)(k22 - Id w^2 + Ip Omega w) - k12^2 = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dropsim.modes import modes_at_speed
from dropsim.rotor import add_disk, assemble_shaft, cowper_shear_coefficient, section_properties

E, NU = 2.1e11, 0.3
L, D = 0.3, 0.03
DISK_M, DISK_D, DISK_H = 5.0, 0.2, 0.02


def _disk():
    ip = DISK_M * DISK_D**2 / 8
    return DISK_M, ip / 2 + DISK_M * DISK_H**2 / 12, ip


def hand_frequencies(spin):
    A, I = section_properties(D, 0.0)
    kGA = cowper_shear_coefficient(NU) * E / (2 * (1 + NU)) * A
    flex = np.array(
        [[L**3 / (3 * E * I) + L / kGA, L**2 / (2 * E * I)], [L**2 / (2 * E * I), L / (E * I)]]
    )
    k = np.linalg.inv(flex)
    m, Id, Ip = _disk()
    # (k11 - m w^2)(k22 - Id w^2 + Ip Om w) - k12^2, expanded in powers of w
    p1 = np.poly1d([-m, 0.0, k[0, 0]])
    p2 = np.poly1d([-Id, Ip * spin, k[1, 1]])
    roots = (p1 * p2 - k[0, 1] ** 2).roots.real
    fwd = np.sort(roots[roots > 0]) / (2 * math.pi)
    bwd = np.sort(-roots[roots < 0]) / (2 * math.pi)
    return fwd, bwd


def fem_frequencies(spin):
    n_el = 6
    # a massless shaft: density 1e-6 of steel's, so the disk carries all the inertia
    M, K, G, x, _ = assemble_shaft(7850e-6, E, NU, [L / n_el] * n_el, [D] * n_el, [0.0] * n_el)
    add_disk(M, G, n_el, *_disk())
    keep = np.arange(4, M.shape[0])  # clamp node 0
    M, K, G = (A[np.ix_(keep, keep)] for A in (M, K, G))
    f, whirl, _ = modes_at_speed(M, K, G, spin, n_modes=4)
    if spin == 0.0:  # degenerate (y, z) pairs: whirl direction undefined, return both
        return np.sort(f)[::2], np.sort(f)[1::2]
    fwd = np.sort([fi for fi, w in zip(f, whirl, strict=True) if w == "forward"])
    bwd = np.sort([fi for fi, w in zip(f, whirl, strict=True) if w == "backward"])
    return fwd, bwd


@pytest.mark.parametrize("rpm", [0.0, 10000.0, 30000.0])
def test_disk_on_cantilever_whirl_split(rpm):
    spin = rpm * math.pi / 30
    fwd, bwd = hand_frequencies(spin)
    ffem, bfem = fem_frequencies(spin)
    assert len(ffem) == 2 and len(bfem) == 2
    np.testing.assert_allclose(ffem, fwd, rtol=1e-3, err_msg="forward whirl vs hand result")
    np.testing.assert_allclose(bfem, bwd, rtol=1e-3, err_msg="backward whirl vs hand result")
    if rpm > 0:
        f0, _ = hand_frequencies(0.0)
        # gyroscopic stiffening of the forward conical mode, softening of the backward one
        assert ffem[1] > f0[1] and bfem[1] < f0[1]
