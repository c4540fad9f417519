"""End-to-end benchmark of ``drop-sim drop --duration 1`` (warm numba cache, with figures):
the wall time a user waits, and where it goes.

    python benchmarks/bench_end_to_end.py [--repeats N] [--duration S] [--src PATH] [--pin]
                                          [--json PATH]

1. **Total**: ``drop-sim drop --duration S --out TMP`` as a user types it (a fresh process
   each time, after one untimed run that warms numba's on-disk cache), median / min / max
   of N runs, against the 1.5 s target of the speed issue.
2. **Phases**, each in its own fresh process (median of N), of the same command run through
   ``dropsim.cli.main`` with timers wrapped around the functions that do each part:

   - *python start*: the interpreter alone (``python -c pass``);
   - *import*: ``import dropsim.cli`` and the modules a drop needs (pipeline, case, params,
     solver, results; not matplotlib, which the figure process imports);
   - *JIT cache loading*: numba loading the cached kernels at their first call;
   - *assembly*: parameters and case (``case.resolve``) and the system matrices
     (``system.build_system``);
   - *solve*: ``solver.simulate`` less the JIT cache loading;
   - *writing*: response.parquet, profile.parquet and summary.json (``run_writer.write_run``
     less the figures and the report);
   - *figures*: drawing the four PNGs, or waiting for the figure process to finish them;
   - *report*: report.html (``report_html.write_report``);
   - *rest*: option parsing, the claim, printing the summary.

``--src PATH`` runs another checkout's source (``PYTHONPATH=PATH``), e.g. a ``git worktree``
of an earlier commit, to compare before / after on the same machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 1.5

_DRIVER = r"""
import sys, time, json
T0 = time.perf_counter()
import dropsim.cli as cli
import dropsim.pipeline, dropsim.case, dropsim.params, dropsim.solver, dropsim.results
T1 = time.perf_counter()
acc = {"jit": 0.0, "resolve": 0.0, "build_system": 0.0, "simulate": 0.0, "write_run": 0.0,
       "figures": 0.0, "report": 0.0}
depth = {}

def wrap(mod, name, key):
    fn = getattr(mod, name, None)
    if fn is None:
        return
    def timed(*a, **k):
        if depth.get(key):  # nested calls count once
            return fn(*a, **k)
        depth[key] = 1
        t = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            acc[key] += time.perf_counter() - t
            depth[key] = 0
    setattr(mod, name, timed)

import numba.core.dispatcher as nd
wrap(nd.Dispatcher, "_compile_for_args", "jit")
import dropsim.case, dropsim.system, dropsim.solver, dropsim.run_writer, dropsim.report_html
import dropsim.pipeline
wrap(dropsim.case, "resolve", "resolve")
wrap(dropsim.pipeline, "resolve", "resolve")
wrap(dropsim.system, "build_system", "build_system")
wrap(dropsim.solver, "build_system", "build_system")
wrap(dropsim.solver, "simulate", "simulate")
wrap(dropsim.run_writer, "write_run", "write_run")
wrap(dropsim.report_html, "write_report", "report")
try:
    import dropsim.figure_worker as fw
    wrap(fw.FigureWorker, "wait", "figures")
except ImportError:
    pass
# figures drawn in this process (no worker, or an earlier commit): time save_drop_figures
import builtins
_real_import = builtins.__import__
def _import(name, globals=None, locals=None, fromlist=(), level=0):
    m = _real_import(name, globals, locals, fromlist, level)
    p = sys.modules.get("dropsim.plots")
    if p is not None and hasattr(p, "save_drop_figures") and not hasattr(p, "_bench"):
        p._bench = True
        wrap(p, "save_drop_figures", "figures")
    return m
builtins.__import__ = _import
sys.argv = ["drop-sim", *sys.argv[1:]]
try:
    cli.main()
except SystemExit as e:
    if e.code not in (0, None):
        raise
T2 = time.perf_counter()
acc["import"] = T1 - T0
acc["total_in_process"] = T2 - T0
print("PHASES " + json.dumps(acc))
"""


def _env(src: str | None) -> dict[str, str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    # a user's Python keeps the compiled bytecode of what it imports (pip compiles an
    # installed package, an editable one is compiled at its first import); a sandbox that
    # sets PYTHONDONTWRITEBYTECODE compiles drop-sim's sources again at every start (0.04 s)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if src:
        env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _cli(src: str | None) -> list[str]:
    exe = shutil.which("drop-sim")
    if src or exe is None:
        return [sys.executable, "-m", "dropsim.cli"]
    return [exe]


def total_runs(n: int, duration: float, src: str | None, work: Path) -> list[float]:
    out = []
    for k in range(n + 1):  # the first run warms the cache, untimed
        target = work / f"total{k}"
        t = time.perf_counter()
        subprocess.run(
            [*_cli(src), "drop", "--duration", str(duration), "--out", str(target)],
            check=True,
            env=_env(src),
            cwd=work,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        if k:
            out.append(time.perf_counter() - t)
        shutil.rmtree(target)
    return out


def phase_runs(n: int, duration: float, src: str | None, work: Path) -> list[dict]:
    out = []
    for k in range(n):
        target = work / f"phase{k}"
        t = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", _DRIVER, "drop", "--duration", str(duration), "--out",
             str(target)],
            check=True,
            env=_env(src),
            cwd=work,
            capture_output=True,
            text=True,
        )  # fmt: skip
        wall = time.perf_counter() - t
        line = next(x for x in proc.stdout.splitlines() if x.startswith("PHASES "))
        acc = json.loads(line[7:])
        acc["wall"] = wall
        out.append(acc)
        shutil.rmtree(target)
    return out


def python_start(n: int) -> float:
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def phases_table(runs: list[dict], start: float) -> list[tuple[str, float]]:
    def med(f) -> float:
        return statistics.median(f(r) for r in runs)

    rows = [
        ("python start", start),
        ("import", med(lambda r: r["import"])),
        ("JIT cache loading", med(lambda r: r["jit"])),
        ("assembly (case, system)", med(lambda r: r["resolve"] + r["build_system"])),
        ("solve", med(lambda r: r["simulate"] - r["jit"])),
        ("writing (parquet, json)", med(lambda r: r["write_run"] - r["figures"] - r["report"])),
        ("figures (drawn or waited for)", med(lambda r: r["figures"])),
        ("report", med(lambda r: r["report"])),
    ]
    known = sum(v for k, v in rows[1:])
    rows.append(("rest (options, claim, printing)", med(lambda r: r["total_in_process"]) - known))
    rows.append(("total, this process", med(lambda r: r["wall"])))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--src", default=None, help="run this source tree (PYTHONPATH)")
    ap.add_argument("--pin", action="store_true", help="pin the runs to one CPU (inherited)")
    ap.add_argument("--json", default=None, help="also write the target row to this file")
    args = ap.parse_args()
    if args.pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # the children inherit it
    work = Path(tempfile.mkdtemp(prefix="dropsim-e2e-"))
    try:
        totals = total_runs(args.repeats, args.duration, args.src, work)
        runs = phase_runs(args.repeats, args.duration, args.src, work)
        start = python_start(args.repeats)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"drop-sim drop --duration {args.duration:g} (warm cache, figures), "
          f"{args.repeats} runs; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}"
          + (f", source {args.src}" if args.src else "")
          + (f", pinned to CPU {sorted(os.sched_getaffinity(0))}" if args.pin else ""))  # fmt: skip
    print("\nphase                              median (s)")
    phases = phases_table(runs, start)
    for name, v in phases:
        print(f"  {name:<33}{v:8.3f}")
    med = statistics.median(totals)
    print(
        f"\nend to end (as typed): median {med:.3f} s (min {min(totals):.3f}, max "
        f"{max(totals):.3f}); target <= {TARGET_S:.1f} s: ratio {med / TARGET_S:.2f}"
        f" -> {'met' if med <= TARGET_S else 'not met'}"
    )
    if args.json:
        row = {
            "path": f"drop-sim drop {args.duration:g} s, end to end, warm cache, with figures",
            "now": med,
            "unit": "s",
            "target": TARGET_S,
            "ratio": med / TARGET_S,
            "note": f"min {min(totals):.2f}, max {max(totals):.2f} s over {args.repeats} runs",
        }
        raw = {"totals": totals, "phases": dict(phases)}
        Path(args.json).write_text(json.dumps({"rows": [row], "raw": raw}, indent=1))


if __name__ == "__main__":
    main()
