"""Whirl windows (dropsim.whirl_windows) against closed forms: a journal orbit whirling at a
known angular speed w while the spin falls linearly, Omega(t) = Omega0 - beta t, must give in
each window the ratio w / (Omega0 - beta (ta + tb) / 2), ta and tb its first and last rows:
the whirl rate over the window's mean spin (the trapezoidal rule the windows integrate with
is exact for a linear Omega); the regime that ratio implies where it crosses the rubbing
threshold; the same windows to the bit however the rows are split into chunks; and a
constant spin given as rows gives the windows of the constant spin, to the bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dropsim.whirl_windows import FORWARD, RUBBING, WHIRL_RATIO_RUB, WhirlWindows

DT = 1.0e-4  # s between rows
T_END = 1.0  # s: 20 windows of 50 ms
R = 2.5e-4  # m: orbit radius (the clearance)


def _orbit(w: float, n_b: int = 2):
    """Rows of a journal on a circle of radius R at whirl speed w (rad/s), in contact."""
    t = np.arange(round(T_END / DT) + 1) * DT
    phase = w * t[:, None] + np.arange(n_b)[None, :]  # each bearing its own start angle
    y, z = R * np.cos(phase), R * np.sin(phase)
    fn = np.full((t.size, n_b), 100.0)
    return t, y, z, fn, fn.copy()


def _feed(ww: WhirlWindows, rows, speed, cuts=()):
    t = rows[0]
    edges = [0, *sorted(set(cuts)), t.size]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        if hi > lo:
            part = [x[lo:hi] for x in rows]
            ww.add(*part, None if speed is None else speed[lo:hi])
    return ww.result()


def _mean_linear(omega0: float, beta: float, t: np.ndarray, win: dict) -> float:
    """The mean of Omega0 - beta t over the window's rows (both ends included)."""
    rows = t[(t >= win["t_start_s"]) & (t <= win["t_end_s"])]
    return omega0 - beta * 0.5 * (rows[0] + rows[-1])


@settings(max_examples=25, deadline=None)
@given(
    w=st.floats(-900.0, 900.0).filter(lambda x: abs(x) > 1.0),
    omega0=st.floats(200.0, 2000.0),
    fall=st.floats(0.0, 0.9),  # fraction of Omega0 lost over the run
    sign=st.sampled_from([1.0, -1.0]),  # spin direction
    cuts=st.lists(st.integers(1, round(T_END / DT)), max_size=6),
)
def test_ratio_is_the_whirl_over_the_mean_spin_of_each_window(w, omega0, fall, sign, cuts):
    beta = fall * omega0 / T_END
    rows = _orbit(w)
    t = rows[0]
    speed = sign * (omega0 - beta * t)
    got = _feed(WhirlWindows(2, sign * omega0), rows, speed, cuts)
    for b in range(2):
        assert len(got[b]) == 20
        for win in got[b]:
            mean = sign * _mean_linear(omega0, beta, t, win)
            assert win["mean_spin_rad_s"] == pytest.approx(mean, rel=1e-11)
            assert win["whirl_ratio"] == pytest.approx(w / mean, rel=1e-9)


def test_the_regime_follows_the_falling_spin_across_the_rubbing_threshold():
    """A slow forward whirl of 10 rad/s while the spin falls from 400 to 100 rad/s: the ratio
    10 / Omega passes WHIRL_RATIO_RUB = 0.05 at Omega = 200 rad/s, at t = 2/3 s. Windows
    ending before it rub, windows starting after it whirl forward; over the starting spin
    every window would read 10 / 400 = 0.025 and rub."""
    w, omega0, beta = 10.0, 400.0, 300.0
    rows = _orbit(w)
    speed = omega0 - beta * rows[0]
    got = _feed(WhirlWindows(2, omega0), rows, speed)
    t_cross = (omega0 - w / WHIRL_RATIO_RUB) / beta
    for win in got[0]:
        if win["t_end_s"] < t_cross - 1e-9:
            assert win["regime"] == RUBBING
        elif win["t_start_s"] > t_cross + 1e-9:
            assert win["regime"] == FORWARD
    last = got[0][-1]
    assert last["whirl_ratio"] == pytest.approx(w / _mean_linear(omega0, beta, rows[0], last))
    assert sum(x["regime"] == FORWARD for x in got[0]) == 7  # windows from 0.65 s on


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(1, round(T_END / DT)), max_size=8), seed=st.integers(0, 99))
def test_windows_do_not_depend_on_how_the_rows_are_split(cuts, seed):
    """A noisy spin and orbit: chunks give the windows of the whole rows to the bit."""
    rng = np.random.default_rng(seed)
    t, y, z, fn, wp = _orbit(-300.0)
    y = y + rng.normal(0.0, 2e-5, y.shape)
    fn = np.where(rng.random(fn.shape) < 0.3, 0.0, fn)
    speed = 1000.0 - 400.0 * t + rng.normal(0.0, 5.0, t.size)
    rows = (t, y, z, fn, wp)
    assert _feed(WhirlWindows(2, 1000.0), rows, speed, cuts) == _feed(
        WhirlWindows(2, 1000.0), rows, speed
    )


def test_a_constant_spin_given_as_rows_is_the_constant_spin_to_the_bit():
    """The rows' speed equal to spin_rad_s (a levitated run without coast-down) or absent:
    the same windows, each ratio the whirl rate over spin_rad_s as numpy computes it."""
    spin = -1884.955592153876
    rows = _orbit(-123.0)
    t, y, z = rows[0], rows[1], rows[2]
    none = _feed(WhirlWindows(2, spin), rows, None, cuts=(4001,))
    const = _feed(WhirlWindows(2, spin), rows, np.full(t.size, spin), cuts=(777,))
    assert none == const
    ang = np.unwrap(np.arctan2(z, y), axis=0)
    for b in range(2):
        for win in none[b]:
            m = (t >= win["t_start_s"]) & (t <= win["t_end_s"])
            tt = t[m]
            rate = (ang[m, b][-1] - ang[m, b][0]) / (tt[-1] - tt[0])
            assert win["mean_spin_rad_s"] == spin
            assert win["whirl_ratio"] == float(rate / spin)
