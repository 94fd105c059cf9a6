"""Benchmark: run_filter_campaign (any filter) on 1 vs 2 local processes, on a Dask LocalCluster, and the
streaming mode's peak memory as the number of runs grows.

Filter: filterpy's KalmanFilter on lessonkit.sim.cv_scenario (4 states, 2-D position measurements).
Timings are wall-clock seconds (parallel work is what is measured), best of ``--repeat``, measured side
by side in one run of this script, so the printed ratios compare like with like on this shared machine.

* speed-up: jobs=1 time / jobs=2 time (target >= 1.8x on two cores);
* Dask overhead: LocalCluster (2 worker processes, 1 thread each, 127.0.0.1) time / jobs=2 time;
* streaming memory: ``stream=True`` campaigns of a short scenario, each in a fresh interpreter, peak
  resident memory of the parent and of its largest worker: flat in the number of runs.

Usage: python benchmarks/harness.py [--runs 2000] [--steps 50] [--repeat 2] [--stream-runs 100000 1000000]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from lessonkit import sim
from lessonkit.campaign import run_filter_campaign

ROOT = Path(__file__).resolve().parents[1]

STREAM_CHILD = """
import json, resource, sys, time
from lessonkit import sim
from lessonkit.campaign import run_filter_campaign
scen = sim.cv_scenario(steps={steps})
t0 = time.perf_counter()
s = run_filter_campaign(scen.make_kalman_filter, scen, runs={runs}, seed=1, jobs=2, stream=True)
wall = time.perf_counter() - t0
self_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
kids_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
print(json.dumps({{"wall": wall, "self_mb": self_kb / 1024, "child_mb": kids_kb / 1024,
                  "nees": float(s.nees_mean.mean()), "chunks": -(-{runs} // s.config["chunk_size"])}}))
"""


def best_wall(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--stream-runs", type=int, nargs="*", default=[100_000, 1_000_000])
    ap.add_argument("--stream-steps", type=int, default=5)
    a = ap.parse_args(argv)
    scen = sim.cv_scenario(steps=a.steps)
    mk = scen.make_kalman_filter

    def go(**kw):
        return run_filter_campaign(mk, scen, runs=a.runs, seed=1, **kw)

    print(f"run_filter_campaign: filterpy KalmanFilter, {a.runs} runs x {a.steps} steps (wall s, best of {a.repeat})")
    t1 = best_wall(lambda: go(jobs=1), a.repeat)
    t2 = best_wall(lambda: go(jobs=2), a.repeat)
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                      processes=True, silence_logs=50) as cluster, Client(cluster) as client:
        go(client=client)                                   # warm the workers (imports)
        td = best_wall(lambda: go(client=client), a.repeat)
    print(f"{'jobs=1':>10} {'jobs=2':>10} {'dask x2':>10} {'speed-up 1->2':>14} {'dask/jobs=2':>12}")
    print(f"{t1:10.2f} {t2:10.2f} {td:10.2f} {t1 / t2:13.2f}x {td / t2:11.2f}x")
    print("targets: speed-up >= 1.8x on two cores; Dask within a small overhead of local processes")

    if a.stream_runs:
        print(f"\nstream=True, {a.stream_steps}-step scenario, jobs=2, each size in a fresh interpreter")
        print(f"{'runs':>10} {'wall s':>9} {'parent MB':>10} {'worker MB':>10} {'chunks':>7} {'mean NEES':>10}")
        for runs in a.stream_runs:
            code = STREAM_CHILD.format(root=str(ROOT), steps=a.stream_steps, runs=runs)
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"{runs:10d} {r['wall']:9.1f} {r['self_mb']:10.1f} {r['child_mb']:10.1f} {r['chunks']:7d} {r['nees']:10.3f}")
        print("peak memory should stay flat as runs grow (per-chunk sums; chunk size <= 256 runs)")


if __name__ == "__main__":
    main()
