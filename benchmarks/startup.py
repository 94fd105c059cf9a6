"""Benchmark: start-up of ``lessonkit check`` against ``evo_ape`` on a small TUM pair, side by side.

A small pair of TUM files (``--poses``, default 300) is written to a temporary folder; then, interleaved
``--repeat`` times, the two commands run as fresh processes (what a CI step pays):

* ``lessonkit check est.tum --truth gt.tum --align se --quiet`` (read, associate, align, ATE / RPE);
* ``evo_ape tum gt.tum est.tum --align`` (read, associate, align, APE), from the same environment.

Printed: the best wall time of each, their ratio (lessonkit / evo, the issue's target is <= 1), and the
modules ``lessonkit check`` imported (``-X importtime``, the five slowest), so a regression says where
it comes from.

Usage: python benchmarks/startup.py [--poses 300] [--repeat 5]
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def write_pair(d, n, seed=0):
    from lessonkit.check.synth import simulated_logs, write_tum

    truth, est = simulated_logs("honest", steps=n, seed=seed, innovations=False)
    write_tum(d / "gt.tum", truth)
    write_tum(d / "est.tum", est)


def wall(cmd, env):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    took = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    return took


def slowest_imports(cmd, env, k=5):
    proc = subprocess.run([sys.executable, "-X", "importtime"] + cmd[1:], capture_output=True, text=True, env=env)
    rows = []
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            parts = [p.strip() for p in line[len("import time:"):].split("|")]
            if parts[1].isdigit():
                rows.append((int(parts[1]), parts[2]))
    top = [r for r in rows if not r[1].startswith(" ")]   # top-level imports (cumulative time)
    return sorted(top, reverse=True)[:k]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--poses", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    evo = shutil.which("evo_ape", path=str(Path(sys.executable).parent)) or shutil.which("evo_ape")
    if evo is None:
        raise SystemExit("evo_ape not found (pip install evo: it is in the [dev] extra)")
    d = Path(tempfile.mkdtemp(prefix="lk-startup-"))
    try:
        write_pair(d, args.poses)
        env = dict(os.environ, MPLBACKEND="Agg")
        lk = [sys.executable, "-m", "lessonkit", "check", str(d / "est.tum"), "--truth", str(d / "gt.tum"),
              "--align", "se", "--quiet"]
        ev = [evo, "tum", str(d / "gt.tum"), str(d / "est.tum"), "--align", "--no_warnings"]
        wall(lk, env), wall(ev, env)          # warm the file cache
        t_lk, t_ev = [], []
        for _ in range(args.repeat):
            t_lk.append(wall(lk, env))
            t_ev.append(wall(ev, env))
        a, b = min(t_lk), min(t_ev)
        print(f"start-up on a {args.poses}-pose TUM pair, best of {args.repeat} (wall, fresh processes):")
        print(f"  lessonkit check : {a:.3f} s")
        print(f"  evo_ape         : {b:.3f} s")
        print(f"  ratio lessonkit / evo_ape = {a / b:.2f} (target <= 1)")
        print("  slowest top-level imports of lessonkit check (cumulative, ms): "
              + ", ".join(f"{name} {us / 1000:.0f}" for us, name in slowest_imports(lk, env)))
        return 0 if np.isfinite(a / b) else 1
    finally:
        shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
