"""One parallel runner: a function over items, in this process, on a local process pool or
on a Dask cluster, behind one interface.

``make_runner(workers, dask)`` picks the runner; every runner has

- ``as_completed(fn, items, progress)``: an iterator of ``Outcome`` (index, item, value or
  the exception ``fn`` raised for that item) in the order the items finish;
- ``map(fn, items, progress)``: the values in the order of ``items``, the first failure
  raised.

``fn`` and the items must be picklable (a top-level function or a ``functools.partial`` of
one) for the pool and Dask; ``progress(done, total)`` is called after each item.

Local pool: ``concurrent.futures.ProcessPoolExecutor`` with the one start method
``START_METHOD`` ("spawn": a fresh interpreter per worker, safe with threads and numba; a
script that uses a pool needs the ``if __name__ == "__main__":`` guard). Its workers end when
the parent process dies, however it dies (``kill -9`` included): on Linux the kernel sends
them SIGKILL (``prctl(PR_SET_PDEATHSIG)``), and on every platform a watchdog thread in each
worker waits on the parent's sentinel pipe and exits the worker when it closes. No worker
outlives the sweep, and with the workers gone multiprocessing's resource tracker ends too.

Dask: ``DaskOptions`` names the scheduler by address (``tcp://host:8786``,
``tls://host:8786``) or by a scheduler file, and optionally TLS certificates
(``distributed.Security``; with any of them encryption is required). Dask pickles tasks and
their results: connect only to a cluster you trust, and prefer TLS on any shared network.
"""

from __future__ import annotations

import functools
import os
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import ConfigError, DropSimError

#: The one start method of every process pool drop-sim creates.
START_METHOD = "spawn"

ProgressFn = Callable[[int, int], None]  # (items done, items total)


class WorkerLost(DropSimError):
    """A pool worker died (out of memory, killed, or it could not start)."""


@dataclass(frozen=True)
class Outcome:
    """One finished item: ``value`` if ``fn(item)`` returned, else ``error`` (the exception,
    or for Dask the exception the worker reported)."""

    index: int
    item: Any
    value: Any = None
    error: BaseException | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def one_line(exc: BaseException) -> str:
    """A one-line message of ``exc`` (drop-sim errors as they are, others with their type)."""
    text = str(exc) if isinstance(exc, DropSimError) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split()) or type(exc).__name__


# ------------------------------------------------------------------------------ runners
class Runner:
    """Base of the runners; ``description`` says where the items run (for messages)."""

    description = ""

    def as_completed(
        self,
        fn: Callable[[Any], Any],
        items: Sequence[Any],
        progress: ProgressFn | None = None,
    ) -> Iterator[Outcome]:
        raise NotImplementedError

    def map(
        self,
        fn: Callable[[Any], Any],
        items: Sequence[Any],
        progress: ProgressFn | None = None,
    ) -> list[Any]:
        """``[fn(item) for item in items]``; the first failing item's exception is raised
        (the remaining items are cancelled)."""
        out: list[Any] = [None] * len(items)
        for o in self.as_completed(fn, items, progress):
            if o.error is not None:
                raise o.error
            out[o.index] = o.value
        return out


class SerialRunner(Runner):
    """The items one after the other in this process."""

    description = "this process"

    def as_completed(self, fn, items, progress=None):
        items = list(items)
        for i, item in enumerate(items):
            try:
                o = Outcome(i, item, fn(item))
            except Exception as exc:  # an item's failure is its outcome
                o = Outcome(i, item, error=exc)
            if progress is not None:
                progress(i + 1, len(items))
            yield o


#: Pools of up to this many processes count this process as one of them when the caller
#: allows it (``PoolRunner(share=True)``): starting a worker (interpreter, imports, numba's
#: cache) costs about a second of a core, an eighth of a 63-case envelope on two cores, and
#: this process has all of it loaded already or loads it while the started workers do. In
#: larger pools this process is kept free for its own work (a row per finished item).
SHARE_MAX_WORKERS = 4
#: Items queued per started worker when this process works too: one running and one waiting,
#: so that a worker never waits for this process to finish its own item. Once no more than
#: that many items are left to hand out, each worker gets one at a time: an item queued
#: behind a running one cannot be taken back, and at the end this process waited for two
#: (0.4 s of a 6 s envelope on two cores) where it could have run one of them itself.
SHARE_QUEUE = 2


class PoolRunner(Runner):
    """A local process pool of ``workers`` processes (``START_METHOD``), created for each
    ``as_completed`` call and shut down when it ends; workers die with the parent.

    ``share``: this process is one of the ``workers`` (when there are at most
    ``SHARE_MAX_WORKERS``): it starts ``workers - 1`` and runs items itself between handing
    out the others, each outcome yielded as it finishes. An item that kills the process it
    runs in (a crash, out of memory) then ends the whole run when it is this process's, as
    ``workers = 1`` does; the outcomes yielded before stay the caller's."""

    def __init__(self, workers: int, *, share: bool = False) -> None:
        if workers < 1:
            raise ConfigError(f"--workers {workers}: must be >= 1")
        self.workers = workers
        self.share = share and 2 <= workers <= SHARE_MAX_WORKERS
        self.description = f"local pool of {workers} processes" + (
            f" (this one and {workers - 1} started)" if self.share else ""
        )

    def _executor(self, n: int) -> Any:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        return ProcessPoolExecutor(
            max_workers=n,
            mp_context=multiprocessing.get_context(START_METHOD),
            initializer=_worker_init,
            initargs=(os.getpid(),),
        )

    def as_completed(self, fn, items, progress=None):
        from concurrent.futures import as_completed as futures_done

        items = list(items)
        if not items:
            return
        if self.share and len(items) > 1:
            yield from self._shared(fn, items, progress)
            return
        ex = self._executor(min(self.workers, len(items)))
        done = False
        try:
            futs = {ex.submit(fn, item): i for i, item in enumerate(items)}
            for n, fut in enumerate(futures_done(futs), start=1):
                i = futs[fut]
                o = _outcome(i, items[i], fut.result)
                if progress is not None:
                    progress(n, len(items))
                yield o
            done = True
        finally:
            _shut(ex, done)

    def _shared(self, fn, items, progress):
        """``as_completed`` with this process as one of the workers (class docstring)."""
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        started = min(self.workers, len(items)) - 1
        ex = self._executor(started)
        futs: dict[Any, int] = {}
        nxt = n = 0
        done = False

        def outcome(i: int, run: Callable[[], Any]) -> Outcome:
            return _outcome(i, items[i], run)

        try:
            while n < len(items):
                left = len(items) - nxt
                depth = SHARE_QUEUE * started if left > SHARE_QUEUE * started else started
                while nxt < len(items) and len(futs) < depth:
                    try:
                        futs[ex.submit(fn, items[nxt])] = nxt
                    except BrokenProcessPool:  # a worker died since the last check
                        raise WorkerLost(LOST) from None
                    nxt += 1
                ready = [f for f in futs if f.done()]
                if ready:
                    outs = [outcome(futs.pop(f), f.result) for f in ready]
                elif nxt < len(items):  # nothing finished: this process takes the next item
                    i, nxt = nxt, nxt + 1
                    outs = [outcome(i, functools.partial(fn, items[i]))]
                else:  # every item handed out: wait for the workers
                    wait(list(futs), return_when=FIRST_COMPLETED)
                    continue
                for o in outs:
                    n += 1
                    if progress is not None:
                        progress(n, len(items))
                    yield o
            done = True
        finally:
            _shut(ex, done)


#: why a local pool ended before its items did
LOST = (
    "a worker process died (out of memory, killed, or it could not start: a script that uses "
    "a process pool needs `if __name__ == '__main__':`)"
)


def _outcome(i: int, item: Any, run: Callable[[], Any]) -> Outcome:
    """Item ``i``'s outcome from ``run()`` (its result, or the exception it raised: fn
    raised, or its result could not be pickled); a dead worker ends the run (WorkerLost)."""
    from concurrent.futures.process import BrokenProcessPool

    try:
        return Outcome(i, item, run())
    except BrokenProcessPool:
        raise WorkerLost(LOST) from None
    except Exception as exc:
        return Outcome(i, item, error=exc)


def _shut(ex: Any, done: bool) -> None:
    """Shut the pool ``ex`` down: after the last outcome without waiting for its workers to
    exit (0.17 s, a tenth of the pool's overhead on a 63-case envelope; they exit on their
    own, or with this process); after an error or an interrupt waiting, queued items
    cancelled."""
    ex.shutdown(wait=not done, cancel_futures=True)


@dataclass(frozen=True)
class DaskOptions:
    """How to reach a Dask scheduler: ``address`` or ``scheduler_file`` (one of them), and
    TLS files for ``distributed.Security`` (``tls_ca_file`` the CA that signed the cluster's
    certificates; ``tls_cert`` / ``tls_key`` this client's certificate and key, the key may
    be inside the certificate file). Paths as given (relative to the working folder)."""

    address: str | None = None
    scheduler_file: str | None = None
    tls_ca_file: str | None = None
    tls_cert: str | None = None
    tls_key: str | None = None

    @property
    def wanted(self) -> bool:
        return self.address is not None or self.scheduler_file is not None

    @property
    def tls(self) -> bool:
        return any(v is not None for v in (self.tls_ca_file, self.tls_cert, self.tls_key))

    def check(self) -> None:
        """Refuse options that cannot work, before any work (one line naming the option)."""
        if self.address is not None and self.scheduler_file is not None:
            raise ConfigError("--scheduler and --scheduler-file: give one of them, not both")
        if not self.wanted:
            if self.tls:
                raise ConfigError("--tls-*: TLS files need --scheduler or --scheduler-file")
            return
        for opt, value in (
            ("--scheduler-file", self.scheduler_file),
            ("--tls-ca-file", self.tls_ca_file),
            ("--tls-cert", self.tls_cert),
            ("--tls-key", self.tls_key),
        ):
            if value is not None and not Path(value).is_file():
                raise ConfigError(f"{opt} {value}: no such file")
        if self.tls and (self.tls_ca_file is None or self.tls_cert is None):
            raise ConfigError(
                "--tls-*: TLS needs --tls-ca-file and --tls-cert (and --tls-key unless the key "
                "is inside the certificate file)"
            )
        if self.address is not None:
            scheme = self.address.split("://", 1)[0] if "://" in self.address else "tcp"
            if self.tls and scheme != "tls":
                raise ConfigError(
                    f"--scheduler {self.address}: TLS files given, so the address must be "
                    "tls://host:port"
                )
            if scheme == "tls" and not self.tls:
                raise ConfigError(
                    f"--scheduler {self.address}: a tls:// scheduler needs --tls-ca-file and "
                    "--tls-cert"
                )

    def security(self) -> Any:
        """``distributed.Security`` of the TLS files, or None without them."""
        if not self.tls:
            return None
        from distributed import Security

        return Security(
            tls_ca_file=self.tls_ca_file,
            tls_client_cert=self.tls_cert,
            tls_client_key=self.tls_key,
            require_encryption=True,
        )

    @property
    def where(self) -> str:
        target = self.address if self.address is not None else f"file {self.scheduler_file}"
        return f"dask {target}{' (TLS)' if self.tls else ''}"


class DaskRunner(Runner):
    """The items as tasks of a Dask distributed cluster (its workers need drop-sim
    installed). Task results come back pickled; connect only to a trusted cluster."""

    def __init__(self, options: DaskOptions) -> None:
        options.check()
        self.options = options
        self.description = options.where
        self._connected: Any = None

    def connect(self) -> None:
        """Connect now (ConfigError naming the cluster if it cannot be reached), so that a
        caller can find out before it writes anything; ``as_completed`` uses this client."""
        if self._connected is None:
            self._connected = self._client()

    def _client(self) -> Any:
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - dask[distributed] is a dependency
            raise DropSimError(
                "a Dask scheduler needs dask[distributed]: pip install 'dask[distributed]'"
            ) from None
        o = self.options
        try:
            if o.scheduler_file is not None:
                return Client(scheduler_file=o.scheduler_file, security=o.security(), timeout="20s")
            return Client(o.address, security=o.security(), timeout="20s")
        except Exception as exc:
            raise ConfigError(f"{o.where}: cannot connect: {one_line(exc)}") from None

    def as_completed(self, fn, items, progress=None):
        from distributed import as_completed as dask_done

        items = list(items)
        client, self._connected = self._connected, None
        if not items:
            if client is not None:
                client.close()
            return
        client = client if client is not None else self._client()
        try:
            futs = {}
            for i, item in enumerate(items):
                futs[client.submit(fn, item, pure=False)] = i
            for n, fut in enumerate(dask_done(list(futs)), start=1):
                i = futs[fut]
                try:
                    o = Outcome(i, items[i], fut.result())
                except Exception as exc:  # the task raised, its worker died, or unpickling
                    o = Outcome(i, items[i], error=exc)
                fut.release()
                if progress is not None:
                    progress(n, len(items))
                yield o
        finally:
            client.close()


def make_runner(
    workers: int | None = None,
    dask: DaskOptions | None = None,
    n_items: int | None = None,
    *,
    share: bool = False,
) -> Runner:
    """The runner for these options: Dask if ``dask`` names a scheduler (``workers`` must
    then be None: the cluster's own workers run the items); else ``workers`` local
    processes (default ``os.cpu_count()``, never more than ``n_items``), 1 in this process.
    ``share``: a small pool counts this process as one of its workers (``PoolRunner``)."""
    if dask is not None and dask.wanted:
        if workers is not None:
            raise ConfigError(
                f"--workers {workers}: sizes the local pool only; with a Dask scheduler the "
                "cluster's own workers run the cases"
            )
        return DaskRunner(dask)
    if dask is not None:
        dask.check()
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers {workers}: must be >= 1")
    w = workers or os.cpu_count() or 1
    if n_items is not None:
        w = min(w, max(n_items, 1))
    return SerialRunner() if w == 1 else PoolRunner(w, share=share)


def run_map(
    fn: Callable[[Any], Any],
    items: Iterable[Any],
    *,
    workers: int | None = None,
    dask: DaskOptions | None = None,
    progress: ProgressFn | None = None,
) -> list[Any]:
    """``[fn(item) for item in items]`` on the runner of ``make_runner(workers, dask)``."""
    items = list(items)
    return make_runner(workers, dask, len(items)).map(fn, items, progress)


# ------------------------------------------------------------------- worker lifetime
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _worker_init(parent_pid: int) -> None:
    """Pool initializer: tie the worker's life to the parent's (module docstring)."""
    die_with_parent(parent_pid)


def die_with_parent(parent_pid: int) -> None:
    """End this process when process ``parent_pid`` (its parent) ends, however it ends."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the watchdog below still works
            pass
    if os.getppid() != parent_pid:  # the parent died before the line above took effect
        os._exit(1)
    threading.Thread(
        target=_watchdog, args=(parent_pid,), name="dropsim-parent-watchdog", daemon=True
    ).start()


def _watchdog(parent_pid: int) -> None:
    import multiprocessing

    parent = multiprocessing.parent_process()
    if parent is not None:
        # the parent's end of a pipe: it closes when the parent dies (a blocking wait, no
        # polling)
        parent.join()
    else:  # not a multiprocessing child: poll for reparenting
        import time

        while os.getppid() == parent_pid:
            time.sleep(1.0)
    os._exit(1)
