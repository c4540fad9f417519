"""The ``drop-sim`` command line (the only package that imports typer). Thin: it parses,
calls the library, prints. Every DropSimError becomes one line on stderr and its exit code
(2 bad input, 3 flight model, 4 solver).

==============  ==================================================================
``_app``        the typer app
``_common``     shared options, progress bars, checks that name the flag typed
``runs``        ``drop``, ``fly``, ``replay``
``tools``       ``reproduce``, ``params``, ``maneuvers``, ``modes``
``sweep``       ``sweep``, ``envelope``
==============  ==================================================================
"""

from __future__ import annotations

import os
import sys
import threading
from pathlib import Path

from ..errors import DropSimError
from . import runs, sweep, tools  # noqa: F401  (the commands register on the app)
from ._app import app

__all__ = ["app", "main"]


def main() -> None:
    """Console entry point: one-line errors, non-zero exit codes, no tracebacks.

    As the ``drop-sim`` command (or ``python -m dropsim.cli``) the process ends right after
    the command: output flushed and the exit handlers run, but without the interpreter's
    teardown of every module (0.3 s after a drop with numba, pyarrow and matplotlib loaded:
    a sixth of a 1 s drop's wait). Called from other code, it returns or raises SystemExit
    as before."""
    try:
        _main()
    except SystemExit as exc:
        if _own_process():
            _exit_now(exc.code)
        raise
    if _own_process():
        _exit_now(0)


def _own_process() -> bool:
    """Whether this process is the ``drop-sim`` command itself (the console script or
    ``python -m dropsim.cli``), with no other thread left that exiting would cut short."""
    top = sys.modules.get("__main__")
    spec = getattr(top, "__spec__", None)
    if getattr(spec, "name", None) == "dropsim.cli.__main__":
        mine = True
    else:  # the console script: a file named drop-sim that imported this main
        file = getattr(top, "__file__", None)
        mine = (
            file is not None
            and Path(file).name in ("drop-sim", "drop-sim-script.py")
            and getattr(top, "main", None) is main
        )
    others = [t for t in threading.enumerate() if t is not threading.main_thread()]
    return mine and all(_cuttable(t) for t in others) and hasattr(os, "_exit")


def _cuttable(t: threading.Thread) -> bool:
    """Whether exiting may cut thread ``t`` short: a daemon, or the manager thread of a
    process pool left joining its workers after its last outcome (``parallel``'s pools do
    not wait for them; they die with this process)."""
    return t.daemon or type(t).__name__ == "_ExecutorManagerThread"


def _exit_now(code: object) -> None:
    """End the process as ``sys.exit(code)`` would, skipping the module teardown."""
    import atexit

    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:  # sys.exit("text"): the text on stderr, status 1
        print(code, file=sys.stderr)
        status = 1
    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    if run_exitfuncs is None:  # not CPython: the ordinary exit
        sys.exit(status)
    run_exitfuncs()  # what atexit holds (temporary folders, multiprocessing's clean-up)
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # a closed pipe: as Python reports it at exit
            status = status or 120
    os._exit(status)


def _main() -> None:
    try:
        rv = app(standalone_mode=False)
        if isinstance(rv, int) and rv != 0:  # click returns 130 (Abort) when interrupted
            if rv == 130:
                print("drop-sim: interrupted", file=sys.stderr)
            sys.exit(rv)
    except DropSimError as exc:
        print(f"drop-sim: error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        print("drop-sim: interrupted", file=sys.stderr)
        sys.exit(130)
    except OSError as exc:
        # a file error the checks before work did not foresee (a name too long, a read-only
        # file system that os.access cannot see for root): one line naming the path, exit 2
        where = exc.filename if exc.filename is not None else ""
        text = exc.strerror or str(exc)
        print(
            f"drop-sim: error: {where}: {text}" if where else f"drop-sim: error: {text}",
            file=sys.stderr,
        )
        sys.exit(2)
    except Exception as exc:
        # click's exceptions, from the click that typer bundles (typer._click) or the
        # installed one: matched by behaviour, not by class
        name = type(exc).__name__
        code = getattr(exc, "exit_code", None)
        if name == "NoArgsIsHelpError" and hasattr(exc, "show"):
            exc.show()
            sys.exit(0)
        if hasattr(exc, "format_message") and code is not None:
            print(f"drop-sim: error: {exc.format_message()} (see drop-sim --help)", file=sys.stderr)
            sys.exit(code)
        if name == "Exit":
            sys.exit(code or 0)
        if name == "Abort":
            print("drop-sim: aborted", file=sys.stderr)
            sys.exit(1)
        raise
