"""Touchdown bearings: geometry, ring masses, contact stiffness and Hunt-Crossley damping.

Contact law (paper Eqs. 3-5): delta = |q_journal - q_inner| - c,
Fn = Kc delta^n (1 + 1.5 lambda delta'), clamped at 0 (no adhesion);
Ft = -mu Fn tanh(v_t / v_tol). The numeric force and tangent live in ``_kernels``.
The values the paper does not give: docs/assumptions.md#contact-stiffness (Kc),
docs/assumptions.md#contact-damping-and-restitution (lambda),
docs/assumptions.md#friction-smoothing-speed (v_tol) and
docs/assumptions.md#ring-masses-and-inner-ring-inertia (ring masses, J_in).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .params import BearingParams, Params

#: Palmgren's line contact, delta = 3.84e-5 Q^0.9 / l^0.8 (delta, l in mm; Q in N).
PALMGREN_COEFF = 3.84e-5
PALMGREN_EXPONENT = 10.0 / 9.0


def palmgren_stiffness(width_m: float) -> float:
    """Kc in N/m^(10/9) of a line contact of length ``width_m`` (Palmgren, see
    docs/assumptions.md#contact-stiffness): Q = (delta_mm l_mm^0.8 / 3.84e-5)^(1/0.9)."""
    l_mm = width_m * 1e3
    k_mm = (l_mm**0.8 / PALMGREN_COEFF) ** (1.0 / 0.9)  # N / mm^(10/9)
    return k_mm * 1e3 ** (1.0 / 0.9)


def restitution_of(chi: float, exponent: float) -> float:
    """Coefficient of restitution of a free Hunt-Crossley impact, as a function of the
    dimensionless damping chi = 1.5 lambda v_impact. With delta = delta* s, t = T tau,
    delta*/T = v and m delta*/T^2 = Kc delta*^n the impact obeys s'' = -s^n (1 + chi s'),
    s(0) = 0, s'(0) = 1, independent of mass, stiffness and speed; e = -s'(exit)."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        s, v = y
        f = max(s, 0.0) ** exponent * (1.0 + chi * v)
        return [v, -max(f, 0.0)]

    def exit_event(_t: float, y: np.ndarray) -> float:
        return y[0]

    from scipy.integrate import solve_ivp  # scipy only when a damping is solved for

    # solve_ivp's event protocol: attributes on the function
    exit_event.terminal = True  # type: ignore[attr-defined]  # set for solve_ivp
    exit_event.direction = -1  # type: ignore[attr-defined]  # set for solve_ivp
    sol = solve_ivp(
        rhs,
        (0.0, 50.0),
        [1e-12, 1.0],
        events=exit_event,
        rtol=1e-11,
        atol=1e-13,
        method="DOP853",
    )
    if not sol.t_events[0].size:
        return 0.0
    return float(-sol.y_events[0][0][1])


@lru_cache(maxsize=64)
def hunt_crossley_lambda(restitution: float, impact_velocity: float, exponent: float) -> float:
    """lambda (s/m) giving ``restitution`` for a free impact at ``impact_velocity``, found
    numerically: the closed form lambda = (1 - e)/v (Hunt & Crossley 1975) holds only as
    e -> 1 (at e = 0.7 it gives e = 0.77, a rebound 10 % too fast)."""
    if restitution >= 1.0:
        return 0.0
    return _damping_chi(float(restitution), float(exponent)) / (1.5 * impact_velocity)


#: chi(e, n) solved once per machine and kept here (the solve and scipy's import cost 0.4 s
#: of every run's start); the key names the solve, so a changed solve is not read back.
_CHI_CACHE = "hunt_crossley_chi.json"
_CHI_SOLVE = "brentq(restitution_of(chi, n) - e, 1e-9, 50, xtol=1e-12); DOP853 1e-11/1e-13"


def _damping_chi(restitution: float, exponent: float) -> float:
    """The chi = 1.5 lambda v giving ``restitution`` (``hunt_crossley_lambda``), read from
    the user's cache folder when an earlier run solved it, else solved and stored there."""
    import json
    import os

    home = os.environ.get("XDG_CACHE_HOME")
    path = (Path(home) if home else Path.home() / ".cache") / "drop-sim" / _CHI_CACHE
    key = f"{restitution!r} {exponent!r}"
    try:
        data = json.loads(path.read_text())
        if data.get("solve") == _CHI_SOLVE and isinstance(data["chi"].get(key), float):
            return data["chi"][key]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        data = {}
    from scipy.optimize import brentq

    chi = brentq(lambda c: restitution_of(c, exponent) - restitution, 1e-9, 50.0, xtol=1e-12)
    try:
        from .fsio import atomic_writer

        table = data.get("chi", {}) if data.get("solve") == _CHI_SOLVE else {}
        table[key] = float(chi)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_writer(path, "w", encoding="utf-8") as fh:
            json.dump({"solve": _CHI_SOLVE, "chi": table}, fh, indent=1)
    except OSError:  # no writable cache: solved again next time
        pass
    return float(chi)


@dataclass(frozen=True)
class BearingModel:
    """One touchdown bearing, SI. ``node`` is the rotor node it surrounds."""

    name: str
    node: int
    x: float
    clearance: float
    journal_radius: float
    ring_radius: float
    m_inner: float
    m_outer: float
    J_inner: float
    #: support chain (Eq. 7): inner ring -> outer ring, outer ring -> casing (N/m, N s/m)
    k_in: float
    c_in: float
    k_s: float
    c_s: float
    Kc: float
    exponent: float
    lam: float
    mu: float
    v_tol: float
    T_drag: float
    w_drag: float
    c_drag: float


def ring_split(
    b: BearingParams, fraction: float, steel_density: float
) -> tuple[float, float, float]:
    """Inner-node mass, outer-node mass (kg) and inner-ring polar inertia (kg m^2).

    Given directly by the bearing (``inner_ring_mass_kg``, ...) or split from its geometry:
    each ring takes ``fraction`` of the radial section (D - d)/2 at ``steel_density``; the
    rest of Table 2's mass (rolling elements, cage) goes half to each node. If the two rings
    alone would outweigh Table 2's mass they are scaled down to it.
    """
    if b.inner_ring_mass_kg is not None:
        mo, j = b.outer_ring_mass_kg, b.inner_ring_inertia_kg_m2
        assert mo is not None and j is not None  # BearingParams: the three come together
        return b.inner_ring_mass_kg, mo, j
    d = b.inner_diameter_mm * 1e-3
    D = b.outer_diameter_mm * 1e-3
    w = b.width_m
    t = fraction * (D - d) / 2.0
    d_in_out = d + 2 * t
    m_in_ring = steel_density * math.pi / 4 * (d_in_out**2 - d**2) * w
    m_out_ring = steel_density * math.pi / 4 * (D**2 - (D - 2 * t) ** 2) * w
    rest = b.mass_kg - m_in_ring - m_out_ring
    if rest < 0:
        scale = b.mass_kg / (m_in_ring + m_out_ring)
        m_in_ring *= scale
        m_out_ring *= scale
        rest = 0.0
    J = m_in_ring * ((d / 2) ** 2 + (d_in_out / 2) ** 2) / 2.0
    return m_in_ring + rest / 2.0, m_out_ring + rest / 2.0, J


def build_bearings(params: Params, node_x: np.ndarray) -> tuple[BearingModel, ...]:
    c = params.contact
    if c.stiffness_N_m_n > 0:
        kc_fixed = c.stiffness_N_m_n
    else:
        kc_fixed = 0.0
        if abs(c.exponent - PALMGREN_EXPONENT) > 1e-9:
            raise ConfigError(
                f"{params.source}: contact.exponent = {c.exponent!r}: Palmgren's Kc needs "
                "n = 10/9; set contact.stiffness_N_m_n for another exponent"
            )
    lam = hunt_crossley_lambda(c.restitution, c.restitution_velocity_m_s, c.exponent)
    out = []
    for i, b in enumerate(params.bearings):
        m_in, m_out, J = ring_split(
            b, params.support.ring_section_fraction, params.rotor.density_kg_m3
        )
        k_in, c_in, k_s, c_s = params.bearing_support(i)
        out.append(
            BearingModel(
                name=b.name,
                node=b.node,
                x=float(node_x[b.node]),
                clearance=b.clearance_m,
                journal_radius=b.journal_radius_m,
                ring_radius=b.ring_radius_m,
                m_inner=m_in,
                m_outer=m_out,
                J_inner=J,
                k_in=k_in,
                c_in=c_in,
                k_s=k_s,
                c_s=c_s,
                Kc=kc_fixed or palmgren_stiffness(b.width_m),
                exponent=c.exponent,
                lam=lam,
                mu=c.friction_coefficient,
                v_tol=c.slip_tolerance_m_s,
                T_drag=c.drag_torque_N_m,
                w_drag=c.drag_torque_speed_rad_s,
                c_drag=c.drag_viscous_N_m_s,
            )
        )
    return tuple(out)


# ------------------------------------------------------------------------ bearing metrics
#: ISO 76:2006, basic static load rating: the contact stress at the most heavily loaded
#: rolling element that defines C0 is 4 000 MPa for roller bearings (line contact),
#: 4 200 MPa for other ball bearings and 4 600 MPa for self-aligning ball bearings.
ISO76_ROLLER_STRESS_PA = 4.0e9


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
    compared with is ISO 76's C0 stress for roller (line-contact) bearings. 0 for F <= 0.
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


def static_margin(static_load_rating_N: float, peak_force_N: float) -> float | None:
    """The static safety factor s0 = C0 / P0 of ISO 76 (-): C0 the bearing's basic static
    load rating, P0 the peak normal contact force of the drop. None when the bearing saw no
    contact (P0 = 0): "no contact" is never a number (not inf), in summary.json, in sweep
    rows or in envelope.json."""
    return float(static_load_rating_N / peak_force_N) if peak_force_N > 0.0 else None


def hertz_margin(p0_Pa: float, limit_Pa: float = ISO76_ROLLER_STRESS_PA) -> float | None:
    """The Hertz stress margin limit / p0 (-), ISO 76's 4 000 MPa by default; None when the
    bearing saw no contact (p0 = 0)."""
    return float(limit_Pa / p0_Pa) if p0_Pa > 0.0 else None
