"""The run-folder figures drawn in a helper process, beside the solve and the writing.

``FigureWorker.start()`` launches ``python -m dropsim.figure_worker`` while the run is being
set up; it imports matplotlib and warms its font cache while the solver runs, then draws
the figures of the ``history.FigureHistory`` it is sent (two at a time: it forks one helper
for half of them) into the run's temporary folder, while this process writes the history,
the profile and the summary. Any trouble (no second core, the helper cannot start or
fails) gives ``None`` from ``wait`` and the caller draws the figures itself, so the figures
never depend on the worker.

The worker ends with its parent, however the parent ends: it reads its job from a pipe
(end of file when the parent is gone) and asks the kernel for SIGKILL when the parent dies
(``parallel.die_with_parent``); its own helper does the same.
"""

from __future__ import annotations

import os
import pickle
import select
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

#: Seconds to wait for the worker's reply before drawing the figures here instead.
WAIT_S = 300.0
#: ``DROPSIM_FIGURE_WORKER=0`` draws the figures in the calling process.
ENV_SWITCH = "DROPSIM_FIGURE_WORKER"
#: The figures each of the two drawing processes takes (about equal drawing times).
SPLIT = (("contact_force.png", "displacement.png"), ("orbit.png", "ring_speed.png"))


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _send(fh: Any, obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    fh.write(struct.pack("<Q", len(data)))
    fh.write(data)
    fh.flush()


def _recv(fh: Any) -> Any:
    head = fh.read(8)
    if len(head) < 8:
        return None
    (n,) = struct.unpack("<Q", head)
    data = fh.read(n)
    if len(data) < n:
        return None
    return pickle.loads(data)


class FigureWorker:
    """A started figure process (``start``), given one job (``render``), then ``wait``."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self._proc = proc
        self._sent = False

    @classmethod
    def start(cls) -> FigureWorker | None:
        """The worker ``start_early`` launched, or a new one; None where it would not help
        (one core, switched off)."""
        global _EARLY
        early, _EARLY = _EARLY, None
        if early is not None and early._proc.poll() is None:
            return early
        return cls._launch()

    @classmethod
    def _launch(cls) -> FigureWorker | None:
        if os.environ.get(ENV_SWITCH, "1") == "0" or _cores() < 2:
            return None
        env = dict(os.environ, MPLBACKEND="Agg")
        try:
            proc = subprocess.Popen(
                [sys.executable, "-m", "dropsim.figure_worker", str(os.getpid())],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                env=env,
                close_fds=True,
            )
        except OSError:
            return None
        return cls(proc)

    def render(self, history: Any, folder: Path, summ: dict[str, Any]) -> None:
        """Send the job: draw ``history`` (a FigureHistory) into ``folder``."""
        try:
            _send(self._proc.stdin, (history, str(folder), summ))
            self._sent = True
        except (OSError, ValueError):
            self._sent = False

    def wait(self) -> list[Path] | None:
        """The paths written, or None when the worker did not draw them all (the caller
        draws them then)."""
        if not self._sent:
            self.stop()
            return None
        try:  # the worker replies when its files are closed (it exits after, unwaited)
            out = self._proc.stdout
            assert out is not None  # started with stdout=PIPE
            ready, _, _ = select.select([out], [], [], WAIT_S)
            reply = _recv(out) if ready else None
        except (OSError, ValueError, EOFError, pickle.UnpicklingError):
            reply = None
        if not isinstance(reply, tuple) or reply[0] != "ok":
            self.stop()
            return None
        return [Path(p) for p in reply[1]]

    def kill(self) -> None:
        """End the worker now (no-op when it has ended)."""
        self._end(wait_s=0.0)

    def stop(self) -> None:
        """End the worker: the end of its pipe, then up to 2 s to exit before it is killed
        (no-op when it has ended)."""
        self._end(wait_s=2.0)

    def _end(self, wait_s: float) -> None:
        proc = self._proc
        if proc.poll() is None:
            if wait_s > 0:
                _close(proc.stdin)  # end of file: the worker returns
                try:
                    proc.wait(timeout=wait_s)
                except subprocess.TimeoutExpired:
                    pass
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        _close(proc.stdin)
        _close(proc.stdout)


def _close(fh: Any) -> None:
    try:
        if fh is not None:
            fh.close()
    except OSError:
        pass


#: the worker ``start_early`` launched, until a run takes it (``FigureWorker.start``)
_EARLY: FigureWorker | None = None


def start_early() -> None:
    """Launch the worker now, for a command that will draw figures: its matplotlib import
    (0.35 s) then runs beside the command's own imports and numba's cache loading instead of
    after them, and it is ready when the solve ends (on a short drop it was not). The run's
    ``FigureWorker.start`` takes it; ``discard_early`` ends it when no run did."""
    global _EARLY
    if _EARLY is None or _EARLY._proc.poll() is not None:
        _EARLY = FigureWorker._launch()


def discard_early() -> None:
    """End the worker ``start_early`` launched if no run took it (the command failed): at
    once, it has nothing to finish (waiting for it to read the end of its pipe would wait
    for its matplotlib import, 0.5-0.9 s of a rejected command)."""
    global _EARLY
    early, _EARLY = _EARLY, None
    if early is not None:
        early.kill()


# ----------------------------------------------------------------------------- worker side
def worker_pids(run_pid: int) -> list[int]:
    """The figure workers of the run process ``run_pid`` (their command line names it), for
    checks that a run leaves none behind; empty where /proc is missing."""
    found: list[int] = []
    try:
        procs = os.listdir("/proc")
    except OSError:
        return found
    for proc in procs:
        if not proc.isdigit():
            continue
        try:
            with open(f"/proc/{proc}/cmdline", "rb") as fh:
                args = fh.read().split(b"\0")
        except OSError:
            continue
        if b"dropsim.figure_worker" in args and str(run_pid).encode() in args:
            found.append(int(proc))
    return found


def _draw(history: Any, folder: Path, summ: dict[str, Any], names: tuple[str, ...]) -> None:
    from .plots.drop import draw_drop_figures

    draw_drop_figures(history, folder, summ, names)


def _warm() -> None:
    """Draw a small figure with text: fonts and renderer set up before the job comes."""
    import io

    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1), dpi=110)
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1])
    ax.set_title("warm-up µ ±")
    fig.savefig(io.BytesIO(), format="png")


def serve(parent_pid: int) -> None:
    """The worker: one job from stdin, the reply on stdout."""
    from .parallel import die_with_parent

    die_with_parent(parent_pid)
    # the reply goes on a copy of stdout; anything a library prints goes to stderr
    reply = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    import matplotlib

    matplotlib.use("Agg")
    from .plots import drop  # noqa: F401  (the slow import, while the parent solves)

    _warm()
    job = _recv(sys.stdin.buffer)
    if job is None:  # the parent had no figures for us (or is gone)
        return
    history, folder, summ = job
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    mine: tuple[str, ...] = SPLIT[0]
    theirs = SPLIT[1]
    pid = -1
    try:
        pid = os.fork()
    except OSError:
        mine = mine + theirs
    if pid == 0:  # the helper: half of the figures
        code = 1
        try:
            die_with_parent(os.getppid())
            _draw(history, folder, summ, theirs)
            code = 0
        finally:
            os._exit(code)
    try:
        _draw(history, folder, summ, mine)
        if pid > 0:
            _, status = os.waitpid(pid, 0)
            if status != 0:  # the helper failed: draw its figures here
                _draw(history, folder, summ, theirs)
        _send(reply, ("ok", [str(folder / n) for pair in SPLIT for n in pair]))
    except Exception as exc:  # reported; the parent draws the figures itself
        _send(reply, ("error", f"{type(exc).__name__}: {exc}"))
    reply.close()
    os._exit(0)  # every file is closed: no interpreter teardown (0.1 s with matplotlib)


if __name__ == "__main__":
    serve(int(sys.argv[1]))
