"""Benchmark: ``lessonkit check`` on a one-hour 100 Hz log (360,000 poses with covariance), end to end.

The log is generated here (not timed): a smooth 3-D path as the truth and an estimate whose errors are
drawn from its own (time-varying) covariance, so the filter is honest by construction. It is written
as an MCAP file (``nav_msgs/Odometry`` + ``geometry_msgs/PoseStamped`` truth), as a CSV with the
documented header, and as TUM files.

Timed (process CPU time, best of ``--repeat``; wall time printed beside it):

* ``lessonkit check log.mcap --est /odom --truth /truth --align se --json --out``: read the bag,
  associate, align, NEES blocks with tau, ATE/RPE/drift, the HTML report and the JSON summary;
* the same from the CSV + TUM files;
* evo's APE (translation part, SE alignment) on the same MCAP (``file_interface.read_bag_trajectory``
  through rosbags) and on the same TUM files: read, associate, align, APE.

Printed: the times, the ratio lessonkit / evo (evo does less: no covariance, no NEES, no report), and
the ATE of both (they must agree to 1e-6 m).

Usage: python benchmarks/check.py [--poses 360000] [--repeat 1] [--keep DIR]
"""
from __future__ import annotations

import argparse
import copy
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from lessonkit.check.cli import main as check_main
from lessonkit.check.synth import write_bag, write_csv, write_tum
from lessonkit.check.track import Track


def make_log(n, rate=100.0, seed=0):
    rng = np.random.default_rng(seed)
    t = 1.7e9 + np.arange(n) / rate
    s = np.arange(n) / rate
    truth_p = np.column_stack([30 * np.sin(s / 60), 20 * np.sin(s / 45), 2 * np.sin(s / 30)])
    yaw = np.unwrap(np.arctan2(np.gradient(truth_p[:, 1]), np.gradient(truth_p[:, 0])))
    truth_q = Rotation.from_euler("zyx", np.column_stack([yaw, 0.05 * np.sin(s / 20), 0.03 * np.cos(s / 25)])).as_quat()
    # a time-varying, correlated covariance; errors drawn from it (honest)
    sig = np.array([0.05, 0.05, 0.08, 0.01, 0.01, 0.02]) * (1 + 0.5 * np.sin(s / 100))[:, None]
    C = np.zeros((n, 6, 6))
    idx = np.arange(6)
    C[:, idx, idx] = sig**2
    C[:, 0, 1] = C[:, 1, 0] = 0.3 * sig[:, 0] * sig[:, 1]
    L = np.linalg.cholesky(C)
    w = np.einsum("nij,nj->ni", L, rng.standard_normal((n, 6)))
    est_p = truth_p - w[:, :3]
    est_q = (Rotation.from_rotvec(-w[:, 3:]) * Rotation.from_quat(truth_q)).as_quat()
    truth = Track(t=t, p=truth_p, q=truth_q)
    est = Track(t=t.copy(), p=est_p, q=est_q, cov=C, covered=np.ones(6, dtype=bool))
    return truth, est


WALL = {}


def best(fn, repeat):
    """Best process CPU time of ``repeat`` calls (on a shared machine wall time mostly measures the
    neighbours); the matching wall time is kept in WALL."""
    times, out = [], None
    for _ in range(repeat):
        t0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        times.append((time.process_time() - t0, time.perf_counter() - w0))
    cpu, wall = min(times)
    WALL[fn] = wall
    return cpu, out


def _evo_ape(ref, e):
    """evo's APE (translation part, RMSE) after its association (0.01 s) and SE(3) alignment, timed
    with the readers by the callers."""
    from evo.core import metrics, sync

    ref, e = sync.associate_trajectories(ref, e, max_diff=0.01)
    e = copy.deepcopy(e)
    e.align(ref, correct_scale=False)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, e))
    return ape.get_statistic(metrics.StatisticsType.rmse)


def evo_ape_tum(gt, est):
    from evo.tools import file_interface

    ref = file_interface.read_tum_trajectory_file(str(gt))
    e = file_interface.read_tum_trajectory_file(str(est))
    return _evo_ape(ref, e)


def evo_ape_bag(bag):
    from evo.tools import file_interface
    from rosbags.highlevel import AnyReader  # noqa: F401 - timed: lessonkit's bag path imports it too
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        ref = file_interface.read_bag_trajectory(reader, "/truth")
        e = file_interface.read_bag_trajectory(reader, "/odom")
    return _evo_ape(ref, e)


def run_check(argv):
    import json

    rc = check_main(argv)
    if rc not in (0, 1):
        raise SystemExit(f"lessonkit check failed with status {rc}")
    return json.loads(Path(argv[argv.index("--json") + 1]).read_text())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--poses", type=int, default=360_000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--keep", help="write the logs here and keep them")
    a = ap.parse_args(argv)
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="lk-bench-check-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        print(f"generating {a.poses} poses at 100 Hz ({a.poses / 100 / 3600:.2f} h) ...", flush=True)
        t0 = time.perf_counter()
        truth, est = make_log(a.poses)
        bag = work / "log"
        if bag.exists():
            shutil.rmtree(bag)
        write_bag(bag, {"/odom": (est, "odometry"), "/truth": (truth, "pose")}, "mcap")
        write_csv(work / "est.csv", est)
        write_tum(work / "gt.tum", truth)
        write_tum(work / "est.tum", est)
        print(f"  written in {time.perf_counter() - t0:.1f} s (not timed)")
        mcap = bag / "log.mcap"
        argv_bag = ["check", str(mcap), "--est", "/odom", "--truth", "/truth", "--align", "se", "--quiet",
                    "--json", str(work / "bag.json"), "--out", str(work / "bag.html")]
        argv_csv = ["check", str(work / "est.csv"), "--truth", str(work / "gt.tum"), "--align", "se", "--quiet",
                    "--json", str(work / "csv.json"), "--out", str(work / "csv.html")]
        fns = {"bag": lambda: run_check(argv_bag), "csv": lambda: run_check(argv_csv),
               "evo_bag": lambda: evo_ape_bag(bag), "evo_tum": lambda: evo_ape_tum(work / "gt.tum", work / "est.tum")}
        t_bag, s_bag = best(fns["bag"], a.repeat)
        t_csv, s_csv = best(fns["csv"], a.repeat)
        t_evo_bag, ate_evo_bag = best(fns["evo_bag"], a.repeat)
        t_evo_tum, ate_evo_tum = best(fns["evo_tum"], a.repeat)
        w = {k: WALL[f] for k, f in fns.items()}
        ate_bag = s_bag["accuracy"]["ate_rmse_m"]
        ate_csv = s_csv["accuracy"]["ate_rmse_m"]
        print(f"{'':38s} {'CPU (s)':>9s} {'wall (s)':>9s} {'ATE (m)':>12s}")
        print(f"{'lessonkit check  MCAP  (full report)':38s} {t_bag:9.2f} {w['bag']:9.2f} {ate_bag:12.8f}")
        print(f"{'lessonkit check  CSV+TUM (full report)':38s} {t_csv:9.2f} {w['csv']:9.2f} {ate_csv:12.8f}")
        print(f"{'evo APE          MCAP  (ATE only)':38s} {t_evo_bag:9.2f} {w['evo_bag']:9.2f} {ate_evo_bag:12.8f}")
        print(f"{'evo APE          TUM   (ATE only)':38s} {t_evo_tum:9.2f} {w['evo_tum']:9.2f} {ate_evo_tum:12.8f}")
        print(f"ratio lessonkit / evo: MCAP {t_bag / t_evo_bag:.2f}, files {t_csv / t_evo_tum:.2f}")
        print(f"|ATE lessonkit - ATE evo|: MCAP {abs(ate_bag - ate_evo_bag):.2e} m, files {abs(ate_csv - ate_evo_tum):.2e} m")
        v = {k: x["verdict"] for k, x in s_bag["verdicts"].items()}
        print(f"verdicts (honest by construction): {v}")
        print(f"target: under 10 s CPU end to end -> MCAP {'met' if t_bag < 10 else 'NOT met'}, "
              f"CSV {'met' if t_csv < 10 else 'NOT met'}")
        ok = abs(ate_bag - ate_evo_bag) < 1e-6 and abs(ate_csv - ate_evo_tum) < 1e-6
        return 0 if ok else 1
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
