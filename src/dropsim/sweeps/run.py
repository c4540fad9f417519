"""Running a sweep: every case not yet on disk, on one runner, rows saved as they finish.

``run_sweep(plan, out)`` writes

- ``plan.json``: the spec and every case (id, index, settings);
- ``cases/<case_id>.parquet``: one row per finished case (``dataset.write_row``: atomic and
  fsynced; ``pandas.read_parquet(OUT / "cases")`` reads the rows so far);
- ``results.parquet``: all rows sorted by case id, only deterministic columns (the same spec
  gives the same values on every runner, run after run), and ``timings.parquet`` (case wall
  time and worker, which vary);
- ``sweep.json``: counts, the last run's runner and rate, and what the resume reported.

A rerun into the same folder skips every case whose file is readable (``retry_failed``
reruns failed ones) and reports and reruns unreadable ones. One sweep at a time holds the
folder (a lock file; a second concurrent sweep into it is refused). Runners: ``workers = 1``
in this process, more a local process pool (of which this process is one worker when it is
small: ``parallel.PoolRunner(share=True)``), ``dask`` a Dask cluster (``dropsim.parallel``);
the parent writes every row, so a cluster's workers need no shared file system.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import socket
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import fsio
from ..errors import ConfigError, DropSimError
from ..parallel import DaskOptions, DaskRunner, WorkerLost, make_runner, one_line
from .dataset import (
    merge_results,
    row_metrics,
    row_schema,
    scan_cases,
    write_row,
)
from .plan import Plan, Task
from .spec import SweepSpec

ProgressFn = Callable[[int, int, int], None]  # (cases done, cases total, cases failed)
NoteFn = Callable[[str], None]
LOCK_NAME = ".sweep.lock"


def default_out(spec: SweepSpec) -> Path:
    """The one default folder of a spec, for ``drop-sim sweep`` and ``drop-sim envelope``."""
    return Path("runs") / f"sweep-{spec.name}"


# ============================================================================ one case
def _worker() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _base_row(task: Task) -> dict[str, Any]:
    return {
        "case_id": task.case_id,
        "case_index": task.index,
        **task.settings,
        "profile": task.profile.name,
        "duration_s": task.params.solver.duration_s,
    }


def error_row(task: Task, exc: BaseException | str, wall_s: float | None = None) -> dict:
    """The row of a failed case: its settings, status "error" and the one-line message."""
    row = _base_row(task)
    row["status"] = "error"
    row["error"] = exc if isinstance(exc, str) else one_line(exc)
    row["case_wall_s"] = wall_s
    row["worker"] = _worker()
    return row


def run_case(task: Task) -> dict[str, Any]:
    """Run one case and return its row; never raises for a failing drop (the row then has
    status "error" and the message). Top-level, so process pools and Dask can pickle it."""
    from ..results import summary
    from ..solver import simulate

    t0 = time.perf_counter()
    try:
        event = getattr(task, "event", None)
        metrics = row_metrics(summary(simulate(task.params, task.profile, event=event)))
    except Exception as exc:  # a failed case is a result, the sweep goes on
        return error_row(task, exc, time.perf_counter() - t0)
    row = _base_row(task)
    row.update(status="ok", error=None, **metrics)
    row["case_wall_s"] = time.perf_counter() - t0
    row["worker"] = _worker()
    return row


# ============================================================================== sweeps
@dataclass(frozen=True)
class SweepReport:
    out: Path
    n_cases: int
    n_skipped: int  # already finished before this run
    n_run: int  # run by this call
    n_ok: int
    n_failed: int
    wall_s: float
    runner: str
    results: Path
    notes: tuple[str, ...] = field(default=())

    @property
    def cases_per_minute(self) -> float:
        return 60.0 * self.n_run / self.wall_s if self.wall_s > 0 else math.nan


def check_runner(workers: int | None, dask: DaskOptions | str | None) -> None:
    """Refuse a runner choice that cannot be honoured (before anything is written)."""
    make_runner(workers, _dask_options(dask), 1)


def _dask_options(dask: DaskOptions | str | None) -> DaskOptions | None:
    return DaskOptions(address=dask) if isinstance(dask, str) else dask


@contextlib.contextmanager
def _hold(out: Path) -> Iterator[None]:
    """Hold the sweep folder for this process (released when it ends, however it ends)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - no advisory locks on this platform
        yield
        return
    fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(
                f"{out}: another sweep is running into this folder; wait for it or choose "
                "another --out"
            ) from None
        yield
    finally:
        os.close(fd)


def _check_folder(out: Path, plan: Plan) -> None:
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out}: is a file, not a sweep folder; choose another --out")
    plan_file = out / "plan.json"
    if plan_file.is_file():
        try:
            old = json.loads(plan_file.read_text())["spec"]["name"]
        except (ValueError, KeyError, TypeError, OSError):
            old = None
        if old is not None and old != plan.spec.name:
            raise ConfigError(
                f"{out}: holds sweep {old!r}, not {plan.spec.name!r}; choose another --out"
            )


def run_sweep(
    plan: Plan,
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    dask: DaskOptions | None = None,
    scheduler: str | None = None,
    progress: ProgressFn | None = None,
    retry_failed: bool = False,
    notes: NoteFn | None = None,
) -> SweepReport:
    """Run every case of ``plan`` not yet in ``out/cases`` and merge ``out/results.parquet``.

    ``workers``: 1 runs in this process, more a local process pool (default
    ``os.cpu_count()``); ``dask`` (or ``scheduler``, an address) a Dask cluster instead
    (``workers`` must then be None). ``progress(done, total, failed)`` is called once before
    the first case and after each; ``notes(line)`` gets what the resume found (unreadable
    case files, left-over temporaries). Each row is on disk before the next is awaited."""
    if scheduler is not None:
        if dask is not None:
            raise ConfigError("run_sweep: give dask or scheduler, not both")
        dask = DaskOptions(address=scheduler)
    check_runner(workers, dask)
    out = Path(out)
    _check_folder(out, plan)
    cluster = None
    if dask is not None and dask.wanted:  # an unreachable cluster: found before any folder
        cluster = make_runner(workers, dask, len(plan.tasks))
        assert isinstance(cluster, DaskRunner)  # make_runner's runner for a wanted cluster
        cluster.connect()
    cases = out / "cases"
    try:
        cases.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{out}: cannot create the sweep folder: {exc.strerror or exc}") from None
    with _hold(out):
        return _run(plan, out, workers, dask, progress, retry_failed, notes, cluster)


def _run(plan, out, workers, dask, progress, retry_failed, notes, cluster=None) -> SweepReport:
    cases = out / "cases"
    fsio.write_json(
        out / "plan.json",
        {
            "spec": plan.spec.to_dict(),
            "flight": plan.flight,
            "cases": [
                {"case_id": t.case_id, "index": t.index, "settings": t.settings} for t in plan.tasks
            ],
        },
    )
    schema = row_schema(plan)
    scan = scan_cases(cases)
    scan.stale_temporaries += fsio.remove_stale_temporaries(out)
    said = scan.notes()
    for line in said:
        if notes is not None:
            notes(line)
    ids = set(plan.ids)
    done = {
        cid
        for cid, status in scan.status.items()
        if cid in ids and (status == "ok" or not retry_failed)
    }
    todo = [t for t in plan.tasks if t.case_id not in done]
    failed = sum(scan.status[cid] != "ok" for cid in done)
    total = len(plan.tasks)
    n_done = len(done)
    # a small local pool counts this process as one of its workers: it would only wait
    # for rows otherwise, and each worker it does not start saves a second of start-up
    runner = cluster if cluster is not None else make_runner(workers, dask, len(todo), share=True)
    if progress is not None:
        progress(n_done, total, failed)
    t0 = time.perf_counter()
    n_run = 0
    try:
        for o in runner.as_completed(run_case, todo):
            row = o.value if o.error is None else error_row(o.item, o.error)  # o.ok
            write_row(cases, row, schema)
            n_run += 1
            n_done += 1
            failed += row["status"] != "ok"
            if progress is not None:
                progress(n_done, total, failed)
    except WorkerLost as exc:
        raise DropSimError(
            f"{exc}; the {n_run} case(s) finished are saved in {cases}, run the sweep again to "
            "resume"
        ) from None
    wall = time.perf_counter() - t0
    results = merge_results(out, plan)
    import pyarrow.parquet as pq

    n_ok = pq.read_table(results, columns=["status"]).column(0).to_pylist().count("ok")
    report = SweepReport(
        out,
        total,
        total - len(todo),
        n_run,
        n_ok,
        total - n_ok,
        wall,
        runner.description,
        results,
        tuple(said),
    )
    fsio.write_json(
        out / "sweep.json",
        {
            "name": plan.spec.name,
            "kind": plan.spec.kind,
            "spec": plan.spec.source,
            "n_cases": total,
            "n_ok": n_ok,
            "n_failed": total - n_ok,
            "last_run": {
                "runner": runner.description,
                "n_run": n_run,
                "n_skipped": report.n_skipped,
                "wall_s": wall,
                "cases_per_minute": report.cases_per_minute,
                "notes": list(said),
            },
        },
    )
    return report
