"""Numba kernels of the lumped thermal network of a touchdown bearing.

Conventions as in ``dropsim._kernels``: ``@njit(cache=True, fastmath=False)``, float64
arrays, no allocation (the caller passes a work array), never raise. Imports only math,
numpy and numba. SI: temperatures in K or degC (only differences enter), energies in J.

Network of n nodes with heat capacities C_i (J/K), conductances G_ij = G_ji between nodes
(W/K, zero diagonal) and g_i to a fixed ambient T_a:

    C_i dT_i/dt = -sum_j G_ij (T_i - T_j) - g_i (T_i - T_a) + q_i.

One theta-step of length h with the heat Q_i (J) that entered node i during the step
(theta = 1: backward Euler, 0.5: trapezoidal; both unconditionally stable):

    (C/h + theta L) T1 = (C/h - (1 - theta) L) T0 + g T_a + Q/h,   L = Laplacian + diag(g).

Summing the rows, the internal conductances cancel, so the energy identity
sum C_i (T1_i - T0_i) = sum Q_i - h sum g_i (theta T1_i + (1 - theta) T0_i - T_a) holds to
round-off: heat in = stored + conducted to ambient, step by step (``network_step`` returns
the conducted term it used).
"""

from __future__ import annotations

from numba import njit

from ._kernel_cache import lean_loading

lean_loading()  # numba loads the cached kernels without its compiler's refresh

#: Bearing network nodes (``dropsim.thermal``): inner ring, rolling elements, outer ring,
#: housing.
NODE_NAMES: tuple[str, ...] = ("inner_ring", "rolling_elements", "outer_ring", "housing")
N_INNER, N_ROLLING, N_OUTER, N_HOUSING = range(len(NODE_NAMES))

#: Share of the bearing's internal drag heat (T_res x ring speed) per node: equal partition
#: between ball and race at each rolling contact, equal loss at the inner and outer contacts
#: (docs/amb_and_thermal.md).
DRAG_SPLIT = (0.25, 0.5, 0.25, 0.0)


@njit(cache=True, fastmath=False)
def network_step(T, C, G, g_amb, T_amb, Q, h, theta, work):
    """Advance the temperatures T (n) in place by one step h (s) with heats Q (n, J).

    ``work``: (n, n + 1) scratch. Returns the energy conducted to ambient during the step
    (J), the one that makes heat in = stored + conducted exact."""
    n = T.shape[0]
    for i in range(n):
        lii = g_amb[i]
        for j in range(n):
            if j != i:
                lii += G[i, j]
        rhs = C[i] / h * T[i] + g_amb[i] * T_amb + Q[i] / h
        rhs -= (1.0 - theta) * lii * T[i]
        for j in range(n):
            if j != i:
                rhs += (1.0 - theta) * G[i, j] * T[j]
                work[i, j] = -theta * G[i, j]
        work[i, i] = C[i] / h + theta * lii
        work[i, n] = rhs
    # Gaussian elimination: the matrix is symmetric, positive definite and diagonally
    # dominant, so no pivoting is needed
    for k in range(n):
        p = work[k, k]
        for i in range(k + 1, n):
            f = work[i, k] / p
            if f != 0.0:
                for j in range(k, n + 1):
                    work[i, j] -= f * work[k, j]
    out = 0.0
    for i in range(n - 1, -1, -1):
        s = work[i, n]
        for j in range(i + 1, n):
            s -= work[i, j] * work[j, n]
        work[i, n] = s / work[i, i]
    for i in range(n):
        t_mid = theta * work[i, n] + (1.0 - theta) * T[i]
        out += h * g_amb[i] * (t_mid - T_amb)
        T[i] = work[i, n]
    return out


@njit(cache=True, fastmath=False)
def split_heat(friction_J, drag_J, journal_fraction, Q):
    """Heat of one bearing over a step into its nodes: the journal-ring friction work
    ``friction_J`` goes to the inner ring except ``journal_fraction`` of it, which goes into
    the rotor journal (returned, J); the drag work ``drag_J`` is split by ``DRAG_SPLIT``.
    Writes Q (4, J)."""
    for i in range(4):
        Q[i] = DRAG_SPLIT[i] * drag_J
    Q[N_INNER] += (1.0 - journal_fraction) * friction_J
    return journal_fraction * friction_J


@njit(cache=True, fastmath=False)
def network_rows(T, C, G, g_amb, T_amb, h, friction_J, drag_J, journal_fraction, theta,
                 work, Q, T_rows, peak):  # fmt: skip
    """Advance one bearing's network over k intervals of h (s) each: per interval the
    friction work friction_J[i] and drag work drag_J[i] (J) enter (``split_heat``), T (n)
    is updated in place and written to T_rows[i]; peak (n) keeps the nodes' maxima. Returns
    (heat into the network, friction heat into the journal, conducted to ambient), J."""
    heat_in = 0.0
    journal = 0.0
    conducted = 0.0
    n = T.shape[0]
    for i in range(friction_J.shape[0]):
        journal += split_heat(friction_J[i], drag_J[i], journal_fraction, Q)
        for j in range(n):
            heat_in += Q[j]
        conducted += network_step(T, C, G, g_amb, T_amb, Q, h, theta, work)
        for j in range(n):
            T_rows[i, j] = T[j]
            if T[j] > peak[j]:
                peak[j] = T[j]
    return heat_in, journal, conducted
