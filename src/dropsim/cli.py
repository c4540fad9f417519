"""The ``drop-sim`` command line (the only module that imports typer). Thin: it parses,
calls the library, prints. Every DropSimError becomes one line on stderr and its exit code."""

from __future__ import annotations

import datetime as _dt
import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from .errors import ConfigError, DropSimError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Rotor drop on touchdown bearings of an AMB aero-engine rotor under flight maneuvers.",
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"drop-sim {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Rotor drop on touchdown bearings of an AMB aero-engine rotor under flight maneuvers."""


ParamsOpt = Annotated[
    Path | None, typer.Option("--params", help="TOML file overriding any packaged parameter.")
]
OutOpt = Annotated[Path | None, typer.Option("--out", help="Run folder to write (atomic).")]


def _console():
    from rich.console import Console

    return Console(stderr=True)


def _progress(label: str):
    """A rich progress bar; returns (context manager, callback(done, total))."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    prog = Progress(
        TextColumn(f"[bold]{label}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f} %"),
        TimeRemainingColumn(),
        console=_console(),
        transient=False,
    )
    task = prog.add_task(label, total=1.0)

    def cb(done: int, total: int) -> None:
        prog.update(task, completed=done / total)

    return prog, cb


def check_out(out: Path, overwrite: bool) -> None:
    """Refuse an existing run folder before any work is done (see results.check_out)."""
    from .results import check_out as _check

    _check(out, overwrite)


def _default_out(kind: str) -> Path:
    """runs/KIND-YYYYmmdd-HHMMSS, with -2, -3, ... if that name is taken."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = Path("runs") / f"{kind}-{stamp}"
    k = 2
    while out.exists():
        out = Path("runs") / f"{kind}-{stamp}-{k}"
        k += 1
    return out


#: CLI options that set a parameter, for error messages that name what the user typed.
_OPTION_OF = {
    "rotor.speed_rpm": "--speed-rpm",
    "contact.friction_coefficient": "--mu",
    "solver.duration_s": "--duration",
    "solver.dt_s": "--dt",
    "load.load_factor": "--nz",
}


def _load(params: Path | None, overrides: dict):
    """Parameters from the packaged file, a user file and the command-line options; an error
    caused by an option names the option."""
    from .params import load_params

    given = {k: v for k, v in overrides.items() if v is not None}
    base = load_params(params)  # errors of the files themselves come first
    if not given:
        return base
    try:
        return load_params(params, given)
    except ConfigError as exc:
        for key, value in given.items():
            if key in str(exc):
                opt = _OPTION_OF.get(key, key)
                why = str(exc).split(": ")[-1]
                raise ConfigError(f"{opt} {value}: {key} {why}") from None
        raise


def print_summary(summ: dict, out: Path) -> None:
    """Terminal summary: one row per quantity, one column per bearing (fits 80 columns)."""
    from rich.console import Console
    from rich.table import Table

    bs = summ["bearings"]
    t = Table(title=f"drop summary: {summ.get('profile', '')}")
    t.add_column("quantity")
    for b in bs:
        t.add_column(b["name"], justify="right")

    def fc(b):
        return "none" if b["first_contact_s"] is None else f"{b['first_contact_s']:.4f}"

    rows = [
        ("peak normal force Fn (N)", lambda b: f"{b['peak_normal_force_N']:.0f}"),
        ("  at t (s)", lambda b: f"{b['peak_normal_force_time_s']:.4f}"),
        ("max penetration (µm)", lambda b: f"{b['max_penetration_m'] * 1e6:.2f}"),
        ("peak friction force Ft (N)", lambda b: f"{b['peak_friction_force_N']:.0f}"),
        ("first contact (s)", fc),
        ("contact fraction (-)", lambda b: f"{b['contact_fraction']:.3f}"),
        ("final ring speed (rad/s)", lambda b: f"{b['final_ring_speed_rad_s']:.0f}"),
        ("rolling ring speed (rad/s)", lambda b: f"{b['rolling_ring_speed_rad_s']:.0f}"),
        ("dominant regime", lambda b: str(b["dominant_regime"])),
    ]
    for label, fn in rows:
        t.add_row(label, *[fn(b) for b in bs])
    t.add_row("static reaction z (N)", *[f"{r['z_N']:.1f}" for r in summ["static_reactions_N"]])
    t.add_row("static reaction y (N)", *[f"{r['y_N']:.1f}" for r in summ["static_reactions_N"]])
    con = Console()
    con.print(t)
    s = summ["solver"]
    par = summ["parameters"]
    con.print(
        f"rotor mass {summ['rotor_mass_kg']:.3f} kg; speed {par['rotor']['speed_rpm']:.0f} "
        f"r/min; mu {par['contact']['friction_coefficient']:g}; {s['duration_s']:g} s at dt "
        f"{s['dt_s']:.1e} s"
    )
    con.print(
        f"solver: {s['n_steps']} steps of {s['dt_s']:.1e} s, "
        f"{s['newton_iterations_per_step']:.2f} Newton iterations/step, "
        f"{s['substep_retries']} sub-step retr{'y' if s['substep_retries'] == 1 else 'ies'}, "
        f"{s['wall_s']:.2f} s wall"
    )
    con.print(f"run folder: {out}")


def _drop_profile(p, maneuver, nz, roll_rate, yaw_rate, pitch_rate, lateral_g):
    """The casing motion of a ``drop`` run: a maneuver file, the quick flags, or fixed base."""
    from .maneuver import ManeuverProfile
    from .profiles_io import maneuver_for_run, quick_profile

    quick = {
        "--roll-rate": roll_rate,
        "--yaw-rate": yaw_rate,
        "--pitch-rate": pitch_rate,
        "--lateral-g": lateral_g,
    }
    given = [k for k, v in quick.items() if v is not None]
    dur = p.solver.duration_s
    if maneuver is not None:
        if given or nz is not None:
            flags = ", ".join(given or ["--nz"])
            raise ConfigError(f"--maneuver {maneuver}: cannot be combined with {flags}")
        return maneuver_for_run(maneuver, dur)
    if given:
        return quick_profile(
            nz=p.load.load_factor if nz is None else nz,
            roll_rate=roll_rate or 0.0,
            yaw_rate=yaw_rate or 0.0,
            pitch_rate=pitch_rate or 0.0,
            lateral_g=lateral_g or 0.0,
            duration_s=dur,
            gravity=p.load.gravity_m_s2,
        )
    return ManeuverProfile.fixed_base(p.load.load_factor, p.load.gravity_m_s2, dur)


@app.command()
def drop(
    params: ParamsOpt = None,
    speed_rpm: Annotated[float | None, typer.Option(help="Rotor speed, r/min.")] = None,
    mu: Annotated[float | None, typer.Option(help="Friction coefficient, -.")] = None,
    duration: Annotated[float | None, typer.Option(help="Simulated time after release, s.")] = None,
    dt: Annotated[float | None, typer.Option(help="Time step, s.")] = None,
    maneuver: Annotated[
        str | None,
        typer.Option(
            help="Idealised maneuver: a TOML file or a shipped name (ideal_turn_3g_yaw1)."
        ),
    ] = None,
    nz: Annotated[float | None, typer.Option(help="Load factor n (f_z = n g), -.")] = None,
    roll_rate: Annotated[float | None, typer.Option(help="Constant roll rate w_x, rad/s.")] = None,
    pitch_rate: Annotated[
        float | None, typer.Option(help="Constant pitch rate w_y, rad/s.")
    ] = None,
    yaw_rate: Annotated[float | None, typer.Option(help="Constant yaw rate w_z, rad/s.")] = None,
    lateral_g: Annotated[float | None, typer.Option(help="Lateral specific force f_y, g.")] = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Drop the rotor onto its touchdown bearings (AMB failure at t = 0) and write a run folder.

    The casing is fixed (n = 1) unless a maneuver file or quick flags say otherwise."""
    from .results import write_run
    from .solver import simulate

    p = _load(
        params,
        {
            "rotor.speed_rpm": speed_rpm,
            "contact.friction_coefficient": mu,
            "solver.duration_s": duration,
            "solver.dt_s": dt,
            "load.load_factor": nz,
        },
    )
    profile = _drop_profile(p, maneuver, nz, roll_rate, yaw_rate, pitch_rate, lateral_g)
    out = out or _default_out("drop")
    check_out(out, overwrite)
    prog, cb = _progress("drop")
    with prog:
        result = simulate(p, profile, progress=cb)
    folder, summ = write_run(result, out, figures=figures, overwrite=overwrite)
    print_summary(summ, folder)


def _flight_extra(record) -> dict:
    """Flight facts for summary.json at the failure instant (SI, angles in rad and deg)."""
    import numpy as np

    f = record.frame
    t = f["t_s"].to_numpy()

    def at(col: str) -> float:
        return float(np.interp(record.fail_at_s, t, f[col].to_numpy()))

    return {
        "flight": {
            "script": str(record.script),
            "installation": str(record.installation.source),
            "fail_at_s": record.fail_at_s,
            "flight_duration_s": float(t[-1]),
            "jsbsim_dt_s": record.dt_s,
            # engine reference point from the CG, body axes (X fwd, Y right, Z down), m: what
            # `drop-sim replay --mount-offset` needs for a record at the CG
            "mount_offset_m": [float(v) for v in record.mount_offset_m()],
            "at_failure": {
                "nz_g": at("nz_g"),
                "mach": at("mach"),
                "altitude_m": at("altitude_m"),
                "bank_deg": float(np.degrees(at("phi_rad"))),
                "pitch_deg": float(np.degrees(at("theta_rad"))),
                "sideslip_deg": float(np.degrees(at("sideslip_rad"))),
                "w_B_rad_s": [at("wx"), at("wy"), at("wz")],
                "f_B_m_s2": [at("fx"), at("fy"), at("fz")],
            },
        }
    }


def _run_profile_drop(p, profile, out, overwrite, figures, extra=None, extra_files=None):
    from .results import write_run
    from .solver import simulate

    prog, cb = _progress("drop")
    with prog:
        result = simulate(p, profile, progress=cb)
    folder, summ = write_run(
        result,
        out,
        figures=figures,
        overwrite=overwrite,
        extra_summary=extra,
        extra_files=extra_files,
    )
    print_summary(summ, folder)
    return folder, summ


@app.command()
def fly(
    script: Annotated[
        str, typer.Argument(help="JSBSim script: a shipped name (turn_3g.xml) or a path.")
    ],
    fail_at: Annotated[
        float | None,
        typer.Option(help="AMB failure time in the flight, s (default: the script's)."),
    ] = None,
    duration: Annotated[float, typer.Option(help="Simulated drop after the failure, s.")] = 1.0,
    params: ParamsOpt = None,
    installation: Annotated[
        Path | None,
        typer.Option(help="Engine installation TOML (default: aircraft/f16_engine.toml)."),
    ] = None,
    jsbsim_csv: Annotated[
        Path | None,
        typer.Option(help="Also have JSBSim write its own CSV output of the flight here."),
    ] = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Fly a maneuver with JSBSim, fail the AMB in flight, drop the rotor, write a run folder.

    Until the failure the rotor is levitated at the bearing centres (on its unbalance orbit);
    from the failure on it feels the flown casing motion at the engine reference point."""
    from .flight import fly as fly_script
    from .flight import plan_flight

    p = _load(params, {"solver.duration_s": duration})
    out = out or _default_out("fly")
    check_out(out, overwrite)
    # script, installation and failure time are checked before the progress bar starts, so
    # their errors stay one line on stderr
    plan = plan_flight(script, fail_at, duration, installation)
    if plan.installation.spin_direction != 1:
        raise ConfigError(
            f"{plan.installation.source}: rotor.spin_direction = "
            f"{plan.installation.spin_direction}: only +1 (spin about +x_B) is modelled"
        )
    prog, cb = _progress("flight")
    with prog:
        record = fly_script(
            plan.script,
            fail_at=plan.fail_at_s,
            duration_after_fail=duration,
            installation=installation,
            progress=lambda t, T: cb(t, T),
            jsbsim_csv=jsbsim_csv,
        )
    profile = record.drop_profile()
    at = _flight_extra(record)["flight"]["at_failure"]
    typer.echo(
        f"AMB failure at {record.fail_at_s:.3f} s: Nz {at['nz_g']:.3f} g, Mach {at['mach']:.3f}, "
        f"altitude {at['altitude_m']:.0f} m, bank {at['bank_deg']:.1f} deg, sideslip "
        f"{at['sideslip_deg']:.2f} deg"
    )

    def flight_files(tmp: Path) -> None:
        record.frame.to_parquet(tmp / "flight.parquet", index=False)
        if figures:
            from .plots import flight_figures

            flight_figures(record.frame, record.fail_at_s, duration, tmp / "figures")

    _run_profile_drop(p, profile, out, overwrite, figures, _flight_extra(record), flight_files)


@app.command()
def replay(
    file: Annotated[
        Path, typer.Argument(help="Recorded flight: canonical CSV/Parquet or JSBSim CSV.")
    ],
    fail_at: Annotated[
        float | None, typer.Option(help="AMB failure time in the record, s (default: its start).")
    ] = None,
    duration: Annotated[
        float | None, typer.Option(help="Simulated drop after the failure, s (default: params).")
    ] = None,
    mount_offset: Annotated[
        str | None,
        typer.Option(
            help="Engine point from the CG in body axes (X fwd, Y right, Z down), m: x,y,z. "
            "Needed for records at the CG."
        ),
    ] = None,
    params: ParamsOpt = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Drop the rotor under a recorded flight profile (resampled to the solver grid).

    JSBSim's own CSV output begins with the untrimmed state at t = 0; give --fail-at inside
    the flight. For records at the CG, --mount-offset is the engine reference point from the
    CG (summary.json of a fly run gives it as flight.mount_offset_m)."""
    from .profiles_io import read_profile

    offset = None
    if mount_offset is not None:
        try:
            offset = [float(v) for v in mount_offset.split(",")]
            if len(offset) != 3:
                raise ValueError
        except ValueError:
            raise ConfigError(f"--mount-offset = {mount_offset!r}: expected x,y,z in m") from None
    p = _load(params, {"solver.duration_s": duration})
    out = out or _default_out("replay")
    check_out(out, overwrite)
    profile = read_profile(file, fail_at=fail_at, mount_offset_m=offset)
    need = p.solver.duration_s
    if profile.t[-1] < need - 0.5 * p.solver.dt_s:
        raise ConfigError(
            f"{file}: the record holds {profile.t[-1]:.6g} s after the failure, the drop needs "
            f"{need:g} s (use an earlier --fail-at or a shorter --duration)"
        )
    extra = {"replay": {"file": str(Path(file).resolve()), "fail_at_s": fail_at}}
    _run_profile_drop(p, profile, out, overwrite, figures, extra)


@app.command()
def reproduce(
    which: Annotated[str, typer.Argument(help="overload, roll, turn or all.")] = "all",
    out: OutOpt = None,
    workers: Annotated[int | None, typer.Option(help="Processes (default: all cores).")] = None,
    duration: Annotated[float | None, typer.Option(help="Simulated time per case, s.")] = None,
    params: ParamsOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing folder.")] = False,
) -> None:
    """Reproduce the paper's studies: overload sweep, roll, turn. Writes CSVs, figures and a
    REPORT.md putting the paper's numbers beside ours."""
    from .results import atomic_run_folder
    from .studies import CASES, STUDIES, run_cases, write_report

    names = list(STUDIES) if which == "all" else [which]
    if any(n not in CASES for n in names):
        raise ConfigError(f"reproduce {which!r}: must be one of {', '.join(STUDIES)} or all")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers = {workers}: must be >= 1")
    p = _load(params, {"solver.duration_s": duration})
    out = out or _default_out("reproduce")
    check_out(out, overwrite)
    cases = [c for n in names for c in CASES[n]()]
    ov = {"solver.duration_s": p.solver.duration_s}
    cases = [
        type(c)(c.study, c.key, c.label, c.profile, {**ov, **c.overrides}, c.info) for c in cases
    ]
    prog, cb = _progress(f"reproduce {which} ({len(cases)} drops)")
    with prog:
        flat = run_cases(cases, str(params) if params else None, workers, cb)
    results = {n: [r for r in flat if r["case"].study == n] for n in names}
    text = {}

    def fill(tmp: Path) -> None:
        text["report"] = write_report(
            results, tmp, str(params) if params else None, p.solver.duration_s
        )

    folder = atomic_run_folder(out, fill, overwrite)
    typer.echo(text["report"])
    typer.echo(f"folder: {folder}")


@app.command("params")
def show_params(
    params: ParamsOpt = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Write the packaged baseline TOML here to edit.")
    ] = None,
) -> None:
    """Print the packaged baseline parameters with their sources (or, with --params, the
    values in force after your file); --out writes an editable copy of the baseline."""
    from importlib import resources

    from .params import BASELINE_NAME

    text = resources.files("dropsim").joinpath("data", BASELINE_NAME).read_text("utf-8")
    if out is not None:
        if out.exists():
            raise ConfigError(f"{out}: exists; choose another file name")
        out.write_text(text)
        typer.echo(f"wrote {out}: edit the values you need and pass it with --params")
        return
    if params is None:
        typer.echo(text)
        return
    p = _load(params, {})
    typer.echo(json.dumps(p.to_dict(), indent=2))


@app.command("maneuvers")
def list_maneuvers() -> None:
    """List the shipped maneuvers: JSBSim scripts (for fly) and idealised profiles (for drop)."""
    from .profiles_io import shipped_maneuvers

    typer.echo("Idealised casing-motion profiles (drop-sim drop --maneuver NAME):")
    for name in shipped_maneuvers():
        typer.echo(f"  {name}")
    try:
        from .flight import list_maneuvers as flights
    except ImportError:  # pragma: no cover - flight adapter not installed
        return
    typer.echo("JSBSim scripts (drop-sim fly NAME):")
    for name in flights():
        typer.echo(f"  {name}")
    from .sweep import shipped_specs

    typer.echo("Example sweep specs (drop-sim sweep NAME):")
    for name in shipped_specs():
        typer.echo(f"  {name}")


@app.command()
def modes(
    params: ParamsOpt = None,
    support_stiffness: Annotated[
        float | None,
        typer.Option(help="Isotropic support stiffness at both TDB nodes, N/m (none: free-free)."),
    ] = None,
    speeds_rpm: Annotated[
        str, typer.Option(help="Comma-separated speeds, r/min.")
    ] = "0,18000,30000",
    n_modes: Annotated[int, typer.Option(help="Modes to list per speed.")] = 8,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Write the modes as JSON.")
    ] = None,
    campbell_png: Annotated[Path, typer.Option("--campbell", help="Campbell diagram PNG.")] = Path(
        "campbell.png"
    ),
) -> None:
    """Natural frequencies with whirl direction, Campbell diagram and 1X critical speeds."""
    import numpy as np

    from .modes import campbell, critical_speeds_1x
    from .plots import campbell_figure
    from .rotor import build_rotor

    try:
        speeds = [float(s) for s in speeds_rpm.split(",") if s.strip()]
    except ValueError:
        raise ConfigError(
            f"--speeds-rpm = {speeds_rpm!r}: expected numbers separated by commas"
        ) from None
    if not speeds or any(s < 0 for s in speeds):
        raise ConfigError(f"--speeds-rpm = {speeds_rpm!r}: needs speeds >= 0")
    if support_stiffness is not None and support_stiffness <= 0:
        raise ConfigError(f"--support-stiffness = {support_stiffness!r}: must be > 0 N/m")
    p = _load(params, {})
    rotor = build_rotor(p)
    nodes = tuple(b.node for b in p.bearings)
    sets = campbell(rotor, speeds, nodes, support_stiffness, n_modes)
    top = max(max(speeds), p.rotor.speed_rpm) * 1.2 or 30000.0
    crit = critical_speeds_1x(rotor, nodes, support_stiffness, max_rpm=10 * top)
    dense = campbell(rotor, list(np.linspace(0.0, top, 41)), nodes, support_stiffness, n_modes)
    campbell_figure(np.linspace(0.0, top, 41), dense, crit, campbell_png)
    sup = "free-free" if not support_stiffness else f"{support_stiffness:.3g} N/m at the TDB nodes"
    typer.echo(f"Rotor modes ({sup}), rigid-body zeros left out:")
    for m in sets:
        fl = ", ".join(
            f"{f:.1f} Hz {w[0].upper()}" for f, w in zip(m.frequencies_hz, m.whirl, strict=True)
        )
        typer.echo(f"  {m.speed_rpm:>8.0f} r/min: {fl}")
    typer.echo("  (F forward, B backward whirl)")
    typer.echo(
        "1X critical speeds (forward): " + ", ".join(f"{c:.0f} r/min" for c in crit["forward"])
    )
    typer.echo(
        "1X critical speeds (backward): " + ", ".join(f"{c:.0f} r/min" for c in crit["backward"])
    )
    typer.echo(f"Campbell diagram: {campbell_png}")
    if json_file is not None:
        data = {
            "speeds_rpm": speeds,
            "support_stiffness_N_m": support_stiffness,
            "modes": [
                {
                    "speed_rpm": m.speed_rpm,
                    "frequencies_hz": [float(f) for f in m.frequencies_hz],
                    "whirl": list(m.whirl),
                }
                for m in sets
            ],
            "critical_speeds_1x_rpm": crit,
        }
        json_file.write_text(json.dumps(data, indent=2) + "\n")
        typer.echo(f"JSON: {json_file}")


from .cli_sweep import register as _register_sweep  # noqa: E402

_register_sweep(app)


def main() -> None:
    """Console entry point: one-line errors, non-zero exit codes, no tracebacks."""
    try:
        app(standalone_mode=False)
    except DropSimError as exc:
        print(f"drop-sim: error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        print("drop-sim: interrupted", file=sys.stderr)
        sys.exit(130)
    except Exception as exc:
        # click's exceptions, from the click that typer bundles (typer._click) or the
        # installed one: matched by behaviour, not by class
        name = type(exc).__name__
        code = getattr(exc, "exit_code", None)
        if name == "NoArgsIsHelpError" and hasattr(exc, "show"):
            exc.show()
            sys.exit(0)
        if hasattr(exc, "format_message") and code is not None:
            print(f"drop-sim: error: {exc.format_message()} (see drop-sim --help)", file=sys.stderr)
            sys.exit(code)
        if name == "Exit":
            sys.exit(code or 0)
        if name == "Abort":
            print("drop-sim: aborted", file=sys.stderr)
            sys.exit(1)
        raise


if __name__ == "__main__":
    main()
