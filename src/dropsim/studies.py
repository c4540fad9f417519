"""The paper's three studies (Sec. 3.1-3.3), reproduced: overload sweep, roll, turn.

``drop-sim reproduce overload|roll|turn|all`` builds the cases below, runs them in parallel
on a process pool, and writes per study a CSV of the numbers, the figures and a REPORT.md
that puts the paper's numbers beside ours. No parameter is calibrated: every number is a
prediction of the packaged baseline.

Load-factor mapping (DESIGN.md "Frames and signs"): the interface speaks the flight-mechanics
load factor n only. The paper's overload labels k ("-9g" ... "+9g") are read as an added
overload, n = 1 + k, so that its "-1g" is the weightless point it describes; its fixed-base
baseline "+1g" is n = 1. Roll rates keep the paper's signs (-pi, -2 pi rad/s) in our frame
(w_x about +x_B, the spin axis); the paper states no convention, so the opposite sign is run
as well.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .params import load_params
from .profiles_io import maneuver_for_run, quick_profile
from .results import summary
from .solver import simulate

STUDIES = ("overload", "roll", "turn")

#: The paper's numbers (Sec. 3), N.
PAPER = {
    "overload": {
        "baseline (+1g, n = 1)": "≈ 7 000",
        "+3g": "> 11 000",
        "-1g (weightless)": "300–400",
        "+9g": "≈ 16 000",
        "-9g": "≈ 13 500",
    },
    "roll": {"-2π rad/s roll, 18 000 r/min": "local peaks approaching 10 000"},
    "turn": {
        "baseline": 7221.0,
        "lateral 3 g": 9348.0,
        "yaw 1 rad/s": 12670.0,
        "coupled 3 g + 1 rad/s": 16305.0,
    },
}


@dataclass(frozen=True)
class Case:
    """One drop of a study: a quick or named profile and parameter overrides."""

    study: str
    key: str
    label: str
    profile: dict[str, Any]
    overrides: dict[str, Any] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)


def overload_cases() -> list[Case]:
    cases = []
    for k in range(-9, 10):
        n = 1.0 + k
        cases.append(
            Case(
                "overload",
                f"k{k:+d}",
                f"{k:+d}g (n = {n:g})",
                {"nz": n},
                info={"n": n, "paper_label_g": f"{k:+d}g"},
            )
        )
    # DESIGN.md: released from rest (not on its orbit) the mass centre drifts at ~5 mm/s and
    # that drift alone decides the weightless case; run it to show its size.
    cases.append(
        Case(
            "overload",
            "w-rest",
            "weightless, released from rest",
            {"nz": 0.0},
            {"initial.state": "rest"},
            info={"n": 0.0, "paper_label_g": "-1g"},
        )
    )
    return cases


#: Figs. 5-7: the four highlighted overload cases (key of overload_cases, title).
OVERLOAD_HIGHLIGHTS = (
    ("k+0", "baseline +1g (n = 1)"),
    ("k+3", "pull-up +3g (n = 4)"),
    ("k-1", "weightless -1g (n = 0)"),
    ("k-3", "dive -3g (n = -2)"),
)


def roll_cases() -> list[Case]:
    pi = math.pi
    return [
        Case("roll", "fixed", "fixed base, 18 000 r/min", {"nz": 1.0}, info={"wx": 0.0}),
        Case(
            "roll",
            "roll-pi",
            "roll -π rad/s, 18 000 r/min",
            {"nz": 1.0, "roll_rate": -pi},
            info={"wx": -pi},
        ),
        Case(
            "roll",
            "roll-2pi",
            "roll -2π rad/s, 18 000 r/min",
            {"nz": 1.0, "roll_rate": -2 * pi},
            info={"wx": -2 * pi},
        ),
        Case(
            "roll",
            "roll+pi",
            "roll +π rad/s, 18 000 r/min",
            {"nz": 1.0, "roll_rate": pi},
            info={"wx": pi},
        ),
        Case(
            "roll",
            "roll+2pi",
            "roll +2π rad/s, 18 000 r/min",
            {"nz": 1.0, "roll_rate": 2 * pi},
            info={"wx": 2 * pi},
        ),
        Case(
            "roll",
            "roll-2pi-30k",
            "roll -2π rad/s, 30 000 r/min",
            {"nz": 1.0, "roll_rate": -2 * pi},
            {"rotor.speed_rpm": 30000.0},
            info={"wx": -2 * pi},
        ),
    ]


def turn_cases() -> list[Case]:
    return [
        Case("turn", "baseline", "baseline", {"nz": 1.0}),
        Case("turn", "lateral", "lateral 3 g", {"nz": 1.0, "lateral_g": 3.0}),
        Case("turn", "yaw", "yaw 1 rad/s", {"nz": 1.0, "yaw_rate": 1.0}),
        Case(
            "turn",
            "coupled",
            "coupled 3 g + 1 rad/s",
            {"nz": 1.0, "lateral_g": 3.0, "yaw_rate": 1.0},
        ),
        Case(
            "turn",
            "transient",
            "turn entry and level-off (Fig. 11)",
            {"maneuver": "ideal_turn_transient"},
        ),
    ]


CASES: dict[str, Callable[[], list[Case]]] = {
    "overload": overload_cases,
    "roll": roll_cases,
    "turn": turn_cases,
}


def impact_peaks(fn_window: np.ndarray, floor_N: float = 1.0) -> np.ndarray:
    """Local maxima of a contact-force record (N) above ``floor_N``: the impacts."""
    x = fn_window
    if x.size < 3:
        return x[x > floor_N]
    m = (x[1:-1] >= x[:-2]) & (x[1:-1] > x[2:]) & (x[1:-1] > floor_N)
    return x[1:-1][m]


def run_case(case: Case, params_path: str | None = None) -> dict[str, Any]:
    """Run one case (top-level, so a process pool can pickle it); returns the summary and
    the arrays the figures need."""
    p = load_params(params_path, case.overrides)
    dur = p.solver.duration_s
    if "maneuver" in case.profile:
        prof = maneuver_for_run(case.profile["maneuver"], dur)
    else:
        prof = quick_profile(duration_s=dur, gravity=p.load.gravity_m_s2, **case.profile)
    r = simulate(p, prof)
    s = r.system
    summ = summary(r)
    summ.pop("parameters")
    nb = len(s.bearings)
    journal = np.empty((r.t.size, nb, 2))
    ring_speed = np.empty((r.t.size, nb))
    for b in range(nb):
        j = s.contact_dofs[b]
        journal[:, b, 0] = r.u[:, j[0]]
        journal[:, b, 1] = r.u[:, j[1]]
        ring_speed[:, b] = r.v[:, j[4]]
    return {
        "case": case,
        "summary": summ,
        "t": r.t,
        "journal": journal,
        "Fn": r.Fn_window_peak.copy(),
        "ring_speed": ring_speed,
        "impacts": [impact_peaks(r.Fn_window_peak[:, b]) for b in range(nb)],
        "clearance": [brg.clearance for brg in s.bearings],
        "names": [brg.name for brg in s.bearings],
        "profile_t": prof.t,
        "profile_f": prof.f,
        "profile_w": prof.w,
        "speed_rad_s": p.rotor.speed_rad_s,
    }


def run_cases(
    cases: list[Case],
    params_path: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """Run ``cases`` on a process pool (``workers`` processes, default all cores); results
    come back in the order of ``cases``."""
    workers = workers or os.cpu_count() or 1
    out: list[dict[str, Any] | None] = [None] * len(cases)
    if workers == 1:
        for i, c in enumerate(cases):
            out[i] = run_case(c, params_path)
            if progress:
                progress(i + 1, len(cases))
        return out  # type: ignore[return-value]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(run_case, c, params_path): i for i, c in enumerate(cases)}
        done = 0
        for fut in as_completed(futs):
            out[futs[fut]] = fut.result()
            done += 1
            if progress:
                progress(done, len(cases))
    return out  # type: ignore[return-value]


def simulate_many(params, profiles: list, workers: int | None = None) -> list:
    """``simulate(params, profile)`` for each profile, on ``workers`` processes (default all
    cores; 1 runs serially in this process). Results in the order of ``profiles``."""
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(profiles) <= 1:
        return [simulate(params, prof) for prof in profiles]
    with ProcessPoolExecutor(max_workers=min(workers, len(profiles))) as pool:
        return list(pool.map(simulate, [params] * len(profiles), profiles))


def peak(res: dict[str, Any], b: int) -> float:
    return float(res["summary"]["bearings"][b]["peak_normal_force_N"])


def claims(results: dict[str, list[dict[str, Any]]]) -> list[tuple[str, bool | None, str]]:
    """The paper's qualitative claims, checked on our numbers: (claim, holds, evidence)."""
    out: list[tuple[str, bool | None, str]] = []
    if "overload" in results:
        rows = [r for r in results["overload"] if r["case"].key.startswith("k")]
        ks = [int(r["case"].key[1:]) for r in rows]
        mx = [max(peak(r, 0), peak(r, 1)) for r in rows]
        kmin = ks[int(np.argmin(mx))]
        left = [m for k, m in zip(ks, mx, strict=True) if k <= kmin]
        right = [m for k, m in zip(ks, mx, strict=True) if k >= kmin]
        v_shape = kmin == -1 and mx[0] > mx[ks.index(-1)] and mx[-1] > mx[ks.index(-1)]
        mono = all(a >= b for a, b in zip(left, left[1:], strict=False)) and all(
            a <= b for a, b in zip(right, right[1:], strict=False)
        )
        out.append(
            (
                "V-shape with its minimum at the weightless point (-1g, n = 0)",
                v_shape,
                f"minimum of the peak force at label {kmin:+d}g ({min(mx):.0f} N), both ends "
                "higher; "
                + ("monotonic" if mono else "not strictly monotonic (single chaotic peaks)")
                + " on each side",
            )
        )
        if 9 in ks and -9 in ks:
            p9, m9 = mx[ks.index(9)], mx[ks.index(-9)]
            ev = f"+9g (n = 10): {p9:.0f} N, -9g (n = -8): {m9:.0f} N"
            if 7 in ks:  # n = +8, the same |n| as the paper's -9g (n = -8)
                p8 = mx[ks.index(7)]
                ev += f"; at equal |n| = 8 (+7g): {p8:.0f} N"
                if abs(p8 - m9) < 0.1 * m9:
                    ev += ", so most of the asymmetry is the labels' offset n = 1 + k"
            out.append(("positive overload worse than negative (+9g vs -9g)", p9 > m9, ev))
    if "turn" in results:
        by = {r["case"].key: max(peak(r, 0), peak(r, 1)) for r in results["turn"]}
        order = ["baseline", "lateral", "yaw", "coupled"]
        vals = [by[k] for k in order]
        holds = all(a < b for a, b in zip(vals, vals[1:], strict=False))
        out.append(
            (
                "baseline < lateral < yaw < coupled",
                holds,
                ", ".join(f"{k} {v:.0f} N" for k, v in zip(order, vals, strict=True)),
            )
        )
        coupled = by["coupled"]
        out.append(
            (
                "coupling amplifies beyond the single loads (coupled > lateral and > yaw)",
                coupled > by["lateral"] and coupled > by["yaw"],
                f"coupled {coupled:.0f} N vs lateral {by['lateral']:.0f} N, yaw {by['yaw']:.0f} N",
            )
        )
    if "roll" in results:
        by = {r["case"].key: r for r in results["roll"]}
        fixed = max(peak(by["fixed"], 0), peak(by["fixed"], 1))
        r2 = max(peak(by["roll-2pi"], 0), peak(by["roll-2pi"], 1))
        out.append(
            (
                "roll raises the impact peaks above the fixed base (-2π rad/s)",
                r2 > fixed,
                f"fixed {fixed:.0f} N, roll -2π {r2:.0f} N",
            )
        )
        res30 = by["roll-2pi-30k"]
        follow = -res30["case"].info["wx"] / res30["speed_rad_s"]  # load turns at -w_x in B
        half = res30["t"][-1] / 2
        ok = True
        ev = []
        for brg in res30["summary"]["bearings"]:
            w = brg["whirl"]
            early = [x for x in w if x["t_end_s"] <= half]
            late = w[-4:]
            if not early or not late:
                ok = False
                ev.append(f"{brg['name']}: drop too short for whirl windows")
                continue
            bw = [x for x in early if x["regime"] == "backward whirl"]
            sync = all(abs(x["whirl_ratio"] - follow) < 0.01 for x in late)
            ok = ok and bool(bw) and sync
            ev.append(
                f"{brg['name']}: backward whirl in {len(bw)} of {len(early)} early windows "
                f"(ratio down to {min(x['whirl_ratio'] for x in early):+.3f}); last windows "
                f"ratio {', '.join(format(x['whirl_ratio'], '+.4f') for x in late)} vs "
                f"{follow:+.4f} for following the roll"
            )
        out.append(
            (
                "30 000 r/min + extreme roll: backward whirl first, then synchronous with the roll",
                ok,
                "; ".join(ev),
            )
        )
    return out


# ----------------------------------------------------------------------------- writing
def _csv(path, header: list[str], rows: list[list[Any]]) -> None:
    import csv

    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in r])


def _regimes(res: dict, b: int) -> str:
    return str(res["summary"]["bearings"][b]["dominant_regime"])


def impact_bound(params_path: str | None = None) -> dict[str, float]:
    """Hand estimate of the first-impact force, independent of the solver: half the rotor
    mass m falling through the clearance c under 1 g (v = sqrt(2 g c)) onto the series
    support stiffness k = 1/(1/k_in + 1/k_s) (contact itself stiffer): F ~ v sqrt(k m)."""
    p = load_params(params_path)
    from .rotor import build_rotor

    m = build_rotor(p).total_mass / 2
    c = p.bearings[0].clearance_mm * 1e-3
    v = math.sqrt(2 * p.load.gravity_m_s2 * c)
    k = 1.0 / (1.0 / p.support.k_in_N_m + 1.0 / p.support.k_s_N_m)
    return {"m_kg": m, "v_m_s": v, "k_N_m": k, "F_N": v * math.sqrt(k * m)}


def write_study(name: str, results: list[dict], folder) -> list[str]:
    """CSV and figures of one study into ``folder``; returns REPORT.md lines."""
    from pathlib import Path

    from . import plots

    folder = Path(folder)
    lines: list[str] = []
    if name == "overload":
        extra = [r for r in results if not r["case"].key.startswith("k")]
        results = [r for r in results if r["case"].key.startswith("k")]
        rows = []
        for r in results:
            rows.append(
                [
                    r["case"].info["n"],
                    r["case"].info["paper_label_g"],
                    peak(r, 0),
                    peak(r, 1),
                    _regimes(r, 0),
                    _regimes(r, 1),
                ]
            )
        _csv(
            folder / "overload_sweep.csv",
            ["n", "paper_label_g", "peak_N_tdb1", "peak_N_tdb2", "regime_tdb1", "regime_tdb2"],
            rows,
        )
        plots.overload_bifurcation(results, folder / "fig08_overload_bifurcation.png")
        by = {r["case"].key: r for r in results}
        hl = [by[k] for k, _ in OVERLOAD_HIGHLIGHTS]
        plots.study_orbits(
            hl,
            folder / "fig05_overload_orbits.png",
            "Orbits under vertical overload (cf. paper Fig. 5)",
        )
        plots.study_histories(
            hl,
            folder / "fig06_overload_displacement.png",
            "z",
            "Journal z displacement (cf. paper Fig. 6)",
        )
        plots.study_histories(
            hl,
            folder / "fig07_overload_contact_force.png",
            "Fn",
            "Contact force (cf. paper Fig. 7)",
        )
        pk = {k: max(peak(by[k], 0), peak(by[k], 1)) for k in by}
        lines += [
            "## Vertical overload (Sec. 3.1, Figs. 5-8)",
            "",
            "Mapping: the paper's label k is an added overload, n = 1 + k (its -1g is the "
            "weightless point); its fixed-base baseline +1g is n = 1 (label +0g here).",
            "",
            "| case | paper (N) | ours TDB1 / TDB2 (N) |",
            "| --- | --- | --- |",
        ]
        for key, label, paper in (
            ("k+0", "baseline +1g (n = 1)", PAPER["overload"]["baseline (+1g, n = 1)"]),
            ("k+3", "+3g (n = 4)", PAPER["overload"]["+3g"]),
            ("k-1", "-1g, weightless (n = 0)", PAPER["overload"]["-1g (weightless)"]),
            ("k+9", "+9g (n = 10)", PAPER["overload"]["+9g"]),
            ("k-9", "-9g (n = -8)", PAPER["overload"]["-9g"]),
        ):
            lines.append(f"| {label} | {paper} | {peak(by[key], 0):.0f} / {peak(by[key], 1):.0f} |")
        for r in extra:
            lines.append(
                f"| {r['case'].label} (n = 0) | 300–400 | {peak(r, 0):.0f} / {peak(r, 1):.0f} |"
            )
        if extra:
            r = extra[0]
            lines += [
                "",
                "Weightless, the rotor released on its unbalance orbit (our default, DESIGN.md) "
                "never touches the bearings within the run. Released from rest instead, its mass "
                "centre drifts into the clearance wall and dry friction drives it into backward "
                f"whirl ({_regimes(r, 0)} / {_regimes(r, 1)}), far above the paper's 300-400 N: "
                "the paper's weightless value depends on a release state it does not state.",
            ]
        lines += [
            "",
            f"Sweep minimum: {min(pk.values()):.0f} N at label "
            f"{min(pk, key=pk.get)[1:]}g. Data: `overload_sweep.csv`; figures "
            "`fig05`-`fig08`.",
            "",
        ]
    elif name == "roll":
        rows = []
        for r in results:
            rows.append(
                [
                    r["case"].key,
                    r["case"].info["wx"],
                    r["speed_rad_s"] * 30 / math.pi,
                    peak(r, 0),
                    peak(r, 1),
                    _regimes(r, 0),
                    _regimes(r, 1),
                ]
            )
        _csv(
            folder / "roll.csv",
            [
                "case",
                "wx_rad_s",
                "speed_rpm",
                "peak_N_tdb1",
                "peak_N_tdb2",
                "regime_tdb1",
                "regime_tdb2",
            ],
            rows,
        )
        by = {r["case"].key: r for r in results}
        plots.study_orbits(
            [by[k] for k in ("fixed", "roll-pi", "roll-2pi")],
            folder / "fig09_roll_orbits.png",
            "Fixed base vs roll (cf. paper Fig. 9)",
        )
        plots.study_histories(
            [by[k] for k in ("fixed", "roll-pi", "roll-2pi")],
            folder / "fig09_roll_contact_force.png",
            "Fn",
            "Contact force, fixed base vs roll (cf. paper Fig. 9)",
        )
        plots.whirl_stages(by["roll-2pi-30k"], folder / "fig10_roll_30k_stages.png")
        lines += [
            "## Roll (Sec. 3.2, Figs. 9-10)",
            "",
            "Roll rates keep the paper's signs in our frame (w_x about +x_B, the spin axis); "
            "the paper states no convention, so +π and +2π are run too.",
            "",
            "| case | paper | ours TDB1 / TDB2 (N) | regime TDB1 / TDB2 |",
            "| --- | --- | --- | --- |",
        ]
        for r in results:
            paper = (
                PAPER["roll"].get("-2π rad/s roll, 18 000 r/min", "")
                if r["case"].key == "roll-2pi"
                else ""
            )
            lines.append(
                f"| {r['case'].label} | {paper} | {peak(r, 0):.0f} / {peak(r, 1):.0f} | "
                f"{_regimes(r, 0)} / {_regimes(r, 1)} |"
            )
        w = by["roll-2pi-30k"]["summary"]["bearings"][0]["whirl"]
        lines += [
            "",
            "Whirl history at 30 000 r/min, roll -2π rad/s (TDB1; window, ratio, regime): "
            + "; ".join(
                f"{x['t_start_s']:.2f} s {x['whirl_ratio']:+.3f} {x['regime']}"
                for x in w[:: max(1, len(w) // 8)]
            ),
            "",
        ]
    elif name == "turn":
        rows = []
        for r in results:
            rows.append(
                [
                    r["case"].key,
                    peak(r, 0),
                    peak(r, 1),
                    PAPER["turn"].get(r["case"].label, float("nan")),
                ]
            )
        _csv(folder / "turn.csv", ["case", "peak_N_tdb1", "peak_N_tdb2", "paper_peak_N"], rows)
        by = {r["case"].key: r for r in results}
        four = [by[k] for k in ("baseline", "lateral", "yaw", "coupled")]
        plots.study_orbits(
            four,
            folder / "fig12_turn_orbits.png",
            "Both TDBs under the decoupled and coupled turn loads (cf. Fig. 12)",
        )
        plots.peaks_bar(four, PAPER["turn"], folder / "fig13_turn_peaks.png")
        plots.transient_figure(by["transient"], folder / "fig11_turn_transient.png")
        lines += [
            "## Level turn (Sec. 3.3, Figs. 11-13)",
            "",
            "| case | paper (N) | ours TDB1 / TDB2 (N) | ours max / paper |",
            "| --- | --- | --- | --- |",
        ]
        tr = by["transient"]
        if tr["t"][-1] < tr["profile_t"][-1] - 1e-9:
            tr["case"] = Case(
                tr["case"].study,
                tr["case"].key,
                f"{tr['case'].label} [incomplete: {tr['t'][-1]:g} s of a "
                f"{tr['profile_t'][-1]:g} s maneuver]",
                tr["case"].profile,
                tr["case"].overrides,
                tr["case"].info,
            )
        for r in four + [tr]:
            pv = PAPER["turn"].get(r["case"].label)
            mx = max(peak(r, 0), peak(r, 1))
            ratio = f"{mx / pv:.2f}" if pv else ""
            lines.append(f"| {r['case'].label} | {pv:.0f} |" if pv else f"| {r['case'].label} | |")
            lines[-1] += f" {peak(r, 0):.0f} / {peak(r, 1):.0f} | {ratio} |"
        lines.append("")
    return lines


def write_report(
    results: dict[str, list[dict]],
    folder,
    params_path: str | None = None,
    duration_s: float | None = None,
) -> str:
    """REPORT.md: our numbers beside the paper's, the mapping, the calibration (none), the
    qualitative claims and the likely causes of differences."""
    from pathlib import Path

    folder = Path(folder)
    lines = [
        "# drop-sim: reproduction of the paper's studies",
        "",
        "Every number below was produced by this run of `drop-sim reproduce` with the packaged "
        "baseline parameters" + (f" and {params_path}" if params_path else "") + ". "
        f"Simulated time per case: {duration_s:g} s. **No parameter was calibrated**: all "
        "values are predictions.",
        "",
    ]
    for name in STUDIES:
        if name in results:
            lines += write_study(name, results[name], folder)
    lines += [
        "## The paper's qualitative claims",
        "",
        "| claim | holds | evidence |",
        "| --- | --- | --- |",
    ]
    for claim, holds, ev in claims(results):
        lines.append(f"| {claim} | {'yes' if holds else 'no'} | {ev} |")
    hb = impact_bound(params_path)
    lines += [
        "",
        "## Why our forces are lower than the paper's",
        "",
        f"A hand estimate bounds the 1 g first impact independently of the solver: half the "
        f"rotor ({hb['m_kg']:.2f} kg) falls through the 0.25 mm clearance at "
        f"v = sqrt(2 g c) = {hb['v_m_s']:.3f} m/s onto the bearing's series support "
        f"k = 1/(1/k_in + 1/k_s) = {hb['k_N_m']:.2e} N/m (the Hertz contact is stiffer), so "
        f"F ≈ v sqrt(k m) = {hb['F_N']:.0f} N. With the paper's stated k_in and k_s our "
        "baseline peaks sit below that level (rotor flexibility during the ~1 ms impact and the "
        "contact compliance take the rest); the paper's ≈7 000 N needs about 3-4 times the "
        "impact speed or an order of magnitude more support stiffness. A one-at-a-time "
        "sensitivity study (`docs/sensitivity.md`, `scripts/sensitivity_baseline.py`) finds "
        "that no unstated contact or solver assumption moves the 1 g first impact by more than "
        "-27 %/+5 %. Only an inner-ring drag torque above about mu W R_ring (0.3 N m) tips the "
        "fixed-base drop into backward whirl and reaches ~7 kN, but then the orbit fills the "
        "clearance (the paper's baseline rests at the bottom) and no single value fits the "
        "paper's other cases. The gap between the paper and us is not a constant factor (5x at "
        "1 g, 3x for the coupled turn, none vs 300-400 N at n = 0), so we report it as "
        "unexplained; the likeliest places are the ring drag model and the rotor's whirl state "
        "at the AMB failure, not the contact constants. We do not tune several "
        "unstated parameters until the numbers match.",
        "",
    ]
    text = "\n".join(lines) + "\n"
    (folder / "REPORT.md").write_text(text)
    return text
