"""drop-sim reproduce: cases, parallel runner, CSV/figure/REPORT outputs (short durations)."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from dropsim.studies import impact_bound, impact_peaks, overload_cases, roll_cases, turn_cases


def test_case_lists_cover_the_paper():
    labels = [c.info["paper_label_g"] for c in overload_cases() if c.key.startswith("k")]
    assert labels[0] == "-9g" and labels[-1] == "+9g" and len(labels) == 19
    ns = {c.info["paper_label_g"]: c.info["n"] for c in overload_cases() if c.key.startswith("k")}
    assert ns["-1g"] == 0.0 and ns["+0g"] == 1.0, "DESIGN.md mapping n = 1 + k"
    wx = {c.key: c.info["wx"] for c in roll_cases()}
    assert wx["roll-pi"] == pytest.approx(-np.pi) and wx["roll-2pi"] == pytest.approx(-2 * np.pi)
    assert {c.key for c in turn_cases()} >= {"baseline", "lateral", "yaw", "coupled"}


def test_impact_peaks_are_local_maxima():
    x = np.array([0, 0, 5, 2, 0, 0, 7, 7, 1, 0.5, 0])
    np.testing.assert_array_equal(impact_peaks(x), [5.0, 7.0])


def test_impact_bound_hand_value():
    hb = impact_bound()
    assert hb["k_N_m"] == pytest.approx(1.0 / (1 / 1.5e8 + 1 / 3e8))
    assert hb["v_m_s"] == pytest.approx((2 * 9.80665 * 0.25e-3) ** 0.5)


@pytest.fixture(scope="module")
def turn_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro") / "turn"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "dropsim.cli",
            "reproduce",
            "turn",
            "--duration",
            "0.03",
            "--workers",
            "2",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, proc


def test_reproduce_turn_writes_csv_figures_report(turn_run):
    out, proc = turn_run
    rows = list(csv.DictReader(open(out / "turn.csv")))
    assert [r["case"] for r in rows][:4] == ["baseline", "lateral", "yaw", "coupled"]
    assert set(rows[0]) >= {"case", "peak_N_tdb1", "peak_N_tdb2"}
    assert float(rows[3]["paper_peak_N"]) == 16305.0
    for fig in ("fig11_turn_transient.png", "fig12_turn_orbits.png", "fig13_turn_peaks.png"):
        assert (out / fig).stat().st_size > 10_000
    report = (out / "REPORT.md").read_text()
    assert "No parameter was calibrated" in report and "16305" in report
    assert "baseline < lateral < yaw < coupled" in report


def test_reproduce_rejects_unknown_study(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "dropsim.cli", "reproduce", "spin", "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and "overload, roll, turn" in proc.stderr
    assert not (tmp_path / "x").exists()
