"""A drop's stored history as a stream: response.parquet written in row groups as the run
goes, and everything the summary and the figures read from the history accumulated on the
fly, so a drop of any duration runs in bounded memory.

``HistoryStream`` is a ``solver.simulate(sink=...)`` sink: it receives the history in
chunks (``solver.HistoryChunk``: t = 0 first, then each chunk's stored rows) and keeps

- ``WhirlWindows`` (module ``whirl_windows``): per bearing and per window of
  ``WHIRL_WINDOW_S`` the first and last journal angle (unwrapped across chunks exactly as
  ``numpy.unwrap`` does on the whole history), the row count, the rows in contact and the
  largest window-peak force;
- the last stored row (final ring and rotor speeds, the end time of the history);
- ``FigureHistory`` (module ``figure_history``): what the run-folder figures draw, bounded
  whatever the duration: per bin of rows (about 1 200 bins) the minimum and maximum of each
  trace (no peak lost), orbit rows strided to what a 1 600-pixel figure shows, and the
  first impact at full stored resolution.

Where the rotor speed is a state (a coast-down: the ``rotor_speed_rad_s`` column), the
windows divide each whirl rate by the window's mean rotor speed and the figures' rolling
speed follows it; otherwise both use the constant ``rotor.spin_rad_s``.

Fed the whole in-memory history as one chunk, the same code gives the same numbers: the
summary of a streamed run and of a kept history are identical by construction.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._kernel_layout import HB_DELTA, HB_FN, HB_FT, HB_WINDOW_PEAK, N_HISTORY_BEARING
from .errors import ConfigError
from .figure_history import (
    FIGURE_BINS,
    ORBIT_POINTS,
    TRACES,
    ZOOM_AFTER_S,
    ZOOM_BEFORE_S,
    ZOOM_CAPTURE_MAX_S,
    FigureHistory,
    _FigureStream,
)
from .whirl_windows import WHIRL_WINDOW_S, WhirlWindows

# what the stream keeps lives in whirl_windows and figure_history (one module per concept);
# the figure names are re-exported here, where importers have always read them (the whirl
# regimes are read from whirl_windows or, as always, from results)
__all__ = [
    "BATCH_ROWS",
    "FIGURE_BINS",
    "ORBIT_POINTS",
    "ROW_GROUP_ROWS",
    "TRACES",
    "ZOOM_AFTER_S",
    "ZOOM_BEFORE_S",
    "ZOOM_CAPTURE_MAX_S",
    "Columns",
    "FigureHistory",
    "Final",
    "HistoryStream",
    "ParquetRows",
    "arrow_array",
    "check_history_size",
    "history_columns",
    "history_rows",
    "result_chunk",
]

#: Stored rows a stream collects before it processes them (about 3 MB of a 42-DOF rotor).
BATCH_ROWS = 4096
#: Rows per Parquet row group (16 Ki rows of ~30 float64 columns: ~4 MB buffered).
ROW_GROUP_ROWS = 16384
#: A history estimated above this many bytes is reported before the run.
LARGE_HISTORY_BYTES = 2 * 1024**3
#: Bytes per stored value (float64, written uncompressed in the worst case).
VALUE_BYTES = 8


# ============================================================================ columns
@dataclass(frozen=True)
class Columns:
    """Which state entries make the response columns (names with units, system DOFs)."""

    names: tuple[str, ...]
    bearings: tuple[str, ...]
    #: per bearing: journal y, z, inner y, z, outer y, z (displacement DOFs)
    u_idx: np.ndarray  # (nb, 6)
    ring_speed_idx: np.ndarray  # (nb,) velocity DOF of the inner-ring spin
    disk_names: tuple[str, ...]
    disk_idx: np.ndarray  # (nd, 2) y, z DOFs of each disk node

    @classmethod
    def of(cls, system: Any) -> Columns:
        s = system
        u_idx, ring, names = [], [], ["t_s"]
        for b, brg in enumerate(s.bearings):
            j, i, o = s.contact_dofs[b], s.inner_dofs(b), s.outer_dofs(b)
            u_idx.append([j[0], j[1], i[0], i[1], o[0], o[1]])
            ring.append(j[4])
            nm = brg.name
            names += [
                f"{nm}_journal_y_m",
                f"{nm}_journal_z_m",
                f"{nm}_inner_y_m",
                f"{nm}_inner_z_m",
                f"{nm}_outer_y_m",
                f"{nm}_outer_z_m",
                f"{nm}_Fn_N",
                f"{nm}_Fn_window_peak_N",
                f"{nm}_Ft_N",
                f"{nm}_penetration_m",
                f"{nm}_ring_speed_rad_s",
            ]
        disks, didx = [], []
        for d, node in enumerate(s.rotor.disk_nodes):
            nm = s.params.rotor.disks[d].name
            disks.append(nm)
            didx.append([s.dofs.node_dof(node, "y"), s.dofs.node_dof(node, "z")])
            names += [f"{nm}_y_m", f"{nm}_z_m"]
        return cls(
            names=tuple(names),
            bearings=tuple(b.name for b in s.bearings),
            u_idx=np.array(u_idx, dtype=np.int64).reshape(-1, 6),
            ring_speed_idx=np.array(ring, dtype=np.int64),
            disk_names=tuple(disks),
            disk_idx=np.array(didx, dtype=np.int64).reshape(-1, 2),
        )

    def arrays(
        self,
        t: np.ndarray,
        u: np.ndarray,
        v: np.ndarray,
        bearing_rows: np.ndarray,
        extra: dict[str, np.ndarray] | None = None,
    ) -> dict[str, np.ndarray]:
        """The response columns of rows ``t`` (k,), ``u``/``v`` (k, n), ``bearing_rows``
        (k, nb, 4), then the named ``extra`` columns (each (k,), SI, unit in the name)."""
        cols: dict[str, np.ndarray] = {"t_s": t}
        for b, nm in enumerate(self.bearings):
            jy, jz, iy, iz, oy, oz = self.u_idx[b]
            cols[f"{nm}_journal_y_m"] = u[:, jy]
            cols[f"{nm}_journal_z_m"] = u[:, jz]
            cols[f"{nm}_inner_y_m"] = u[:, iy]
            cols[f"{nm}_inner_z_m"] = u[:, iz]
            cols[f"{nm}_outer_y_m"] = u[:, oy]
            cols[f"{nm}_outer_z_m"] = u[:, oz]
            cols[f"{nm}_Fn_N"] = bearing_rows[:, b, HB_FN]
            cols[f"{nm}_Fn_window_peak_N"] = bearing_rows[:, b, HB_WINDOW_PEAK]
            cols[f"{nm}_Ft_N"] = bearing_rows[:, b, HB_FT]
            cols[f"{nm}_penetration_m"] = np.maximum(bearing_rows[:, b, HB_DELTA], 0.0)
            cols[f"{nm}_ring_speed_rad_s"] = v[:, self.ring_speed_idx[b]]
        for d, nm in enumerate(self.disk_names):
            cols[f"{nm}_y_m"] = u[:, self.disk_idx[d, 0]]
            cols[f"{nm}_z_m"] = u[:, self.disk_idx[d, 1]]
        for name, col in (extra or {}).items():
            if name in cols:
                raise ValueError(f"extra history column {name!r} repeats a response column")
            cols[name] = np.asarray(col)
        return cols

    def relative_journal(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Journal minus inner-ring centre, (k, nb) each for y and z (m)."""
        y = u[:, self.u_idx[:, 0]] - u[:, self.u_idx[:, 2]]
        z = u[:, self.u_idx[:, 1]] - u[:, self.u_idx[:, 3]]
        return y, z


# ============================================================================ Parquet
class ParquetRows:
    """response.parquet in row groups of ``ROW_GROUP_ROWS`` rows, written as rows arrive
    (the schema is that of the first rows: float64 columns, named with their units)."""

    def __init__(self, path: Path, row_group_rows: int = ROW_GROUP_ROWS) -> None:
        self.path = Path(path)
        self.row_group_rows = int(row_group_rows)
        self._writer: Any = None
        self._names: tuple[str, ...] | None = None
        self._parts: list[dict[str, np.ndarray]] = []
        self._buffered = 0
        self.rows = 0
        self.row_groups = 0

    def write(self, cols: dict[str, np.ndarray]) -> None:
        names = tuple(cols)
        if self._names is None:
            self._names = names
        elif names != self._names:
            raise ValueError(
                f"{self.path.name}: history columns changed during the run "
                f"({sorted(set(names) ^ set(self._names))})"
            )
        k = len(cols["t_s"])
        i = 0
        while i < k:  # row groups of row_group_rows rows (the last one: what is left)
            take = min(k - i, self.row_group_rows - self._buffered)
            self._parts.append({n: np.array(c[i : i + take], copy=True) for n, c in cols.items()})
            self._buffered += take
            i += take
            if self._buffered >= self.row_group_rows:
                self._flush()

    def _flush(self) -> None:
        if not self._parts:
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        assert self._names is not None
        # the buffered chunks as chunked columns: one row group, no concatenated copy
        table = pa.Table.from_arrays(
            [pa.chunked_array([arrow_array(p[n]) for p in self._parts]) for n in self._names],
            names=list(self._names),
        )
        self._parts = []
        self._buffered = 0
        if self._writer is None:
            # no dictionary pages: the float columns hardly repeat, and trying a dictionary
            # first made the writing 7 times slower (and the file 20 % larger)
            self._writer = pq.ParquetWriter(
                self.path, table.schema, compression="snappy", use_dictionary=False
            )
        self._writer.write_table(table, row_group_size=max(table.num_rows, 1))
        self.rows += table.num_rows
        self.row_groups += 1

    def close(self) -> None:
        """Write the buffered rows and the footer (the file is complete after this)."""
        self._flush()
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def abort(self) -> None:
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:  # the folder is removed anyway
                pass
            self._writer = None
        self._parts = []


def arrow_array(x: np.ndarray) -> Any:
    """A pyarrow array over ``x``'s memory (float64 unless ``x`` is another numeric type);
    ``pa.array`` would import pandas (0.3 s) only to ask whether ``x`` is a pandas object."""
    import pyarrow as pa

    x = np.ascontiguousarray(x)
    if x.dtype.kind not in "fiu":
        return pa.array(x)
    return pa.Array.from_buffers(pa.from_numpy_dtype(x.dtype), x.size, [None, pa.py_buffer(x)])


def history_rows(n_steps: int, decimation: int) -> int:
    """Stored rows of a run: t = 0 and every ``decimation``-th step."""
    return 1 + int(n_steps) // int(decimation)


def history_columns(n_bearings: int, n_disks: int) -> int:
    return 1 + 11 * int(n_bearings) + 2 * int(n_disks)


def check_history_size(params: Any, out: Path, n_extra: int = 0) -> list[str]:
    """The size of response.parquet, estimated before the run (float64, uncompressed: an
    upper bound): a history that cannot fit the free space of ``out``'s file system is
    refused (ConfigError naming solver.decimation), one above ``LARGE_HISTORY_BYTES`` is
    reported. Returns the warnings."""
    sp = params.solver
    rows = history_rows(sp.n_steps, sp.decimation)
    cols = history_columns(len(params.bearings), len(params.rotor.disks)) + int(n_extra)
    size = rows * cols * VALUE_BYTES
    probe = Path(out).resolve().parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    free = shutil.disk_usage(probe).free
    target = min(LARGE_HISTORY_BYTES // 2, free // 2)
    need = max(1, math.ceil(sp.decimation * size / max(target, 1)))
    if size > free:
        raise ConfigError(
            f"solver.decimation = {sp.decimation}: the history (response.parquet, {rows} rows "
            f"x {cols} columns) needs up to {_gb(size)}, {probe} has {_gb(free)} free; "
            f"a decimation of {need} or more keeps it under {_gb(target)}"
        )
    said: list[str] = []
    if size > LARGE_HISTORY_BYTES:
        said.append(
            f"the history (response.parquet) will take up to {_gb(size)} ({rows} rows x "
            f"{cols} columns); solver.decimation = {need} would keep it under {_gb(target)}"
        )
    left = sp.n_steps % sp.decimation
    if left:
        # the kernel stores every decimation-th step: the last steps are in the peaks, not in
        # the history nor in the summary's final values (the last stored row)
        last = (sp.n_steps - left) * sp.dt_s
        said.append(
            f"solver.decimation = {sp.decimation} does not divide the {sp.n_steps} steps of "
            f"the run: the history (response.parquet) and the final values of summary.json "
            f"end at t = {last:.6g} s, {left} step(s) before solver.duration_s = "
            f"{sp.duration_s:g} s (the peaks use every step)"
        )
    return said


def _gb(n: float) -> str:
    if n >= 1024**3:
        return f"{n / 1024**3:.1f} GB"
    return f"{n / 1024**2:.0f} MB" if n >= 1024**2 else f"{n / 1024:.0f} kB"


# ============================================================================ the stream
#: The history column of the rotor speed where it is a state (``event.column_names``).
ROTOR_SPEED = "rotor_speed_rad_s"


@dataclass
class Final:
    """The last stored row: its time (s), the inner-ring speeds and the signed rotor speed
    (rad/s; the constant ``rotor.spin_rad_s`` where the speed is not a state)."""

    t_s: float = 0.0
    ring_speed_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rotor_speed_rad_s: float = 0.0


class HistoryStream:
    """A ``simulate(sink=...)`` sink (module docstring). ``path``: write response.parquet
    there as rows come (None: keep nothing on disk); ``figures``: build the FigureHistory;
    ``n_rows``: the rows the run will store (sets the figures' bins and orbit stride)."""

    def __init__(
        self,
        system: Any,
        *,
        n_rows: int,
        path: Path | None = None,
        figures: bool = True,
        window_s: float = WHIRL_WINDOW_S,
    ) -> None:
        self.system = system
        self.columns = Columns.of(system)
        self.n_rows_expected = int(n_rows)
        self.parquet = ParquetRows(path) if path is not None else None
        self.whirl = WhirlWindows(len(system.bearings), system.params.rotor.spin_rad_s, window_s)
        self._figures = _FigureStream(system, self.columns, n_rows) if figures else None
        self.final = Final(rotor_speed_rad_s=self.whirl.spin)
        self.rows = 0
        self.extra_names: tuple[str, ...] = ()
        self.warnings: list[str] = []
        self.figure_worker: Any = None  # run_writer.open_stream: renders the figures
        self._pending: list[tuple[Any, ...]] = []
        self._pending_rows = 0

    def __call__(self, chunk: Any) -> None:
        t = np.asarray(chunk.t, dtype=float)
        if not t.size:
            return
        u, v, br = chunk.u, chunk.v, chunk.bearing_rows
        extra = dict(getattr(chunk, "extra", None) or {})
        if self.rows == 0:
            self.extra_names = tuple(extra)
        elif tuple(extra) != self.extra_names:
            raise ValueError(
                f"history chunk at t = {t[0]:g} s has the extra columns {list(extra)}, the "
                f"rows before it {list(self.extra_names)}: a sink needs every column from "
                "the t = 0 row on"
            )
        # kept until BATCH_ROWS rows are pending (the chunks are the caller's copies): the
        # per-call work of the Parquet rows, windows and figure bins is then paid per batch,
        # and their results do not depend on how the rows are split (module docstring)
        self._pending.append((t, u, v, br, extra))
        self._pending_rows += t.size
        spin = extra[ROTOR_SPEED][-1] if ROTOR_SPEED in extra else self.whirl.spin
        self.final = Final(float(t[-1]), v[-1, self.columns.ring_speed_idx].copy(), float(spin))
        self.rows += t.size
        if self._pending_rows >= BATCH_ROWS:
            self._drain()
        if self.rows >= self.n_rows_expected // 2 and self.parquet is not None:
            from .runfolder import _fault

            _fault("streaming")  # tests: a run killed half-way through its history

    def _drain(self) -> None:
        """Take the pending rows into the Parquet rows, the windows and the figures."""
        if not self._pending:
            return
        parts, self._pending, self._pending_rows = self._pending, [], 0
        if len(parts) == 1:
            t, u, v, br, extra = parts[0]
        else:
            t, u, v, br = (np.concatenate([p[j] for p in parts]) for j in range(4))
            extra = {k: np.concatenate([p[4][k] for p in parts]) for k in parts[0][4]}
        if self.parquet is not None:
            self.parquet.write(self.columns.arrays(t, u, v, br, extra))
        y, z = self.columns.relative_journal(u)
        speed = extra.get(ROTOR_SPEED)  # None: the constant spin
        self.whirl.add(t, y, z, br[:, :, HB_FN], br[:, :, HB_WINDOW_PEAK], speed)
        if self._figures is not None:
            self._figures.add(t, u, v, br, speed)

    def close(self) -> None:
        self._drain()
        if self.parquet is not None:
            self.parquet.close()

    def abort(self) -> None:
        self._pending, self._pending_rows = [], 0
        if self.parquet is not None:
            self.parquet.abort()

    def windows(self) -> list[list[dict[str, Any]]]:
        self._drain()
        return self.whirl.result()

    def figure_history(self, result: Any) -> FigureHistory:
        if self._figures is None:
            raise ValueError("this history stream was opened without figures")
        self._drain()
        return self._figures.result(result.peaks, result.first_contact_step)

    @classmethod
    def of_result(
        cls, result: Any, *, figures: bool = False, window_s: float = WHIRL_WINDOW_S
    ) -> HistoryStream:
        """The stream of an in-memory result's whole history (``result_chunk``)."""
        chunk = result_chunk(result)
        s = cls(result.system, n_rows=chunk.t.size, figures=figures, window_s=window_s)
        s(chunk)
        return s


def result_chunk(result: Any) -> _Chunk:
    """The whole stored history of a result as one chunk; refuses a result that kept only
    its first and last rows (``simulate(keep_history=False)``: the rest went to its sink)."""
    expected = history_rows(result.n_steps, result.system.params.solver.decimation)
    if result.t.size < expected:
        raise ValueError(
            f"this result holds {result.t.size} of its {expected} stored rows (it was run "
            "with keep_history=False): read its summary from the HistoryStream it streamed "
            "into"
        )
    rows = np.empty((*result.Fn.shape, N_HISTORY_BEARING))
    rows[:, :, HB_FN] = result.Fn
    rows[:, :, HB_FT] = result.Ft
    rows[:, :, HB_DELTA] = result.delta
    rows[:, :, HB_WINDOW_PEAK] = result.Fn_window_peak
    extra = {
        k: np.asarray(c)
        for k, c in (getattr(result, "extra", None) or {}).items()
        if np.shape(c) == result.t.shape
    }
    return _Chunk(result.t, result.u, result.v, rows, extra)


@dataclass(frozen=True)
class _Chunk:
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    bearing_rows: np.ndarray
    extra: dict[str, np.ndarray]
