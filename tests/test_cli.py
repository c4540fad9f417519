"""The drop-sim command line: run folders, summaries, modes JSON (short simulated times)."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "dropsim.cli", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture(scope="module")
def drop_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    proc = run("drop", "--duration", "0.03", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_drop_writes_complete_run_folder(drop_run):
    out, proc = drop_run
    for name in ("response.parquet", "profile.parquet", "summary.json"):
        assert (out / name).is_file()
    for fig in ("orbit.png", "displacement.png", "contact_force.png", "ring_speed.png"):
        assert (out / "figures" / fig).stat().st_size > 10_000
    assert "peak normal force Fn" in proc.stdout and " N " in proc.stdout
    assert "within rating, margin" in proc.stdout  # the verdict against C0 comes first
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")], "no temp folders"


def test_summary_schema(drop_run):
    out, _ = drop_run
    s = json.loads((out / "summary.json").read_text())
    assert {"bearings", "rotor_mass_kg", "static_reactions_N", "parameters", "version"} <= set(s)
    for b in s["bearings"]:
        assert {
            "name",
            "node",
            "peak_normal_force_N",
            "max_penetration_m",
            "first_contact_s",
            "contact_fraction",
            "final_ring_speed_rad_s",
        } <= set(b)
        assert b["first_contact_s"] == pytest.approx(0.00714, rel=0.05)
    assert s["parameters"]["solver"]["duration_s"] == 0.03


def test_response_columns_carry_units(drop_run):
    out, _ = drop_run
    df = pd.read_parquet(out / "response.parquet")
    for col in (
        "t_s",
        "TDB1_journal_y_m",
        "TDB2_journal_z_m",
        "TDB1_inner_y_m",
        "TDB1_Fn_N",
        "TDB2_Ft_N",
        "TDB1_ring_speed_rad_s",
        "disk1_y_m",
        "disk2_z_m",
    ):
        assert col in df.columns
    assert df["t_s"].iloc[-1] == pytest.approx(0.03)


def test_existing_run_folder_is_refused(drop_run):
    out, _ = drop_run
    proc = run("drop", "--duration", "0.001", "--out", str(out))
    assert proc.returncode != 0 and "exists" in proc.stderr and "Traceback" not in proc.stderr


def test_modes_json_and_campbell(tmp_path):
    js = tmp_path / "modes.json"
    png = tmp_path / "campbell.png"
    proc = run(
        "modes",
        "--speeds-rpm",
        "0,18000",
        "--json",
        str(js),
        "--campbell",
        str(png),
        "--support-stiffness",
        "1e8",
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(js.read_text())
    assert data["speeds_rpm"] == [0.0, 18000.0]
    for m in data["modes"]:
        assert m["frequencies_hz"] == sorted(m["frequencies_hz"]) and m["frequencies_hz"][0] > 0
        assert set(m["whirl"]) <= {"forward", "backward"}
    assert png.stat().st_size > 10_000
    assert "critical speeds" in proc.stdout


def test_free_free_modes_leave_out_rigid_body_zeros(tmp_path):
    js = tmp_path / "m.json"
    proc = run(
        "modes", "--speeds-rpm", "0", "--json", str(js), "--campbell", str(tmp_path / "c.png")
    )
    assert proc.returncode == 0, proc.stderr
    f = json.loads(js.read_text())["modes"][0]["frequencies_hz"]
    assert f[0] > 100.0, "first free-free bending mode, not a rigid-body zero"


def test_params_command_writes_a_copy_that_loads_back(tmp_path):
    copy = tmp_path / "mine.toml"
    proc = run("params", "--out", str(copy))
    assert proc.returncode == 0, proc.stderr
    assert "Table 1" in copy.read_text()
    from dropsim.params import load_params

    assert load_params(copy) == load_params()
    proc = run("params", "--out", str(copy))
    assert proc.returncode == 2 and "exists" in proc.stderr


def test_help_keeps_bracketed_sections_and_defaults():
    """Help texts name TOML sections and defaults in brackets; they reach the user verbatim."""
    out = run("fly", "--help")
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())
    assert "[amb] section" in text
    assert "[default: the script's]" in text


def test_maneuvers_lists_the_shipped_rotors():
    from dropsim.params import shipped_rotors

    out = run("maneuvers")
    assert out.returncode == 0, out.stderr
    tail = out.stdout.split("Shipped rotors", 1)[1].split()
    assert set(shipped_rotors()) <= set(tail) and "ufu_amb_rig" in tail


def test_output_files_on_a_file_system_that_refuses_writes_are_one_line(tmp_path):
    """os.access says yes to root on /proc: the writes there failed after the work with a
    traceback. Now a probe file is created before any work (found by scripts/fault_suite.py)."""
    for args, opt in (
        (("params", "--out", "/proc/my.toml"), "--out /proc/my.toml"),
        (("modes", "--json", "/proc/m.json"), "--json /proc/m.json"),
    ):
        proc = run(*args, cwd=tmp_path)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.startswith(f"drop-sim: error: {opt}: cannot write into /proc (")
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not list(tmp_path.iterdir())


def test_an_os_error_the_checks_miss_is_one_line_exit_2(tmp_path):
    """An --out name longer than the file system allows (ENAMETOOLONG) is one line naming
    the path, exit 2 (the CLI's last resort for OS errors)."""
    name = "x" * 300
    proc = run("drop", "--duration", "0.005", "--out", name, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith(f"drop-sim: error: {name}: File name too long")
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not list(tmp_path.iterdir())


def test_envelope_speed_is_checked_before_it_names_the_sweep(tmp_path):
    proc = run(
        "envelope", "--nz", "1", "--yaw-rates", "0", "--pitch-rates", "0",
        "--speed-rpm", "1e300", cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "--speed-rpm 1e+300: must be a finite speed in [0, 1e+06] r/min" in proc.stderr
    assert not list(tmp_path.iterdir())


def test_a_rejected_command_leaves_no_early_figure_worker(tmp_path, monkeypatch):
    """drop, fly and replay start the figure worker before their imports
    (figure_worker.start_early); a command rejected before any run (here in this process,
    as a caller of the CLI from Python sees it) ends that worker at once."""
    import os
    import time

    from typer.testing import CliRunner

    from dropsim import figure_worker
    from dropsim.cli import app

    monkeypatch.setattr(figure_worker, "_cores", lambda: 2)  # a worker even where one core
    runner = CliRunner()
    for args in (
        ["fly", "no_such_script.xml", "--out", str(tmp_path / "a")],  # fails before the run
        ["drop", "--min-speed-rpm", "100", "--out", str(tmp_path / "b")],  # no --coast-down
        ["drop", "--mu", "-1", "--out", str(tmp_path / "c")],  # refused by the checks
    ):
        t = time.perf_counter()
        res = runner.invoke(app, args)
        assert res.exit_code != 0 or res.exception is not None, args
        assert time.perf_counter() - t < 30.0
        assert figure_worker._EARLY is None, args
        assert figure_worker.worker_pids(os.getpid()) == [], args
