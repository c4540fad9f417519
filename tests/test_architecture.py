"""Layering contracts (STYLE.md 1): kernels import only math/numpy/numba; only the CLI imports
typer, only plots import matplotlib, only the flight adapter imports jsbsim."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    exe = shutil.which("lint-imports") or str(Path(sys.executable).parent / "lint-imports")
    if not Path(exe).exists():
        pytest.fail("import-linter is part of the test extra: pip install '.[test]'")
    proc = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-2000:]


def test_importing_the_package_does_no_heavy_imports():
    code = (
        "import sys, dropsim, dropsim.solver, dropsim.results;"
        "bad = [m for m in ('jsbsim', 'matplotlib', 'typer') if m in sys.modules];"
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""
