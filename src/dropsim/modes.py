"""Natural frequencies, whirl direction, Campbell data and 1X critical speeds of the rotor.

The rotor FEM (``rotor.build_rotor``) on optional isotropic linear springs at the TDB nodes
(none: free-free). Undamped: M q'' + Omega G q' + K q = 0. Whirl direction of a mode at
frequency w > 0 with node amplitudes (Y, Z) of q = Re(U e^{i w t}): forward (same sense as
the spin, +y towards +z) when sum Im(conj(Y) Z) < 0, backward otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .rotor import DOF_PER_NODE, RotorModel

#: Frequencies below this are rigid-body zeros of the free-free rotor, left out (Hz).
RIGID_BODY_HZ = 0.5


@dataclass(frozen=True)
class ModeSet:
    speed_rpm: float
    frequencies_hz: np.ndarray
    whirl: tuple[str, ...]


def supported_stiffness(rotor: RotorModel, nodes: tuple[int, ...], k: float | None) -> np.ndarray:
    """Rotor K plus isotropic springs k (N/m) on y and z at ``nodes``."""
    K = rotor.K.copy()
    if k:
        for node in nodes:
            for j in (0, 1):
                K[DOF_PER_NODE * node + j, DOF_PER_NODE * node + j] += k
    return K


def whirl_direction(U: np.ndarray) -> str:
    y = U[0::DOF_PER_NODE]
    z = U[1::DOF_PER_NODE]
    s = float(np.sum(np.imag(np.conj(y) * z)))
    return "forward" if s < 0 else "backward"


def modes_at_speed(
    M: np.ndarray, K: np.ndarray, G: np.ndarray, speed_rad_s: float, n_modes: int | None = None
) -> tuple[np.ndarray, tuple[str, ...], np.ndarray]:
    """Natural frequencies (Hz, ascending, rigid-body zeros left out), whirl labels and mode
    shapes (columns) at spin speed ``speed_rad_s``."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ (speed_rad_s * G)
    lam, vec = np.linalg.eig(A)
    w = lam.imag
    keep = w > 2 * np.pi * RIGID_BODY_HZ
    w = w[keep]
    vec = vec[:n, keep]
    order = np.argsort(w)
    w = w[order]
    vec = vec[:, order]
    if n_modes is not None:
        w, vec = w[:n_modes], vec[:, :n_modes]
    labels = [whirl_direction(vec[:, i]) for i in range(w.size)]
    if speed_rad_s == 0.0:
        # at standstill each (y, z) pair is degenerate and its whirl direction undefined: a
        # planar mode is the sum of a backward and a forward whirl of the same frequency, which
        # split with speed (lower branch backward, upper forward); label the pair that way
        i = 0
        while i + 1 < w.size:
            if abs(w[i + 1] - w[i]) <= 1e-6 * w[i]:
                labels[i], labels[i + 1] = "backward", "forward"
                i += 2
            else:
                i += 1
    return w / (2 * np.pi), tuple(labels), vec


def campbell(
    rotor: RotorModel,
    speeds_rpm: list[float],
    support_nodes: tuple[int, ...] = (),
    support_stiffness: float | None = None,
    n_modes: int = 8,
) -> list[ModeSet]:
    K = supported_stiffness(rotor, support_nodes, support_stiffness)
    out = []
    for rpm in speeds_rpm:
        f, labels, _ = modes_at_speed(rotor.M, K, rotor.G, rpm * np.pi / 30.0, n_modes)
        out.append(ModeSet(float(rpm), f, labels))
    return out


def critical_speeds_1x(
    rotor: RotorModel,
    support_nodes: tuple[int, ...] = (),
    support_stiffness: float | None = None,
    max_rpm: float = 1e6,
) -> dict[str, list[float]]:
    """Synchronous (1X) critical speeds, r/min, labelled by whirl direction.

    q = Re(U e^{i Omega t}) whirling at the spin speed needs K U = Omega^2 (M - iG) U; the
    real positive eigenvalues are the critical speeds, the eigenvector tells forward from
    backward (unbalance excites only the forward ones)."""
    K = supported_stiffness(rotor, support_nodes, support_stiffness)
    mu, vec = scipy.linalg.eig(K, rotor.M - 1j * rotor.G)
    out: dict[str, list[float]] = {"forward": [], "backward": []}
    for i in range(mu.size):
        m = mu[i]
        if not np.isfinite(m) or m.real <= 0 or abs(m.imag) > 1e-6 * abs(m):
            continue
        rpm = float(np.sqrt(m.real) * 30.0 / np.pi)
        if RIGID_BODY_HZ * 60 < rpm < max_rpm:
            out[whirl_direction(vec[:, i])].append(rpm)
    return {k: sorted(v) for k, v in out.items()}
