"""Run folders (atomic writing) and the whirl classification of summary.json."""

from __future__ import annotations

import numpy as np
import pytest

from dropsim.errors import DropSimError
from dropsim.maneuver import ManeuverProfile
from dropsim.results import (
    CONTACT_PERSISTENT,
    MARKER,
    WHIRL_RATIO_RUB,
    atomic_run_folder,
    summary,
    whirl_windows,
)
from dropsim.solver import simulate


def test_atomic_folder_leaves_nothing_on_failure(tmp_path):
    def fill(tmp):
        (tmp / "half.txt").write_text("x")
        raise RuntimeError("solver blew up")

    with pytest.raises(RuntimeError):
        atomic_run_folder(tmp_path / "run", fill)
    assert list(tmp_path.iterdir()) == []


def test_atomic_folder_refuses_existing_and_replaces_with_overwrite(tmp_path):
    out = tmp_path / "run"
    atomic_run_folder(out, lambda t: (t / "a").write_text("1"))
    with pytest.raises(DropSimError):
        atomic_run_folder(out, lambda t: (t / "b").write_text("2"))
    atomic_run_folder(out, lambda t: (t / "b").write_text("2"), overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "b"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_overwrite_never_replaces_a_folder_drop_sim_did_not_write(tmp_path):
    precious = tmp_path / "thesis"
    precious.mkdir()
    (precious / "chapter1.tex").write_text("years of work")
    with pytest.raises(DropSimError, match="not a drop-sim run folder"):
        atomic_run_folder(precious, lambda t: (t / "a").write_text("1"), overwrite=True)
    assert (precious / "chapter1.tex").read_text() == "years of work"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thesis"]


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
