"""The machine in the parameter file: materials, shaft elements, disks, named locations
(AMBs, sensors), the rotor, the touchdown bearings and their support (typed, frozen models;
the file speaks mm, the ``*_m`` properties give SI)."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from ..validation import FieldProblem, Int, Num, Str, StrictModel

REFERENCE_POINTS = ("mass_centre", "tdb_midspan", "node0")
INITIAL_STATES = ("free_orbit", "amb_orbit", "rest")

#: Bounds that keep every derived quantity finite (issue: "validate everything before work").
MAX_SPEED_RPM = 1.0e6  # 10^6 r/min: beyond any rotor; Omega^2 stays far from overflow
MIN_DT_S = 1.0e-9
MAX_DT_S = 1.0e-2
MAX_DURATION_S = 1.0e5
MAX_STEPS = 2**31 - 1
MAX_NEWTON_ITERATIONS = 1000
#: dt must divide the duration to this relative tolerance (no silently shortened run)
STEP_DIVISION_RTOL = 1e-9

Pos = Annotated[Num, Field(gt=0)]
NonNeg = Annotated[Num, Field(ge=0)]
Name = Annotated[Str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.+-]+$")]
Node = Annotated[Int, Field(ge=0)]


def _mm(v: float) -> float:
    return v * 1e-3


# ---------------------------------------------------------------------------- rotor
class MaterialParams(StrictModel):
    """A named shaft/disk material (SI)."""

    name: Name
    density_kg_m3: Pos
    youngs_modulus_Pa: Pos
    poisson_ratio: Annotated[Num, Field(ge=0, lt=0.5)]


class ElementParams(StrictModel):
    """One Timoshenko shaft element, left to right. Hollow with ``inner_diameter_mm`` > 0;
    tapered (diameters linear along the element) with the ``*_end_mm`` diameters."""

    length_mm: Pos
    outer_diameter_mm: Pos
    inner_diameter_mm: NonNeg = 0.0
    outer_diameter_end_mm: Pos | None = None
    inner_diameter_end_mm: NonNeg | None = None
    material: Name | None = None

    @model_validator(mode="after")
    def _bore_inside(self) -> ElementParams:
        if not self.inner_diameter_mm < self.outer_diameter_mm:
            raise _at("inner_diameter_mm", self.inner_diameter_mm, "must be < outer_diameter_mm")
        if not self.inner_end_mm < self.outer_end_mm:
            raise _at(
                "inner_diameter_end_mm",
                self.inner_end_mm,
                "must be < the outer diameter at the end",
            )
        return self

    @property
    def outer_end_mm(self) -> float:
        return (
            self.outer_diameter_mm
            if self.outer_diameter_end_mm is None
            else (self.outer_diameter_end_mm)
        )

    @property
    def inner_end_mm(self) -> float:
        return (
            self.inner_diameter_mm
            if self.inner_diameter_end_mm is None
            else (self.inner_diameter_end_mm)
        )

    @property
    def tapered(self) -> bool:
        return (self.outer_end_mm, self.inner_end_mm) != (
            self.outer_diameter_mm,
            self.inner_diameter_mm,
        )

    @property
    def length_m(self) -> float:
        return _mm(self.length_mm)

    @property
    def diameters_m(self) -> tuple[float, float, float, float]:
        """(outer start, inner start, outer end, inner end), m."""
        return (
            _mm(self.outer_diameter_mm),
            _mm(self.inner_diameter_mm),
            _mm(self.outer_end_mm),
            _mm(self.inner_end_mm),
        )


_DISK_GEOMETRY = ("inner_diameter_mm", "outer_diameter_mm", "thickness_mm")


class DiskParams(StrictModel):
    """A rigid disk at a node: mass properties from geometry (``inner_diameter_mm``,
    ``outer_diameter_mm``, ``thickness_mm``, density of its material) or given directly
    (``mass_kg``, ``Id_kg_m2``, ``Ip_kg_m2``); unbalance as a mass eccentricity
    (``eccentricity_mm``) or directly (``unbalance_kg_m``), at ``unbalance_phase_deg``."""

    name: Name
    node: Node
    inner_diameter_mm: NonNeg | None = None
    outer_diameter_mm: Pos | None = None
    thickness_mm: Pos | None = None
    material: Name | None = None
    mass_kg: Pos | None = None
    Id_kg_m2: NonNeg | None = None
    Ip_kg_m2: NonNeg | None = None
    eccentricity_mm: NonNeg | None = None
    unbalance_kg_m: NonNeg | None = None
    unbalance_phase_deg: Num = 0.0

    @model_validator(mode="after")
    def _one_form(self) -> DiskParams:
        inner, outer, thickness = self.inner_diameter_mm, self.outer_diameter_mm, self.thickness_mm
        geo = (inner, outer, thickness)
        direct = (self.mass_kg, self.Id_kg_m2, self.Ip_kg_m2)
        if all(v is None for v in direct):
            if inner is None or outer is None or thickness is None:
                missing = next(k for k, v in zip(_DISK_GEOMETRY, geo, strict=True) if v is None)
                raise _at(
                    missing,
                    None,
                    "missing: give inner_diameter_mm, outer_diameter_mm and thickness_mm, or "
                    "mass_kg, Id_kg_m2 and Ip_kg_m2",
                )
            if not inner < outer:
                raise _at(
                    "inner_diameter_mm", self.inner_diameter_mm, "must be < outer_diameter_mm"
                )
        elif any(v is None for v in direct) or any(v is not None for v in geo):
            raise _at(
                "mass_kg",
                self.mass_kg,
                "mass given directly: give all of mass_kg, Id_kg_m2, Ip_kg_m2 and no geometry",
            )
        if self.eccentricity_mm is not None and self.unbalance_kg_m is not None:
            raise _at(
                "unbalance_kg_m", self.unbalance_kg_m, "give eccentricity_mm or unbalance_kg_m"
            )
        return self

    @property
    def from_geometry(self) -> bool:
        return self.mass_kg is None


class LocationParams(StrictModel):
    """A named node of the rotor (an AMB or a position sensor)."""

    name: Name
    node: Node


class RotorParams(StrictModel):
    """The rotor: speed, default material, shaft elements, disks, named locations."""

    speed_rpm: Annotated[NonNeg, Field(le=MAX_SPEED_RPM)]
    #: +1: the rotor spins at Omega about +x_B; -1: about -x_B
    spin_direction: Literal[1, -1] = 1
    density_kg_m3: Pos
    youngs_modulus_Pa: Pos
    poisson_ratio: Annotated[Num, Field(ge=0, lt=0.5)]
    materials: tuple[MaterialParams, ...] = ()
    elements: Annotated[tuple[ElementParams, ...], Field(min_length=1, max_length=1000)]
    rayleigh_alpha_1_s: NonNeg
    rayleigh_beta_s: NonNeg
    disks: tuple[DiskParams, ...] = ()
    ambs: tuple[LocationParams, ...] = ()
    sensors: tuple[LocationParams, ...] = ()

    @model_validator(mode="after")
    def _references(self) -> RotorParams:
        n = self.n_nodes
        names = [m.name for m in self.materials]
        _unique("materials", names)
        for i, e in enumerate(self.elements):
            if e.material is not None and e.material not in names:
                raise _at(f"elements[{i}].material", e.material, _known(names))
        for table in ("disks", "ambs", "sensors"):
            entries = getattr(self, table)
            _unique(table, [d.name for d in entries])
            for i, d in enumerate(entries):
                if not d.node < n:
                    raise _at(f"{table}[{i}].node", d.node, f"must be in 0..{n - 1}")
        for i, d in enumerate(self.disks):
            if d.material is not None and d.material not in names:
                raise _at(f"disks[{i}].material", d.material, _known(names))
        return self

    @property
    def n_nodes(self) -> int:
        return len(self.elements) + 1

    @property
    def speed_rad_s(self) -> float:
        """|Omega|, rad/s."""
        return self.speed_rpm * 2.0 * math.pi / 60.0

    @property
    def spin_rad_s(self) -> float:
        """Signed Omega about +x_B, rad/s."""
        return self.spin_direction * self.speed_rad_s

    def material(self, name: str | None) -> MaterialParams:
        """A material by name; None: the rotor's default material."""
        if name is None:
            return MaterialParams(
                name="default",
                density_kg_m3=self.density_kg_m3,
                youngs_modulus_Pa=self.youngs_modulus_Pa,
                poisson_ratio=self.poisson_ratio,
            )
        return next(m for m in self.materials if m.name == name)


# ------------------------------------------------------------------------- bearings
class BearingParams(StrictModel):
    """One touchdown bearing around a rotor node: Table 2 geometry, mass, rating, and
    optionally its own support and ring masses (default: ``[support]`` and the split of
    ``mass_kg`` by ring geometry)."""

    name: Name
    node: Node
    outer_diameter_mm: Pos
    inner_diameter_mm: Pos
    shaft_diameter_mm: Pos
    clearance_mm: Pos
    width_mm: Pos
    mass_kg: Pos
    static_load_rating_N: Pos
    k_in_N_m: Pos | None = None
    c_in_N_s_m: NonNeg | None = None
    k_s_N_m: Pos | None = None
    c_s_N_s_m: NonNeg | None = None
    inner_ring_mass_kg: Pos | None = None
    outer_ring_mass_kg: Pos | None = None
    inner_ring_inertia_kg_m2: Pos | None = None

    @model_validator(mode="after")
    def _geometry(self) -> BearingParams:
        if not self.shaft_diameter_mm < self.inner_diameter_mm < self.outer_diameter_mm:
            raise _at(
                "inner_diameter_mm",
                self.inner_diameter_mm,
                "must lie between shaft_diameter_mm and outer_diameter_mm",
            )
        direct = (self.inner_ring_mass_kg, self.outer_ring_mass_kg, self.inner_ring_inertia_kg_m2)
        if any(v is None for v in direct) and any(v is not None for v in direct):
            raise _at(
                "inner_ring_mass_kg",
                self.inner_ring_mass_kg,
                "ring masses given directly: give all of inner_ring_mass_kg, "
                "outer_ring_mass_kg and inner_ring_inertia_kg_m2",
            )
        return self

    @property
    def clearance_m(self) -> float:
        return _mm(self.clearance_mm)

    @property
    def journal_radius_m(self) -> float:
        return _mm(self.shaft_diameter_mm) / 2.0

    @property
    def ring_radius_m(self) -> float:
        return _mm(self.inner_diameter_mm) / 2.0

    @property
    def width_m(self) -> float:
        return _mm(self.width_mm)


class SupportParams(StrictModel):
    """Support chain of every bearing that does not give its own (Eq. 7)."""

    k_in_N_m: Pos
    c_in_N_s_m: NonNeg
    k_s_N_m: Pos
    c_s_N_s_m: NonNeg
    ring_section_fraction: Annotated[Num, Field(gt=0, lt=0.5)]


def _at(where: str, value: Any, why: str) -> FieldProblem:
    return FieldProblem(where, value, why)


def _known(names: list[str]) -> str:
    return f"no such material (known: {', '.join(names) or 'none'})"


def _unique(table: str, names: list[str]) -> None:
    seen: set[str] = set()
    for i, n in enumerate(names):
        if n in seen:
            raise _at(f"{table}[{i}].name", n, "appears twice")
        seen.add(n)


def _plain(o: Any) -> Any:
    if isinstance(o, dict):
        return {k: _plain(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_plain(v) for v in o]
    return o
