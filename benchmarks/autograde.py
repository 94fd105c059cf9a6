"""Benchmark: plain serial ``nbgrader autograde`` vs ``python -m autograder grade --jobs 2``, and the
local pool vs a Dask cluster (``--cluster``) of 1 and 2 workers.

Generates 40 submissions of one assignment (the reference solution, the blank release and every
misconception, round robin), grades them

1. with plain nbgrader: a course folder with ``autograder/nbgrader_config.py``, ``nbgrader
   generate_assignment`` then one ``nbgrader autograde`` over all students (serial, the stock
   python3 kernel, the verdict taken in-kernel by the notebook's own ``part_score``, the same rulebook,
   with ``$AUTOGRADER_REFERENCE`` so the hidden checks are decided in the kernel too), and
2. with our grader: ``--jobs 2``, sandboxed kernels, verdicts outside the kernel,

prints submissions per minute for each and their ratio (target >= 1.8x on two cores), and checks that
both give every student the same total.

3. on a ``distributed.LocalCluster`` (127.0.0.1, one thread per worker, the recommended scheduler
   settings) of 1 and then 2 workers, against the local pool with ``--jobs`` 1 and 2: the Dask path's
   overhead in percent (target: within 10 % at 2 workers). The cluster's own start-up is printed
   apart (a lab's cluster outlives a batch); the grading time includes connecting, the workers'
   checks and every transfer.

    python benchmarks/autograde.py [--n 40] [--assignment ch02-nees] [--jobs 2] [--no-plain] [--no-dask]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def make_submissions(assignment: str, n: int, root: Path):
    """``root/<student>/<assignment>/<assignment>.ipynb`` for n students; returns {student: kind}."""
    from autograder.spec import load_spec

    spec = load_spec(REPO / "solutions", assignment)
    src = json.loads((REPO / "solutions" / assignment / f"{assignment}.ipynb").read_text())
    rel = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text())
    kinds = [("reference", src), ("blank", rel)]
    for m in spec.mistakes:
        nb = json.loads(json.dumps(src))
        for cell in nb["cells"]:
            if cell.get("metadata", {}).get("nbgrader", {}).get("grade_id") == m.replaces:
                cell["source"] = m.source
        kinds.append((m.name, nb))
    made = {}
    for i in range(n):
        kind, nb = kinds[i % len(kinds)]
        student = f"s{i:03d}"
        d = root / student / assignment
        d.mkdir(parents=True)
        (d / f"{assignment}.ipynb").write_text(json.dumps(nb))
        made[student] = kind
    return made


def plain_nbgrader(assignment: str, subs: Path, work: Path) -> tuple[float, dict]:
    """Serial stock nbgrader in a fresh course; returns (seconds, {student: score})."""
    from nbgrader.api import Gradebook

    course = work / "plain-course"
    (course / "source" / assignment).mkdir(parents=True)
    shutil.copy(REPO / "solutions" / assignment / f"{assignment}.ipynb", course / "source" / assignment)
    shutil.copy(REPO / "autograder" / "nbgrader_config.py", course / "nbgrader_config.py")
    shutil.copytree(subs, course / "submitted")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONWARNINGS="ignore",
               AUTOGRADER_REFERENCE=str(REPO / "solutions"))   # each notebook's <assignment>/reference.py
    nbg = [sys.executable, "-m", "nbgrader"]
    t0 = time.perf_counter()
    for cmd in (nbg + ["generate_assignment", assignment, "--force"], nbg + ["autograde", assignment, "--force"]):
        proc = subprocess.run(cmd, cwd=course, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-3000:]}")
    seconds = time.perf_counter() - t0
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        scores = {s.student.id: float(s.score) for s in gb.find_assignment(assignment).submissions}
    return seconds, scores


def ours(assignment: str, subs: Path, work: Path, jobs: int) -> tuple[float, dict]:
    from autograder.grade import GradeOptions, grade_batch

    t0 = time.perf_counter()
    results = grade_batch(subs, assignment, work / "ours" / "grades.csv", GradeOptions(jobs=jobs))
    return time.perf_counter() - t0, {r.student: r.score for r in results}


def on_dask(assignment: str, subs: Path, work: Path, workers: int) -> tuple[float, float, dict]:
    """Grade on a fresh LocalCluster of ``workers`` workers; returns (start-up s, grading s, scores)."""
    import dask
    from distributed import LocalCluster

    from autograder.cluster import RECOMMENDED
    from autograder.grade import Cluster, GradeOptions, grade_batch

    settings = {"distributed.scheduler.allowed-failures": RECOMMENDED["allowed_failures"],
                "distributed.scheduler.worker-saturation": RECOMMENDED["worker_saturation"]}
    t0 = time.perf_counter()
    with dask.config.set(settings), LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as lc:
        from distributed import Client

        with Client(lc.scheduler_address, set_as_default=False) as c:
            c.wait_for_workers(workers, timeout=120)
        t_up = time.perf_counter() - t0
        t1 = time.perf_counter()
        results = grade_batch(subs, assignment, work / f"dask{workers}" / "grades.csv",
                              GradeOptions(cluster=Cluster(lc.scheduler_address)))
        t_grade = time.perf_counter() - t1
    return t_up, t_grade, {r.student: r.score for r in results}


def _differences(kinds, a, b):
    return {s: (a.get(s), b.get(s)) for s in kinds if abs((a.get(s) or -1) - (b.get(s) or -1)) > 1e-9}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--assignment", default="ch02-nees")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-plain", action="store_true", help="skip plain nbgrader (only ours vs Dask)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask cluster runs")
    args = ap.parse_args(argv)
    status = 0
    with tempfile.TemporaryDirectory(prefix="autograde-bench-") as tmp:
        tmp = Path(tmp)
        kinds = make_submissions(args.assignment, args.n, tmp / "subs")
        if not args.no_plain:
            t_plain, s_plain = plain_nbgrader(args.assignment, tmp / "subs", tmp)
        t_ours, s_ours = ours(args.assignment, tmp / "subs", tmp, args.jobs)
        if not args.no_dask:
            status |= dask_comparison(args, kinds, tmp, t_ours, s_ours)
    if args.no_plain:
        return status
    rate_plain, rate_ours = 60 * args.n / t_plain, 60 * args.n / t_ours
    print(f"{args.n} submissions of {args.assignment} ({len(set(kinds.values()))} kinds: reference, blank, "
          "misconceptions)")
    print(f"{'grader':<42}{'seconds':>9}{'subs/min':>10}")
    print(f"{'plain nbgrader autograde (serial)':<42}{t_plain:>9.1f}{rate_plain:>10.1f}")
    print(f"{f'python -m autograder grade --jobs {args.jobs}':<42}{t_ours:>9.1f}{rate_ours:>10.1f}")
    ratio = rate_ours / rate_plain
    print(f"ratio ours / plain: {ratio:.2f}x (target >= 1.8x)")
    diff = _differences(kinds, s_plain, s_ours)
    if diff:
        print(f"DIFFERENT GRADES for {len(diff)} submission(s): " + ", ".join(
            f"{s} ({kinds[s]}): plain {a} vs ours {b}" for s, (a, b) in sorted(diff.items())[:10]))
        return 1
    print(f"identical grades for all {args.n} submissions")
    return status


def dask_comparison(args, kinds, tmp: Path, t_ours: float, s_ours: dict) -> int:
    """Local pool with 1 and ``--jobs`` workers vs the Dask path with as many; prints the overheads."""
    local = {args.jobs: t_ours}
    rows, status = [], 0
    for workers in sorted({1, args.jobs}):
        if workers not in local:
            local[workers], s_local = ours(args.assignment, tmp / "subs", tmp / f"local{workers}", workers)
        t_up, t_dask, s_dask = on_dask(args.assignment, tmp / "subs", tmp, workers)
        diff = _differences(kinds, s_ours, s_dask)
        if diff:
            status = 1
            print(f"DIFFERENT GRADES on Dask with {workers} worker(s): {sorted(diff.items())[:10]}")
        rows.append((workers, local[workers], t_dask, t_up))
    print(f"{args.n} submissions of {args.assignment}: local pool vs Dask LocalCluster (127.0.0.1)")
    print(f"{'workers':<9}{'local s':>9}{'dask s':>9}{'overhead':>10}{'cluster start s':>17}")
    for workers, t_local, t_dask, t_up in rows:
        print(f"{workers:<9}{t_local:>9.1f}{t_dask:>9.1f}{100 * (t_dask / t_local - 1):>9.1f}%{t_up:>17.1f}")
    two = [r for r in rows if r[0] == args.jobs]
    if two:
        over = 100 * (two[0][2] / two[0][1] - 1)
        print(f"Dask overhead at {args.jobs} workers: {over:.1f}% (target within 10%)")
    if not status:
        print(f"identical grades on Dask for all {args.n} submissions")
    return status


if __name__ == "__main__":
    sys.exit(main())
