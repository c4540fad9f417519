"""Parameter sweeps, Monte Carlo studies and maneuver envelopes: many drops, one row each.

A sweep is a TOML spec that names its axes by dotted keys. It is expanded into cases; every
case is one ``(Params, ManeuverProfile)`` pair run by ``simulate`` and reduced to one summary
row. Rows are written one Parquet file per case as the cases finish, so a sweep that is killed
resumes where it stopped, and a case that fails is recorded with its error.

Spec format
-----------
::

    [sweep]
    name = "friction_speed_grid"  # names the default output folder runs/sweep-NAME
    kind = "grid"                 # "grid" | "monte_carlo" | "envelope"
    duration_s = 0.2              # simulated drop per case, s (sets params.solver.duration_s)
    params_file = "my.toml"       # optional parameter file, relative to the spec
    samples = 200                 # monte_carlo only: number of cases
    seed = 1                      # monte_carlo only (required): reproducible draws

    [fixed]                       # settings shared by every case
    "profile.nz" = 3.0

    [axes]                        # grid: the cartesian product; monte_carlo: one draw each
    "params.contact.friction_coefficient" = [0.1, 0.2, 0.3]
    "params.rotor.speed_rpm" = { start = 12000.0, stop = 24000.0, num = 5 }
    # monte_carlo only:
    "profile.yaw_rate" = { distribution = "uniform", low = 0.0, high = 1.5 }
    "params.contact.friction_coefficient" = { distribution = "normal", mean = 0.2,
                                              std = 0.03, low = 0.0 }

Keys (quote a key that holds brackets; unquoted dotted keys also work):

- ``params.<key path>``: any parameter of ``load_params`` (``params.rotor.speed_rpm``,
  ``params.contact.friction_coefficient``). ``params.bearings.clearance_mm`` sets every
  bearing, ``"params.bearings[1].clearance_mm"`` one of them (also ``rotor.disks``).
- ``profile.nz | roll_rate | yaw_rate | pitch_rate | lateral_g``: the constant maneuver of
  ``quick_profile`` (n, -; rates, rad/s; lateral specific force, g). Unset ones are 0 (n: the
  parameter file's ``load.load_factor``); gravity is ``load.gravity_m_s2``.
- ``profile.maneuver``: an idealised maneuver TOML (shipped name or path), cut to the duration.
- ``flight.script`` and ``flight.fail_at`` (s): a JSBSim script, flown once in the parent
  process; each case drops at ``fail_at`` along that flight (``record.profile.shifted``).
- With no profile or flight key, the casing is fixed with ``load.load_factor``.

Axis values: a list (grid: its values; monte_carlo: a uniform choice among them),
``{start, stop, num}`` (grid: ``numpy.linspace``), or for monte_carlo a distribution:
``{distribution = "uniform", low, high}`` or ``{distribution = "normal", mean, std}``, the
latter optionally truncated to ``[low, high]`` by redrawing. Each monte_carlo axis draws from
its own generator seeded by ``(seed, crc32(key))``, so adding an axis leaves the others' draws
unchanged. ``kind = "envelope"`` replaces ``[axes]`` by ``[envelope]`` with ``nz``,
``yaw_rate`` and ``pitch_rate`` (grid values): the cases are the (n, yaw rate) grid at zero
pitch rate and the (n, pitch rate) grid at zero yaw rate (shared cases run once).

Everything is validated before any case runs: unknown tables or keys, an unknown parameter,
an empty range, a bad value for a parameter (every case's ``Params`` is built), a maneuver that
does not exist, a failure time outside the flight. The error is one line naming spec file and key.

Output folder
-------------
``plan.json`` (the spec and every case: id, index, settings), ``cases/<case_id>.parquet``
(one row per finished case, written to a hidden temporary name and renamed; the folder is a
Parquet dataset, ``pandas.read_parquet(OUT / "cases")`` reads the rows so far), and at the end
``results.parquet`` (all rows, sorted by case id; only deterministic columns: the same spec
gives the same values on any runner, run after run) and ``timings.parquet`` (case wall time
and worker, which vary). A case id is a hash of the case's resolved parameters, profile and
settings: a rerun skips every case whose file exists (``retry_failed`` reruns failed ones).
``sweep.json`` holds the counts and the last run's runner and rate; the CLI adds
``figures/*.png`` and, for an envelope, ``envelope.json`` (``save_envelope``).

Runners: ``workers = 1`` runs in this process; more use a local ``spawn`` process pool
(default ``os.cpu_count()`` workers; each worker imports drop-sim afresh, about 1 s, so a
script that calls ``run_sweep`` needs the ``if __name__ == "__main__":`` guard);
``scheduler = "tcp://host:port"`` submits the same top-level ``run_case`` to a Dask
distributed cluster, whose workers need drop-sim installed.
The parent writes every row, so the cluster's workers need no shared file system.

Margins (``margin_C0`` and ``hertz_stress_Pa`` columns, see ``hertz_line_stress``): the
static safety factor s0 = C0 / P0 of ISO 76, with C0 the basic static load rating
``bearings.static_load_rating_N`` and P0 the peak normal contact force of the drop; and, as a
second criterion, the Hertz line-contact stress of the journal on the inner-ring bore against
4 000 MPa (ISO 76's C0 stress for roller bearings).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import re
import socket
import time
import tomllib
import zlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ConfigError, DropSimError
from .maneuver import ManeuverProfile
from .params import Params, load_params
from .results import REGIMES as WHIRL_REGIMES

#: Bump when the row layout changes: it is part of every case id, so old rows are not reused.
ROW_VERSION = 1
KINDS = ("grid", "monte_carlo", "envelope")
SPEC_TABLES = ("sweep", "fixed", "axes", "envelope")
SWEEP_KEYS = ("name", "kind", "duration_s", "params_file", "samples", "seed")
QUICK_KEYS = ("nz", "roll_rate", "yaw_rate", "pitch_rate", "lateral_g")
PROFILE_KEYS = (*QUICK_KEYS, "maneuver")
FLIGHT_KEYS = ("script", "fail_at")
ENVELOPE_AXES = {
    "nz": "profile.nz",
    "yaw_rate": "profile.yaw_rate",
    "pitch_rate": "profile.pitch_rate",
}
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std", "low", "high")}
_RANGE_KEYS = ("start", "stop", "num")
_LEAF_KEYS = {"start", "stop", "num", "distribution", "low", "high", "mean", "std"}
MAX_CASES = 100_000

#: ISO 76:2006, basic static load rating: the contact stress at the most heavily loaded
#: rolling element that defines C0 is 4 000 MPa for roller bearings (line contact),
#: 4 200 MPa for other ball bearings and 4 600 MPa for self-aligning ball bearings.
ISO76_ROLLER_STRESS_PA = 4.0e9

#: Per-bearing summary fields in each row (column ``<bearing name>_<field>``).
BEARING_FLOAT_FIELDS = (
    "peak_normal_force_N",
    "peak_normal_force_time_s",
    "max_penetration_m",
    "peak_friction_force_N",
    "first_contact_s",
    "contact_fraction",
    "max_ring_speed_rad_s",
    "final_ring_speed_rad_s",
    "static_load_rating_N",
    "margin_C0",
    "hertz_stress_Pa",
    "margin_hertz",
)
BEARING_STR_FIELDS = ("dominant_regime", "final_regime")
#: Columns that describe the run, not the result: kept out of results.parquet.
TIMING_COLUMNS = ("case_wall_s", "worker")

ProgressFn = Callable[[int, int, int], None]  # (cases done, cases total, cases failed)


# =================================================================================== spec
@dataclass(frozen=True)
class Axis:
    """One swept setting: explicit ``values`` (grid, or choice in monte_carlo) or a
    ``distribution`` with its ``args`` (monte_carlo)."""

    key: str
    values: tuple[Any, ...] = ()
    distribution: str | None = None
    args: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class SweepSpec:
    source: str
    name: str
    kind: str
    duration_s: float | None
    params_file: Path | None
    samples: int | None
    seed: int | None
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    base_dir: Path = field(default=Path("."), compare=False)

    @property
    def keys(self) -> tuple[str, ...]:
        """All setting keys, fixed first, in spec order."""
        return tuple(k for k, _ in self.fixed) + tuple(a.key for a in self.axes)

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "name": self.name,
            "kind": self.kind,
            "duration_s": self.duration_s,
            "params_file": None if self.params_file is None else str(self.params_file),
            "samples": self.samples,
            "seed": self.seed,
            "fixed": dict(self.fixed),
            "axes": {
                a.key: (
                    list(a.values)
                    if a.distribution is None
                    else {"distribution": a.distribution, **dict(a.args)}
                )
                for a in self.axes
            },
        }


def _bad(source: str, where: str, value: Any, why: str) -> ConfigError:
    return ConfigError(f"{source}: {where} = {value!r}: {why}")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _flatten(source: str, table: str, tree: dict[str, Any], leaf_tables: bool) -> list:
    """[(dotted key, value)] of a TOML table whose keys may be quoted ("a.b") or nested
    (a.b = ...). With ``leaf_tables`` a table holding start/stop/num or distribution keys is
    a value, not a nesting level."""
    out: list[tuple[str, Any]] = []

    def walk(prefix: str, node: dict[str, Any]) -> None:
        for k, v in node.items():
            key = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict) and not (leaf_tables and _LEAF_KEYS & set(v)):
                if not v:
                    raise _bad(source, f"{table}.{key}", v, "empty table")
                walk(key, v)
            else:
                out.append((key, v))

    walk("", tree)
    return out


def _check_key(source: str, where: str, key: str) -> None:
    head, _, rest = key.partition(".")
    if head == "params" and rest:
        return  # checked against the parameter tree in plan_sweep
    if head == "profile" and rest in PROFILE_KEYS:
        return
    if head == "flight" and rest in FLIGHT_KEYS:
        return
    raise ConfigError(
        f"{source}: {where}: unknown setting {key!r} (allowed: params.<parameter key path>, "
        f"{', '.join('profile.' + k for k in PROFILE_KEYS)}, "
        f"{', '.join('flight.' + k for k in FLIGHT_KEYS)})"
    )


def _scalar(source: str, where: str, v: Any) -> Any:
    if isinstance(v, bool) or isinstance(v, str) or _is_number(v):
        if isinstance(v, float) and not math.isfinite(v):
            raise _bad(source, where, v, "must be finite")
        return v
    raise _bad(source, where, v, "must be a number, string or boolean")


def _axis(source: str, key: str, raw: Any, kind: str) -> Axis:
    where = f"axes.{key}" if kind != "envelope" else f"envelope.{key}"
    if isinstance(raw, list):
        if not raw:
            raise _bad(source, where, raw, "empty range (no values)")
        values = tuple(_scalar(source, f"{where}[{i}]", v) for i, v in enumerate(raw))
        kinds = {("number" if _is_number(v) else type(v).__name__) for v in values}
        if len(kinds) > 1:
            raise _bad(source, where, raw, "mixes value types")
        if len(set(values)) != len(values):
            raise _bad(source, where, raw, "repeats a value")
        return Axis(key, values)
    if not isinstance(raw, dict):
        raise _bad(source, where, raw, "must be a list, {start, stop, num} or a distribution")
    if "distribution" in raw:
        dist = raw["distribution"]
        if kind != "monte_carlo":
            raise _bad(source, where, raw, 'a distribution needs sweep.kind = "monte_carlo"')
        if dist not in DISTRIBUTIONS:
            raise _bad(
                source, f"{where}.distribution", dist, f"must be one of {list(DISTRIBUTIONS)}"
            )
        allowed = DISTRIBUTIONS[dist]
        args = {}
        for k, v in raw.items():
            if k == "distribution":
                continue
            if k not in allowed:
                raise _bad(
                    source, f"{where}.{k}", v, f"unknown key (allowed: {', '.join(allowed)})"
                )
            if not _is_number(v) or not math.isfinite(v):
                raise _bad(source, f"{where}.{k}", v, "must be a finite number")
            args[k] = float(v)
        need = ("low", "high") if dist == "uniform" else ("mean", "std")
        for k in need:
            if k not in args:
                raise ConfigError(f"{source}: {where}.{k}: missing key for {dist}")
        if dist == "uniform" and not args["high"] > args["low"]:
            raise _bad(source, where, raw, "empty range (needs high > low)")
        if dist == "normal":
            if not args["std"] > 0:
                raise _bad(source, f"{where}.std", args["std"], "must be > 0")
            lo, hi = args.get("low", -math.inf), args.get("high", math.inf)
            if not hi > lo:
                raise _bad(source, where, raw, "empty range (needs high > low)")
        return Axis(key, distribution=dist, args=tuple(sorted(args.items())))
    unknown = set(raw) - set(_RANGE_KEYS)
    if unknown:
        k = sorted(unknown)[0]
        raise _bad(
            source, f"{where}.{k}", raw[k], f"unknown key (allowed: {', '.join(_RANGE_KEYS)})"
        )
    if kind == "monte_carlo":
        raise _bad(source, where, raw, "monte_carlo axes take a list or a distribution")
    for k in _RANGE_KEYS:
        if k not in raw:
            raise ConfigError(f"{source}: {where}.{k}: missing key")
    start, stop, num = raw["start"], raw["stop"], raw["num"]
    for k, v in (("start", start), ("stop", stop)):
        if not _is_number(v) or not math.isfinite(v):
            raise _bad(source, f"{where}.{k}", v, "must be a finite number")
    if isinstance(num, bool) or not isinstance(num, int):
        raise _bad(source, f"{where}.num", num, "must be an integer")
    if num < 1:
        raise _bad(source, f"{where}.num", num, "empty range (needs num >= 1)")
    if num > 1 and start == stop:
        raise _bad(source, where, raw, "empty range (start == stop with num > 1)")
    return Axis(key, tuple(float(v) for v in np.linspace(float(start), float(stop), num)))


def spec_from_dict(
    tree: dict[str, Any], source: str = "<spec>", base_dir: Path | None = None
) -> SweepSpec:
    """Validate a parsed spec (see the module docstring); errors name ``source`` and key."""
    for k in tree:
        if k not in SPEC_TABLES:
            raise _bad(source, k, tree[k], f"unknown table (allowed: {', '.join(SPEC_TABLES)})")
    head = tree.get("sweep")
    if not isinstance(head, dict):
        raise ConfigError(f"{source}: [sweep]: missing table (name, kind, ...)")
    for k, v in head.items():
        if k not in SWEEP_KEYS:
            raise _bad(source, f"sweep.{k}", v, f"unknown key (allowed: {', '.join(SWEEP_KEYS)})")
    name = head.get("name", Path(source).stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise _bad(source, "sweep.name", name, "must be a name of letters, digits, _ . -")
    kind = head.get("kind", "grid")
    if kind not in KINDS:
        raise _bad(source, "sweep.kind", kind, f"must be one of {list(KINDS)}")
    duration = head.get("duration_s")
    if duration is not None and (not _is_number(duration) or not duration > 0):
        raise _bad(source, "sweep.duration_s", duration, "must be a number > 0 (s)")
    base_dir = base_dir or Path(".")
    pfile = head.get("params_file")
    if pfile is not None:
        if not isinstance(pfile, str):
            raise _bad(source, "sweep.params_file", pfile, "must be a path")
        pfile = _relative(base_dir, pfile)
        if not pfile.is_file():
            raise _bad(source, "sweep.params_file", str(pfile), "no such parameter file")
    samples, seed = head.get("samples"), head.get("seed")
    if kind == "monte_carlo":
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise _bad(source, "sweep.samples", samples, "monte_carlo needs an integer >= 1")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise _bad(source, "sweep.seed", seed, "monte_carlo needs an integer seed >= 0")
    else:
        for k, v in (("samples", samples), ("seed", seed)):
            if v is not None:
                raise _bad(source, f"sweep.{k}", v, 'only for kind = "monte_carlo"')

    fixed_raw = tree.get("fixed", {})
    if not isinstance(fixed_raw, dict):
        raise _bad(source, "fixed", fixed_raw, "must be a table")
    fixed = []
    for key, v in _flatten(source, "fixed", fixed_raw, leaf_tables=False):
        _check_key(source, f"fixed.{key}", key)
        fixed.append((key, _scalar(source, f"fixed.{key}", v)))

    if kind == "envelope":
        if "axes" in tree:
            raise _bad(
                source, "axes", tree["axes"], 'kind = "envelope" takes [envelope], not [axes]'
            )
        env = tree.get("envelope")
        if not isinstance(env, dict):
            raise ConfigError(f"{source}: [envelope]: missing table (nz, yaw_rate, pitch_rate)")
        axes = []
        for k, v in env.items():
            if k not in ENVELOPE_AXES:
                raise _bad(
                    source, f"envelope.{k}", v, f"unknown key (allowed: {', '.join(ENVELOPE_AXES)})"
                )
        for k, key in ENVELOPE_AXES.items():
            if k not in env:
                raise ConfigError(f"{source}: envelope.{k}: missing key")
            ax = _axis(source, k, env[k], kind)
            if not all(_is_number(v) for v in ax.values):
                raise _bad(source, f"envelope.{k}", env[k], "must be numbers")
            axes.append(Axis(key, tuple(float(v) for v in ax.values)))
    else:
        if "envelope" in tree:
            raise _bad(source, "envelope", tree["envelope"], 'only for kind = "envelope"')
        axes_raw = tree.get("axes")
        if not isinstance(axes_raw, dict) or not axes_raw:
            raise ConfigError(f"{source}: [axes]: missing or empty table (no swept setting)")
        axes = []
        for key, v in _flatten(source, "axes", axes_raw, leaf_tables=True):
            _check_key(source, f"axes.{key}", key)
            axes.append(_axis(source, key, v, kind))
    keys = [k for k, _ in fixed] + [a.key for a in axes]
    for k in keys:
        if keys.count(k) > 1:
            raise ConfigError(f"{source}: {k}: set twice (in [fixed] and as an axis)")
    if duration is not None and "params.solver.duration_s" in keys:
        raise ConfigError(
            f"{source}: params.solver.duration_s: give either it or sweep.duration_s, not both"
        )
    _check_profile_keys(source, keys)
    return SweepSpec(
        source=source,
        name=name,
        kind=kind,
        duration_s=None if duration is None else float(duration),
        params_file=pfile,
        samples=samples,
        seed=seed,
        fixed=tuple(fixed),
        axes=tuple(axes),
        base_dir=base_dir,
    )


def _check_profile_keys(source: str, keys: Sequence[str]) -> None:
    quick = [k for k in keys if k in {f"profile.{q}" for q in QUICK_KEYS}]
    man = "profile.maneuver" in keys
    flight = [k for k in keys if k.startswith("flight.")]
    groups = [
        g
        for g, on in (
            ("profile quick keys", quick),
            ("profile.maneuver", man),
            ("flight.*", flight),
        )
        if on
    ]
    if len(groups) > 1:
        raise ConfigError(f"{source}: {' and '.join(groups)}: one casing-motion source per sweep")
    if "flight.fail_at" in keys and "flight.script" not in keys:
        raise ConfigError(f"{source}: flight.fail_at: needs flight.script")


def _relative(base: Path, name: str) -> Path:
    p = Path(name).expanduser()
    return p if p.is_absolute() else base / p


def shipped_specs() -> list[str]:
    """Names of the example sweep specs installed with the package."""
    from importlib import resources

    folder = resources.files("dropsim.sweeps")
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".toml"))


def resolve_spec(name: str | os.PathLike[str]) -> Path:
    """An existing path as given, else a shipped spec by name (``friction_speed_grid`` or
    ``sweeps/friction_speed_grid.toml``), from any working folder."""
    from importlib import resources

    path = Path(name)
    if path.is_file():
        return path
    stem = path.name[:-5] if path.name.endswith(".toml") else path.name
    if path.parent in (Path("."), Path("sweeps")) and stem:
        entry = resources.files("dropsim.sweeps").joinpath(f"{stem}.toml")
        if entry.is_file():
            return Path(str(entry))
    raise ConfigError(
        f"{name}: no such sweep spec (shipped: {', '.join(shipped_specs()) or 'none'})"
    )


def load_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a sweep spec TOML (structure only; ``plan_sweep`` checks values).
    ``path`` may name a shipped spec."""
    path = resolve_spec(path)
    try:
        with open(path, "rb") as fh:
            tree = tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such sweep spec") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return spec_from_dict(tree, str(path), path.parent)


def envelope_spec(
    nz: Sequence[float],
    yaw_rates: Sequence[float],
    pitch_rates: Sequence[float],
    *,
    speed_rpm: float | None = None,
    duration_s: float | None = None,
    params_file: str | os.PathLike[str] | None = None,
    name: str = "envelope",
    fixed: dict[str, Any] | None = None,
) -> SweepSpec:
    """The envelope preset: (n, yaw rate) and (n, pitch rate) grids at one rotor speed."""
    tree: dict[str, Any] = {
        "sweep": {"name": name, "kind": "envelope"},
        "envelope": {"nz": list(nz), "yaw_rate": list(yaw_rates), "pitch_rate": list(pitch_rates)},
        "fixed": dict(fixed or {}),
    }
    if duration_s is not None:
        tree["sweep"]["duration_s"] = duration_s
    if params_file is not None:
        tree["sweep"]["params_file"] = str(Path(params_file).resolve())
    if speed_rpm is not None:
        tree["fixed"]["params.rotor.speed_rpm"] = speed_rpm
    return spec_from_dict(tree, "<envelope options>")


# ========================================================================= expansion
def expand(spec: SweepSpec) -> list[dict[str, Any]]:
    """The cases' settings (fixed + axis values), in a stable order. Monte Carlo settings
    carry their sample number under ``"sample"``."""
    fixed = dict(spec.fixed)
    if spec.kind == "grid":
        names = [a.key for a in spec.axes]
        return [
            {**fixed, **dict(zip(names, combo, strict=True))}
            for combo in itertools.product(*(a.values for a in spec.axes))
        ]
    if spec.kind == "envelope":
        ax = {a.key: a.values for a in spec.axes}
        n, yaw, pitch = ax["profile.nz"], ax["profile.yaw_rate"], ax["profile.pitch_rate"]
        out, seen = [], set()
        for plane in (
            [(a, b, 0.0) for b in yaw for a in n],
            [(a, 0.0, c) for c in pitch for a in n],
        ):
            for a, b, c in plane:
                if (a, b, c) in seen:
                    continue
                seen.add((a, b, c))
                out.append(
                    {**fixed, "profile.nz": a, "profile.yaw_rate": b, "profile.pitch_rate": c}
                )
        return out
    draws = {a.key: _draw(spec, a) for a in spec.axes}
    return [
        {**fixed, **{k: v[i] for k, v in draws.items()}, "sample": i}
        for i in range(spec.samples or 0)
    ]


def _draw(spec: SweepSpec, axis: Axis) -> list[Any]:
    n = spec.samples or 0
    rng = np.random.default_rng([spec.seed or 0, zlib.crc32(axis.key.encode())])
    if axis.distribution is None:
        idx = rng.integers(0, len(axis.values), n)
        return [axis.values[i] for i in idx]
    a = dict(axis.args)
    if axis.distribution == "uniform":
        return [float(v) for v in rng.uniform(a["low"], a["high"], n)]
    lo, hi = a.get("low", -math.inf), a.get("high", math.inf)
    x = rng.normal(a["mean"], a["std"], n)
    for _ in range(1000):
        bad = (x < lo) | (x > hi)
        if not bad.any():
            return [float(v) for v in x]
        x[bad] = rng.normal(a["mean"], a["std"], int(bad.sum()))
    raise ConfigError(
        f"{spec.source}: axes.{axis.key}: truncated normal: [low, high] holds almost none of "
        "the distribution (1000 redraws)"
    )


# ======================================================================= parameter keys
_SEG = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def _param_path(source: str, key: str, tree: dict[str, Any]) -> list[tuple[str, int | None]]:
    """Parse and check ``params.<path>`` against the parameter tree; returns its segments."""
    segs = []
    node: Any = tree
    parts = key.split(".")[1:]
    for i, part in enumerate(parts):
        m = _SEG.match(part)
        if m is None:
            raise ConfigError(f"{source}: {key}: bad key segment {part!r}")
        name, index = m.group(1), m.group(2)
        if isinstance(node, list):  # a list of tables without index: every entry
            node = node[0]
        if not isinstance(node, dict) or name not in node:
            where = ".".join(p for p in parts[:i]) or "<top>"
            allowed = ", ".join(node) if isinstance(node, dict) else "none (a value)"
            raise ConfigError(
                f"{source}: {key}: unknown parameter {name!r} under {where} (allowed: {allowed})"
            )
        node = node[name]
        if index is not None:
            if not isinstance(node, list) or not int(index) < len(node):
                n = len(node) if isinstance(node, list) else 0
                raise ConfigError(f"{source}: {key}: index [{index}] out of range ({n} entries)")
            node = node[int(index)]
        segs.append((name, None if index is None else int(index)))
    if isinstance(node, dict):
        raise ConfigError(f"{source}: {key}: names a table, not a value ({', '.join(node)})")
    if isinstance(node, list) and node and isinstance(node[0], dict):
        raise ConfigError(f"{source}: {key}: names a list of tables, not a value")
    return segs


def _set_path(node: Any, segs: list[tuple[str, int | None]], value: Any) -> None:
    name, index = segs[0]
    if len(segs) == 1:
        old = node[name] if index is None else node[name][index]
        if isinstance(old, int) and not isinstance(old, bool) and isinstance(value, float):
            if value.is_integer():
                value = int(value)  # an integer parameter swept by linspace
        if index is None:
            node[name] = value
        else:
            node[name][index] = value
        return
    child = node[name] if index is None else node[name][index]
    if isinstance(child, list):
        for entry in child:
            _set_path(entry, segs[1:], value)
    else:
        _set_path(child, segs[1:], value)


def apply_params(base: Params, settings: dict[str, Any], source: str = "<settings>") -> Params:
    """``base`` with the ``params.*`` settings applied (validated like a parameter file)."""
    tree = base.to_dict()
    touched = []
    for key, value in settings.items():
        if not key.startswith("params."):
            continue
        segs = _param_path(source, key, tree)
        _set_path(tree, segs, value)
        touched.append(segs[0][0])
    if not touched:
        return base
    return base.replace(**{top: tree[top] for top in dict.fromkeys(touched)})


# ============================================================================ planning
@dataclass(frozen=True)
class Task:
    """One case, everything a worker needs (picklable): ``run_case(task)`` gives its row."""

    case_id: str
    index: int
    settings: dict[str, Any]
    params: Params
    profile: ManeuverProfile


@dataclass(frozen=True)
class Plan:
    spec: SweepSpec
    tasks: tuple[Task, ...]
    setting_columns: tuple[str, ...]
    bearing_names: tuple[str, ...]
    flight: dict[str, Any] | None = None

    @property
    def ids(self) -> list[str]:
        return [t.case_id for t in self.tasks]


def _profile_hash(p: ManeuverProfile) -> str:
    h = hashlib.sha256(np.ascontiguousarray(p.table()).tobytes())
    if p.attitude is not None:
        h.update(np.ascontiguousarray(p.attitude, dtype=float).tobytes())
    h.update(p.name.encode())
    return h.hexdigest()


def case_id(params: Params, profile: ManeuverProfile, settings: dict[str, Any]) -> str:
    """Stable id of a case: a hash of its resolved parameters, profile and settings."""
    blob = json.dumps(
        {
            "row_version": ROW_VERSION,
            "params": params.to_dict(),
            "profile": _profile_hash(profile),
            "settings": settings,
        },
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def cut_profile(profile: ManeuverProfile, t_end: float) -> ManeuverProfile:
    """The profile up to ``t_end`` (keeping the first sample at or beyond it, so the solver
    interpolates the same values): a few KB per case instead of the whole flight."""
    t = profile.t
    last = int(np.searchsorted(t, t_end, side="left"))
    keep = slice(0, min(last + 1, t.size))
    att = None if profile.attitude is None else profile.attitude[keep]
    return ManeuverProfile(
        t[keep], profile.w[keep], profile.w_dot[keep], profile.f[keep], att, profile.name
    )


def _fly(spec: SweepSpec, settings_list: list[dict[str, Any]], duration: float):
    """Fly every distinct script once; validate the failure times against each flight."""
    from .errors import FlightError
    from .flight import fly

    records = {}
    scripts = dict.fromkeys(s["flight.script"] for s in settings_list)
    for script in scripts:
        if not isinstance(script, str):
            raise _bad(spec.source, "flight.script", script, "must be a script name or path")
        fails = [s.get("flight.fail_at") for s in settings_list if s["flight.script"] == script]
        for f in fails:
            if f is not None and (not _is_number(f) or not f > 0):
                raise _bad(spec.source, "flight.fail_at", f, "must be a time > 0 s in the flight")
        path = _relative(spec.base_dir, script)
        target = str(path) if path.is_file() else script
        numeric = [float(f) for f in fails if f is not None]
        try:
            rec = fly(
                target, fail_at=max(numeric) if numeric else None, duration_after_fail=duration
            )
        except FlightError as exc:
            if numeric and "failure time" in str(exc):
                raise _bad(spec.source, "flight.fail_at", max(numeric), str(exc)) from None
            raise ConfigError(f"{spec.source}: flight.script = {script!r}: {exc}") from None
        t0, t1 = float(rec.profile.t[0]), float(rec.profile.t[-1])
        for f in numeric:
            if not t0 <= f <= t1 - duration + 1e-9:
                raise _bad(
                    spec.source,
                    "flight.fail_at",
                    f,
                    f"outside the flight of {script} ([{t0:.4f}, {t1 - duration:.4f}] s "
                    f"leaves {duration:g} s of drop)",
                )
        records[script] = rec
    return records


def plan_sweep(spec: SweepSpec, *, max_cases: int = MAX_CASES) -> Plan:
    """Expand and validate every case (parameters, profiles, flight), before any case runs."""
    from .profiles_io import load_maneuver_toml, quick_profile, resolve_maneuver_toml

    src = spec.source
    try:
        base = load_params(spec.params_file)
    except ConfigError as exc:
        raise ConfigError(f"{src}: sweep.params_file: {exc}") from None
    tree = base.to_dict()
    for key in spec.keys:
        if key.startswith("params."):
            _param_path(src, key, tree)
    settings_list = expand(spec)
    if len(settings_list) > max_cases:
        raise ConfigError(f"{src}: {len(settings_list)} cases: more than the {max_cases} allowed")
    if spec.duration_s is not None:
        base = base.replace(**{"solver.duration_s": spec.duration_s})

    labels, plist = [], []
    for i, s in enumerate(settings_list):
        label = ", ".join(f"{k} = {v!r}" for k, v in s.items() if k not in dict(spec.fixed))
        try:
            plist.append(apply_params(base, s, src))
        except ConfigError as exc:
            raise ConfigError(f"{src}: case {i} ({label or 'fixed settings'}): {exc}") from None
        labels.append(label or "fixed settings")
    records = None
    if "flight.script" in spec.keys:
        records = _fly(spec, settings_list, max(p.solver.duration_s for p in plist))
    maneuvers: dict[str, Path] = {}

    tasks = []
    seen: set[str] = set()
    names: tuple[str, ...] | None = None
    for i, (s, p, label) in enumerate(zip(settings_list, plist, labels, strict=True)):
        dur = p.solver.duration_s
        g = p.load.gravity_m_s2
        try:
            if any(f"profile.{q}" in s for q in QUICK_KEYS):
                q = {k: s.get(f"profile.{k}", 0.0) for k in QUICK_KEYS}
                if "profile.nz" not in s:
                    q["nz"] = p.load.load_factor
                for k, v in q.items():
                    if not _is_number(v):
                        raise _bad(src, f"profile.{k}", v, "must be a number")
                prof = quick_profile(**q, duration_s=dur, gravity=g)
            elif "profile.maneuver" in s:
                name = s["profile.maneuver"]
                if name not in maneuvers:
                    path = _relative(spec.base_dir, str(name))
                    maneuvers[name] = resolve_maneuver_toml(path if path.is_file() else str(name))
                prof = load_maneuver_toml(maneuvers[name], {"duration_s": max(dur, 1e-3)})
            elif records is not None:
                rec = records[s["flight.script"]]
                fail = s.get("flight.fail_at", rec.fail_at_s)
                prof = cut_profile(rec.profile.shifted(float(fail)), dur)
            else:
                prof = ManeuverProfile.fixed_base(p.load.load_factor, g, dur)
        except DropSimError as exc:
            raise ConfigError(f"{src}: case {i} ({label}): {exc}") from None
        bn = tuple(b.name for b in p.bearings)
        if names is None:
            names = bn
        elif bn != names:
            raise ConfigError(f"{src}: case {i}: bearing names {bn} differ from {names}")
        cid = case_id(p, prof, s)
        if cid in seen:
            continue
        seen.add(cid)
        tasks.append(Task(cid, i, s, p, prof))
    cols = tuple(dict.fromkeys(k for s in settings_list for k in s))
    flight = None
    if records:
        flight = {
            k: {
                "script": str(r.script),
                # the script's own failure time, used where no flight.fail_at is set
                "fail_at_s": None if "flight.fail_at" in spec.keys else r.fail_at_s,
                "flight_end_s": float(r.profile.t[-1]),
            }
            for k, r in records.items()
        }
    return Plan(spec, tuple(tasks), cols, names or (), flight)


# ============================================================================ one case
def hertz_line_stress(
    force_N: float,
    width_m: float,
    journal_radius_m: float,
    bore_radius_m: float,
    youngs_modulus_Pa: float,
    poisson_ratio: float,
) -> float:
    """Peak Hertz pressure (Pa) of the journal pressed into the inner-ring bore, a line contact
    of length l = the bearing width (Johnson, *Contact Mechanics*, 1985, Sec. 4.2):

        p0 = sqrt(F E* / (pi l R*)),   1/R* = 1/R_journal - 1/R_bore,
        1/E* = 2 (1 - nu^2) / E        (journal and ring of the same steel).

    The bore is concave, so R* is large (1.2 m for TDB1's 17.25 mm journal in a 17.5 mm
    bore) and p0 is low. The contact half-width b = sqrt(4 F R* / (pi l E*)) then reaches
    millimetres, no longer small against R: Hertz's assumption b << R fails and p0 is an
    indicator, not a stress analysis. The stress that sets C0 is inside the rolling bearing
    (ball or roller on raceway), which this model does not resolve; the 4 000 MPa it is
    compared with is ISO 76's C0 stress for roller (line-contact) bearings.
    """
    if force_N <= 0.0:
        return 0.0
    inv_r = 1.0 / journal_radius_m - 1.0 / bore_radius_m
    if not inv_r > 0:
        raise ConfigError(
            f"Hertz line contact: journal radius {journal_radius_m} m must be below the bore "
            f"radius {bore_radius_m} m"
        )
    e_star = youngs_modulus_Pa / (2.0 * (1.0 - poisson_ratio**2))
    return math.sqrt(force_N * e_star * inv_r / (math.pi * width_m))


def dominant_regime(regimes: Sequence[str]) -> str | None:
    """The most frequent whirl regime of the windows; a tie goes to the later regime (the
    more settled state of the drop). ``results.summary``'s own ``dominant_regime`` breaks
    ties by set order, which changes with PYTHONHASHSEED from process to process, so rows
    do not use it."""
    if not regimes:
        return None
    counts = {r: regimes.count(r) for r in regimes}
    last = {r: i for i, r in enumerate(regimes)}
    return max(counts, key=lambda r: (counts[r], last[r]))


def _metrics(summ: dict[str, Any], params: Params) -> dict[str, Any]:
    row: dict[str, Any] = {}
    peaks, margins, stresses, hmargins = [], [], [], []
    r = params.rotor
    for b, brg in zip(summ["bearings"], params.bearings, strict=True):
        nm = brg.name
        F = brg_peak = float(b["peak_normal_force_N"])
        C0 = float(brg.static_load_rating_N)
        p0 = hertz_line_stress(
            F,
            brg.width_mm * 1e-3,
            brg.shaft_diameter_mm * 0.5e-3,
            brg.inner_diameter_mm * 0.5e-3,
            r.youngs_modulus_Pa,
            r.poisson_ratio,
        )
        margin = C0 / F if F > 0 else math.inf
        hmargin = ISO76_ROLLER_STRESS_PA / p0 if p0 > 0 else math.inf
        whirl = b["whirl"]
        vals = {
            "peak_normal_force_N": brg_peak,
            "peak_normal_force_time_s": b["peak_normal_force_time_s"],
            "max_penetration_m": b["max_penetration_m"],
            "peak_friction_force_N": b["peak_friction_force_N"],
            "first_contact_s": math.nan if b["first_contact_s"] is None else b["first_contact_s"],
            "contact_fraction": b["contact_fraction"],
            "max_ring_speed_rad_s": b["max_ring_speed_rad_s"],
            "final_ring_speed_rad_s": b["final_ring_speed_rad_s"],
            "static_load_rating_N": C0,
            "margin_C0": margin,
            "hertz_stress_Pa": p0,
            "margin_hertz": hmargin,
            "dominant_regime": dominant_regime([w["regime"] for w in whirl]),
            "final_regime": whirl[-1]["regime"] if whirl else None,
        }
        for k, v in vals.items():
            row[f"{nm}_{k}"] = float(v) if k in BEARING_FLOAT_FIELDS else v
        peaks.append(F)
        margins.append(margin)
        stresses.append(p0)
        hmargins.append(hmargin)
    crit = (
        int(np.argmin(margins)) if any(math.isfinite(m) for m in margins) else int(np.argmax(peaks))
    )
    row["max_peak_normal_force_N"] = max(peaks)
    row["min_margin_C0"] = min(margins)
    row["critical_bearing"] = params.bearings[crit].name
    row["max_hertz_stress_Pa"] = max(stresses)
    row["min_margin_hertz"] = min(hmargins)
    s = summ["solver"]
    row["n_steps"] = int(s["n_steps"])
    row["newton_iterations_per_step"] = float(s["newton_iterations_per_step"])
    row["substep_retries"] = int(s["substep_retries"])
    return row


def _one_line(exc: BaseException) -> str:
    text = str(exc) if isinstance(exc, DropSimError) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split()) or type(exc).__name__


def _base_row(task: Task) -> dict[str, Any]:
    return {
        "case_id": task.case_id,
        "case_index": task.index,
        **{k: v for k, v in task.settings.items()},
        "profile": task.profile.name,
        "duration_s": task.params.solver.duration_s,
    }


def error_row(task: Task, exc: BaseException | str, wall_s: float = math.nan) -> dict[str, Any]:
    """The row of a failed case: its settings, status "error" and the one-line message."""
    row = _base_row(task)
    row["status"] = "error"
    row["error"] = exc if isinstance(exc, str) else _one_line(exc)
    row["case_wall_s"] = wall_s
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def run_case(task: Task) -> dict[str, Any]:
    """Run one case and return its summary row; never raises for a failing drop (the row
    then has status "error" and the message). Top-level, so process pools can pickle it."""
    from .results import summary
    from .solver import simulate

    t0 = time.perf_counter()
    try:
        result = simulate(task.params, task.profile)
        metrics = _metrics(summary(result), task.params)
    except Exception as exc:  # a failed case is a result, the sweep goes on
        return error_row(task, exc, time.perf_counter() - t0)
    row = _base_row(task)
    row.update(status="ok", error=None, **metrics)
    row["case_wall_s"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# ======================================================================= rows on disk
def row_schema(plan: Plan):
    """The Arrow schema of every row of ``plan`` (fixed, so failed rows merge cleanly)."""
    import pyarrow as pa

    fields = [
        ("case_id", pa.string()),
        ("case_index", pa.int64()),
        ("status", pa.string()),
        ("error", pa.string()),
    ]
    for key in plan.setting_columns:
        vals = [t.settings[key] for t in plan.tasks if key in t.settings]
        if all(isinstance(v, bool) for v in vals):
            tp = pa.bool_()
        elif all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            tp = pa.int64()
        elif all(_is_number(v) for v in vals):
            tp = pa.float64()
        else:
            tp = pa.string()
        fields.append((key, tp))
    fields += [("profile", pa.string()), ("duration_s", pa.float64())]
    for nm in plan.bearing_names:
        fields += [(f"{nm}_{k}", pa.float64()) for k in BEARING_FLOAT_FIELDS]
        fields += [(f"{nm}_{k}", pa.string()) for k in BEARING_STR_FIELDS]
    fields += [
        ("max_peak_normal_force_N", pa.float64()),
        ("min_margin_C0", pa.float64()),
        ("critical_bearing", pa.string()),
        ("max_hertz_stress_Pa", pa.float64()),
        ("min_margin_hertz", pa.float64()),
        ("n_steps", pa.int64()),
        ("newton_iterations_per_step", pa.float64()),
        ("substep_retries", pa.int64()),
        ("case_wall_s", pa.float64()),
        ("worker", pa.string()),
    ]
    return pa.schema(fields)


def _write_row(cases: Path, row: dict[str, Any], schema) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    row = dict(row)
    for k, v in list(row.items()):
        if schema.field(k).type == pa.string() and v is not None and not isinstance(v, str):
            row[k] = str(v)
    table = pa.Table.from_pylist([row], schema=schema)
    final = cases / f"{row['case_id']}.parquet"
    tmp = cases / f".{row['case_id']}.{os.getpid()}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, final)
    return final


def _done_ids(cases: Path, retry_failed: bool) -> set[str]:
    import pyarrow.parquet as pq

    for stale in cases.glob(".*.tmp"):
        stale.unlink(missing_ok=True)  # a row being written when the sweep was killed
    done = set()
    for f in cases.glob("*.parquet"):
        if retry_failed:
            try:
                status = pq.read_table(f, columns=["status"]).column(0)[0].as_py()
            except Exception:  # an unreadable file is a case to run again
                continue
            if status != "ok":
                continue
        done.add(f.stem)
    return done


# ============================================================================= runners
def _iter_serial(tasks: Sequence[Task]) -> Iterator[dict[str, Any]]:
    for t in tasks:
        yield run_case(t)


def _iter_pool(tasks: Sequence[Task], workers: int) -> Iterator[dict[str, Any]]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    ex = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        futs = {ex.submit(run_case, t): t for t in tasks}
        for fut in as_completed(futs):
            try:
                yield fut.result()
            except BrokenProcessPool:
                raise DropSimError(
                    "a worker process died (out of memory, killed, or it could not start: a "
                    "script that runs a sweep needs `if __name__ == '__main__':`); finished "
                    "cases are saved, run the sweep again to resume"
                ) from None
            except Exception as exc:  # e.g. the row could not be pickled
                yield error_row(futs[fut], exc)
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _iter_dask(tasks: Sequence[Task], address: str) -> Iterator[dict[str, Any]]:
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - dask[distributed] is a dependency
        raise DropSimError(
            "--scheduler needs dask[distributed]: pip install 'dask[distributed]'"
        ) from None
    try:
        client = Client(address, timeout="20s")
    except Exception as exc:
        raise DropSimError(f"scheduler {address}: cannot connect: {_one_line(exc)}") from None
    try:
        futs = {}
        for t in tasks:
            fut = client.submit(run_case, t, key=f"dropsim-case-{t.case_id}", pure=False)
            futs[fut.key] = (fut, t)
        for fut in as_completed([f for f, _ in futs.values()]):
            task = futs[fut.key][1]
            try:
                row = fut.result()
            except Exception as exc:  # the worker died (KilledWorker) or could not unpickle
                row = error_row(task, exc)
            fut.release()
            yield row
    finally:
        client.close()


# ============================================================================== sweeps
@dataclass(frozen=True)
class SweepReport:
    out: Path
    n_cases: int
    n_skipped: int  # already finished before this run
    n_run: int  # run by this call
    n_ok: int
    n_failed: int
    wall_s: float
    runner: str
    results: Path

    @property
    def cases_per_minute(self) -> float:
        return 60.0 * self.n_run / self.wall_s if self.wall_s > 0 else math.nan


def _atomic_json(path: Path, data: Any) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str, allow_nan=True) + "\n")
    os.replace(tmp, path)


def check_runner(workers: int | None, scheduler: str | None) -> None:
    """Refuse a runner choice that cannot be honoured (before anything is written)."""
    if scheduler is not None and workers is not None:
        raise ConfigError(
            f"--workers {workers}: sizes the local pool only; with --scheduler the cluster's "
            "own workers run the cases"
        )
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers {workers}: must be >= 1")


def run_sweep(
    plan: Plan,
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: ProgressFn | None = None,
    retry_failed: bool = False,
) -> SweepReport:
    """Run every case of ``plan`` not yet in ``out/cases`` and merge ``out/results.parquet``.

    ``workers``: 1 runs in this process, more a local spawn process pool (default
    ``os.cpu_count()``); ``scheduler``: a Dask scheduler address instead (``workers`` must
    then be None). ``progress(done, total, failed)`` is called once before the first case and
    after each. Each finished row is on disk (atomically) before the next is awaited."""
    check_runner(workers, scheduler)
    out = Path(out)
    cases = out / "cases"
    plan_file = out / "plan.json"
    if plan_file.is_file():
        try:
            old = json.loads(plan_file.read_text())["spec"]["name"]
        except (ValueError, KeyError, TypeError):
            old = None
        if old is not None and old != plan.spec.name:
            raise ConfigError(
                f"{out}: holds sweep {old!r}, not {plan.spec.name!r}; choose another --out"
            )
    cases.mkdir(parents=True, exist_ok=True)
    _atomic_json(
        plan_file,
        {
            "spec": plan.spec.to_dict(),
            "flight": plan.flight,
            "cases": [
                {"case_id": t.case_id, "index": t.index, "settings": t.settings} for t in plan.tasks
            ],
        },
    )
    schema = row_schema(plan)
    ids = set(plan.ids)
    done = _done_ids(cases, retry_failed) & ids
    todo = [t for t in plan.tasks if t.case_id not in done]
    failed = _count_failed(cases, done)
    total = len(plan.tasks)
    n_done = len(done)
    if scheduler is not None:
        runner, rows = f"dask {scheduler}", _iter_dask(todo, scheduler)
    else:
        w = workers or os.cpu_count() or 1
        w = min(w, max(len(todo), 1))
        if w == 1:
            runner, rows = "this process", _iter_serial(todo)
        else:
            runner, rows = f"local pool of {w} processes", _iter_pool(todo, w)
    if progress is not None:
        progress(n_done, total, failed)
    t0 = time.perf_counter()
    n_run = 0
    if todo:
        for row in rows:
            _write_row(cases, row, schema)
            n_run += 1
            n_done += 1
            failed += row["status"] != "ok"
            if progress is not None:
                progress(n_done, total, failed)
    wall = time.perf_counter() - t0
    results = merge_results(out, plan)
    import pyarrow.parquet as pq

    status = pq.read_table(results, columns=["status"]).column(0).to_pylist()
    n_ok = sum(s == "ok" for s in status)
    report = SweepReport(
        out, total, total - len(todo), n_run, n_ok, total - n_ok, wall, runner, results
    )
    _atomic_json(
        out / "sweep.json",
        {
            "name": plan.spec.name,
            "kind": plan.spec.kind,
            "spec": plan.spec.source,
            "n_cases": total,
            "n_ok": n_ok,
            "n_failed": total - n_ok,
            "last_run": {
                "runner": runner,
                "n_run": n_run,
                "n_skipped": report.n_skipped,
                "wall_s": wall,
                "cases_per_minute": report.cases_per_minute,
            },
        },
    )
    return report


def _count_failed(cases: Path, ids: set[str]) -> int:
    import pyarrow.parquet as pq

    n = 0
    for cid in ids:
        try:
            status = pq.read_table(cases / f"{cid}.parquet", columns=["status"]).column(0)[0]
        except Exception:
            continue
        n += status.as_py() != "ok"
    return n


def merge_results(out: str | os.PathLike[str], plan: Plan) -> Path:
    """Merge the plan's case files into ``results.parquet`` (sorted by case id, timing
    columns left out) and ``timings.parquet``; both written atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out)
    schema = row_schema(plan)
    tables = []
    for cid in sorted(plan.ids):
        f = out / "cases" / f"{cid}.parquet"
        if f.is_file():
            tables.append(pq.read_table(f, schema=schema))
    table = pa.concat_tables(tables) if tables else schema.empty_table()
    table = table.sort_by("case_id")
    keep = [n for n in table.column_names if n not in TIMING_COLUMNS]
    paths = []
    for name, t in (
        ("results.parquet", table.select(keep)),
        ("timings.parquet", table.select(["case_id", *TIMING_COLUMNS])),
    ):
        path = out / name
        tmp = out / f".{name}.{os.getpid()}.tmp"
        pq.write_table(t, tmp)
        os.replace(tmp, path)
        paths.append(path)
    return paths[0]


def read_results(out: str | os.PathLike[str]):
    """``results.parquet`` of a sweep folder as a pandas DataFrame."""
    import pandas as pd

    path = Path(out) / "results.parquet"
    if not path.is_file():
        raise DropSimError(f"{out}: no results.parquet (run the sweep first)")
    return pd.read_parquet(path)


# ============================================================================ envelope
#: Whirl regimes of ``results.whirl_windows`` in map order, plus "error" for failed cases.
REGIMES = (*WHIRL_REGIMES, "error")


def unit_of(key: str) -> str:
    """The unit of a setting key, from its name (``profile.*`` and ``flight.*`` explicitly,
    parameter keys by their unit suffix); "-" for dimensionless values, "" if unknown."""
    fixed = {
        "profile.nz": "-",
        "profile.roll_rate": "rad/s",
        "profile.yaw_rate": "rad/s",
        "profile.pitch_rate": "rad/s",
        "profile.lateral_g": "g",
        "flight.fail_at": "s",
        "sample": "-",
    }
    if key in fixed:
        return fixed[key]
    leaf = key.rsplit(".", 1)[-1].split("[")[0]
    suffixes = (
        ("_kg_m3", "kg/m^3"),
        ("_N_s_m", "N s/m"),
        ("_m_s2", "m/s^2"),
        ("_rad_s2", "rad/s^2"),
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_N_m_n", "N/m^n"),
        ("_1_s", "1/s"),
        ("_rpm", "r/min"),
        ("_mm", "mm"),
        ("_Pa", "Pa"),
        ("_kg", "kg"),
        ("_deg", "deg"),
        ("_N", "N"),
        ("_m", "m"),
        ("_s", "s"),
    )
    if leaf.endswith("_N_m"):
        return "N m" if "torque" in leaf else "N/m"
    if leaf.endswith("_N_m_s"):
        return "N m s"
    for suf, unit in suffixes:
        if leaf.endswith(suf):
            return unit
    if any(
        w in leaf
        for w in ("coefficient", "ratio", "fraction", "factor", "restitution", "exponent", "alpha")
    ):
        return "-"
    return ""


def format_setting(key: str, value: Any) -> str:
    unit = unit_of(key)
    v = f"{value:g}" if _is_number(value) else str(value)
    return f"{key} = {v} {unit}".rstrip() if unit else f"{key} = {v}"


def worst_case(df, settings: Sequence[str] = ()) -> dict[str, Any] | None:
    """The finished case with the smallest C0 margin (largest peak force relative to the
    bearing's C0), with its settings, bearing, peak force and both margins; None if no case
    finished."""
    ok = df[df["status"] == "ok"]
    if ok.empty:
        return None
    order = ok.sort_values(
        ["min_margin_C0", "max_peak_normal_force_N", "case_id"], ascending=[True, False, True]
    )
    r = order.iloc[0]
    nm = r["critical_bearing"]
    return {
        "case_id": r["case_id"],
        "settings": {k: _py(r[k]) for k in settings if k in r.index},
        "bearing": nm,
        "peak_normal_force_N": float(r[f"{nm}_peak_normal_force_N"]),
        "peak_normal_force_time_s": float(r[f"{nm}_peak_normal_force_time_s"]),
        "static_load_rating_N": float(r[f"{nm}_static_load_rating_N"]),
        "margin_C0": float(r[f"{nm}_margin_C0"]),
        "hertz_stress_Pa": float(r[f"{nm}_hertz_stress_Pa"]),
        "margin_hertz": float(r[f"{nm}_margin_hertz"]),
        "dominant_regime": r[f"{nm}_dominant_regime"],
    }


def _py(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


@dataclass(frozen=True)
class GridMap:
    """Per-bearing maps of one (x, y) plane of a sweep; arrays are (n_bearings, ny, nx) with
    NaN (force, margin) or "" (regime) where no case, and "error" where the case failed."""

    x_key: str
    y_key: str
    x: np.ndarray
    y: np.ndarray
    bearings: tuple[str, ...]
    peak_N: np.ndarray
    margin_C0: np.ndarray
    hertz_Pa: np.ndarray
    regime: np.ndarray
    case_id: np.ndarray  # (ny, nx)
    worst: dict[str, Any] | None
    title: str = ""


def grid_map(
    df,
    x_key: str,
    y_key: str,
    where: dict[str, Any] | None = None,
    bearings: Sequence[str] | None = None,
    title: str = "",
    settings: Sequence[str] = (),
) -> GridMap:
    """Maps of peak force, C0 margin, Hertz stress and dominant whirl regime over the rows
    of ``df`` matching ``where`` (one case per (x, y) cell)."""
    sel = df
    for k, v in (where or {}).items():
        sel = sel[sel[k] == v]
    if bearings is None:
        bearings = tuple(
            c[: -len("_peak_normal_force_N")]
            for c in df.columns
            if c.endswith("_peak_normal_force_N") and c != "max_peak_normal_force_N"
        )
    xs = np.array(sorted(sel[x_key].unique()), dtype=float)
    ys = np.array(sorted(sel[y_key].unique()), dtype=float)
    nb = len(bearings)
    shape = (nb, ys.size, xs.size)
    peak = np.full(shape, np.nan)
    margin = np.full(shape, np.nan)
    hertz = np.full(shape, np.nan)
    regime = np.full(shape, "", dtype=object)
    ids = np.full(shape[1:], "", dtype=object)
    for _, r in sel.iterrows():
        i = int(np.searchsorted(ys, r[y_key]))
        j = int(np.searchsorted(xs, r[x_key]))
        if ids[i, j]:
            raise DropSimError(
                f"grid map {x_key} x {y_key}: more than one case at ({r[x_key]}, {r[y_key]}); "
                "fix the other settings with `where`"
            )
        ids[i, j] = r["case_id"]
        for b, nm in enumerate(bearings):
            if r["status"] != "ok":
                regime[b, i, j] = "error"
                continue
            peak[b, i, j] = r[f"{nm}_peak_normal_force_N"]
            margin[b, i, j] = r[f"{nm}_margin_C0"]
            hertz[b, i, j] = r[f"{nm}_hertz_stress_Pa"]
            regime[b, i, j] = r[f"{nm}_dominant_regime"] or "no contact"
    settings = tuple(dict.fromkeys([x_key, y_key, *settings, *(where or {})]))
    return GridMap(
        x_key,
        y_key,
        xs,
        ys,
        tuple(bearings),
        peak,
        margin,
        hertz,
        regime,
        ids,
        worst_case(sel, settings),
        title,
    )


@dataclass(frozen=True)
class Envelope:
    """The maneuver envelope: the (n, yaw rate) and (n, pitch rate) maps and the worst case
    over both."""

    speed_rpm: float
    maps: dict[str, GridMap]
    worst: dict[str, Any] | None
    criterion: str


ENVELOPE_CRITERION = (
    "margin = C0 / peak Fn per bearing: C0 = bearings.static_load_rating_N, the basic static "
    "load rating of ISO 76 (static safety factor s0 = C0 / P0 with P0 = peak normal contact "
    "force of the drop); second criterion: Hertz line-contact stress of the journal on the "
    "inner-ring bore, p0 = sqrt(F E* / (pi l R*)), 1/R* = 1/R_journal - 1/R_bore, against "
    "4000 MPa (ISO 76 C0 stress for roller bearings)"
)


def envelope(df, plan: Plan | None = None) -> Envelope:
    """Envelope maps of an envelope sweep's results."""
    keys = ("profile.nz", "profile.yaw_rate", "profile.pitch_rate")
    for k in keys:
        if k not in df.columns:
            raise DropSimError(f"envelope: results have no column {k} (not an envelope sweep)")
    speed = math.nan
    if plan is not None and plan.tasks:
        speed = plan.tasks[0].params.rotor.speed_rpm
    elif "params.rotor.speed_rpm" in df.columns:
        speed = float(df["params.rotor.speed_rpm"].iloc[0])
    maps = {
        "yaw": grid_map(
            df,
            "profile.nz",
            "profile.yaw_rate",
            {"profile.pitch_rate": 0.0},
            title="load factor n x yaw rate",
            settings=keys,
        ),
        "pitch": grid_map(
            df,
            "profile.nz",
            "profile.pitch_rate",
            {"profile.yaw_rate": 0.0},
            title="load factor n x pitch rate",
            settings=keys,
        ),
    }
    return Envelope(speed, maps, worst_case(df, keys), ENVELOPE_CRITERION)


def numeric_axes(plan: Plan) -> list[str]:
    """Swept settings with more than one numeric value (the candidates for map axes)."""
    out = []
    for a in plan.spec.axes:
        vals = {t.settings.get(a.key) for t in plan.tasks}
        if len(vals) > 1 and all(_is_number(v) for v in vals):
            out.append(a.key)
    return out


def _finite(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else "inf"
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    return v


def save_envelope(env: Envelope, path: str | os.PathLike[str]) -> Path:
    """``envelope.json``: criterion, rotor speed, the worst case overall and per map, and
    the axes of each map (margins "inf" where a bearing saw no contact)."""
    data = {
        "criterion": env.criterion,
        "hertz_limit_Pa": ISO76_ROLLER_STRESS_PA,
        "speed_rpm": env.speed_rpm,
        "worst": _finite(env.worst) if env.worst else None,
        "maps": {
            plane: {
                "x": gm.x_key,
                "y": gm.y_key,
                "x_values": [float(v) for v in gm.x],
                "y_values": [float(v) for v in gm.y],
                "worst": _finite(gm.worst) if gm.worst else None,
            }
            for plane, gm in env.maps.items()
        },
    }
    path = Path(path)
    _atomic_json(path, data)
    return path
