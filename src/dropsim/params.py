"""Parameters: frozen, validated dataclasses loaded from TOML.

The packaged baseline (``data/paper_baseline.toml``) holds every default with its source. A
user file overrides any subset: tables merge key by key, arrays of tables (``rotor.disks``,
``bearings``) merge entry by entry in order, plain arrays are replaced whole. Unknown keys,
wrong types and out-of-range values raise ``ConfigError`` naming file, key path and value.
Inside the code everything is SI: the ``*_mm`` geometry keys are converted here, once.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, get_type_hints

from .errors import ConfigError

BASELINE_NAME = "paper_baseline.toml"

_INITIAL_STATES = ("free_orbit", "amb_orbit", "rest")
REFERENCE_POINTS = ("mass_centre", "tdb_midspan", "node0")


@dataclass(frozen=True)
class DiskParams:
    name: str
    node: int
    inner_diameter_mm: float
    outer_diameter_mm: float
    thickness_mm: float
    eccentricity_mm: float
    unbalance_phase_deg: float


@dataclass(frozen=True)
class RotorParams:
    density_kg_m3: float
    youngs_modulus_Pa: float
    poisson_ratio: float
    speed_rpm: float
    element_lengths_mm: tuple[float, ...]
    element_outer_diameters_mm: tuple[float, ...]
    element_inner_diameters_mm: tuple[float, ...]
    rayleigh_alpha_1_s: float
    rayleigh_beta_s: float
    disks: tuple[DiskParams, ...]

    @property
    def speed_rad_s(self) -> float:
        return self.speed_rpm * 2.0 * math.pi / 60.0

    @property
    def n_nodes(self) -> int:
        return len(self.element_lengths_mm) + 1


@dataclass(frozen=True)
class BearingParams:
    name: str
    node: int
    outer_diameter_mm: float
    inner_diameter_mm: float
    shaft_diameter_mm: float
    clearance_mm: float
    width_mm: float
    mass_kg: float
    static_load_rating_N: float


@dataclass(frozen=True)
class SupportParams:
    k_in_N_m: float
    c_in_N_s_m: float
    k_s_N_m: float
    c_s_N_s_m: float
    ring_section_fraction: float


@dataclass(frozen=True)
class ContactParams:
    exponent: float
    stiffness_N_m_n: float
    restitution: float
    restitution_velocity_m_s: float
    friction_coefficient: float
    slip_tolerance_m_s: float
    drag_torque_N_m: float
    drag_torque_speed_rad_s: float
    drag_viscous_N_m_s: float


@dataclass(frozen=True)
class LoadParams:
    gravity_m_s2: float
    load_factor: float
    reference_point: str


@dataclass(frozen=True)
class InitialParams:
    state: str
    amb_stiffness_N_m: float
    amb_damping_N_s_m: float


@dataclass(frozen=True)
class SolverParams:
    dt_s: float
    duration_s: float
    hht_alpha: float
    newton_tolerance_m: float
    newton_max_iterations: int
    substep_levels: int
    decimation: int
    max_penetration_m: float

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.dt_s))


@dataclass(frozen=True)
class Params:
    rotor: RotorParams
    bearings: tuple[BearingParams, ...]
    support: SupportParams
    contact: ContactParams
    load: LoadParams
    initial: InitialParams
    solver: SolverParams
    source: str = field(default="<defaults>", compare=False)

    def replace(self, **changes: Any) -> Params:
        """Copy with dotted-key overrides, e.g. ``replace(**{"rotor.speed_rpm": 0.0})``,
        validated like a file."""
        tree = to_dict(self)
        for dotted, value in changes.items():
            _set_dotted(tree, dotted.split("."), value, self.source)
        return _build(tree, self.source)

    def to_dict(self) -> dict[str, Any]:
        return to_dict(self)


# --------------------------------------------------------------------------- validation rules
# (key path, rule, message). Rules are checked after types; the path names the offending key.
_POSITIVE = {
    "rotor.density_kg_m3",
    "rotor.youngs_modulus_Pa",
    "bearings.outer_diameter_mm",
    "bearings.inner_diameter_mm",
    "bearings.shaft_diameter_mm",
    "bearings.clearance_mm",
    "bearings.width_mm",
    "bearings.mass_kg",
    "bearings.static_load_rating_N",
    "support.k_in_N_m",
    "support.k_s_N_m",
    "contact.exponent",
    "contact.restitution_velocity_m_s",
    "contact.slip_tolerance_m_s",
    "contact.drag_torque_speed_rad_s",
    "load.gravity_m_s2",
    "initial.amb_stiffness_N_m",
    "solver.dt_s",
    "solver.duration_s",
    "solver.newton_tolerance_m",
    "solver.newton_max_iterations",
    "solver.decimation",
    "solver.max_penetration_m",
    "rotor.disks.outer_diameter_mm",
    "rotor.disks.thickness_mm",
}
_NON_NEGATIVE = {
    "rotor.speed_rpm",
    "rotor.rayleigh_alpha_1_s",
    "rotor.rayleigh_beta_s",
    "rotor.disks.inner_diameter_mm",
    "rotor.disks.eccentricity_mm",
    "support.c_in_N_s_m",
    "support.c_s_N_s_m",
    "contact.stiffness_N_m_n",
    "contact.friction_coefficient",
    "contact.drag_torque_N_m",
    "contact.drag_viscous_N_m_s",
    "initial.amb_damping_N_s_m",
    "solver.substep_levels",
}


def _fail(source: str, path: str, value: Any, why: str) -> ConfigError:
    return ConfigError(f"{source}: {path} = {value!r}: {why}")


def _check_value(source: str, path: str, generic: str, value: Any) -> None:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not math.isfinite(value):
            raise _fail(source, path, value, "must be finite")
        if generic in _POSITIVE and not value > 0:
            raise _fail(source, path, value, "must be > 0")
        if generic in _NON_NEGATIVE and value < 0:
            raise _fail(source, path, value, "must be >= 0")


def _coerce(source: str, path: str, generic: str, tp: Any, value: Any) -> Any:
    """Type-check one leaf (int accepted for float), and its range."""
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _fail(source, path, value, "must be a number")
        value = float(value)
    elif tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _fail(source, path, value, "must be an integer")
    elif tp is str:
        if not isinstance(value, str):
            raise _fail(source, path, value, "must be a string")
    elif tp == tuple[float, ...]:
        if not isinstance(value, list) or not value:
            raise _fail(source, path, value, "must be a non-empty array of numbers")
        out = []
        for i, v in enumerate(value):
            out.append(_coerce(source, f"{path}[{i}]", generic, float, v))
        return tuple(out)
    _check_value(source, path, generic, value)
    return value


def _build_dc(cls: type, data: Any, source: str, path: str, generic: str) -> Any:
    if not isinstance(data, dict):
        raise _fail(source, path or "<top>", data, "must be a table")
    hints = get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.name != "source"]
    for key in data:
        if key not in names:
            where = f"{path}.{key}" if path else key
            raise _fail(source, where, data[key], f"unknown key (allowed: {', '.join(names)})")
    kwargs: dict[str, Any] = {}
    for name in names:
        where = f"{path}.{name}" if path else name
        gwhere = f"{generic}.{name}" if generic else name
        if name not in data:
            raise ConfigError(f"{source}: {where}: missing key")
        tp = hints[name]
        value = data[name]
        if dataclasses.is_dataclass(tp):
            kwargs[name] = _build_dc(tp, value, source, where, gwhere)
        elif getattr(tp, "__origin__", None) is tuple and dataclasses.is_dataclass(tp.__args__[0]):
            if not isinstance(value, list) or not value:
                raise _fail(source, where, value, "must be a non-empty array of tables")
            kwargs[name] = tuple(
                _build_dc(tp.__args__[0], v, source, f"{where}[{i}]", gwhere)
                for i, v in enumerate(value)
            )
        else:
            kwargs[name] = _coerce(source, where, gwhere, tp, value)
    return cls(**kwargs)


def _cross_checks(p: Params, source: str) -> None:
    r = p.rotor
    ne = len(r.element_lengths_mm)
    for key in ("element_outer_diameters_mm", "element_inner_diameters_mm"):
        v = getattr(r, key)
        if len(v) != ne:
            raise _fail(source, f"rotor.{key}", list(v), f"needs {ne} entries, one per element")
    for i, (do, di) in enumerate(
        zip(r.element_outer_diameters_mm, r.element_inner_diameters_mm, strict=True)
    ):
        if not 0.0 <= di < do:
            raise _fail(
                source, f"rotor.element_inner_diameters_mm[{i}]", di, "must be in [0, outer)"
            )
    if not 0.0 <= r.poisson_ratio < 0.5:
        raise _fail(source, "rotor.poisson_ratio", r.poisson_ratio, "must be in [0, 0.5)")
    for i, d in enumerate(r.disks):
        if not 0 <= d.node < r.n_nodes:
            raise _fail(source, f"rotor.disks[{i}].node", d.node, f"must be in 0..{r.n_nodes - 1}")
        if d.inner_diameter_mm >= d.outer_diameter_mm:
            raise _fail(
                source,
                f"rotor.disks[{i}].inner_diameter_mm",
                d.inner_diameter_mm,
                "must be < outer_diameter_mm",
            )
    if len(p.bearings) != 2:
        raise _fail(source, "bearings", len(p.bearings), "exactly two touchdown bearings")
    nodes = set()
    for i, b in enumerate(p.bearings):
        if not 0 <= b.node < r.n_nodes:
            raise _fail(source, f"bearings[{i}].node", b.node, f"must be in 0..{r.n_nodes - 1}")
        if b.node in nodes:
            raise _fail(source, f"bearings[{i}].node", b.node, "two bearings on one node")
        nodes.add(b.node)
        if not b.shaft_diameter_mm < b.inner_diameter_mm < b.outer_diameter_mm:
            raise _fail(
                source,
                f"bearings[{i}].inner_diameter_mm",
                b.inner_diameter_mm,
                "must lie between shaft_diameter_mm and outer_diameter_mm",
            )
    if not 0.0 < p.support.ring_section_fraction < 0.5:
        raise _fail(
            source,
            "support.ring_section_fraction",
            p.support.ring_section_fraction,
            "must be in (0, 0.5)",
        )
    if not 0.0 < p.contact.restitution <= 1.0:
        raise _fail(source, "contact.restitution", p.contact.restitution, "must be in (0, 1]")
    if p.load.reference_point not in REFERENCE_POINTS:
        raise _fail(
            source,
            "load.reference_point",
            p.load.reference_point,
            f"must be one of {list(REFERENCE_POINTS)}",
        )
    if p.initial.state not in _INITIAL_STATES:
        raise _fail(
            source, "initial.state", p.initial.state, f"must be one of {list(_INITIAL_STATES)}"
        )
    if not -1.0 / 3.0 - 1e-12 <= p.solver.hht_alpha <= 0.0:
        raise _fail(source, "solver.hht_alpha", p.solver.hht_alpha, "must be in [-1/3, 0]")
    if p.solver.duration_s < p.solver.dt_s:
        raise _fail(source, "solver.duration_s", p.solver.duration_s, "must be >= solver.dt_s")
    if p.solver.substep_levels > 4:
        raise _fail(source, "solver.substep_levels", p.solver.substep_levels, "must be <= 4")


def _build(tree: dict[str, Any], source: str) -> Params:
    p = _build_dc(Params, tree, source, "", "")
    p = dataclasses.replace(p, source=source)
    _cross_checks(p, source)
    return p


# --------------------------------------------------------------------------- loading / merging
def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such parameter file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None


def baseline_dict() -> dict[str, Any]:
    text = resources.files("dropsim").joinpath("data", BASELINE_NAME).read_text("utf-8")
    return tomllib.loads(text)


def _merge(base: Any, over: Any, source: str, path: str) -> Any:
    if isinstance(base, dict):
        if not isinstance(over, dict):
            raise _fail(source, path or "<top>", over, "must be a table")
        out = dict(base)
        for k, v in over.items():
            where = f"{path}.{k}" if path else k
            if k not in base:
                raise _fail(source, where, v, f"unknown key (allowed: {', '.join(base)})")
            out[k] = _merge(base[k], v, source, where)
        return out
    if isinstance(base, list) and base and isinstance(base[0], dict):
        if not isinstance(over, list):
            raise _fail(source, path, over, "must be an array of tables")
        out = [dict(b) for b in base]
        names = [b.get("name") for b in base]
        by_name = all(isinstance(v, dict) and "name" in v for v in over)
        for i, v in enumerate(over):
            where = f"{path}[{i}]"
            if by_name:
                # entries that name themselves override the base entry of that name
                if v["name"] not in names:
                    raise _fail(
                        source,
                        f"{where}.name",
                        v["name"],
                        f"no such entry (known: {', '.join(map(str, names))})",
                    )
                j = names.index(v["name"])
                out[j] = _merge(base[j], v, source, where)
            elif any(isinstance(e, dict) and "name" in e for e in over):
                raise _fail(
                    source,
                    where,
                    v,
                    "give every entry a name, or none (then they merge by position)",
                )
            elif i < len(base):
                out[i] = _merge(base[i], v, source, where)
            else:
                out.append(v)
        return out
    return over


def load_params(path: str | Path | None = None, overrides: dict[str, Any] | None = None) -> Params:
    """Baseline parameters, optionally overridden by a user TOML file and by dotted keys
    (``{"contact.friction_coefficient": 0.1}``, as the CLI options give them)."""
    tree = baseline_dict()
    source = f"<packaged {BASELINE_NAME}>"
    if path is not None:
        path = Path(path)
        tree = _merge(tree, _read_toml(path), str(path), "")
        source = str(path)
    for dotted, value in (overrides or {}).items():
        if value is not None:
            _set_dotted(tree, dotted.split("."), value, source)
    return _build(tree, source)


def _set_dotted(tree: dict[str, Any], keys: list[str], value: Any, source: str = "") -> None:
    """Set ``a.b.c`` (or ``bearings.1.clearance_mm`` for an entry of an array of tables);
    an unknown key raises ConfigError naming it."""
    node: Any = tree
    dotted = ".".join(keys)
    where = source or "<override>"
    for i, k in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(node, list):
            if not k.isdigit() or int(k) >= len(node):
                raise ConfigError(
                    f"{where}: {dotted}: {k!r} is not an index of "
                    f"{'.'.join(keys[:i])} (0..{len(node) - 1})"
                )
            k = int(k)
        elif not isinstance(node, dict) or k not in node:
            raise ConfigError(f"{where}: {dotted}: unknown key {k!r}")
        if last:
            node[k] = list(value) if isinstance(value, tuple) else value
        else:
            node = node[k]


def to_dict(obj: Any) -> Any:
    """Plain dict/list tree of a params dataclass, as it would appear in TOML."""
    if dataclasses.is_dataclass(obj):
        return {
            f.name: to_dict(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if f.name != "source"
        }
    if isinstance(obj, tuple):
        return [to_dict(v) for v in obj]
    return obj
