"""Benchmark: a grading worker's start-up (its imports, before its first submission), with and without
jsonschema's IRI format checker (``autograder.config.without_iri_format_checker``).

Each grading batch starts ``--jobs`` workers (and one more after each killed one), and every
``python -m autograder`` command imports nbformat too. The two variants run as fresh interpreters,
interleaved, ``--n`` times each; prints the median CPU and wall seconds of each and their ratio.

    python benchmarks/worker_start.py [--n 7]
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

# what autograder/worker.py imports before it says READY
IMPORTS = "import warnings; warnings.filterwarnings('ignore'); import nbgrader.apps, nbgrader.converters.autograde"
VARIANTS = {
    "with the IRI checker (before)": IMPORTS,
    "without it (the grader's workers)": "from autograder.config import without_iri_format_checker as off; off(); "
                                         + IMPORTS,
}


def run_once(code: str) -> tuple[float, float]:
    """(CPU seconds of the child, wall seconds) of one fresh interpreter running ``code``."""
    before = os.times()
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True)
    wall = time.perf_counter() - t0
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system - before.children_system), wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=7, help="runs of each variant (default 7)")
    a = ap.parse_args(argv)
    if a.n < 1:
        ap.error("--n: expected a positive number of runs")
    times = {name: [] for name in VARIANTS}
    for _ in range(a.n):
        for name, code in VARIANTS.items():
            times[name].append(run_once(code))
    med = {name: (statistics.median(c for c, _ in t), statistics.median(w for _, w in t)) for name, t in times.items()}
    for name, (cpu, wall) in med.items():
        print(f"{name:36s} CPU {cpu:5.2f} s   wall {wall:5.2f} s   (median of {a.n})")
    (b_cpu, b_wall), (a_cpu, a_wall) = med.values()
    print(f"a worker starts in {a_cpu / b_cpu:.2f} of the CPU and {a_wall / b_wall:.2f} of the wall time it took")
    return 0


if __name__ == "__main__":
    sys.exit(main())
