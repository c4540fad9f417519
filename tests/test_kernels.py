"""The typed kernel boundary and the kernel's building blocks.

- Every row and array crossing the Python <-> numba boundary is named in one table
  (``dropsim._kernel_layout``); the solver fills the bearing row from ``BearingModel``
  attributes of those names.
- The kernel takes named tuples of different types: handing it one where another is
  expected fails to compile (numba types each field by name) instead of running. Within a
  tuple, two same-shaped arrays cannot be exchanged by position because the tuples are
  only ever built by keyword (``solver.kernel_problem`` and ``integrate``), never
  positionally; a misspelt field name fails at construction.
- The banded / dense products, the solves and the inverse agree with numpy.
- The DOF map is the one the kernel's contact layout expects; the spin direction mirrors
  the drop exactly (every formula holds for a negative Omega).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from dropsim import _kernel_layout as lay
from dropsim import _linalg_kernels as lk
from dropsim.bearings import BearingModel
from dropsim.solver import (
    _STATUS_TEXT,
    band_offsets,
    bearing_param_rows,
    from_band,
    kernel_problem,
    simulate,
    to_band,
)
from dropsim.system import build_system


def _tables():
    return [
        (lay.BEARING_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("BP_")]),
        (lay.COUNTER_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("CNT_")]),
        (lay.PEAK_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("PK_")]),
        (lay.HISTORY_BEARING_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("HB_")]),
        (lay.CONTACT_DOF_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("CD_")]),
        (lay.CONTACT_COUNT_FIELDS, [getattr(lay, n) for n in dir(lay) if n.startswith("CC_")]),
    ]


@pytest.mark.parametrize("names, indices", _tables())
def test_index_constants_cover_their_table_once(names, indices):
    assert sorted(indices) == list(range(len(names))), "one constant per name, no gaps"


def test_bearing_row_is_read_by_name_from_the_bearing_model(baseline):
    s = build_system(baseline)
    fields = set(BearingModel.__dataclass_fields__)
    assert set(lay.BEARING_FIELDS) <= fields
    bp = bearing_param_rows(s)
    for b, brg in enumerate(s.bearings):
        assert bp[b, lay.BP_KC] == brg.Kc
        assert bp[b, lay.BP_CLEARANCE] == brg.clearance
        assert bp[b, lay.BP_RING_RADIUS] == brg.ring_radius
        assert bp[b, lay.BP_W_DRAG] == brg.w_drag
        for i, f in enumerate(lay.BEARING_FIELDS):
            assert bp[b, i] == getattr(brg, f)


def test_status_codes_and_messages_are_distinct():
    codes = [
        lay.STATUS_OK,
        lay.STATUS_CONTACT_NEWTON,
        lay.STATUS_MANEUVER_ITERATION,
        lay.STATUS_PENETRATION,
        lay.STATUS_NAN,
    ]
    assert len(set(codes)) == len(codes)
    texts = [_STATUS_TEXT[c] for c in codes[1:]]
    assert len(set(texts)) == len(texts)
    assert "contact" in _STATUS_TEXT[lay.STATUS_CONTACT_NEWTON]
    assert "maneuver" in _STATUS_TEXT[lay.STATUS_MANEUVER_ITERATION]


def _problem(baseline, levels=2):
    s = build_system(baseline)
    n = s.n_dof
    spin = baseline.rotor.spin_rad_s
    prob = kernel_problem(
        s.M,
        s.C + spin * s.G,
        s.K,
        np.vstack([s.specific_force_load("z"), s.unbalance_cos, s.unbalance_sin]),
        np.full((11, 1), baseline.load.gravity_m_s2),
        s.contact_dofs.reshape(-1),
        bearing_param_rows(s),
        np.zeros((0, n, n)),
        np.zeros(0, np.int64),
        np.zeros((11, 0)),
        dt=1e-5,
        alpha=-0.05,
        spin=spin,
        levels=levels,
        tol=1e-12,
        maxit=30,
        max_pen=1.0,
        decimation=1,
        drift_tol=1e-4,
    )
    nb = len(s.bearings)
    st = lay.RunState(
        u=np.zeros(n),
        v=np.zeros(n),
        a=np.zeros(n),
        fc=np.zeros(5 * nb),
        g=np.zeros(n),
        g_old=np.zeros(n),
        win_peak=np.zeros(nb),
        counters=np.zeros(lay.N_COUNTERS, np.int64),
        residual=np.zeros(1),
    )
    out = lay.Output(
        hist=np.zeros((4, 1 + 2 * n + 4 * nb)),
        peaks=np.zeros((nb, lay.N_PEAKS)),
        counts=np.zeros((nb, 2), np.int64),
    )
    return prob, st, out


def test_kernel_rejects_swapped_named_inputs(baseline):
    from dropsim._hht_kernels import run_chunk

    prob, st, out = _problem(baseline)
    m, sc, se, ops, wk = prob.model, prob.sched, prob.settings, prob.ops, prob.work
    run_chunk(3, m, sc, se, ops, st, out, wk)  # the right order runs
    assert st.counters[lay.CNT_STEP] == 3
    with pytest.raises(TypingError):
        run_chunk(3, m, sc, se, ops, st, wk, out)  # output and work exchanged
    with pytest.raises(TypingError):
        run_chunk(3, m, se, sc, ops, st, out, wk)  # schedule and settings exchanged


def test_named_tuples_refuse_unknown_or_missing_fields():
    with pytest.raises(TypeError):
        lay.Schedule(gridF=np.zeros((2, 0)), gridX=np.zeros((2, 0)), dt=np.ones(1))
    with pytest.raises(TypeError):
        lay.Schedule(gridF=np.zeros((2, 0)), gridX=np.zeros((2, 0)))


def test_substep_levels_use_the_one_factor(baseline):
    prob, _, _ = _problem(baseline, levels=3)
    assert np.allclose(prob.sched.dts, 1e-5 / lay.SUBSTEP_FACTOR ** np.arange(4), rtol=1e-15)


# ------------------------------------------------------------------ linear algebra blocks
@njit(cache=False)
def _band2(offsets, B1, B2, x1, x2, y):
    lk.band_matvec2_neg(offsets, B1, B2, 0, x1, x2, y)


@njit(cache=False)
def _dense(AT, x, y):
    """Every term of every column (lo = 0, hi = n): the full product."""
    n = AT.shape[2]
    lk.dense_matvec_t_cols(AT, 0, x, y, np.zeros(n, np.int64), np.full(n, n, np.int64))


@njit(cache=False)
def _dense_cols(AT, x, y, lo, hi):
    lk.column_ranges(AT, 0, lo, hi)
    lk.dense_matvec_t_cols(AT, 0, x, y, lo, hi)


@njit(cache=False)
def _band2_ranged(offsets, B1, B2, x1, x2, y, rng):
    lk.band_ranges(offsets, B1, 0, y.size, rng, B2)
    lk.band_matvec2_neg_r(offsets, B1, B2, 0, x1, x2, y, rng)


@njit(cache=False)
def _sparse_solve(A, b, x, idx, Asub, bsub, xsub):
    return lk.solve_sparse_columns(A, b, x, idx, Asub, bsub, xsub)


def test_band_storage_and_products_match_dense(baseline):
    s = build_system(baseline)
    rng = np.random.default_rng(3)
    offs = band_offsets(s.M, s.K, s.C, s.G)
    for A in (s.M, s.K, s.C + 1e3 * s.G):
        assert np.array_equal(from_band(to_band(A, offs), offs), A)
    x1, x2 = rng.standard_normal((2, s.n_dof))
    y = np.empty(s.n_dof)
    _band2(offs, to_band(s.C, offs)[None], to_band(s.K, offs)[None], x1, x2, y)
    np.testing.assert_allclose(y, -(s.C @ x1 + s.K @ x2), rtol=1e-12, atol=1e-12 * np.abs(y).max())
    with pytest.raises(ValueError):
        to_band(np.ones((5, 5)), np.array([0, 1]))  # entries off the given diagonals


def test_dense_product_inverse_and_solves_match_numpy():
    rng = np.random.default_rng(7)
    n = 13
    A = rng.standard_normal((n, n)) + n * np.eye(n)
    x = rng.standard_normal(n)
    y = np.empty(n)
    _dense(A.T.copy()[None], x, y)
    np.testing.assert_allclose(y, A @ x, rtol=1e-13, atol=1e-13)
    AT = np.empty((n, n))
    assert lk.invert_transposed(A.copy(), AT, np.zeros(n, np.int64))
    np.testing.assert_allclose(AT.T @ A, np.eye(n), atol=1e-13)
    # columns 3 and 7 zero off the diagonal: solved without the dense elimination
    J = A.copy()
    for c in (3, 7):
        J[:, c] = 0.0
        J[c, c] = 2.0
    b = rng.standard_normal(n)
    xs = np.empty(n)
    work = (np.zeros(n, np.int64), np.empty((n, n)), np.empty(n), np.empty(n))
    assert _sparse_solve(J, b, xs, *work)
    np.testing.assert_allclose(xs, np.linalg.solve(J, b), rtol=1e-12)


def test_products_over_the_nonzeros_are_the_full_products_to_the_bit(baseline):
    """The products that skip zeros (A'^-1 columns by their nonzero rows, banded matrices
    by the nonzero range of each diagonal) leave out only zero terms: the same sums in the
    same order as the full products, to the last bit."""
    rng = np.random.default_rng(11)
    n = 42
    # block diagonal (a rotor block and ring blocks, as A'^-1 of a drop), one zero column
    A = np.zeros((n, n))
    for lo, hi in ((0, 32), (32, 34), (34, 37), (37, 42)):
        A[lo:hi, lo:hi] = rng.standard_normal((hi - lo, hi - lo))
    A[:, 5] = 0.0
    AT = A.T.copy()[None]
    x = rng.standard_normal(n)
    y_full, y_cols = np.empty(n), np.empty(n)
    _dense(AT, x, y_full)
    _dense_cols(AT, x, y_cols, np.zeros(n, np.int64), np.zeros(n, np.int64))
    assert np.array_equal(y_full, y_cols)
    # banded: the system's damping and stiffness, with a maneuver-like matrix on the rotor
    s = build_system(baseline)
    offs = band_offsets(s.M, s.K, s.C, s.G)
    C, K = to_band(s.C + 1e3 * s.G, offs)[None], to_band(s.K, offs)[None]
    K[0, :, 30:] = 0.0  # zero tails and whole zero diagonals
    K[0, 0] = 0.0
    x1, x2 = rng.standard_normal((2, s.n_dof))
    y_full, y_r = np.empty(s.n_dof), np.empty(s.n_dof)
    _band2(offs, C, K, x1, x2, y_full)
    _band2_ranged(offs, C, K, x1, x2, y_r, np.zeros((offs.size, 2), np.int64))
    assert np.array_equal(y_full, y_r)


# ------------------------------------------------------------------ DOF map and spin sense
def test_dof_map_matches_the_system_layout(baseline):
    s = build_system(baseline)
    d = s.dofs
    nb = len(s.bearings)
    assert d.n_dof == s.n_dof == 4 * s.rotor.n_nodes + 5 * nb
    assert d.node(2).tolist() == [8, 9, 10, 11] and d.node_dof(2, "thz") == 11
    assert d.element(1).tolist() == list(range(4, 12))
    for b, brg in enumerate(s.bearings):
        row = s.contact_dofs[b]
        assert row[lay.CD_JOURNAL_Y] == s.rotor.dof(brg.node, "y")
        assert row[lay.CD_JOURNAL_Z] == s.rotor.dof(brg.node, "z")
        assert (row[lay.CD_RING_Y], row[lay.CD_RING_Z]) == s.inner_dofs(b)
        assert row[lay.CD_RING_ANGLE] == s.spin_dof(b)
        # inner ring mass on its DOFs, J on the spin angle
        assert s.M[row[lay.CD_RING_Y], row[lay.CD_RING_Y]] == pytest.approx(brg.m_inner)
        assert s.M[s.spin_dof(b), s.spin_dof(b)] == pytest.approx(brg.J_inner)
    assert np.array_equal(d.rotor_axis("z"), np.arange(1, s.n_rotor, 4))


def test_negative_spin_mirrors_the_drop(baseline):
    """Mirror symmetry in the x-z plane (y -> -y) turns a rotor spinning at +Omega into one
    spinning at -Omega: with no unbalance (whose phase would need mirroring too) the drop
    with spin direction -1 is the mirror image of the drop with +1: same normal forces,
    opposite ring speeds, y displacements of opposite sign, equal z."""
    p = baseline.replace(**{"solver.duration_s": 0.009, "solver.decimation": 1})
    p = p.replace(**{f"rotor.disks[{i}].eccentricity_mm": 0.0 for i in range(len(p.rotor.disks))})
    a = simulate(p)
    b = simulate(p.replace(**{"rotor.spin_direction": -1}))
    assert a.first_contact_step.min() > 0
    y = a.system.dofs.rotor_axis("y")
    z = a.system.dofs.rotor_axis("z")
    scale = np.abs(a.u[:, z]).max()
    np.testing.assert_allclose(b.peaks[:, lay.PK_FN], a.peaks[:, lay.PK_FN], rtol=1e-12)
    np.testing.assert_allclose(
        b.peaks[:, lay.PK_RING_SPEED], -a.peaks[:, lay.PK_RING_SPEED], rtol=1e-12
    )
    np.testing.assert_allclose(b.u[:, y], -a.u[:, y], atol=1e-12 * scale)
    np.testing.assert_allclose(b.u[:, z], a.u[:, z], atol=1e-12 * scale)
    assert math.isclose(b.static_reactions_N[0, 1], a.static_reactions_N[0, 1], rel_tol=1e-12)
