"""Benchmark: a batched Monte Carlo campaign (lessonkit.run_campaign) vs a loop of filterpy runs.

Scenario: the 4-state constant-velocity filter with position measurements, honest noise, M runs x T
steps (default 1000 x 500), once without a gate (one shared covariance sequence) and once with a 99%
validation gate (every run carries its own covariance).

Reference: the same campaign as a Python loop over runs of filterpy's KalmanFilter
(``lessonkit.sim.run_filter``, which logs x, P, y, S, NIS per step) plus filterpy.stats.NEES, on the
*same* truth and measurements. The script checks the two agree (max |NEES difference|, max |NIS
difference|) and prints both times and the speed-ups side by side:

* ``batch_filter``  -- the batched filter + NEES/NIS on the given measurements: the same work the loop
  does, so this is the like-for-like ratio;
* ``run_campaign``  -- end to end, also simulating truth and measurements (the loop is given them).

Timings are process CPU time (``time.process_time``: on a shared machine wall time mostly measures the
neighbours), best of ``--repeat`` runs for the batched code, one pass for the loop. ``--loop-runs`` times the loop on a subset of runs and scales it per run (said in the output).

Usage: python benchmarks/campaign.py [--runs 1000] [--steps 500] [--loop-runs N] [--repeat 3]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from lessonkit import campaign, sim


def best_of(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def filterpy_loop(res, runs, gate):
    """Per-run filterpy campaign on res's data; returns (seconds, nees (runs, T), nis (runs, T))."""
    model = sim.constant_velocity()
    c = res.config
    nees, nis = np.empty((runs, res.steps)), np.empty((runs, res.steps))
    t0 = time.process_time()
    for i in range(runs):
        run = sim.run_filter(model, res.measurements[i], c["initial_estimates"][i], c["P0"],
                             Q=c["Q_filter"], R=c["R_filter"], gate=gate)
        nees[i] = run.nees(res.truth[i])
        nis[i] = run.nis
    return time.process_time() - t0, nees, nis


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--loop-runs", type=int, default=None,
                    help="time the filterpy loop on this many runs and scale per run (default: all)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    loop_runs = a.runs if a.loop_runs is None else min(a.loop_runs, a.runs)

    print(f"campaign: {a.runs} runs x {a.steps} steps, 4-state CV filter, 2-D position measurements")
    if loop_runs < a.runs:
        print(f"filterpy loop timed on {loop_runs} runs and scaled per run to {a.runs} runs")
    rows = []
    for label, gate in (("no gate (shared P)", None), ("gate 0.99 (per-run P)", 0.99)):
        t_campaign, res = best_of(lambda: campaign.run_campaign(a.runs, a.steps, a.seed, gate=gate), a.repeat)
        c = res.config
        t_batch, _ = best_of(lambda: campaign.batch_filter(
            res.measurements, c["F"], c["H"], c["Q_filter"], c["R_filter"], c["initial_estimates"], c["P0"],
            gate=gate, truth=res.truth), a.repeat)
        t_loop, nees_ref, nis_ref = filterpy_loop(res, loop_runs, gate)
        t_loop_full = t_loop * a.runs / loop_runs
        d_nees = float(np.max(np.abs(res.nees[:loop_runs] - nees_ref)))
        d_nis = float(np.nanmax(np.abs(res.nis[:loop_runs] - nis_ref)))
        same_mask = bool(np.array_equal(np.isnan(res.nis[:loop_runs]), np.isnan(nis_ref)))
        rejected = float(1.0 - res.accepted.mean())
        rows.append((label, t_loop_full, t_batch, t_loop_full / t_batch, t_campaign,
                     t_loop_full / t_campaign, d_nees, d_nis, same_mask, rejected, res.shared_covariance))

    head = (f"{'configuration':<24}{'filterpy loop':>14}{'batch_filter':>14}{'ratio':>8}"
            f"{'run_campaign':>14}{'ratio':>8}{'max|dNEES|':>12}{'max|dNIS|':>11}{'rejected':>10}")
    print(head)
    print("-" * len(head))
    for (label, tl, tb, rb, tc, rc, dn, di, same, rej, shared) in rows:
        print(f"{label:<24}{tl:>13.2f}s{tb:>13.3f}s{rb:>7.0f}x{tc:>13.3f}s{rc:>7.0f}x"
              f"{dn:>12.1e}{di:>11.1e}{rej:>9.2%}")
        assert same, "missing-NIS pattern differs between batched and loop"
        assert dn < 1e-8 and di < 1e-8, "batched campaign disagrees with the filterpy loop"
    print("batch_filter: batched filter + NEES/NIS on the loop's measurements (like for like);")
    print("run_campaign: also simulates truth and measurements (6 normal draws per run-step).")
    print("times are process CPU seconds")
    print(f"targets: >= 300x without gate, >= 100x with gate (batch_filter column)")


if __name__ == "__main__":
    main()
