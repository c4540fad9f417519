"""The whirl classification and the metrics of summary.json."""

from __future__ import annotations

import numpy as np
import pytest

from dropsim.maneuver import ManeuverProfile
from dropsim.results import CONTACT_PERSISTENT, WHIRL_RATIO_RUB, summary, whirl_windows
from dropsim.solver import simulate


def test_weightless_rotor_on_its_orbit_never_touches(baseline):
    p = baseline.replace(**{"solver.duration_s": 0.1})
    r = simulate(p, ManeuverProfile.fixed_base(0.0, p.load.gravity_m_s2, 0.1))
    for rows in whirl_windows(r):
        assert {w["regime"] for w in rows} == {"no contact"}
    s = summary(r)
    assert all(b["first_contact_s"] is None for b in s["bearings"])


def test_resting_rotor_is_rubbing_at_the_load_direction(baseline):
    p = baseline.replace(
        **{"rotor.speed_rpm": 0.0, "solver.duration_s": 0.3, "rotor.rayleigh_alpha_1_s": 500.0}
    )
    r = simulate(p)
    for rows in whirl_windows(r):
        late = rows[-2:]
        assert all(w["regime"] == "rubbing at the load direction" for w in late), late
        assert all(w["contact_fraction"] >= CONTACT_PERSISTENT for w in late)


def test_dry_friction_backward_whirl_is_labelled(baseline):
    """Weightless and released from rest, the drifting rotor reaches the wall and dry
    friction drives it into backward whirl (journal angle turning against the spin)."""
    p = baseline.replace(**{"solver.duration_s": 0.35, "initial.state": "rest"})
    r = simulate(p, ManeuverProfile.fixed_base(0.0, p.load.gravity_m_s2, 0.35))
    for rows in whirl_windows(r):
        last = rows[-1]
        assert last["regime"] == "backward whirl"
        assert last["whirl_ratio"] < -WHIRL_RATIO_RUB
    ratios = [w["whirl_ratio"] for w in whirl_windows(r)[0]]
    assert np.all(np.isfinite(ratios))


def test_whirl_direction_is_relative_to_the_spin(baseline):
    """Spinning the other way, the mirror image in the x-z plane (y -> -y; spin direction -1
    and the unbalance phase 180 deg - phase), the journal whirls the other way round in B
    and it is still backward whirl: the whirl ratio is taken against the signed speed."""
    p = baseline.replace(**{"solver.duration_s": 0.35, "initial.state": "rest"})
    prof = ManeuverProfile.fixed_base(0.0, p.load.gravity_m_s2, 0.35)
    mirror = {
        f"rotor.disks[{i}].unbalance_phase_deg": 180.0 - d.unbalance_phase_deg
        for i, d in enumerate(p.rotor.disks)
    }
    a = whirl_windows(simulate(p, prof))
    b = whirl_windows(simulate(p.replace(**{"rotor.spin_direction": -1, **mirror}), prof))
    for wa, wb in zip(a, b, strict=True):
        assert [w["regime"] for w in wa] == [w["regime"] for w in wb]
        assert wa[-1]["regime"] == "backward whirl"
        # the mirrored runs agree to round-off at first, then dry-friction whirl amplifies
        # it (~1e-6 at 0.35 s); the first window starts at the release from rest, where the
        # journal sits at the centre and its angle is not defined (0 or pi)
        touch = [k for k, w in enumerate(wa) if w["t_start_s"] > 0.0]
        assert len(touch) >= 5
        np.testing.assert_allclose(
            [wb[k]["whirl_ratio"] for k in touch], [wa[k]["whirl_ratio"] for k in touch],
            rtol=1e-4,
        )  # fmt: skip


def test_a_reversed_spin_rolls_its_rings_the_other_way(baseline):
    """Spinning about -x_B (0.2 s fixed-base drop at 18 000 r/min), the mirror image in the
    x-z plane of the +x_B run (y -> -y, unbalance phase 180 deg - phase): the rolling ring
    speed is -Omega R_j / R_ring with Table 2's radii (34.5 / 35 mm, 39.5 / 40 mm), the
    rings spin up towards it on the same (negative) side, and ring and rolling speeds are
    the +x_B run's negated."""
    p = baseline.replace(**{"solver.duration_s": 0.2})
    mirror = {
        f"rotor.disks[{i}].unbalance_phase_deg": 180.0 - d.unbalance_phase_deg
        for i, d in enumerate(p.rotor.disks)
    }
    a = summary(simulate(p))
    b = summary(simulate(p.replace(**{"rotor.spin_direction": -1, **mirror})))
    omega = 18000.0 * np.pi / 30.0
    for ba, bb, rho in zip(a["bearings"], b["bearings"], (34.5 / 35.0, 39.5 / 40.0), strict=True):
        assert bb["rolling_ring_speed_rad_s"] == pytest.approx(-omega * rho, rel=1e-14)
        assert bb["rolling_ring_speed_rad_s"] == -ba["rolling_ring_speed_rad_s"]
        # near rolling at 0.2 s: within 0.5 % of it, on its side (0.2 % / 0.02 % measured)
        assert bb["final_ring_speed_rad_s"] == pytest.approx(
            bb["rolling_ring_speed_rad_s"], rel=5e-3
        )
        # the peak (at the spin-up) mirrors to round-off; by 0.2 s the dry-friction
        # contact has amplified the mirrored runs' round-off to ~2e-4 in the final speed
        assert bb["max_ring_speed_rad_s"] == pytest.approx(-ba["max_ring_speed_rad_s"], rel=1e-7)
        assert bb["final_ring_speed_rad_s"] == pytest.approx(
            -ba["final_ring_speed_rad_s"], rel=1e-3
        )


def test_a_coast_down_reports_its_rolling_speed_and_whirl_at_the_falling_spin(baseline):
    """A short coast-down on held rings (1 000 r/min, 0.1 s: the spin falls about 1 % under
    the journal friction): the rolling ring speed is Omega R_j / R_ring with Omega of the
    history's last row and Table 2's radii (34.5 / 35 mm, 39.5 / 40 mm), not the starting
    speed; each window's ratio divides by the trapezoidal mean of the stored rotor speed
    over its rows; a streamed run gives the same summary."""
    from dropsim import history as hs
    from dropsim.event import EventOptions
    from dropsim.summary_view import rows

    p = baseline.replace(
        **{
            "solver.duration_s": 0.1,
            "rotor.speed_rpm": 1000.0,
            "contact.drag_viscous_N_m_s": 1.0e3,  # holds the rings: the journal slides
        }
    )
    ev = EventOptions(coast_down=True)
    r = simulate(p, event=ev, chunk_steps=97)
    s = summary(r)
    t, om = r.extra["t_s"], r.extra["rotor_speed_rad_s"]
    start = 1000.0 * np.pi / 30.0
    assert om[0] == start and om[-1] < 0.995 * start
    for b, rho in zip(s["bearings"], (34.5 / 35.0, 39.5 / 40.0), strict=True):
        assert b["rolling_ring_speed_rad_s"] == pytest.approx(om[-1] * rho, rel=1e-14)
        assert b["rolling_ring_speed_rad_s"] < 0.995 * start * rho
        for w in b["whirl"]:
            m = (t >= w["t_start_s"]) & (t <= w["t_end_s"])
            mean = np.trapezoid(om[m], t[m]) / (t[m][-1] - t[m][0])
            assert w["mean_spin_rad_s"] == pytest.approx(mean, rel=1e-12)
    labels = [x.label for x in rows(s)]
    assert "rolling ring speed at the end" in labels and "rolling ring speed" not in labels
    stream = hs.HistoryStream(
        r.system, n_rows=hs.history_rows(p.solver.n_steps, p.solver.decimation)
    )
    lean = simulate(p, event=ev, system=r.system, chunk_steps=61, sink=stream,
                    keep_history=False)  # fmt: skip
    stream.close()
    a, b2 = summary(lean, history=stream), s
    assert a["bearings"] == b2["bearings"]
