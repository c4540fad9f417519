"""The figure data of a coast-down (dropsim.figure_history): the rolling speed the ring-speed
figure draws follows the falling rotor speed, Omega(t) R_j / R_ring with the signed Omega
(negative for a reversed spin, as the ring speeds) and Table 2's radii (34.5 / 35 mm,
39.5 / 40 mm), in every bin; a constant-speed run keeps the one rolling speed of its rated
spin."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dropsim import history as hs
from dropsim._kernel_layout import N_HISTORY_BEARING
from dropsim.figure_history import ROLLING
from dropsim.system import build_system

RHO = np.array([34.5 / 35.0, 39.5 / 40.0])


NO_RESULT = SimpleNamespace(peaks=np.zeros((2, 5)), first_contact_step=np.array([-1, -1]))


def _figures(system, k: int, omega: np.ndarray | None, chunk: int = 777):
    """The figure data of k stored rows at rest (1 ms apart) with the rotor speed ``omega``
    (None: no rotor-speed column, a constant-speed run), streamed in chunks."""
    t = np.arange(k) * 1e-3
    n, nb = system.n_dof, len(system.bearings)
    stream = hs.HistoryStream(system, n_rows=k)
    for lo in range(0, k, chunk):
        s = slice(lo, lo + chunk)
        extra = {} if omega is None else {"rotor_speed_rad_s": omega[s]}
        m = t[s].size
        rows = np.zeros((m, nb, N_HISTORY_BEARING))
        z = np.zeros((m, n))
        stream(SimpleNamespace(t=t[s], u=z, v=z, bearing_rows=rows, extra=extra))
    stream.close()
    return stream.figure_history(NO_RESULT), stream


@pytest.fixture(scope="module")
def system(baseline):
    return build_system(baseline)


@pytest.fixture(scope="module")
def reversed_system(baseline):
    """The rotor spinning about -x_B (``rotor.spin_direction = -1``)."""
    return build_system(baseline.replace(**{"rotor.spin_direction": -1}))


@pytest.mark.parametrize("k", [500, 5000])  # a bin of one row, and bins of 5 rows
def test_the_rolling_speed_follows_the_falling_spin(reversed_system, k):
    t = np.arange(k) * 1e-3
    omega = -(1884.96 - 300.0 * t)  # spinning the other way: Omega < 0, its size falls
    h, stream = _figures(reversed_system, k, omega)
    assert stream.final.rotor_speed_rad_s == omega[-1]
    size = h.bin_rows
    for b in range(2):
        tb, lo, hi = h.envelope(ROLLING, b)
        first = np.arange(0, k, size)
        last = np.minimum(first + size - 1, k - 1)
        # the signed Omega rises towards 0: each bin's smallest value at its first row, its
        # largest at its last, both negative as the ring speeds of a reversed spin
        np.testing.assert_allclose(lo, omega[first] * RHO[b], rtol=1e-15)
        np.testing.assert_allclose(hi, omega[last] * RHO[b], rtol=1e-15)
        assert np.all(hi < 0.0)
    # at the rated 18 000 r/min about -x_B: -Omega R_j / R_ring by hand
    np.testing.assert_allclose(h.rolling_speed_rad_s, -18000.0 * np.pi / 30.0 * RHO, rtol=1e-15)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    omega=st.lists(st.floats(-2000.0, 2000.0), min_size=2, max_size=60),
    chunk=st.integers(1, 60),
)
def test_mirroring_the_spin_mirrors_the_rolling_speed(system, reversed_system, omega, chunk):
    """Spinning the other way, Omega -> -Omega: the rolling trace is the negated one, each
    bin's minimum the other's maximum, and the constant rolling speed negated, to the bit."""
    w = np.array(omega)
    a, _ = _figures(system, w.size, w, chunk)
    b, _ = _figures(reversed_system, w.size, -w, chunk)
    assert np.array_equal(b.lo[ROLLING], -a.hi[ROLLING])
    assert np.array_equal(b.hi[ROLLING], -a.lo[ROLLING])
    assert np.array_equal(b.rolling_speed_rad_s, -a.rolling_speed_rad_s)


def test_a_constant_speed_run_has_no_rolling_trace(system):
    h, stream = _figures(system, 100, None)
    assert ROLLING not in h.lo
    assert stream.final.rotor_speed_rad_s == system.params.rotor.spin_rad_s


def _rolling_lines(h) -> list[np.ndarray]:
    """The y data of the ring-speed panel's dotted rolling-speed lines, one per bearing."""
    import matplotlib

    matplotlib.use("Agg")
    from dropsim.plots.drop import ring_speed_history

    ax = ring_speed_history(h)
    dotted = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
    assert len(dotted) == 2
    return [np.asarray(ln.get_ydata(), dtype=float) for ln in dotted]


def test_the_ring_panel_draws_the_falling_rolling_speed(system):
    omega = 1000.0 - 500.0 * np.arange(400) * 1e-3
    h, _ = _figures(system, 400, omega)
    for b, y in enumerate(_rolling_lines(h)):
        assert y[0] == pytest.approx(1000.0 * RHO[b]) and y[-1] == pytest.approx(omega[-1] * RHO[b])


def test_the_ring_panel_draws_a_reversed_spin_below_zero(reversed_system):
    """A constant-speed run spinning about -x_B: the dotted rolling lines lie at
    -Omega R_j / R_ring, on the side of its (negative) ring speeds."""
    h, _ = _figures(reversed_system, 100, None)
    for b, y in enumerate(_rolling_lines(h)):
        np.testing.assert_allclose(y, -18000.0 * np.pi / 30.0 * RHO[b], rtol=1e-15)
