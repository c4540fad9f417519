"""Figures of one drop (a DropResult), as written into every run folder's ``figures/``.

- ``contact_force.png``: per bearing, the first impact (zoom) beside the whole drop, against
  the bearing's static load rating C0, with its verdict;
- ``orbit.png``: per bearing, the journal relative to the inner ring (the clearance circle
  bounds it) beside its absolute position in B, coloured by time, the stages of the drop
  (free fall, first impact, then the whirl regimes of ``results.whirl_windows``) numbered on
  the orbit and laid out on a time strip below;
- ``displacement.png``: per bearing, journal relative to the inner ring against ±c;
- ``ring_speed.png``: inner-ring spin-up against the rolling speed.

Times are after the AMB failure (ms in zooms, s otherwise); flown runs get a top axis in
flight time. Every figure names its case (maneuver, speed, mu, load) in its title.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.patches import Patch

from .. import history as _history
from ..history import FigureHistory, HistoryStream
from ..summary_view import Margin, annotate, margin
from ._base import (
    REGIME_COLOURS,
    WIDTH_IN,
    add_time_axis,
    caption,
    case_line,
    drop_view,
    new_figure,
    save,
    time_base,
)

#: First-impact zoom: from this long before the first contact ...
ZOOM_BEFORE_S = _history.ZOOM_BEFORE_S
#: ... to this long after it (the fall's impact and the first rebounds).
ZOOM_AFTER_S = _history.ZOOM_AFTER_S
#: Orbit points drawn at most (a whirl period at 18 000 r/min spans ~30 stored rows).
ORBIT_POINTS = _history.ORBIT_POINTS
#: Colour steps of the time colouring along an orbit.
COLOUR_STEPS = 96
#: Draw the C0 line when it lies below this multiple of the largest force shown.
C0_ON_SCALE = 1.6
TIME_CMAP = "viridis"
#: Stages numbered on the orbits (the rest are on the strip only).
MARKED_STAGES = 9


# ----------------------------------------------------------------------------- data
def journal_yz(result, b: int, relative: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Journal centre of bearing b in B (m): relative to the inner-ring centre (bounded by
    the clearance plus the contact penetration) or absolute (the rings move too)."""
    s = result.system
    j = s.contact_dofs[b]
    y, z = result.u[:, j[0]], result.u[:, j[1]]
    if relative:
        i = s.inner_dofs(b)
        return y - result.u[:, i[0]], z - result.u[:, i[1]]
    return y, z


def figure_history(data) -> FigureHistory:
    """What the figures draw: ``data`` itself (a ``history.FigureHistory``, bounded, from a
    streamed run) or that of a DropResult that kept its whole history."""
    if isinstance(data, FigureHistory):
        return data
    return HistoryStream.of_result(data, figures=True).figure_history(data)


def _summary(data, summ: dict[str, Any] | None) -> dict[str, Any]:
    if summ is not None:
        return summ if "verdict" in summ else annotate(summ)
    if isinstance(data, FigureHistory):
        raise ValueError("the figures of a streamed history need its summary (summ)")
    from ..results import summary

    return annotate(summary(data), data.profile)


def first_contact_s(data, b: int) -> float | None:
    return figure_history(data).first_contact_s[b]


def first_impact_end_s(data, b: int) -> float | None:
    """End of the first contact episode (first stored row without contact after it), s."""
    return figure_history(data).first_impact_end_s[b]


def stages(data, b: int, summ: dict[str, Any]) -> list[tuple[str, float, float]]:
    """(label, t0, t1) of the drop's stages at bearing b: free fall, first impact, then the
    runs of equal whirl regime over the windows of the summary (s after the failure)."""
    h = figure_history(data)
    T = float(h.t_end_s)
    fc = h.first_contact_s[b]
    if fc is None:
        return [("free fall", 0.0, T)]
    fe = h.first_impact_end_s[b]
    assert fe is not None
    out = [("free fall", 0.0, fc), ("first impact", fc, fe)]
    for w in summ["bearings"][b].get("whirl", []):
        t0, t1 = max(float(w["t_start_s"]), fe), float(w["t_end_s"])
        if t1 <= t0:
            continue
        if out[-1][0] == w["regime"] and len(out) > 2:
            out[-1] = (w["regime"], out[-1][1], t1)
        else:
            out.append((w["regime"], t0, t1))
    if out[-1][2] < T and len(out) > 2:
        out[-1] = (out[-1][0], out[-1][1], T)
    return out


def _ms(t: float) -> str:
    return f"{t * 1e3:.1f} ms" if t < 1.0 else f"{t:.3f} s"


# ----------------------------------------------------------------------------- orbit
def _clearance(ax, c_mm: float) -> None:
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(c_mm * np.cos(th), c_mm * np.sin(th), "k--", lw=1.0, zorder=4)


def _orbit_extent_mm(h: FigureHistory, b: int, relative: bool) -> float:
    return 1e3 * max(float(h.clearance_m[b]), float(h.orbit_extent_m[b, 0 if relative else 1]))


def _orbit(
    ax,
    h: FigureHistory,
    b: int,
    relative: bool,
    marks: list[tuple[str, float, float]] | None,
    lim: float | None = None,
):
    """Draw one orbit coloured by time; returns the LineCollection (for a colour bar)."""
    k = 0 if relative else 2
    t = h.orbit_t  # every orbit_stride-th stored row: what the figure can show
    yy, zz = h.orbit[:, b, k] * 1e3, h.orbit[:, b, k + 1] * 1e3
    pts = np.column_stack([yy, zz])
    # one polyline per colour step, not per segment: the same picture, far fewer paths
    edges = np.linspace(0, pts.shape[0] - 1, min(COLOUR_STEPS, pts.shape[0] - 1) + 1).astype(int)
    pieces = [pts[i0 : i1 + 1] for i0, i1 in zip(edges[:-1], edges[1:], strict=True)]
    lc = LineCollection(pieces, cmap=TIME_CMAP, norm=Normalize(0.0, max(h.t_end_s, 1e-12)))
    lc.set_array(0.5 * (t[edges[:-1]] + t[edges[1:]]))
    lc.set_linewidth(0.6)
    ax.add_collection(lc, autolim=False)
    c = float(h.clearance_m[b]) * 1e3
    _clearance(ax, c)
    ax.plot(yy[0], zz[0], "o", mfc="white", mec="k", ms=5, zorder=5)
    if marks:
        for n, (_, t0, _) in enumerate(marks, start=1):
            i = min(int(np.searchsorted(t, t0)), yy.size - 1)
            ax.annotate(
                str(n),
                (yy[i], zz[i]),
                fontsize=7,
                ha="center",
                va="center",
                zorder=6,
                bbox={"boxstyle": "circle,pad=0.15", "fc": "white", "ec": "k", "lw": 0.6},
            )
    lim = lim or 1.12 * _orbit_extent_mm(h, b, relative)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("y_B (mm)")
    ax.set_ylabel("z_B (mm)")
    return lc


def orbit(data, b: int, ax=None, *, relative: bool = True, summ: dict | None = None):
    """Journal orbit of bearing b inside its clearance circle (mm, frame B), coloured by time
    after the failure; the release is the open circle. ``relative``: journal minus inner-ring
    centre (what the clearance bounds); else the absolute journal centre in B."""
    if ax is None:
        ax = new_figure(5, 5).add_subplot()
    h = figure_history(data)
    marks = stages(h, b, _summary(data, summ)) if summ is not None else None
    _orbit(ax, h, b, relative, marks)
    what = "relative to inner ring" if relative else "absolute, in B"
    ax.set_title(f"{h.names[b]} journal orbit, {what}", fontsize=9, y=1.0)
    return ax


def orbit_figure(data, summ: dict[str, Any]):
    h = figure_history(data)
    nb = len(h.names)
    ht = 7.2 + 0.3 * nb
    fig = new_figure(WIDTH_IN, ht)
    gs = fig.add_gridspec(
        2,
        2 * nb,
        height_ratios=(4.2, 0.3 * nb + 0.3),
        left=0.045,
        right=0.985,
        top=1 - 0.95 / ht,
        bottom=1.75 / ht,
        hspace=0.42,
        wspace=0.28,
    )
    lc: LineCollection | None = None
    notes = []
    all_stages = []
    lim = 1.12 * max(_orbit_extent_mm(h, b, rel) for b in range(nb) for rel in (True, False))
    for b, name in enumerate(h.names):
        st = stages(h, b, summ)
        all_stages.append(st)
        for k, relative in enumerate((True, False)):
            ax = fig.add_subplot(gs[0, 2 * b + k])
            lc = _orbit(ax, h, b, relative, st[:MARKED_STAGES], lim)
            what = "relative to inner ring" if relative else "absolute, in frame B"
            ax.set_title(f"{name}: journal {what}", fontsize=9, y=1.0)
            if b or k:  # one scale for all four: y labels on the first only
                ax.tick_params(labelleft=False)
                ax.set_ylabel("")
        ring = float(h.max_ring_offset_m[b])
        out = float(h.max_abs_radius_m[b]) - float(h.clearance_m[b])
        pen = summ["bearings"][b]["max_penetration_m"]
        notes.append(
            f"{name} up to {out * 1e6:.0f} µm beyond c, the ring moving up to "
            f"{ring * 1e6:.0f} µm, penetration at most {pen * 1e6:.1f} µm"
        )
    # stage strip: one bar per bearing, the stages numbered as on the orbits
    ax = fig.add_subplot(gs[1, :])
    T = float(h.t_end_s)
    seen: dict[str, str] = {}
    for b, st in enumerate(all_stages):
        for k, (lab, t0, t1) in enumerate(st, start=1):
            ax.broken_barh(
                [(t0, max(t1 - t0, T * 1e-3))], (b - 0.38, 0.76), color=REGIME_COLOURS[lab]
            )
            seen.setdefault(lab, REGIME_COLOURS[lab])
            if k <= MARKED_STAGES and t1 - t0 > 0.03 * T:
                ax.text(t0, b, f" {k}", fontsize=7, va="center", ha="left", clip_on=True)
    ax.set_yticks(range(nb), list(h.names), fontsize=8)
    ax.set_ylim(nb - 0.5, -0.5)
    ax.set_xlim(0.0, T)
    ax.set_xlabel("t after the AMB failure (s)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(
        handles=[Patch(color=c, label=lab) for lab, c in seen.items()],
        loc="upper right",
        bbox_to_anchor=(1.0, -0.32 - 0.1 * (2 - min(nb, 2))),
        ncol=len(seen),
        fontsize=7.5,
        frameon=False,
    )
    tb = time_base(summ)
    add_time_axis(ax, tb)
    cax = fig.add_axes((0.045, 1 - 0.55 / ht, 0.22, 0.1 / ht))
    assert lc is not None  # every drop has at least one bearing, so an orbit
    cb = fig.colorbar(lc, cax=cax, orientation="horizontal")
    cb.set_label("orbit colour: t after the failure (s)", fontsize=7.5, labelpad=1)
    cb.ax.tick_params(labelsize=7)
    cb.ax.xaxis.set_label_position("top")
    fig.suptitle(f"Journal orbits: {case_line(summ)}", fontsize=10, x=0.6, y=0.985)
    win = summ.get("whirl_thresholds", {}).get("window_s", 0.05) * 1e3
    caption(
        fig,
        "Numbers: where each stage begins (strip: free fall, first impact, then the whirl "
        f"regime of each {win:.0f} ms window). Relative: journal minus inner-ring centre, "
        "inside the clearance circle (dashed) but for the contact penetration. Absolute: the "
        "journal centre in the casing frame B; it can lie outside the circle because the inner "
        "ring itself moves on the bearing's internal and housing springs (ring and housing "
        "compliance): " + "; ".join(notes) + ".",
    )
    return fig


# ----------------------------------------------------------------------------- force
def _c0_mark(ax, m: Margin, ymax: float) -> float:
    """C0 line when on scale, else a note; returns the y-limit to use."""
    if m.C0_N <= C0_ON_SCALE * ymax:
        ax.axhline(m.C0_N, color="tab:red", ls="--", lw=1.1, zorder=4)
        ax.text(
            0.995,
            m.C0_N,
            f"C0 = {m.C0_N:.0f} N ",
            color="tab:red",
            fontsize=7.5,
            ha="right",
            va="bottom",
            transform=ax.get_yaxis_transform(),
        )
        return 1.1 * max(m.C0_N, ymax)
    ax.text(
        0.995,
        0.97,
        f"C0 = {m.C0_N:.0f} N off scale ↑ ({m.C0_N / max(ymax, 1e-9):.1f} × top of axis)",
        color="tab:red",
        fontsize=7.5,
        ha="right",
        va="top",
        transform=ax.transAxes,
    )
    return 1.12 * max(ymax, 1.0)


def contact_force_figure(data, summ: dict[str, Any]):
    h = figure_history(data)
    nb = len(h.names)
    tb = time_base(summ)
    extra = 0.45 if tb is not None else 0.0  # room for the flight-time axis on top
    ht = (2.9 + extra) * nb + 1.6
    fig = new_figure(WIDTH_IN, ht)
    gs = fig.add_gridspec(
        nb,
        2,
        width_ratios=(1, 2.3),
        left=0.055,
        right=0.955,
        top=1 - (0.75 + extra) / ht,
        bottom=0.9 / ht,
        hspace=0.62 + 0.25 * bool(tb),
        wspace=0.2,
    )
    pad = 30 if tb is not None else 6
    T = float(h.t_end_s)
    dt_store = h.stored_interval_s
    bin_s = h.bin_s if h.bin_t.size > 1 else dt_store
    for b, name in enumerate(h.names):
        m = margin(summ["bearings"][b])
        col = f"C{b}"
        fc = h.first_contact_s[b]
        # zoom on the first impact: every stored row (history.FigureHistory.zoom)
        ax = fig.add_subplot(gs[b, 0])
        if fc is not None:
            t0, t1 = max(0.0, fc - ZOOM_BEFORE_S), min(T, fc + ZOOM_AFTER_S)
        else:
            t0, t1 = 0.0, min(T, ZOOM_AFTER_S)
        tz_rows, fn, wp = h.zoom[b]
        ax.fill_between(tz_rows * 1e3, 0, wp, step="pre", color=col, alpha=0.35, lw=0)
        ax.plot(tz_rows * 1e3, fn, color=col, lw=0.9)
        zmax = float(wp.max()) if wp.size else 0.0
        if zmax > 0:
            iz = int(np.argmax(wp))
            tz = tz_rows[iz]
            # the exact peak time when the run's peak is this one (stored rows end intervals)
            exact = t0 <= h.peaks[b, 1] <= t1 and zmax >= h.peaks[b, 0] * (1 - 1e-12)
            at = f"at {h.peaks[b, 1] * 1e3:.2f} ms" if exact else f"by {tz * 1e3:.2f} ms"
            ax.annotate(
                f"{zmax:.0f} N {at}",
                (tz * 1e3, zmax),
                xytext=(6, -2),
                textcoords="offset points",
                fontsize=7.5,
                va="top",
            )
        ax.set_ylim(0, _c0_mark(ax, m, zmax))
        ax.set_xlim(t0 * 1e3, t1 * 1e3)
        ax.set_xlabel("t after the AMB failure (ms)", fontsize=8)
        ax.set_ylabel("normal force Fn (N)", fontsize=8)
        ax.set_title(f"{name}: first impact", fontsize=9, y=1.0, pad=pad)
        add_time_axis(ax, tb, scale=1e3)
        # the whole drop
        ax2 = fig.add_subplot(gs[b, 1])
        tt, _, hi = h.envelope("Fn_window_peak", b)
        ax2.fill_between(tt, 0, hi, step="post", color=col, lw=0.4, alpha=0.85)
        if fc is not None:
            ax2.axvspan(t0, t1, color="0.85", zorder=0)
        pk, tpk = float(h.peaks[b, 0]), float(h.peaks[b, 1])
        ax2.plot(tpk, pk, "*", color="k", ms=9, zorder=5)
        ax2.annotate(
            f"peak {pk:.0f} N at {tpk * 1e3:.2f} ms",
            (tpk, pk),
            xytext=(8, 0),
            textcoords="offset points",
            fontsize=7.5,
            va="center",
        )
        top = _c0_mark(ax2, m, pk)
        ax2.set_ylim(0, top)
        ax2.set_xlim(0, T)
        ax2.set_xlabel("t after the AMB failure (s)", fontsize=8)
        add_time_axis(ax2, tb)
        ax2.set_title(
            m.text,
            fontsize=8.5,
            loc="left",
            y=1.0,
            pad=pad,
            color="tab:red" if m.ok is False else "darkgreen",
        )
    fig.suptitle(f"Normal contact force: {case_line(summ)}", fontsize=10, y=1 - 0.12 / ht)
    caption(
        fig,
        f"Left: the first impact after the free fall: Fn at each stored instant (line, every "
        f"{dt_store * 1e3:.2g} ms) and its maximum over each stored interval (shaded). Right: "
        f"the whole drop as the maximum of Fn over {bin_s * 1e3:.2g} ms bins (no impact lost; "
        "grey: the zoom window); star: the peak from every solver step. Red: the bearing's "
        "static load rating C0.",
    )
    return fig


# ----------------------------------------------------------------------------- histories
def displacement_figure(data, summ: dict[str, Any]):
    h = figure_history(data)
    nb = len(h.names)
    tb = time_base(summ)
    extra = 0.45 if tb is not None else 0.0
    ht = (2.5 + extra) * nb + 1.3
    fig = new_figure(WIDTH_IN, ht)
    gs = fig.add_gridspec(
        nb,
        1,
        left=0.06,
        right=0.86,
        top=1 - (0.7 + extra) / ht,
        bottom=1.0 / ht,
        hspace=0.55 + 0.25 * bool(tb),
    )
    for b in range(nb):
        ax = fig.add_subplot(gs[b, 0])
        pen = summ["bearings"][b]["max_penetration_m"]
        _displacement_panel(ax, h, b, pen, pad=30 if tb is not None else 6)
        add_time_axis(ax, tb)
    fig.suptitle(f"Journal displacement relative to the inner ring: {case_line(summ)}", fontsize=10)
    caption(
        fig,
        "y_B and z_B of the journal centre minus the inner-ring centre (mm) and its radial "
        "distance; dashed: the radial clearance ±c, reached in contact (exceeded only by the "
        "contact penetration). The absolute journal position, which includes the ring's own "
        "motion, is in orbit.png.",
    )
    return fig


def _displacement_panel(
    ax, h: FigureHistory, b: int, max_pen_m: float | None = None, pad: float = 6
) -> None:
    c = float(h.clearance_m[b]) * 1e3
    for trace, lab, col, lw in (
        ("e_rel", "radial |e|", "0.55", 0.6),
        ("y_rel", "y_B", "tab:blue", 0.7),
        ("z_rel", "z_B", "tab:orange", 0.7),
    ):
        tt, yy = h.trace(trace, b)  # min and max per bin: every excursion shown
        ax.plot(tt, yy * 1e3, lw=lw, color=col, label=lab)
    for s in (1, -1):
        ax.axhline(s * c, color="k", ls="--", lw=1.0, zorder=5)
    ax.set_ylim(-1.3 * c, 1.3 * c)
    ax.set_xlim(0, float(h.t_end_s))
    ax.set_ylabel("journal − inner ring (mm)", fontsize=8)
    ax.set_xlabel("t after the AMB failure (s)", fontsize=8)
    pen = "" if max_pen_m is None else f", max penetration {max_pen_m * 1e6:.1f} µm"
    ax.set_title(
        f"{h.names[b]} (radial clearance c = {c:.3f} mm{pen})",
        fontsize=9,
        loc="left",
        y=1.0,
        pad=pad,
    )
    handles, labels = ax.get_legend_handles_labels()
    handles.append(ax.get_lines()[-1])
    labels.append(f"±c = ±{c:.3f} mm")
    ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def ring_speed_figure(data, summ: dict[str, Any]):
    h = figure_history(data)
    tb = time_base(summ)
    fig = new_figure(WIDTH_IN, 4.4)
    ax = fig.add_axes((0.06, 0.17, 0.74, 0.62 if tb is not None else 0.7))
    _ring_panel(ax, h)
    add_time_axis(ax, tb)
    fig.suptitle(f"Inner-ring spin-up: {case_line(summ)}", fontsize=10)
    caption(
        fig,
        "Inner-ring speed relative to the casing; dotted: the rolling speed Omega R_j / "
        "R_ring at which the contact stops slipping.",
    )
    return fig


def _ring_panel(ax, h: FigureHistory) -> None:
    for b, name in enumerate(h.names):
        tt, vv = h.trace("ring_speed", b)
        (line,) = ax.plot(tt, vv, lw=0.9, label=f"{name}")
        style = {"color": line.get_color(), "ls": ":", "lw": 1.0, "label": f"{name} rolling"}
        if "rolling_speed" in h.lo:  # a coast-down: Omega(t) R_j / R_ring
            ax.plot(*h.trace("rolling_speed", b), **style)
        else:
            ax.axhline(float(h.rolling_speed_rad_s[b]), **style)
    ax.set_xlim(0, float(h.t_end_s))
    ax.set_xlabel("t after the AMB failure (s)")
    ax.set_ylabel("inner-ring speed (rad/s)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))


# ----------------------------------------------------------------------------- one-axis views
def displacement_history(data, ax=None):
    """Journal displacement relative to the inner ring (mm) of every bearing on one axis,
    against the clearance lines ±c (``displacement_figure`` gives one panel per bearing)."""
    if ax is None:
        ax = new_figure(9, 3.5).add_subplot()
    h = figure_history(data)
    for b, name in enumerate(h.names):
        for trace, axis in (("y_rel", "y_B"), ("z_rel", "z_B")):
            tt, yy = h.trace(trace, b)
            ax.plot(tt, yy * 1e3, lw=0.6, ls="-", label=f"{name} {axis}")
    c = float(h.clearance_m[0]) * 1e3
    for s in (1, -1):
        ax.axhline(s * c, color="k", ls="--", lw=1.0, zorder=5)
    ax.plot([], [], "k--", lw=1.0, label=f"±c = ±{c:.3f} mm")
    ax.set_ylim(-1.3 * c, 1.3 * c)
    ax.set_xlim(0, float(h.t_end_s))
    ax.set_xlabel("t after the AMB failure (s)")
    ax.set_ylabel("journal − inner ring (mm)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def contact_force_history(data, ax=None):
    """Fn of every bearing (N) over the drop on one axis, as the maximum over bins a figure
    can resolve (no impact lost), drawn as outlines so no bearing hides another."""
    if ax is None:
        ax = new_figure(9, 3.5).add_subplot()
    h = figure_history(data)
    for b, name in enumerate(h.names):
        tt, _, hi = h.envelope("Fn_window_peak", b)
        ax.step(
            tt,
            hi,
            where="post",
            lw=0.7,
            color=f"C{b}",
            alpha=0.9,
            label=f"{name} (peak {h.peaks[b, 0]:.0f} N)",
        )
    ax.set_xlim(0, float(h.t_end_s))
    ax.set_xlabel("t after the AMB failure (s)")
    ax.set_ylabel("normal force Fn (N)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def ring_speed_history(data, ax=None):
    """Inner-ring speed of every bearing (rad/s) against its rolling speed."""
    if ax is None:
        ax = new_figure(9, 3.5).add_subplot()
    _ring_panel(ax, figure_history(data))
    return ax


# ----------------------------------------------------------------------------- run folder
#: The run folder's drop figures and what draws each.
RUN_FIGURES = {
    "contact_force.png": contact_force_figure,
    "orbit.png": orbit_figure,
    "displacement.png": displacement_figure,
    "ring_speed.png": ring_speed_figure,
}


def draw_drop_figures(
    data, folder: Path, summ: dict[str, Any], names: tuple[str, ...] | None = None
) -> list[Path]:
    """Write the run figures ``names`` (default all of ``RUN_FIGURES``) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    h, summ = drop_view(figure_history(data), summ)
    return [save(RUN_FIGURES[n](h, summ), folder / n) for n in (names or tuple(RUN_FIGURES))]


def save_drop_figures(data, folder: Path, summ: dict[str, Any] | None = None) -> list[Path]:
    """Write orbit.png, displacement.png, contact_force.png and ring_speed.png into ``folder``;
    ``data``: a DropResult that kept its history or a streamed run's ``FigureHistory``;
    ``summ`` (the run's summary, annotated or not) names the case and the time bases."""
    return draw_drop_figures(data, folder, _summary(data, summ))
