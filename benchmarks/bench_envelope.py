"""Envelope throughput: the packaged maneuver envelope (``sweeps/envelope_18000rpm.toml``,
``drop-sim envelope envelope_18000rpm``: 63 cases of 0.5 s at 18 000 r/min) on one core and
on two, the speed-up against the speed issue's >= 1.8x one core, and cases per minute per
core.

    python benchmarks/bench_envelope.py [--spec NAME] [--duration S] [--workers N]
                                        [--repeats R] [--json PATH]

- *one core*: ``run_sweep(plan, workers=1)``, the cases one after the other in this process,
  pinned to one CPU, after a warm-up sweep of the same cases at 0.01 s (numba's cache loaded,
  the Hunt-Crossley damping read, every case's parameters resolved once);
- *N workers*: ``run_sweep(plan, workers=N)``, the local spawn pool of ``dropsim.parallel``
  that ``drop-sim envelope`` uses, on all CPUs; its wall includes starting the N worker
  processes (imports, numba cache loading), as a user pays it.

Both run ``--repeats`` times (default 3), alternating one core / N workers, and the medians
are compared: this VM's speed drifts by up to 30 % over a minute (another guest on the
host's core), and one pair of runs gave speed-ups from 1.5x to 2.3x on the same code.
The same plan (the same 63 cases) runs in both, each into a fresh folder, so every case is
computed; ``results.parquet`` of both runs must be equal (the rows are deterministic).
Wall = ``SweepReport.wall_s`` (planning not timed); speed-up = wall(1) / wall(N);
cases/min/core = cases / wall x 60 / cores used. The per-case wall of both runs
(``timings.parquet``) shows how much slower a case runs beside another. BLAS / OpenMP /
numba threads are forced to 1.
"""

from __future__ import annotations

import os

for _var in (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "NUMBA_NUM_THREADS",
):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

TARGET_SPEEDUP = 1.8


def case_walls(folder: Path) -> list[float]:
    import pyarrow.parquet as pq

    t = pq.read_table(folder / "timings.parquet")
    col = "case_wall_s" if "case_wall_s" in t.column_names else "wall_s"
    return [float(x) for x in t.column(col).to_pylist() if x is not None]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", default="envelope_18000rpm", help="shipped spec or path")
    ap.add_argument("--duration", type=float, default=None, help="override s per case")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--repeats", type=int, default=3, help="alternating pairs of runs")
    ap.add_argument("--json", default=None, help="write the rows to this file")
    args = ap.parse_args()

    import numba
    import numpy as np
    import pyarrow.parquet as pq

    from dropsim import __version__
    from dropsim import sweeps as sw

    spec = sw.load_spec(args.spec)
    if args.duration is not None:
        spec = spec.with_duration(args.duration)
    plan = sw.plan_sweep(spec)
    n = len(plan.tasks)
    duration = plan.tasks[0].case.duration_s if hasattr(plan.tasks[0], "case") else None
    all_cpus = os.sched_getaffinity(0)
    print(
        f"drop-sim {__version__}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__}, {platform.machine()}, {os.cpu_count()} CPUs"
    )
    print(
        f"envelope {spec.name}: {n} cases"
        + (f" of {duration:g} s" if duration else "")
        + f" (spec {Path(spec.source).name})"
    )
    with tempfile.TemporaryDirectory(prefix="bench_envelope_") as tmp:
        root = Path(tmp)
        one_cpu = {min(all_cpus)}
        os.sched_setaffinity(0, one_cpu)
        sw.run_sweep(sw.plan_sweep(spec.with_duration(0.01)), root / "warmup", workers=1)
        walls1: list[float] = []
        walls2: list[float] = []
        w1: list[float] = []
        w2: list[float] = []
        same = True
        for k in range(args.repeats):
            os.sched_setaffinity(0, one_cpu)
            serial = sw.run_sweep(plan, root / f"one{k}", workers=1)
            os.sched_setaffinity(0, all_cpus)
            pool = sw.run_sweep(plan, root / f"pool{k}", workers=args.workers)
            for rep in (serial, pool):
                assert rep.n_run == n and rep.n_failed == 0, rep
            same &= pq.read_table(serial.results).equals(pq.read_table(pool.results))
            walls1.append(serial.wall_s)
            walls2.append(pool.wall_s)
            w1 += case_walls(root / f"one{k}")
            w2 += case_walls(root / f"pool{k}")
            print(
                f"  pair {k + 1}: one core {serial.wall_s:.2f} s, {args.workers} workers "
                f"{pool.wall_s:.2f} s: {serial.wall_s / pool.wall_s:.2f}x"
            )
    wall1, wall2 = statistics.median(walls1), statistics.median(walls2)
    speedup = wall1 / wall2
    cores = min(args.workers, len(all_cpus))
    rate1 = 60.0 * n / wall1
    rate2 = 60.0 * n / wall2
    print(f"  medians of {args.repeats} runs each:")
    print(f"  one core (in process, pinned): {wall1:7.2f} s wall, {rate1:6.1f} cases/min")
    print(
        f"  {args.workers} workers (spawn pool):         {wall2:7.2f} s wall, "
        f"{rate2:6.1f} cases/min = {rate2 / cores:.1f} cases/min/core"
    )
    print(
        f"  per case (median): {statistics.median(w1):.3f} s alone, "
        f"{statistics.median(w2):.3f} s with {args.workers} side by side"
    )
    print(f"  results.parquet of both runs equal: {same}")
    print(
        f"  speed-up {speedup:.2f}x, target >= {TARGET_SPEEDUP}x: ratio "
        f"{speedup / TARGET_SPEEDUP:.2f} -> {'met' if speedup >= TARGET_SPEEDUP else 'not met'}"
    )
    if args.json:
        row = {
            "path": f"envelope of {n} cases x {duration:g} s on {cores} cores: speed-up"
            if duration
            else f"envelope of {n} cases on {cores} cores: speed-up",
            "now": speedup,
            "unit": "x",
            "target": TARGET_SPEEDUP,
            "ratio": speedup / TARGET_SPEEDUP,
            "higher_is_better": True,
            "note": f"1 core {wall1:.1f} s, {cores} cores {wall2:.1f} s (medians of "
            f"{args.repeats}); {rate1:.0f} / {rate2 / cores:.0f} cases/min/core",
        }
        raw = {
            "n": n,
            "wall_one_s": wall1,
            "wall_pool_s": wall2,
            "walls_one_s": walls1,
            "walls_pool_s": walls2,
            "workers": args.workers,
            "case_median_one_s": statistics.median(w1),
            "case_median_pool_s": statistics.median(w2),
            "results_equal": same,
        }
        Path(args.json).write_text(json.dumps({"rows": [row], "raw": raw}, indent=1))


if __name__ == "__main__":
    main()
