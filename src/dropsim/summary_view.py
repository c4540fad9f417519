"""What a run means to an engineer: margins, verdicts, the case, both time bases.

Pure functions of a ``summary.json`` dict (``results.summary``), shared by the terminal
table (``print_summary``), the figures (``plots``) and the run report (``report_html``), so
the three show the same numbers. ``annotate`` adds what they show to the summary itself:
per bearing the Hertz limit and margin, the flight-time versions of the event times and a
verdict line; at the top the case and the overall verdict.

Margins: C0 / peak Fn against the bearing's basic static load rating C0 (ISO 76, parameter
file) and limit / p0 for the Hertz line-contact pressure of the journal on the ring bore at
the peak force (``bearings.ISO76_ROLLER_STRESS_PA``, 4 000 MPa). A margin below 1 exceeds the
rating by (1 / margin - 1).

Times in the summary are after the AMB failure (t = 0 at release). Flown runs also carry
flight time (t + ``flight.fail_at_s``), replays with ``--fail-at`` the record's time. An
AMB-levitated run (``--amb``) runs on its own clock, t = 0 at the levitated start: the views
then show times after the AMB failure (t - ``amb.failure_s``, or after the touchdown when the
AMB held until saturation) beside flight (record) time, and ``event_lines`` tells the event:
failure, touchdown and its cause, the AMB's peak force against its capacity, the coast-down,
the bearings' temperatures and the energy balance.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The time base of every time in the summary.
TIME_NOTE = "t: time after the AMB failure (release at t = 0)"


def hertz_limit_Pa(bearing: dict[str, Any]) -> float:
    """The Hertz pressure limit of a bearing (Pa): its own key if the summary has one, else
    the ISO 76 roller-bearing value the envelope uses."""
    lim = bearing.get("hertz_limit_Pa")
    if lim is not None:
        return float(lim)
    from .bearings import ISO76_ROLLER_STRESS_PA

    return float(ISO76_ROLLER_STRESS_PA)


@dataclass(frozen=True)
class Margin:
    """One bearing's peak load against its ratings (N, Pa, -). ``ok`` is None without
    contact, True when both margins are >= 1."""

    name: str
    peak_N: float
    C0_N: float
    margin_C0: float | None
    p0_Pa: float | None
    p0_limit_Pa: float
    margin_hertz: float | None
    ok: bool | None

    @property
    def text(self) -> str:
        """The verdict line, e.g. "TDB1: within rating, margin 1.80 ..." or
        "TDB1: EXCEEDS rating by 12 % ..."."""
        if self.ok is None:
            return f"{self.name}: no contact, no load on the touchdown bearing"
        mc, mh = self.margin_C0 or math.inf, self.margin_hertz or math.inf
        p0 = (self.p0_Pa or 0.0) / 1e6
        lim = self.p0_limit_Pa / 1e6
        load = f"peak Fn {self.peak_N:.0f} N, C0 {self.C0_N:.0f} N"
        hz = f"Hertz p0 {p0:.0f} MPa, limit {lim:.0f} MPa"
        if mc >= 1.0 and mh >= 1.0:
            return (
                f"{self.name}: within rating, margin {mc:.2f} ({load}); "
                f"Hertz margin {mh:.2f} ({hz})"
            )
        parts = []
        if mc < 1.0:
            parts.append(f"EXCEEDS rating C0 by {exceed_pct(mc):.0f} % ({load})")
        else:
            parts.append(f"within C0, margin {mc:.2f} ({load})")
        if mh < 1.0:
            parts.append(f"Hertz p0 EXCEEDS its limit by {exceed_pct(mh):.0f} % ({hz})")
        else:
            parts.append(f"Hertz margin {mh:.2f} ({hz})")
        return f"{self.name}: " + "; ".join(parts)


def exceed_pct(margin: float) -> float:
    """How far a load beyond its rating goes, % (margin = rating / load < 1)."""
    return (1.0 / margin - 1.0) * 100.0


def margin(bearing: dict[str, Any]) -> Margin:
    """The margins of one bearing entry of a summary."""
    peak = float(bearing["peak_normal_force_N"])
    c0 = float(bearing["static_load_rating_N"])
    lim = hertz_limit_Pa(bearing)
    p0 = bearing.get("hertz_p0_at_peak_Pa")
    if peak <= 0.0:
        return Margin(bearing["name"], peak, c0, None, p0, lim, None, None)
    mc = c0 / peak
    mh = bearing.get("margin_hertz_limit_over_p0") or (lim / p0 if p0 else None)
    ok = mc >= 1.0 and (mh is None or mh >= 1.0)
    return Margin(bearing["name"], peak, c0, mc, p0, lim, mh, ok)


def margins(summ: dict[str, Any]) -> list[Margin]:
    return [margin(b) for b in summ["bearings"]]


def _smallest_margin(m: Margin) -> float:
    """The smaller of a bearing's margins (a missing one does not count)."""
    return min(x for x in (m.margin_C0, m.margin_hertz, math.inf) if x is not None)


def overall_verdict(summ: dict[str, Any]) -> str:
    """One line for the whole run: every bearing within rating, or which exceed it."""
    ms = margins(summ)
    bad = [m for m in ms if m.ok is False]
    if bad:
        return "EXCEEDS rating at " + ", ".join(m.name for m in bad)
    if all(m.ok is None for m in ms):
        return "no contact at any touchdown bearing"
    worst = min((m for m in ms if m.ok), key=_smallest_margin)
    return (
        f"within rating at every touchdown bearing (smallest C0 margin {worst.margin_C0:.2f} "
        f"at {worst.name})"
    )


# ----------------------------------------------------------------------------- time bases
@dataclass(frozen=True)
class TimeBase:
    """A second time axis: ``label`` (e.g. "flight time"), t_other = t + ``offset_s``."""

    label: str
    key: str  # summary key suffix, e.g. "flight_time_s"
    offset_s: float


def other_time_base(summ: dict[str, Any]) -> TimeBase | None:
    """Flight time for flown runs; the record's time for replays given ``--fail-at``."""
    lev = summ.get("levitation")  # an AMB-levitated run: t = 0 at the levitated start
    if isinstance(lev, dict) and lev.get("levitated_from_record_s") is not None:
        key = (
            ("flight time", "flight_time_s")
            if "flight" in summ
            else ("record time", "record_time_s")
        )
        return TimeBase(*key, float(lev["levitated_from_record_s"]))
    fl = summ.get("flight")
    if isinstance(fl, dict) and fl.get("fail_at_s") is not None:
        return TimeBase("flight time", "flight_time_s", float(fl["fail_at_s"]))
    rp = summ.get("replay")
    if isinstance(rp, dict) and rp.get("fail_at_s") is not None:
        return TimeBase("record time", "record_time_s", float(rp["fail_at_s"]))
    return None


def levitated(summ: dict[str, Any]) -> bool:
    """An AMB-levitated run (``--amb``): its clock starts at the levitated start."""
    return isinstance(summ.get("amb"), dict)


def coasting(summ: dict[str, Any]) -> bool:
    """A coast-down run (``--coast-down``): the rotor speed falls, so the final ring speed
    and the rolling speed are read at the end of the history, at the rotor speed there."""
    sp = summ.get("rotor_speed")
    return isinstance(sp, dict) and bool(sp.get("coast_down"))


def event_reference(summ: dict[str, Any]) -> tuple[float, str] | None:
    """For an AMB-levitated run: the run-clock time (s) the drop is measured from and its
    name: the timed failure, else the touchdown (saturation or a fault); None for a plain
    drop (its t = 0 is the failure) and for a run the AMB held throughout."""
    amb = summ.get("amb")
    if not isinstance(amb, dict):  # not levitated (``levitated``)
        return None
    if amb.get("failure_s") is not None:
        # a timed failure, else the start of the saturation that lost the rotor
        timed = amb.get("timed_failure_s") is not None
        return float(amb["failure_s"]), (
            "after the AMB failure" if timed else "after the loss of levitation"
        )
    if amb.get("touchdown_s") is not None:
        return float(amb["touchdown_s"]), "after the touchdown"
    return None


def time_note(summ: dict[str, Any]) -> str:
    """The time base of the times shown for this run."""
    if not levitated(summ):
        return TIME_NOTE
    tb = other_time_base(summ)
    start = f" ({tb.label} {tb.offset_s:.3f} s)" if tb is not None else ""
    ref = event_reference(summ)
    tail = f"; the drop starts at t = {ref[0]:.5f} s" if ref is not None else ""
    return f"t: run clock, 0 at the levitated start{start}{tail}"


def _fmt_s(t: float) -> str:
    return f"{t * 1e3:.2f} ms" if abs(t) < 1.0 else f"{t:.3f} s"


def event_lines(summ: dict[str, Any]) -> list[str]:
    """The whole event in a few lines (AMB, rotor speed, temperatures, energy), every number
    with its unit; empty for a plain drop."""
    out: list[str] = []
    amb = summ.get("amb")
    tb = other_time_base(summ)

    def when(t: float) -> str:
        return f"t = {t:.4f} s" + (f" ({tb.label} {t + tb.offset_s:.4f} s)" if tb else "")

    if isinstance(amb, dict):
        parts = ["AMB: levitated from t = 0"]
        if amb.get("levitated_at_start") is False:
            parts[0] = "AMB: load beyond its capacity at t = 0 (controllers at their limits)"
        timed = amb.get("timed_failure_s") is not None
        if amb.get("failure_s") is not None and timed:
            parts.append(f"{amb.get('failure_mode')} failure at {when(amb['failure_s'])}")
        elif amb.get("failure_s") is not None:
            parts.append(f"levitation lost ({amb.get('cause')}) from {when(amb['failure_s'])}")
        td = amb.get("touchdown_s")
        if td is None:
            parts.append("the AMB held the rotor through the run (no touchdown)")
        else:
            after = (
                f", {_fmt_s(td - float(amb['failure_s']))} "
                + ("after the failure" if timed else "after levitation was lost")
                if amb.get("failure_s") is not None
                else ""
            )
            limits = ", ".join(amb.get("limits_at_touchdown") or [])
            parts.append(
                f"touchdown at {when(td)}{after} (cause: {amb.get('cause')}"
                + (f"; limits reached: {limits})" if limits else ")")
            )
        if amb.get("relevitated_s") is not None:
            parts.append(f"re-levitated at {when(amb['relevitated_s'])}")
        out.append("; ".join(parts))
        for a in amb.get("bearings") or []:
            peak, cap = a.get("peak_force_levitated_N"), a.get("capacity_N")
            if peak is None or not cap:
                continue
            out.append(
                f"  {a['name']}: peak force while levitated {peak:.0f} N of its {cap:.0f} N "
                f"capacity ({peak / cap * 100:.0f} %), peak coil current "
                f"{a.get('peak_current_A', float('nan')):.2f} A of "
                f"{a.get('current_limit_A', float('nan')):.2f} A"
            )
    sp = summ.get("rotor_speed")
    if isinstance(sp, dict) and sp.get("coast_down"):
        rpm = 60.0 / (2.0 * math.pi)
        w0, w1 = float(sp["initial_rad_s"]), float(sp["final_rad_s"])
        t0 = sp.get("free_from_s")
        t1 = sp.get("end_s")
        line = f"rotor speed: {w0 * rpm:.0f} -> {w1 * rpm:.0f} r/min"
        if t0 is not None and t1 is not None and t1 > t0:
            line += (
                f" over {t1 - t0:.3f} s of coast-down (mean deceleration "
                f"{(w0 - w1) / (t1 - t0):.2f} rad/s^2)"
            )
        if sp.get("stopped_at_min_speed"):
            line += f"; stopped below {float(sp['min_speed_rad_s']) * rpm:.0f} r/min"
        out.append(line)
    th = summ.get("thermal")
    if isinstance(th, dict) and th.get("bearings"):
        hot = max(th["bearings"], key=lambda b: b["max_temperature_C"])
        out.append(
            f"bearing temperature: max {hot['max_temperature_C']:.1f} °C at {hot['name']} "
            f"(limit {hot['limit_C']:.0f} °C, margin {hot['margin_C']:.1f} °C; ambient "
            f"{float(th.get('ambient_C', float('nan'))):.0f} °C)"
        )
    en = summ.get("energy")
    if isinstance(en, dict) and en.get("balance_relative_error") is not None:
        heat = ", ".join(
            f"{b['name']} {b['friction_J'] + b.get('drag_J', 0.0):.1f} J"
            for b in en.get("bearings") or []
        )
        out.append(
            f"energy: balance error {float(en['balance_relative_error']) * 100:.4f} % of the "
            f"energy exchanged; friction and drag heat {heat}"
        )
    return out


# ----------------------------------------------------------------------------- the case
def _param(summ: dict[str, Any], *path: str) -> Any:
    d: Any = summ.get("parameters", {})
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def case_facts(summ: dict[str, Any], profile=None) -> dict[str, Any]:
    """Speed, friction, load and maneuver of a run. ``profile`` (a ManeuverProfile, frame B)
    gives the load factor n = f_z / g and the casing rates over the drop."""
    g = _param(summ, "load", "gravity_m_s2") or 9.80665
    dur = (summ.get("solver") or {}).get("duration_s")
    facts: dict[str, Any] = {
        "maneuver": summ.get("profile"),
        "speed_rpm": _param(summ, "rotor", "speed_rpm"),
        "friction_coefficient": _param(summ, "contact", "friction_coefficient"),
        "duration_s": dur,
        "dt_s": (summ.get("solver") or {}).get("dt_s"),
    }
    if profile is not None:
        import numpy as np

        t = np.asarray(profile.t, float)
        m = t <= (dur if dur is not None else t[-1]) + 1e-12
        m[0] = True
        f = np.asarray(profile.f, float)[m]
        w = np.asarray(profile.w, float)[m]
        facts.update(
            {
                "load_factor_at_release": float(f[0, 2] / g),
                "load_factor_range": [float(f[:, 2].min() / g), float(f[:, 2].max() / g)],
                "lateral_g_range": [float(f[:, 1].min() / g), float(f[:, 1].max() / g)],
                "specific_force_at_release_m_s2": [float(v) for v in f[0]],
                "casing_rate_at_release_rad_s": [float(v) for v in w[0]],
                "max_casing_rate_rad_s": float(np.linalg.norm(w, axis=1).max()),
            }
        )
    else:
        facts["load_factor_at_release"] = _param(summ, "load", "load_factor")
    tb = other_time_base(summ)
    ref = event_reference(summ)
    if levitated(summ):
        facts["time_base"] = {"t_s": "run clock, 0 at the levitated start"}
        if tb is not None:
            facts["time_base"][tb.key] = tb.label
            facts["levitated_from_s"] = tb.offset_s
        if ref is not None:
            facts["drop_from_s"] = ref[0]
            facts["drop_duration_s"] = None if dur is None else float(dur) - ref[0]
            if tb is not None:
                facts["fail_at_s"] = ref[0] + tb.offset_s
    elif tb is not None:
        facts["time_base"] = {"t_s": "time after the AMB failure", tb.key: tb.label}
        facts["fail_at_s"] = tb.offset_s
    return facts


def case_text(summ: dict[str, Any]) -> str:
    """One line naming the case: maneuver, speed, mu, load (and the flight's failure time)."""
    c = summ.get("case") or case_facts(summ)
    parts = [str(c.get("maneuver") or "drop")]
    fl = summ.get("flight")
    if isinstance(fl, dict) and fl.get("script"):
        parts[0] = f"flight {Path(str(fl['script'])).name}, AMB failure at " + (
            f"{float(fl['fail_at_s']):.2f} s flight time"
        )
    if c.get("speed_rpm") is not None:
        parts.append(f"{c['speed_rpm']:.0f} r/min")
    if c.get("friction_coefficient") is not None:
        parts.append(f"mu = {c['friction_coefficient']:g}")
    rng = c.get("load_factor_range")
    if "n =" in parts[0]:  # the maneuver's name already gives the load
        pass
    elif rng and abs(rng[1] - rng[0]) > 5e-3:
        parts.append(f"n = {rng[0]:.2f} to {rng[1]:.2f}")
    elif c.get("load_factor_at_release") is not None:
        parts.append(f"n = {c['load_factor_at_release']:.2f}")
    lat = c.get("lateral_g_range")
    if lat and max(abs(lat[0]), abs(lat[1])) > 5e-3:
        same = abs(lat[1] - lat[0]) <= 5e-3
        parts.append(
            f"lateral f_y {lat[0]:.2f} g" if same else f"lateral f_y {lat[0]:.2f} to {lat[1]:.2f} g"
        )
    wmax = c.get("max_casing_rate_rad_s")
    if wmax:
        parts.append(f"|w| up to {wmax:.3g} rad/s")
    if c.get("duration_s") is not None and levitated(summ):
        after, ref = c.get("drop_duration_s"), event_reference(summ)
        dur = float(c["duration_s"])
        parts.append(
            f"{after:.4g} s drop after {dur - after:.4g} s on the AMBs"
            if after is not None and ref is not None
            else f"{dur:.4g} s on the AMBs (the AMB held)"
        )
    elif c.get("duration_s") is not None:
        parts.append(f"{c['duration_s']:g} s drop")
    return ", ".join(p for p in parts if p)


def annotate(summ: dict[str, Any], profile=None) -> dict[str, Any]:
    """A copy of ``summ`` with what the views show: per bearing ``hertz_limit_Pa``,
    ``margin_hertz_limit_over_p0`` (if missing), ``verdict`` (and, with a second time base,
    ``peak_normal_force_<key>`` and ``first_contact_<key>``); at the top ``case``,
    ``case_text`` and ``verdict``."""
    out = copy.deepcopy(summ)
    tb = other_time_base(out)
    for b in out["bearings"]:
        m = margin(b)
        b["hertz_limit_Pa"] = m.p0_limit_Pa
        b.setdefault("margin_hertz_limit_over_p0", m.margin_hertz)
        b["verdict"] = m.text
        ref = event_reference(out)
        if ref is not None:
            b["peak_normal_force_after_drop_s"] = round(b["peak_normal_force_time_s"] - ref[0], 10)
            fc0 = b.get("first_contact_s")
            b["first_contact_after_drop_s"] = None if fc0 is None else round(fc0 - ref[0], 10)
        if tb is not None:
            b[f"peak_normal_force_{tb.key}"] = round(
                b["peak_normal_force_time_s"] + tb.offset_s, 10
            )
            fc = b.get("first_contact_s")
            b[f"first_contact_{tb.key}"] = None if fc is None else round(fc + tb.offset_s, 10)
    out["case"] = case_facts(out, profile)
    out["case_text"] = case_text(out)
    out["verdict"] = overall_verdict(out)
    return out


# ----------------------------------------------------------------------------- the table
@dataclass(frozen=True)
class Row:
    """A table row: per-bearing summary ``key`` shown as value * ``scale`` in ``unit`` with
    ``digits`` decimals (``None`` shown as ``none``). ``key`` may be a top-level list key
    with a field, as in "static_reactions_N.z_N"."""

    label: str
    key: str
    unit: str
    scale: float = 1.0
    digits: int = 0
    text: bool = False  # a word, not a number

    def value(self, summ: dict[str, Any], b: int) -> Any:
        if "." in self.key:
            top, field = self.key.split(".", 1)
            return summ[top][b][field]
        return summ["bearings"][b].get(self.key)

    def cell(self, summ: dict[str, Any], b: int) -> str:
        v = self.value(summ, b)
        if v is None:
            return "none"
        if self.text:
            return str(v)
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"{float(v) * self.scale:.{self.digits}f}{unit}"


def rows(summ: dict[str, Any]) -> list[Row]:
    """The summary table, margins first; both time bases for flown runs."""
    tb = other_time_base(summ)
    ref = event_reference(summ)
    out = [
        Row("peak normal force Fn", "peak_normal_force_N", "N"),
        Row("static load rating C0", "static_load_rating_N", "N"),
        Row("margin C0 / peak Fn (-)", "margin_C0_over_peak", "-", digits=2),
        Row("Hertz p0 at peak Fn", "hertz_p0_at_peak_Pa", "MPa", 1e-6),
        Row("Hertz limit", "hertz_limit_Pa", "MPa", 1e-6),
        Row("margin limit / p0 (-)", "margin_hertz_limit_over_p0", "-", digits=2),
    ]
    if ref is not None:
        out.append(Row(f"peak Fn {ref[1]}", "peak_normal_force_after_drop_s", "ms", 1e3, 2))
    elif levitated(summ):
        out.append(Row("peak Fn at t", "peak_normal_force_time_s", "s", digits=4))
    else:
        out.append(Row("peak Fn at t (after failure)", "peak_normal_force_time_s", "ms", 1e3, 2))
    if tb is not None:
        out.append(Row(f"peak Fn at {tb.label}", f"peak_normal_force_{tb.key}", "s", digits=4))
    if ref is not None:
        out.append(Row(f"first contact {ref[1]}", "first_contact_after_drop_s", "ms", 1e3, 2))
    elif levitated(summ):
        out.append(Row("first contact at t", "first_contact_s", "s", digits=4))
    else:
        out.append(Row("first contact at t", "first_contact_s", "ms", 1e3, 2))
    if tb is not None:
        out.append(Row(f"first contact at {tb.label}", f"first_contact_{tb.key}", "s", digits=4))
    out += [
        Row("max penetration", "max_penetration_m", "µm", 1e6, 2),
        Row("peak friction force Ft", "peak_friction_force_N", "N"),
        Row(
            "contact fraction (-)" if ref is None else f"contact fraction {ref[1]} (-)",
            "contact_fraction",
            "-",
            digits=3,
        ),
        Row("final ring speed", "final_ring_speed_rad_s", "rad/s"),
        # Omega R_j / R_ring at the final row's Omega: a coast-down's, not the starting one
        Row(
            "rolling ring speed at the end" if coasting(summ) else "rolling ring speed",
            "rolling_ring_speed_rad_s",
            "rad/s",
        ),
        Row("dominant regime", "dominant_regime", "", text=True),
        Row("static reaction z", "static_reactions_N.z_N", "N", digits=1),
        Row("static reaction y", "static_reactions_N.y_N", "N", digits=1),
    ]
    return out


def solver_line(summ: dict[str, Any]) -> str:
    s = summ["solver"]
    retries = s["substep_retries"]
    return (
        f"solver: {s['n_steps']} steps of {s['dt_s']:.1e} s ({s['duration_s']:g} s), "
        f"{s['newton_iterations_per_step']:.2f} Newton iterations/step, {retries} sub-step "
        f"retr{'y' if retries == 1 else 'ies'}, {s['wall_s']:.2f} s wall; rotor mass "
        f"{summ['rotor_mass_kg']:.3f} kg"
    )


def warnings_of(summ: dict[str, Any]) -> list[str]:
    """Warnings recorded in a summary (top level or under ``flight``), as text lines."""
    found: list[str] = []
    for holder in (summ, summ.get("flight")):
        if not isinstance(holder, dict):
            continue
        for w in holder.get("warnings") or []:
            found.append(w if isinstance(w, str) else str(w.get("message", w)))
    return found


def print_summary(summ: dict[str, Any], out: Path | str | None = None, *, console=None) -> None:
    """Terminal summary of a run: the case, the verdict per bearing (margins against C0 and
    the Hertz limit), warnings, then one row per quantity and one column per bearing, every
    number with its unit; flown runs show times after the failure and in flight time.
    ``console``: a rich Console (default: stdout)."""
    from rich.console import Console
    from rich.table import Table

    summ = annotate(summ) if "verdict" not in summ else summ
    con = console or Console()
    con.print(f"[bold]case:[/bold] {summ['case_text']}")
    for m in margins(summ):
        style = "green" if m.ok else ("bold red" if m.ok is False else "yellow")
        con.print(f"[{style}]{m.text}[/{style}]", highlight=False)
    for line in event_lines(summ):
        con.print(line, highlight=False)
    for w in warnings_of(summ):
        con.print(f"[bold yellow]warning:[/bold yellow] {w}", highlight=False)
    t = Table(title="drop summary", caption=time_note(summ), caption_justify="left")
    t.add_column("quantity")
    for b in summ["bearings"]:
        t.add_column(b["name"], justify="right")
    for r in rows(summ):
        t.add_row(r.label, *[r.cell(summ, b) for b in range(len(summ["bearings"]))])
    con.print(t)
    con.print(solver_line(summ), highlight=False)
    if out is not None:
        con.print(f"run folder: {out}" + ("  (report.html)" if _has_report(out) else ""))


def _has_report(out: Path | str) -> bool:
    return (Path(out) / "report.html").is_file()
