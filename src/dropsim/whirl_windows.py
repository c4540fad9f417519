"""Whirl windows: per bearing and per window of ``WHIRL_WINDOW_S`` the whirl-frequency ratio,
contact fraction and regime of a drop, accumulated from its stored rows as they come
(``history.HistoryStream`` feeds them in chunks).

The journal angle is unwrapped across chunks exactly as ``numpy.unwrap`` does on the whole
history, so a streamed run and a kept history give the same windows bit for bit.

The whirl ratio of a window is the journal's whirl angle over the spin angle across the
window's rows: (a1 - a0) / integral of Omega dt. Where the rotor speed is a state (a
coast-down) the rows bring it and the integral is the trapezoidal rule over them, so the
ratio divides by the mean rotor speed over that window, not by the starting spin; without
it Omega is the constant ``spin_rad_s``. The integral is kept as its deviation from
``spin_rad_s`` (zero for a constant spin), so a constant-spin run's ratios are
rate / spin_rad_s to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Whirl classification (per bearing, per time window). Documented thresholds:
#: contact fraction 0 -> "no contact"; below CONTACT_PERSISTENT -> "bouncing"; otherwise
#: |whirl ratio| below WHIRL_RATIO_RUB -> "rubbing at the load direction", else forward or
#: backward whirl by its sign (ratio = mean rate of the journal's angular position / the
#: window's mean Omega, Omega signed: forward is with the spin, whichever way it turns).
CONTACT_PERSISTENT = 0.5
WHIRL_RATIO_RUB = 0.05
WHIRL_WINDOW_S = 0.05
#: The regime labels, in the order maps and legends use (one vocabulary for the package).
NO_CONTACT, BOUNCING, RUBBING, FORWARD, BACKWARD = REGIMES = (
    "no contact",
    "bouncing",
    "rubbing at the load direction",
    "forward whirl",
    "backward whirl",
)


def _unwrap_step(p: np.ndarray, p_prev: np.ndarray, c_prev: np.ndarray) -> np.ndarray:
    """Cumulative unwrap corrections of rows ``p`` (k, nb) following a row ``p_prev`` whose
    correction is ``c_prev``: numpy.unwrap's operations (period 2 pi), with the running sum
    carried across chunks in the same order, so the result is bit-identical."""
    period = 2.0 * np.pi
    high = period / 2
    dd = np.diff(np.concatenate([p_prev[None, :], p]), axis=0)
    ddmod = np.mod(dd - (-high), period) + (-high)
    np.copyto(ddmod, high, where=(ddmod == -high) & (dd > 0))
    corr = ddmod - dd
    np.copyto(corr, 0, where=abs(dd) < high)
    return np.cumsum(np.concatenate([c_prev[None, :], corr]), axis=0)[1:]


@dataclass
class _Window:
    t0: float
    a0: np.ndarray  # (nb,) unwrapped angle at the first row
    t1: float
    a1: np.ndarray
    n: int
    n_contact: np.ndarray  # (nb,) rows with Fn > 0
    wp_max: np.ndarray  # (nb,)
    s0: float = 0.0  # integral of (Omega - spin_rad_s) dt from t = 0 to the first row (rad)
    s1: float = 0.0  # ... to the last row

    def merge(
        self, t1: float, a1: np.ndarray, s1: float, n: int, nc: np.ndarray, wp: np.ndarray
    ) -> None:
        self.t1, self.a1, self.s1 = t1, a1, s1
        self.n += n
        self.n_contact = self.n_contact + nc
        self.wp_max = np.maximum(self.wp_max, wp)


class WhirlWindows:
    """Per bearing, per window [k w, (k + 1) w] (both ends included, as the summary always
    had them): whirl-frequency ratio, contact fraction and regime, from rows as they come.
    ``spin_rad_s``: the signed rotor speed, or where the rows bring the rotor speed (a
    coast-down) the reference it is integrated against (module docstring)."""

    def __init__(self, n_bearings: int, spin_rad_s: float, window_s: float = WHIRL_WINDOW_S):
        self.nb = int(n_bearings)
        self.spin = float(spin_rad_s)
        self.w = float(window_s)
        self._p_prev: np.ndarray | None = None
        self._c_prev = np.zeros(self.nb)
        # the last row's t, Omega - spin and integral of it (the spin angle's deviation)
        self._sp_prev: tuple[float, float, float] | None = None
        self._open: dict[int, _Window] = {}
        # closed windows packed in rows [n, t0, t1, s0, s1, a0 (nb), a1 (nb), n_contact (nb),
        # wp_max (nb)], window index in _closed_k: ~100 B a window, not an object each
        self._closed_k = np.zeros(0, dtype=np.int64)
        self._closed = np.zeros((0, 5 + 4 * self.nb))
        self._n_closed = 0
        self._whole: _Window | None = None  # all rows: the one window of a short run
        self.t_end = 0.0

    def add(
        self,
        t: np.ndarray,
        y: np.ndarray,
        z: np.ndarray,
        fn: np.ndarray,
        wp: np.ndarray,
        speed: np.ndarray | None = None,
    ) -> None:
        """Rows ``t`` (k,), journal minus inner ring ``y``, ``z`` and ``fn``, ``wp`` (k, nb);
        ``speed`` (k,): the signed rotor speed of each row (rad/s) where it is a state, None
        where it is the constant ``spin_rad_s``."""
        if not t.size:
            return
        sp = self._spin_angle(t, speed)
        p = np.arctan2(z, y)
        if self._p_prev is None:  # the first row has no correction
            cum = np.zeros_like(p)
            if p.shape[0] > 1:
                cum[1:] = _unwrap_step(p[1:], p[0], np.zeros(self.nb))
        else:
            cum = _unwrap_step(p, self._p_prev, self._c_prev)
        ang = p + cum
        self._p_prev, self._c_prev = p[-1].copy(), cum[-1].copy()
        contact = (fn > 0.0).astype(np.int64)
        self._accumulate(-1, t, ang, sp, contact, wp, 0, t.size)
        w = self.w
        k_lo = max(int(math.floor(t[0] / w)) - 1, 0)
        k_hi = int(math.floor(t[-1] / w)) + 1
        for k in range(k_lo, k_hi + 1):
            lo = int(np.searchsorted(t, float(k) * w, "left"))
            hi = int(np.searchsorted(t, float(k + 1) * w, "right"))
            if hi > lo:
                self._accumulate(k, t, ang, sp, contact, wp, lo, hi)
        t_last = float(t[-1])
        for k in sorted(k for k in self._open if float(k + 1) * w < t_last):
            self._close(k, self._open.pop(k))
        self.t_end = t_last

    def _spin_angle(self, t: np.ndarray, speed: np.ndarray | None) -> np.ndarray:
        """Integral of (Omega - spin_rad_s) dt from t = 0 to each row (k,), rad: the
        trapezoidal rule over the rows, its running sum carried across chunks in the order a
        whole-history pass takes it (the same sums to the bit however the rows are split)."""
        d = np.zeros(t.size) if speed is None else np.asarray(speed, dtype=float) - self.spin
        if self._sp_prev is None:  # t = 0: the first row starts the integral at 0
            tt, dd, s_prev = t, d, 0.0
        else:
            t_prev, d_prev, s_prev = self._sp_prev
            tt, dd = np.concatenate([[t_prev], t]), np.concatenate([[d_prev], d])
        inc = 0.5 * (dd[:-1] + dd[1:]) * np.diff(tt)
        cum = np.cumsum(np.concatenate([[s_prev], inc]))
        out = cum if self._sp_prev is None else cum[1:]
        self._sp_prev = (float(t[-1]), float(d[-1]), float(out[-1]))
        return out

    def _close(self, k: int, win: _Window) -> None:
        if self._n_closed == self._closed_k.size:  # grow by doubling
            m = max(64, 2 * self._closed_k.size)
            self._closed_k = np.resize(self._closed_k, m)
            self._closed = np.resize(self._closed, (m, self._closed.shape[1]))
        i = self._n_closed
        self._closed_k[i] = k
        self._closed[i] = np.concatenate(
            [[win.n, win.t0, win.t1, win.s0, win.s1], win.a0, win.a1, win.n_contact, win.wp_max]
        )
        self._n_closed += 1

    def _window(self, k: int) -> _Window | None:
        if k in self._open:
            return self._open[k]
        i = int(np.searchsorted(self._closed_k[: self._n_closed], k))
        if i == self._n_closed or self._closed_k[i] != k:
            return None
        row, nb = self._closed[i], self.nb
        return _Window(
            t0=float(row[1]),
            a0=row[5 : 5 + nb],
            t1=float(row[2]),
            a1=row[5 + nb : 5 + 2 * nb],
            n=int(row[0]),
            n_contact=row[5 + 2 * nb : 5 + 3 * nb],
            wp_max=row[5 + 3 * nb :],
            s0=float(row[3]),
            s1=float(row[4]),
        )

    def _accumulate(self, k, t, ang, sp, contact, wp, lo, hi) -> None:
        nc = contact[lo:hi].sum(axis=0)
        mx = wp[lo:hi].max(axis=0)
        win = self._whole if k < 0 else self._open.get(k)
        if win is None:
            win = _Window(float(t[lo]), ang[lo].copy(), float(t[hi - 1]), ang[hi - 1].copy(),
                          hi - lo, nc, mx, float(sp[lo]), float(sp[hi - 1]))  # fmt: skip
            if k < 0:
                self._whole = win
            else:
                self._open[k] = win
        else:
            win.merge(float(t[hi - 1]), ang[hi - 1].copy(), float(sp[hi - 1]), hi - lo, nc, mx)

    def result(self) -> list[list[dict[str, Any]]]:
        """Per bearing, the windows of the history so far (ending at its last row)."""
        T = self.t_end
        edges = np.arange(0.0, T + 1e-12, self.w)
        wins: list[tuple[float, float, _Window | None]] = []
        if edges.size < 2:
            wins.append((0.0, T, self._whole))
        else:
            for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
                wins.append((float(t0), float(t1), self._window(k)))
        out: list[list[dict[str, Any]]] = [[] for _ in range(self.nb)]
        for t0, t1, win in wins:
            if win is None or win.n < 2:
                continue
            span = win.t1 - win.t0
            rate = (win.a1 - win.a0) / span
            # the window's mean Omega: spin_rad_s exactly when the speed is constant
            spin = self.spin + (win.s1 - win.s0) / span
            for b in range(self.nb):
                ratio = float(rate[b] / spin) if spin != 0.0 else 0.0
                frac = float(win.n_contact[b] / win.n)
                out[b].append(
                    {
                        "t_start_s": t0,
                        "t_end_s": t1,
                        "whirl_ratio": ratio,
                        "mean_spin_rad_s": spin,
                        "contact_fraction": frac,
                        "regime": regime_of(frac, float(win.wp_max[b]), ratio),
                    }
                )
        return out


def regime_of(contact_fraction: float, window_peak_N: float, whirl_ratio: float) -> str:
    """The regime label of one window (thresholds: module constants)."""
    if contact_fraction == 0.0 and window_peak_N == 0.0:
        return NO_CONTACT
    if contact_fraction < CONTACT_PERSISTENT:
        return BOUNCING
    if abs(whirl_ratio) < WHIRL_RATIO_RUB:
        return RUBBING
    return FORWARD if whirl_ratio > 0 else BACKWARD
