"""The bounded figure data of a drop (``FigureHistory``), built from its stored rows as they
come: per bin of rows (about ``FIGURE_BINS`` bins) the minimum and maximum of each trace (no
peak lost), orbit rows strided to what a 1 600-pixel figure shows, and the first impact at
full stored resolution; bounded whatever the duration (``history.HistoryStream`` feeds it).

The rolling speed Omega R_j / R_ring (the inner-ring speed at which the journal stops
slipping on it; signed like the ring speeds: negative for ``rotor.spin_direction = -1``) is
``rolling_speed_rad_s`` at the rotor's starting speed; where the rotor speed is a state (a
coast-down) it is also a trace, ``rolling_speed``, that follows the signed Omega(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ._kernel_layout import HB_FN, HB_WINDOW_PEAK


class Columns(Protocol):
    """What the figure data read of a history's columns (``history.Columns``, whose stream
    builds this module's data: named here so that this module does not import it back)."""

    @property
    def bearings(self) -> tuple[str, ...]: ...

    @property
    def u_idx(self) -> np.ndarray: ...  # (nb, 6) journal y, z, inner y, z, outer y, z DOFs

    @property
    def ring_speed_idx(self) -> np.ndarray: ...  # (nb,)

    def relative_journal(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


#: Bins of the figures' min/max envelopes (about one per 1.3 pixels of a 1 600-pixel figure;
#: ``plots._base.MAX_POINTS`` // 2).
FIGURE_BINS = 1200
#: Orbit rows kept at most (``plots.drop.ORBIT_POINTS``).
ORBIT_POINTS = 12000
#: First-impact zoom of the force figure, before and after the first contact (s).
ZOOM_BEFORE_S = 1.0e-3
ZOOM_AFTER_S = 12.0e-3
#: The zoom rows are captured from the first stored row with contact force; if no stored
#: row shows a force at a step's end within this long, the capture stops (the zoom then
#: shows what it holds; only a run whose contacts all fall between stored rows gets there).
ZOOM_CAPTURE_MAX_S = 1.0


@dataclass
class FigureHistory:
    """What the run-folder figures draw, bounded whatever the run's length (SI, frame B).

    Traces (``TRACES``) are kept as the minimum and maximum over bins of ``bin_rows``
    consecutive stored rows (the rows themselves when ``bin_rows`` is 1); orbits as every
    ``orbit_stride``-th row; the first impact at every stored row."""

    names: tuple[str, ...]
    clearance_m: np.ndarray
    rolling_speed_rad_s: np.ndarray  # (nb,) signed, at the starting speed (coast-down: ROLLING)
    speed_rad_s: float  # |Omega| at the start
    dt_s: float
    stored_interval_s: float
    t_end_s: float
    n_rows: int
    first_contact_s: list[float | None]
    first_impact_end_s: list[float | None]
    peaks: np.ndarray  # (nb, 5) as DropResult.peaks
    bin_rows: int
    bin_t: np.ndarray  # (nbins,) time of each bin's first row
    lo: dict[str, np.ndarray]  # trace -> (nbins, nb)
    hi: dict[str, np.ndarray]
    orbit_stride: int
    orbit_t: np.ndarray
    orbit: np.ndarray  # (k, nb, 4): journal rel y, z; abs y, z
    orbit_extent_m: np.ndarray  # (nb, 2) max |y|, |z| relative / absolute
    max_ring_offset_m: np.ndarray  # (nb,) largest |inner-ring centre|
    max_abs_radius_m: np.ndarray  # (nb,) largest |journal centre| in B
    zoom: list[tuple[np.ndarray, np.ndarray, np.ndarray]]  # per bearing (t, Fn, wp)

    def trace(self, name: str, b: int) -> tuple[np.ndarray, np.ndarray]:
        """A line through each bin's minimum and maximum (``plots._base.minmax_line``)."""
        if self.bin_rows == 1:
            return self.bin_t, self.lo[name][:, b]
        return np.repeat(self.bin_t, 2), np.column_stack(
            [self.lo[name][:, b], self.hi[name][:, b]]
        ).ravel()

    def envelope(self, name: str, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(bin start, min, max) of a trace (``plots._base.envelope``)."""
        return self.bin_t, self.lo[name][:, b], self.hi[name][:, b]

    @property
    def bin_s(self) -> float:
        return float(self.bin_t[1] - self.bin_t[0]) if self.bin_t.size > 1 else self.dt_s


#: Traces the figures draw: journal minus inner ring (y, z, radius; m), ring speed (rad/s),
#: window-peak normal force (N); and, where the rotor speed is a state, ``ROLLING`` (rad/s).
TRACES = ("y_rel", "z_rel", "e_rel", "ring_speed", "Fn_window_peak")
#: The trace of the rolling speed Omega(t) R_j / R_ring, signed (coast-down runs only).
ROLLING = "rolling_speed"


class _Bins:
    """Min and max of (k, nb) rows over bins of ``size`` consecutive rows, as rows come."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self.rows = 0
        self.t: list[np.ndarray] = []
        self.lo: dict[str, list[np.ndarray]] = {}
        self.hi: dict[str, list[np.ndarray]] = {}
        self._open_lo: dict[str, np.ndarray] = {}
        self._open_hi: dict[str, np.ndarray] = {}

    def add(self, t: np.ndarray, values: dict[str, np.ndarray]) -> None:
        k, r0, size = t.size, self.rows, self.size
        first = (-r0) % size  # the chunk's first row that starts a bin
        starts = np.arange(first, k, size)
        self.t.append(t[starts])
        cuts = starts if first == 0 else np.concatenate([[0], starts]).astype(np.int64)
        complete_last = (r0 + k) % size == 0
        for name, x in values.items():
            lo = np.minimum.reduceat(x, cuts, axis=0)
            hi = np.maximum.reduceat(x, cuts, axis=0)
            if first > 0:  # the first piece ends the bin an earlier chunk opened
                lo[0] = np.minimum(lo[0], self._open_lo[name])
                hi[0] = np.maximum(hi[0], self._open_hi[name])
            done = lo.shape[0] - 1 + int(complete_last)
            self.lo.setdefault(name, []).append(lo[:done])
            self.hi.setdefault(name, []).append(hi[:done])
            if done < lo.shape[0]:
                self._open_lo[name], self._open_hi[name] = lo[-1], hi[-1]
            else:
                self._open_lo.pop(name, None)
                self._open_hi.pop(name, None)
        self.rows += k

    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
        lo = {n: np.concatenate(v + ([self._open_lo[n][None]] if n in self._open_lo else []))
              for n, v in self.lo.items()}  # fmt: skip
        hi = {n: np.concatenate(v + ([self._open_hi[n][None]] if n in self._open_hi else []))
              for n, v in self.hi.items()}  # fmt: skip
        return np.concatenate(self.t) if self.t else np.zeros(0), lo, hi


class _FigureStream:
    """Builds a FigureHistory from rows as they come (bounded memory)."""

    def __init__(self, system: Any, cols: Columns, n_rows: int) -> None:
        self.cols = cols
        nb = len(cols.bearings)
        p = system.params
        self.names = cols.bearings
        self.clearance = np.array([b.clearance for b in system.bearings], dtype=float)
        # R_j / R_ring: the ring speed per unit rotor speed when the contact rolls
        self.rho = np.array([b.journal_radius / b.ring_radius for b in system.bearings])
        # signed (spin_direction x |Omega|), as the ring speeds it is drawn against
        self.rolling = np.array(
            [p.rotor.spin_rad_s * b.journal_radius / b.ring_radius for b in system.bearings],
            dtype=float,
        )
        self.speed = float(p.rotor.speed_rad_s)
        self.dt = float(p.solver.dt_s)
        self.n_rows = max(int(n_rows), 1)
        self.bins = _Bins(max(1, math.ceil(self.n_rows / FIGURE_BINS)))
        self.stride = max(1, math.ceil(self.n_rows / ORBIT_POINTS))
        self.rows = 0
        self.t_first: list[float] = []  # the first two row times: the storage interval
        self.orbit_t: list[np.ndarray] = []
        self.orbit: list[np.ndarray] = []
        self.extent = np.zeros((nb, 2))
        self.ring_max = np.zeros(nb)
        self.abs_max = np.zeros(nb)
        self.t_end = 0.0
        # the first impact: rows (t, Fn, wp) from just before the first stored force to the
        # zoom's end; the head (t <= ZOOM_AFTER_S) for a bearing without contact
        self.head: list[np.ndarray] = []  # (k, 1 + 2 nb): t, Fn per bearing, wp per bearing
        self.tail = [np.zeros((0, 3)) for _ in range(nb)]
        self.capture: list[list[np.ndarray]] = [[] for _ in range(nb)]
        self.t_wp: list[float | None] = [None] * nb  # first stored row with window peak > 0
        self.t_fn: list[float | None] = [None] * nb  # first stored row with Fn > 0
        self.capturing = [False] * nb
        self.done = [False] * nb
        self.free_after: list[float | None] = [None] * nb  # wp <= 0 after the capture

    @property
    def interval(self) -> float:
        return self.t_first[1] - self.t_first[0] if len(self.t_first) > 1 else self.dt

    def add(self, t, u, v, br, speed: np.ndarray | None = None) -> None:
        """Stored rows; ``speed`` (k,): the rotor speed (rad/s) where it is a state."""
        if not t.size:
            return
        self.t_first += [float(x) for x in t[: max(0, 2 - len(self.t_first))]]
        ui = self.cols.u_idx
        y, z = self.cols.relative_journal(u)
        ya, za = u[:, ui[:, 0]], u[:, ui[:, 1]]
        fn, wp = br[:, :, HB_FN], br[:, :, HB_WINDOW_PEAK]
        traces = {
            "y_rel": y,
            "z_rel": z,
            "e_rel": np.hypot(y, z),
            "ring_speed": v[:, self.cols.ring_speed_idx],
            "Fn_window_peak": wp,
        }
        if speed is not None:
            traces[ROLLING] = np.asarray(speed, dtype=float)[:, None] * self.rho  # signed
        self.bins.add(t, traces)
        sel = np.arange(self.rows, self.rows + t.size) % self.stride == 0
        self.orbit_t.append(t[sel])
        self.orbit.append(np.stack([y[sel], z[sel], ya[sel], za[sel]], axis=2))
        self.extent[:, 0] = np.maximum(self.extent[:, 0], np.maximum(abs(y), abs(z)).max(0))
        self.extent[:, 1] = np.maximum(self.extent[:, 1], np.maximum(abs(ya), abs(za)).max(0))
        ring = np.hypot(u[:, ui[:, 2]], u[:, ui[:, 3]]).max(axis=0)
        self.ring_max = np.maximum(self.ring_max, ring)
        self.abs_max = np.maximum(self.abs_max, np.hypot(ya, za).max(axis=0))
        head = t <= ZOOM_AFTER_S
        if head.any():
            self.head.append(np.column_stack([t[head], fn[head], wp[head]]))
        for b in range(fn.shape[1]):
            self._zoom_rows(b, np.column_stack([t, fn[:, b], wp[:, b]]))
        self.rows += t.size
        self.t_end = float(t[-1])

    def _zoom_rows(self, b: int, rows: np.ndarray) -> None:
        iv = self.interval
        if self.done[b]:
            if self.free_after[b] is None:
                free = np.flatnonzero(rows[:, 2] <= 0.0)
                if free.size:
                    self.free_after[b] = float(rows[free[0], 0])
            return
        if not self.capturing[b]:
            hit = np.flatnonzero(rows[:, 2] > 0.0)
            if not hit.size:
                keep = ZOOM_BEFORE_S + 2.0 * iv
                both = np.concatenate([self.tail[b], rows])
                self.tail[b] = both[both[:, 0] >= both[-1, 0] - keep]
                return
            t_w = float(rows[hit[0], 0])
            self.t_wp[b] = t_w
            both = np.concatenate([self.tail[b], rows])
            self.tail[b] = np.zeros((0, 3))
            rows = both[both[:, 0] >= t_w - ZOOM_BEFORE_S - 2.0 * iv]
            self.capturing[b] = True
        if self.t_fn[b] is None:
            f = np.flatnonzero(rows[:, 1] > 0.0)
            if f.size:
                self.t_fn[b] = float(rows[f[0], 0])
        anchor = self.t_fn[b]
        first_wp = self.t_wp[b]
        assert first_wp is not None  # set when the capture began (above or in an earlier call)
        cap_end = first_wp + ZOOM_CAPTURE_MAX_S
        end = (min(anchor, cap_end) if anchor is not None else cap_end) + ZOOM_AFTER_S
        inside = rows[:, 0] <= end
        self.capture[b].append(rows[inside])
        if not inside.all():
            self.done[b] = True
            after = rows[~inside]
            free = np.flatnonzero(after[:, 2] <= 0.0)
            if free.size:
                self.free_after[b] = float(after[free[0], 0])

    def result(self, peaks: np.ndarray, first_contact_step: np.ndarray) -> FigureHistory:
        nb = len(self.names)
        bin_t, lo, hi = self.bins.arrays()
        fcs: list[float | None] = []
        fes: list[float | None] = []
        zoom = []
        T = self.t_end
        head = np.concatenate(self.head) if self.head else np.zeros((0, 1 + 2 * nb))
        for b in range(nb):
            step = int(first_contact_step[b])
            fc = None if step < 0 else step * self.dt
            fcs.append(fc)
            cap = np.concatenate(self.capture[b]) if self.capture[b] else np.zeros((0, 3))
            if fc is None:
                fes.append(None)
                t0, t1 = 0.0, min(T, ZOOM_AFTER_S)
                rows = head[:, [0, 1 + b, 1 + nb + b]]
            else:
                after = np.flatnonzero((cap[:, 0] > fc) & (cap[:, 2] <= 0.0))
                if after.size:
                    fes.append(float(cap[after[0], 0]))
                elif self.free_after[b] is not None:
                    fes.append(self.free_after[b])
                else:
                    fes.append(float(T))
                t0, t1 = max(0.0, fc - ZOOM_BEFORE_S), min(T, fc + ZOOM_AFTER_S)
                rows = cap
            w = (rows[:, 0] >= t0) & (rows[:, 0] <= t1)
            zoom.append((rows[w, 0].copy(), rows[w, 1].copy(), rows[w, 2].copy()))
        orbit = np.concatenate(self.orbit) if self.orbit else np.zeros((0, nb, 4))
        return FigureHistory(
            names=self.names,
            clearance_m=self.clearance,
            rolling_speed_rad_s=self.rolling,
            speed_rad_s=self.speed,
            dt_s=self.dt,
            stored_interval_s=self.interval,
            t_end_s=T,
            n_rows=self.rows,
            first_contact_s=fcs,
            first_impact_end_s=fes,
            peaks=np.array(peaks, dtype=float),
            bin_rows=self.bins.size,
            bin_t=bin_t,
            lo=lo,
            hi=hi,
            orbit_stride=self.stride,
            orbit_t=np.concatenate(self.orbit_t) if self.orbit_t else np.zeros(0),
            orbit=orbit,
            orbit_extent_m=self.extent.copy(),
            max_ring_offset_m=self.ring_max.copy(),
            max_abs_radius_m=self.abs_max.copy(),
            zoom=zoom,
        )
