"""numba's on-disk cache of the kernels, kept in step with their sources.

numba keys a cached function on its own file (timestamp and size). The HHT time loop in
``_hht_kernels`` inlines functions of the other kernel modules, so after an edit of one of
those the cache would still hold, and run, the loop compiled from the old code. ``refresh``
digests the source of every kernel module at import of the package and, when the digest
differs from the one stored beside the cache, removes the package's cached kernels; numba then
compiles them afresh on first use (as on a fresh install). A cache the user placed elsewhere
(``NUMBA_CACHE_DIR``) is left to the user.

``lean_loading`` (called at import of the kernel modules) lets numba load the cached kernels
without the refresh of its compiler that it does before every cache load (0.25-0.45 s of a
run's start).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

#: the kernel modules, whose compiled forms call one another
KERNEL_SOURCES = "_*kernel*.py"
#: the digest of their sources the cache was compiled from, beside numba's files
STAMP = "dropsim-kernels.sha256"


def kernel_digest(package_dir: Path) -> str:
    """SHA-256 over the names and bytes of the kernel modules in ``package_dir``."""
    h = hashlib.sha256()
    for f in sorted(package_dir.glob(KERNEL_SOURCES)):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def refresh(package_dir: Path | None = None) -> bool:
    """Remove the cached kernels of ``package_dir`` (default: this package) if they were
    compiled from other kernel sources than today's; True when something was removed.
    Never raises for an unwritable or missing cache (an installed, read-only package)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    pkg = package_dir if package_dir is not None else Path(__file__).resolve().parent
    cache = pkg / "__pycache__"
    try:
        digest = kernel_digest(pkg)
        stamp = cache / STAMP
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        removed = False
        for f in cache.glob("_*kernel*.nb[ic]"):
            f.unlink(missing_ok=True)
            removed = True
        if cache.is_dir():
            tmp = cache / f".{STAMP}.{os.getpid()}"
            tmp.write_text(digest + "\n")
            os.replace(tmp, stamp)
        return removed
    except OSError:
        return False


#: numba versions (major, minor), inclusive, whose cache loading ``lean_loading`` was checked
#: against (0.68.1): the same results bit for bit as numba's own loading, every kernel path
#: (tests/test_kernel_cache.py). Outside them numba loads our kernels its own way.
LEAN_NUMBA = ((0, 68), (0, 68))
#: ``DROPSIM_LEAN_JIT_LOAD=0`` loads the cached kernels numba's own way.
LEAN_SWITCH = "DROPSIM_LEAN_JIT_LOAD"
#: the modules whose cached functions load the lean way: this package's kernels
LEAN_MODULES = "dropsim._"


def lean_loading() -> bool:
    """Let numba load this package's cached kernels without refreshing its compiler first.

    Before every load from its on-disk cache numba refreshes the registries of its compiler:
    it imports the lowering of the whole numpy API it supports (and scipy.linalg with it),
    0.25-0.45 s of a 1.5 s run on the benchmark machine, against 0.09 s to load our kernels.
    A cached kernel is machine code: it needs numba's runtime (NRT: started here) and the
    helper symbols numba registers when its compiler context is made, not the lowering.
    numba's compiler still refreshes before anything is compiled, and every function that is
    not one of ours loads numba's way. Installed once per process, on kernel import; False
    when numba's version is outside ``LEAN_NUMBA``, the switch is off or numba's cache
    internals are not the ones checked."""
    if os.environ.get(LEAN_SWITCH, "1") == "0":
        return False
    try:
        import numba
        from numba.core import caching
        from numba.core.runtime import rtsys
    except ImportError:
        return False
    current = caching.Cache.load_overload
    if getattr(current, "_dropsim_lean", False):
        return True
    try:
        version = tuple(int(p) for p in numba.__version__.split(".")[:2])
    except ValueError:
        return False
    lo, hi = LEAN_NUMBA
    needed = ("_load_overload", "_guard_against_spurious_io_errors")
    if not lo <= version <= hi or not all(hasattr(caching.Cache, n) for n in needed):
        return False

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        module = getattr(getattr(self, "_py_func", None), "__module__", None) or ""
        if not module.startswith(LEAN_MODULES):
            return current(self, sig, target_context)
        rtsys.initialize(target_context)  # what a cached kernel needs of the refresh
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)
        return None  # an I/O error the guard swallowed: numba compiles instead

    load_overload._dropsim_lean = True  # type: ignore[attr-defined]  # marks the install
    setattr(caching.Cache, "load_overload", load_overload)  # noqa: B010  (mypy: a method)
    return True


def no_refcount() -> dict[str, Any]:
    """``{"_nrt": False}``: compile without numba's reference counting (the HHT loop, which
    allocates nothing and only borrows its arrays: ``_hht_kernels``). A private numba option,
    looked up in numba's table of options: where numba lacks it, ``{}``, and the loop compiles
    with counting (slower, the same numbers) instead of failing at the first drop. Called by
    the kernel modules (numba is imported there, not at the package's import)."""
    try:
        from numba.core.options import DefaultOptions
    except ImportError:  # numba's options table moved
        return {}
    return {"_nrt": False} if "_nrt" in vars(DefaultOptions) else {}
