"""Drop results: ``DropResult``, summary metrics and whirl classification.

The summary of a run that streams its history (``dropsim.run_writer.open_stream``) comes
from the stream (``dropsim.history``), so its memory is bounded whatever the duration; a
result that kept its history gives the same summary. The run folder itself is written by
``dropsim.run_writer``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ._version import __version__
from .bearings import BearingModel, hertz_line_stress, hertz_margin, static_margin
from .history import Columns, HistoryStream, result_chunk
from .maneuver import ManeuverProfile
from .system import SystemModel
from .whirl_windows import (
    BACKWARD,
    BOUNCING,
    CONTACT_PERSISTENT,
    FORWARD,
    NO_CONTACT,
    REGIMES,
    RUBBING,
    WHIRL_RATIO_RUB,
    WHIRL_WINDOW_S,
)

if TYPE_CHECKING:
    import pandas as pd

    from .params import Params

__all__ = [
    "BACKWARD",
    "BOUNCING",
    "CONTACT_PERSISTENT",
    "FORWARD",
    "NO_CONTACT",
    "REGIMES",
    "RUBBING",
    "WHIRL_RATIO_RUB",
    "WHIRL_WINDOW_S",
    "DropResult",
    "dominant_regime",
    "journal_angle",
    "profile_frame",
    "response_frame",
    "summary",
    "whirl_windows",
]


@dataclass(frozen=True)
class DropResult:
    """Decimated history and full-resolution peaks of one drop (SI, frame B). A run that
    streamed its history (``simulate(keep_history=False)``) holds only its first and last
    rows here; its summary and figures come from the stream (``dropsim.history``)."""

    system: SystemModel
    profile: ManeuverProfile
    t: np.ndarray
    u: np.ndarray  # (nt, n)
    v: np.ndarray  # (nt, n)
    Fn: np.ndarray  # (nt, nb) at the stored instants
    Ft: np.ndarray
    delta: np.ndarray
    Fn_window_peak: np.ndarray  # (nt, nb) max Fn over each decimation window
    peaks: np.ndarray  # (nb, 5) max Fn, t(max Fn), max delta, max |Ft|, max |ring speed|
    contact_steps: np.ndarray  # (nb,)
    first_contact_step: np.ndarray  # (nb,), -1 none
    n_steps: int
    newton_iterations: int
    substep_retries: int
    wall_s: float
    static_reactions_N: np.ndarray
    meta: dict = field(default_factory=dict)
    #: the kernel's counters (``dropsim._kernel_layout.COUNTER_FIELDS``): Newton iterations,
    #: linear solves, maneuver-iteration passes, refactorisations, ...
    solver_counts: dict[str, int] = field(default_factory=dict)
    #: the event's summary sections (``amb``, ``rotor_speed``, ``energy``, ``thermal``;
    #: ``dropsim.event``), merged into summary.json at the top level; empty for a plain drop
    event: dict = field(default_factory=dict)
    #: decimated histories of the event columns for figures (``t_s`` and the named,
    #: unit-suffixed columns of ``solver.HistoryChunk.extra``); empty for a plain drop
    extra: dict = field(default_factory=dict)

    @property
    def dt(self) -> float:
        return self.system.params.solver.dt_s


def journal_angle(result: DropResult, b: int) -> np.ndarray:
    """Unwrapped angular position (rad) of bearing b's journal relative to its inner ring."""
    j = result.system.contact_dofs[b]
    i = result.system.inner_dofs(b)
    y = result.u[:, j[0]] - result.u[:, i[0]]
    z = result.u[:, j[1]] - result.u[:, i[1]]
    return np.unwrap(np.arctan2(z, y))


def whirl_windows(result: DropResult, window_s: float = WHIRL_WINDOW_S) -> list[list[dict]]:
    """Per bearing, per window: whirl-frequency ratio, contact fraction and regime label
    (``dropsim.whirl_windows.WhirlWindows``) of a result that kept its history."""
    return HistoryStream.of_result(result, window_s=window_s).windows()


def _hertz(force: float, brg: BearingModel, p: Params) -> float:
    """Hertz line-contact pressure of the journal on the ring bore at ``force`` (Pa)."""
    return hertz_line_stress(
        float(force),
        _width(p, brg),
        brg.journal_radius,
        brg.ring_radius,
        p.rotor.youngs_modulus_Pa,
        p.rotor.poisson_ratio,
    )


def _width(p: Params, brg: BearingModel) -> float:
    return next(b.width_m for b in p.bearings if b.name == brg.name)


def dominant_regime(regimes: list[str]) -> str | None:
    """Most frequent regime over the windows; ties go to the one seen last (deterministic,
    independent of hash seeds)."""
    if not regimes:
        return None
    last = {r: i for i, r in enumerate(regimes)}
    return max(last, key=lambda r: (regimes.count(r), last[r]))


def _simulated_s(n_steps: int, dt: float) -> float:
    """n_steps dt, to 12 significant digits (1e5 x 1e-5 s is 1 s, not 1.0000000000000002)."""
    return float(f"{n_steps * dt:.12g}")


def summary(
    result: DropResult,
    extra: dict[str, Any] | None = None,
    *,
    history: HistoryStream | None = None,
) -> dict[str, Any]:
    """The summary.json content (every number in SI, unit in the key). ``history``: the
    stream the run's history went to (``run_writer.open_stream``); without it the result's
    history is read (a result of ``simulate(keep_history=False)`` is refused: its rows are
    gone)."""
    s = result.system
    p = s.params
    dt = p.solver.dt_s
    hist = history if history is not None else HistoryStream.of_result(result)
    whirl = hist.windows()
    final = hist.final
    bearings = []
    # An AMB-levitated run: the contact fraction and the dominant regime describe the drop,
    # from the AMB failure (or the touchdown when the AMB held until saturation) on, not the
    # levitated seconds before it, when no bearing can touch.
    amb = (getattr(result, "event", None) or {}).get("amb") or {}
    drop_from = amb.get("failure_s")
    if drop_from is None:
        drop_from = amb.get("touchdown_s")
    drop_steps = result.n_steps
    if drop_from is not None:
        drop_steps = max(result.n_steps - int(round(float(drop_from) / dt)), 1)
    for b, brg in enumerate(s.bearings):
        first = int(result.first_contact_step[b])
        windows = whirl[b]
        if drop_from is not None:
            windows = [w for w in windows if w["t_end_s"] > float(drop_from) + 1e-12]
        regimes = [w["regime"] for w in windows]
        bearings.append(
            {
                "name": brg.name,
                "node": int(brg.node),
                "x_m": float(brg.x),
                "peak_normal_force_N": float(result.peaks[b, 0]),
                "peak_normal_force_time_s": round(float(result.peaks[b, 1]), 10),
                "max_penetration_m": float(max(result.peaks[b, 2], 0.0)),
                "peak_friction_force_N": float(result.peaks[b, 3]),
                "first_contact_s": None if first < 0 else round(first * dt, 10),
                # over the drop for an AMB-levitated run (``drop_from_s``)
                "contact_fraction": float(result.contact_steps[b]) / drop_steps,
                # the last stored row of the history (solver.history_end_s)
                "final_ring_speed_rad_s": float(final.ring_speed_rad_s[b]),
                "max_ring_speed_rad_s": float(result.peaks[b, 4]),
                # Omega R_j / R_ring at the same row: the signed rotor speed there (the sign
                # of the ring speeds; a coast-down has slowed it from rotor.spin_rad_s)
                "rolling_ring_speed_rad_s": float(
                    final.rotor_speed_rad_s * brg.journal_radius / brg.ring_radius
                ),
                "clearance_m": float(brg.clearance),
                "contact_stiffness_N_m_n": float(brg.Kc),
                "contact_exponent": float(brg.exponent),
                "hunt_crossley_lambda_s_m": float(brg.lam),
                "static_load_rating_N": float(p.bearings[b].static_load_rating_N),
                # None (null) when the bearing saw no contact: bearings.static_margin
                "margin_C0_over_peak": static_margin(
                    p.bearings[b].static_load_rating_N, float(result.peaks[b, 0])
                ),
                "hertz_p0_at_peak_Pa": (p0 := _hertz(result.peaks[b, 0], brg, p)),
                "margin_hertz_limit_over_p0": hertz_margin(p0),
                "dominant_regime": dominant_regime(regimes),
                "whirl": whirl[b],
            }
        )
    reac = result.static_reactions_N
    out = {
        "version": __version__,
        "profile": result.profile.name,
        "bearings": bearings,
        "rotor_mass_kg": float(s.rotor.total_mass),
        "static_reactions_N": [
            {"name": brg.name, "y_N": float(reac[b, 0]), "z_N": float(reac[b, 1])}
            for b, brg in enumerate(s.bearings)
        ],
        "whirl_thresholds": {
            "window_s": hist.whirl.w,
            "persistent_contact_fraction": CONTACT_PERSISTENT,
            "rubbing_max_abs_whirl_ratio": WHIRL_RATIO_RUB,
        },
        "solver": {
            "dt_s": dt,
            # what was simulated: n_steps x dt_s (the parameters refuse a dt that does not
            # divide the duration)
            "duration_s": _simulated_s(result.n_steps, dt),
            "n_steps": result.n_steps,
            "hht_alpha": p.solver.hht_alpha,
            "newton_iterations_per_step": result.newton_iterations / max(result.n_steps, 1),
            "substep_retries": result.substep_retries,
            "wall_s": result.wall_s,
            "stored_every_steps": p.solver.decimation,
            "stored_rows": hist.rows,
            # time of the last stored row: the final values are read there
            "history_end_s": final.t_s,
        },
        "parameters": p.to_dict(),
    }
    # the whole-event sections of the kernel (AMB, rotor speed, energy, thermal)
    out.update(getattr(result, "event", None) or {})
    if drop_from is not None:  # run clock of the drop's start (AMB-levitated runs)
        out["drop_from_s"] = float(drop_from)
    if extra:
        out.update(extra)
    return out


def response_frame(result: DropResult) -> pd.DataFrame:
    """The stored history with named, unit-suffixed columns (a result that kept it)."""
    import pandas as pd

    return pd.DataFrame(_response_columns(result))


def _response_columns(result: DropResult) -> dict[str, np.ndarray]:
    ch = result_chunk(result)
    return Columns.of(result.system).arrays(ch.t, ch.u, ch.v, ch.bearing_rows, ch.extra)


def profile_frame(profile: ManeuverProfile) -> pd.DataFrame:
    import pandas as pd

    tab = profile.table()
    df = pd.DataFrame(
        tab,
        columns=[
            "t_s",
            "wx_rad_s",
            "wy_rad_s",
            "wz_rad_s",
            "wx_dot_rad_s2",
            "wy_dot_rad_s2",
            "wz_dot_rad_s2",
            "fx_m_s2",
            "fy_m_s2",
            "fz_m_s2",
        ],
    )
    if profile.attitude is not None:
        for j, c in enumerate(("phi_rad", "theta_rad", "psi_rad")):
            df[c] = profile.attitude[:, j]
    return df
