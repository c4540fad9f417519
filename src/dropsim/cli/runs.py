"""``drop-sim drop``, ``fly`` and ``replay``: fill a ``Case``, run it through
``dropsim.pipeline.run_drop``, print the summary."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from ..errors import ConfigError, DropSimError
from ..figure_worker import discard_early, start_early
from ._app import app
from ._common import (
    OutOpt,
    ParamsOpt,
    RotorOpt,
    _checked,
    _default_out,
    _named_by_flag,
    _offset,
    _progress,
    check_out,
)

AmbOpt = Annotated[
    bool,
    typer.Option(
        "--amb",
        help="Levitate the rotor on its AMBs from the start of the run ([amb] section); the "
        "AMB fails at --fail-at or by saturation.",
    ),
]
FailureOpt = Annotated[
    str,
    typer.Option(
        "--failure",
        help="Timed failure with --amb: power_loss (coils discharge through L/R) or "
        "controller (outputs frozen).",
    ),
]
RelevitateOpt = Annotated[
    bool,
    typer.Option(
        "--relevitate",
        help="With --amb and the power kept, the controller keeps acting after a touchdown "
        "(without it the AMB protection switches the AMBs off).",
    ),
]
CoastDownOpt = Annotated[
    bool,
    typer.Option(
        "--coast-down",
        help="The rotor speed is a state after the failure: it slows under the touchdown "
        "bearings' friction until --duration or --min-speed-rpm.",
    ),
]
MinSpeedOpt = Annotated[
    float | None,
    typer.Option(
        "--min-speed-rpm",
        help="With --coast-down, end the run below this speed, r/min "
        "[default: coast_down.min_speed_rpm].",
    ),
]
LevitateFromOpt = Annotated[
    float | None,
    typer.Option(
        "--levitate-from",
        help="With --amb, the flight (record) time the levitated phase starts at, s "
        "[default: its first frame].",
    ),
]


def _event(amb, fail_at, failure, relevitate, coast_down, levitate_from=None):
    """The event options of a run (``dropsim.event.EventOptions``); ``fail_at`` is on the
    run's clock (drop) or None (fly, replay: the motion carries it)."""
    from ..event import EventOptions

    return EventOptions(
        amb=amb,
        fail_at_s=fail_at,
        failure=failure,
        relevitate=relevitate,
        coast_down=coast_down,
        levitate_from_s=levitate_from,
    )


def _min_speed(overrides: dict, min_speed_rpm: float | None, coast_down: bool) -> dict:
    if min_speed_rpm is not None and not coast_down:
        raise ConfigError(
            f"--min-speed-rpm {min_speed_rpm:g}: needs --coast-down (without it the rotor "
            "speed is constant)"
        )
    if min_speed_rpm is not None:
        overrides = {**overrides, "coast_down.min_speed_rpm": min_speed_rpm}
    return overrides


def _drop_motion(maneuver, nz, roll_rate, yaw_rate, pitch_rate, lateral_g):
    """The casing motion of a ``drop`` run: a maneuver file, the quick flags, or fixed base."""
    from ..case import FixedBase, Ideal, Quick

    quick = {
        "--roll-rate": roll_rate,
        "--yaw-rate": yaw_rate,
        "--pitch-rate": pitch_rate,
        "--lateral-g": lateral_g,
    }
    given = [k for k, v in quick.items() if v is not None]
    if maneuver is not None:
        if given or nz is not None:
            flags = ", ".join(given or ["--nz"])
            raise ConfigError(f"--maneuver {maneuver}: cannot be combined with {flags}")
        return Ideal(str(maneuver))
    if given:
        return Quick(
            nz=nz,
            roll_rate=roll_rate or 0.0,
            yaw_rate=yaw_rate or 0.0,
            pitch_rate=pitch_rate or 0.0,
            lateral_g=lateral_g or 0.0,
        )
    return FixedBase()


def _figures_early(figures: bool) -> None:
    """With figures: the figure worker starts importing matplotlib now, while this command
    imports the solver and loads its kernels (``figure_worker.start_early``). The command
    is wrapped in ``_ends_early_worker``."""
    if figures:
        start_early()


def _ends_early_worker(command: Callable[..., None]) -> Callable[..., None]:
    """``command`` ends the figure worker it started early if no run took it, whatever it
    raised (a bad option, a missing script, a failed flight)."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        try:
            command(*args, **kwargs)
        finally:
            discard_early()

    return wrapper


def _run(case, out: Path | None, kind: str, overwrite: bool, figures: bool) -> None:
    """Check, resolve, solve, write and print one case (drop, fly, replay)."""
    from ..pipeline import Progress, run_drop

    _checked(case)
    out = out or _default_out(kind)
    check_out(out, overwrite)
    bars: dict = {}

    def flight_cb(t: float, total: float) -> None:
        if "flight" not in bars:
            prog, cb = _progress("flight")
            prog.start()
            bars["flight"] = (prog, cb)
        bars["flight"][1](t, total)

    def before_solve(resolved, warnings) -> None:
        if "flight" in bars:
            bars.pop("flight")[0].stop()
        rec = resolved.flight
        if rec is not None:
            from ..pipeline import flight_facts

            at = flight_facts(rec)["at_failure"]
            typer.echo(
                f"AMB failure at {rec.fail_at_s:.3f} s: Nz {at['nz_g']:.3f} g, Mach "
                f"{at['mach']:.3f}, altitude {at['altitude_m']:.0f} m, bank "
                f"{at['bank_deg']:.1f} deg, sideslip {at['sideslip_deg']:.2f} deg"
            )
        for w in warnings:
            typer.echo(f"warning: {w}", err=True)
        prog, cb = _progress("drop")
        prog.start()
        bars["drop"] = (prog, cb)

    def drop_cb(done: int, total: int) -> None:
        bars["drop"][1](done, total)

    try:
        run = run_drop(
            case,
            out,
            overwrite=overwrite,
            figures=figures,
            progress=Progress(flight=flight_cb, drop=drop_cb),
            before_solve=before_solve,
        )
    except DropSimError as exc:
        raise _named_by_flag(exc, case) from None
    finally:
        for prog, _ in bars.values():
            prog.stop()
    from ..summary_view import print_summary

    print_summary(run.summary, run.folder)


@app.command()
@_ends_early_worker
def drop(
    params: ParamsOpt = None,
    rotor: RotorOpt = None,
    speed_rpm: Annotated[
        float | None, typer.Option(help="Rotor speed, r/min [default: rotor.speed_rpm].")
    ] = None,
    mu: Annotated[
        float | None,
        typer.Option(help="Friction coefficient, - [default: contact.friction_coefficient]."),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(help="Simulated time after release, s [default: solver.duration_s]."),
    ] = None,
    dt: Annotated[float | None, typer.Option(help="Time step, s [default: solver.dt_s].")] = None,
    maneuver: Annotated[
        str | None,
        typer.Option(
            help="Idealised maneuver: a TOML file or a shipped name (ideal_turn_3g_yaw1)."
        ),
    ] = None,
    nz: Annotated[
        float | None, typer.Option(help="Load factor n (f_z = n g), - [default: load.load_factor].")
    ] = None,
    roll_rate: Annotated[float | None, typer.Option(help="Constant roll rate w_x, rad/s.")] = None,
    pitch_rate: Annotated[
        float | None, typer.Option(help="Constant pitch rate w_y, rad/s.")
    ] = None,
    yaw_rate: Annotated[float | None, typer.Option(help="Constant yaw rate w_z, rad/s.")] = None,
    lateral_g: Annotated[float | None, typer.Option(help="Lateral specific force f_y, g.")] = None,
    amb: AmbOpt = False,
    fail_at: Annotated[
        float | None,
        typer.Option(
            "--fail-at",
            help="With --amb: the AMB's timed failure, s from the start of the levitated "
            "phase [default: none, only saturation ends levitation].",
        ),
    ] = None,
    failure: FailureOpt = "power_loss",
    relevitate: RelevitateOpt = False,
    coast_down: CoastDownOpt = False,
    min_speed_rpm: MinSpeedOpt = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Drop the rotor onto its touchdown bearings (AMB failure at t = 0) and write a run folder.

    The casing is fixed (n = 1) unless a maneuver file or quick flags say otherwise. Defaults
    come from the parameters (drop-sim params prints them with their sources). With --amb the
    rotor starts levitated and --duration counts from the start of the levitated phase."""
    _figures_early(figures)
    from ..case import Case

    overrides = {
        "rotor.speed_rpm": speed_rpm,
        "contact.friction_coefficient": mu,
        "solver.dt_s": dt,
        "load.load_factor": nz,
    }
    case = Case(
        motion=_drop_motion(maneuver, nz, roll_rate, yaw_rate, pitch_rate, lateral_g),
        params_file=None if params is None else str(params),
        rotor=rotor,
        overrides=_min_speed(
            {k: v for k, v in overrides.items() if v is not None}, min_speed_rpm, coast_down
        ),
        duration_s=duration,
        event=_event(amb, fail_at, failure, relevitate, coast_down),
    )
    _run(case, out, "drop", overwrite, figures)


@app.command()
@_ends_early_worker
def fly(
    script: Annotated[
        str, typer.Argument(help="JSBSim script: a shipped name (turn_3g.xml) or a path.")
    ],
    fail_at: Annotated[
        float | None,
        typer.Option(help="AMB failure time in the flight, s [default: the script's]."),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(help="Simulated drop after the failure, s [default: solver.duration_s]."),
    ] = None,
    params: ParamsOpt = None,
    rotor: RotorOpt = None,
    installation: Annotated[
        Path | None,
        typer.Option(help="Engine installation TOML [default: aircraft/f16_engine.toml]."),
    ] = None,
    jsbsim_csv: Annotated[
        Path | None,
        typer.Option(help="Also have JSBSim write its own CSV output of the flight here."),
    ] = None,
    engine: Annotated[
        int | None,
        typer.Option(
            help="Engine whose location and orientation give the casing frame "
            "[default: the installation's, else 0]."
        ),
    ] = None,
    mount_offset: Annotated[
        str | None,
        typer.Option(
            help="Engine point from the CG in body axes (X fwd, Y right, Z down), m: x,y,z "
            "(overrides the engine location)."
        ),
    ] = None,
    aircraft_dir: Annotated[
        Path | None,
        typer.Option(
            help="Folder with the aircraft (NAME/NAME.xml) when it is not one of JSBSim's."
        ),
    ] = None,
    amb: AmbOpt = False,
    failure: FailureOpt = "power_loss",
    relevitate: RelevitateOpt = False,
    coast_down: CoastDownOpt = False,
    min_speed_rpm: MinSpeedOpt = None,
    levitate_from: LevitateFromOpt = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Fly a maneuver with JSBSim, fail the AMB in flight, drop the rotor, write a run folder.

    Until the failure the rotor is levitated at the bearing centres (on its unbalance orbit);
    from the failure on it feels the flown casing motion at the engine reference point. With
    --amb the rotor flies the maneuver on its AMBs from the flight's first frame (or
    --levitate-from) in the same solution; --fail-at then times the AMB's failure (without it
    only saturation ends levitation) and --duration counts after the failure."""
    _figures_early(figures)
    from ..case import Case, Flown
    from ..flight import plan_flight

    case = Case(
        motion=Flown(
            script,
            fail_at_s=fail_at,
            installation=None if installation is None else str(installation),
            jsbsim_csv=None if jsbsim_csv is None else str(jsbsim_csv),
            engine=engine,
            mount_offset_m=_offset(mount_offset),
            aircraft_dir=None if aircraft_dir is None else str(aircraft_dir),
        ),
        params_file=None if params is None else str(params),
        rotor=rotor,
        overrides=_min_speed({}, min_speed_rpm, coast_down),
        duration_s=duration,
        event=_event(amb, None, failure, relevitate, coast_down, levitate_from),
    )
    p = _checked(case)
    # script, installation and failure time are checked before any progress bar starts
    m = case.motion
    assert isinstance(m, Flown)
    plan_flight(
        script,
        fail_at,
        p.solver.duration_s,
        installation,
        engine=m.engine,
        mount_offset=m.mount_offset_m,
        aircraft_dir=m.aircraft_dir,
    )
    _run(case, out, "fly", overwrite, figures)


@app.command()
@_ends_early_worker
def replay(
    file: Annotated[
        Path, typer.Argument(help="Recorded flight: canonical CSV/Parquet or JSBSim CSV.")
    ],
    fail_at: Annotated[
        float | None, typer.Option(help="AMB failure time in the record, s [default: its start].")
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(help="Simulated drop after the failure, s [default: solver.duration_s]."),
    ] = None,
    mount_offset: Annotated[
        str | None,
        typer.Option(
            help="Engine point from the CG in body axes (X fwd, Y right, Z down), m: x,y,z. "
            "Needed for records at the CG."
        ),
    ] = None,
    params: ParamsOpt = None,
    rotor: RotorOpt = None,
    amb: AmbOpt = False,
    failure: FailureOpt = "power_loss",
    relevitate: RelevitateOpt = False,
    coast_down: CoastDownOpt = False,
    min_speed_rpm: MinSpeedOpt = None,
    levitate_from: LevitateFromOpt = None,
    out: OutOpt = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing run folder.")] = False,
    figures: Annotated[bool, typer.Option(help="Write PNG figures.")] = True,
) -> None:
    """Drop the rotor under a recorded flight profile (resampled to the solver grid).

    JSBSim's own CSV output begins with the untrimmed state at t = 0; give --fail-at inside
    the flight. For records at the CG, --mount-offset is the engine reference point from the
    CG (summary.json of a fly run gives it as flight.mount_offset_m)."""
    _figures_early(figures)
    from ..case import Case, Recorded

    offset = _offset(mount_offset)
    if file.is_dir():
        hint = file / "profile.parquet"
        tip = f" (a run folder: replay {hint})" if hint.is_file() else ""
        raise ConfigError(f"{file}: is a folder, not a profile file{tip}")
    case = Case(
        motion=Recorded(str(file), fail_at_s=fail_at, mount_offset_m=offset),
        params_file=None if params is None else str(params),
        rotor=rotor,
        overrides=_min_speed({}, min_speed_rpm, coast_down),
        duration_s=duration,
        event=_event(amb, None, failure, relevitate, coast_down, levitate_from),
    )
    _run(case, out, "replay", overwrite, figures)
