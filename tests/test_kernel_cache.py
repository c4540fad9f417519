"""The kernels' numba cache follows their sources: a change in any kernel module (inlined into
the time loop, whose cache numba keys on its own file only) clears the cached kernels."""

from __future__ import annotations

from pathlib import Path

import pytest

from dropsim import _kernel_cache as kc


def _package(tmp_path: Path) -> Path:
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "_hht_kernels.py").write_text("def loop(): return inner()\n")
    (pkg / "_contact_kernels.py").write_text("def inner(): return 1\n")
    (pkg / "solver.py").write_text("x = 1\n")
    return pkg


def _cached(pkg: Path) -> list[Path]:
    files = [
        pkg / "__pycache__" / "_hht_kernels.loop-1.py311.nbi",
        pkg / "__pycache__" / "_hht_kernels.loop-1.py311.1.nbc",
        pkg / "__pycache__" / "_contact_kernels.inner-1.py311.nbi",
    ]
    for f in files:
        f.write_bytes(b"compiled")
    return files


def test_an_edited_inlined_kernel_clears_the_cache(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    pkg = _package(tmp_path)
    other = pkg / "__pycache__" / "solver.cpython-311.pyc"
    other.write_bytes(b"pyc")
    files = _cached(pkg)
    assert kc.refresh(pkg)  # no stamp yet: compiled from unknown sources
    assert not any(f.exists() for f in files) and other.exists()
    files = _cached(pkg)
    assert not kc.refresh(pkg)  # same sources: the cache stays
    assert all(f.exists() for f in files)
    (pkg / "solver.py").write_text("x = 2\n")  # not a kernel: the cache stays
    assert not kc.refresh(pkg)
    (pkg / "_contact_kernels.py").write_text("def inner(): return 2\n")
    assert kc.refresh(pkg)
    assert not any(f.exists() for f in files)


def test_a_user_cache_folder_and_a_read_only_package_are_left_alone(tmp_path, monkeypatch):
    pkg = _package(tmp_path)
    files = _cached(pkg)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert not kc.refresh(pkg) and all(f.exists() for f in files)
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert not kc.refresh(tmp_path / "missing")  # no package there: nothing to do, no error


@pytest.mark.parametrize("name", ["_hht_kernels.py", "_kernel_layout.py", "_kernels.py"])
def test_the_digest_covers_every_kernel_module(name):
    pkg = Path(kc.__file__).parent
    assert (pkg / name).is_file()
    assert name in [p.name for p in pkg.glob(kc.KERNEL_SOURCES)]


# ----------------------------------------------------------------------------- lean loading
_DRIVER = r"""
import hashlib, sys
import numpy as np
from dropsim.event import EventOptions
from dropsim.maneuver import ManeuverProfile
from dropsim.params import load_params
from dropsim.solver import simulate

p = load_params().replace(**{"solver.duration_s": 0.02})
t = np.linspace(0.0, 0.02, 5)
g = 9.80665
turn = ManeuverProfile(  # a pull-up building up: rates, their derivatives, load factor
    t=t,
    w=np.column_stack([0.2 * t / 0.02, 0.5 * t / 0.02, 0.1 + 0 * t]),
    w_dot=np.column_stack([10.0 + 0 * t, 25.0 + 0 * t, 0 * t]),
    f=np.column_stack([0 * t, 0.3 * g + 0 * t, g * (1.0 + 100.0 * t)]),
    name="pull-up",
)
h = hashlib.sha256()
runs = (
    (None, None),  # the fixed-base drop
    (turn, None),  # a time-varying maneuver: every Eq. 8 term
    (None, EventOptions(amb=True, fail_at_s=0.004, coast_down=True)),  # the whole event
)
for profile, event in runs:
    r = simulate(p, profile, event=event)
    for a in (r.t, r.u, r.v, r.Fn):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
print(h.hexdigest(), "numba.np.arraymath" in sys.modules)
"""


def _driver(lean: str) -> tuple[str, bool]:
    import os
    import subprocess
    import sys

    env = dict(os.environ, **{kc.LEAN_SWITCH: lean})
    out = subprocess.run(
        [sys.executable, "-c", _DRIVER], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    return out[0], out[1] == "True"


def test_lean_loading_gives_numbas_results_bit_for_bit_without_the_refresh():
    """The kernels loaded without numba's registry refresh (``lean_loading``) compute the
    same numbers to the last bit as numba's own loading, on the fixed base, under a
    maneuver and through the AMB failure and coast-down; and the refresh (the import of
    numba's lowering, e.g. numba.np.arraymath) is really skipped."""
    import os
    import subprocess
    import sys

    probe = "from dropsim import _kernel_cache as k; print(k.lean_loading())"
    on = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    if on.stdout.strip() != "True":
        pytest.skip("lean loading is off for this numba version (LEAN_NUMBA)")
    _driver("1")  # warms numba's cache (compiles on a fresh one: the refresh is then needed)
    lean, refreshed = _driver("1")
    cache = Path(kc.__file__).parent / "__pycache__"
    writable = not os.environ.get("NUMBA_CACHE_DIR") and os.access(cache, os.W_OK)
    if refreshed and not writable:
        pytest.skip("numba's cache is not writable here: nothing can load lean")
    assert not refreshed, "a warm cache loaded numba's slow way (or compiled again)"
    standard, standard_refreshed = _driver("0")
    assert standard_refreshed  # numba's own loading imports its lowering
    assert lean == standard


def test_every_kernel_module_installs_lean_loading_on_import():
    """A module with numba kernels imports, itself or through another kernel module, one
    that calls ``lean_loading()`` at import: its kernels never load numba's slow way first."""
    import ast

    pkg = Path(kc.__file__).parent
    mods = {p.stem: p.read_text() for p in pkg.glob(kc.KERNEL_SOURCES)}

    def imports(src: str) -> set[str]:
        out: set[str] = set()
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                out.add(node.module)
        return out

    installs = {m for m, s in mods.items() if "\nlean_loading()" in s}

    def covered(m: str, seen: frozenset[str] = frozenset()) -> bool:
        return m in installs or any(
            covered(i, seen | {m}) for i in imports(mods[m]) if i in mods and i not in seen
        )

    with_kernels = [m for m, s in mods.items() if "@njit" in s]
    assert with_kernels and installs
    assert [m for m in with_kernels if not covered(m)] == []


def test_the_package_import_loads_no_numba():
    """``import dropsim`` (done by every command, ``--help`` and the figure worker) clears a
    stale kernel cache but imports neither numba nor matplotlib: numba costs 0.2-0.5 s and
    is imported by the kernel modules, when a drop needs them."""
    import subprocess
    import sys

    probe = "import sys, dropsim; print(sorted({'numba', 'matplotlib'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
