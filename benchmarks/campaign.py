"""Benchmark: a batched Monte Carlo campaign (lessonkit.run_campaign) vs a loop of filterpy runs.

Scenario: the 4-state constant-velocity filter with position measurements, honest noise, M runs x T
steps (default 1000 x 500), once without a gate (one shared covariance sequence) and once with a 99%
validation gate (every run carries its own covariance).

Two references, both a Python loop over runs of filterpy's KalmanFilter (``lessonkit.sim.run_filter``,
which logs x, P, y, S, NIS per step) plus filterpy.stats.NEES:

* loop A, ``given data``: the loop runs on the batched campaign's *own* truth and measurements. This
  is the agreement check (max |NEES difference|, max |NIS difference| must stay below 1e-9) and the
  like-for-like reference for ``batch_filter`` (which is also handed the data).
* loop B, ``own sim``: the same campaign written the way a per-run harness is: every run draws its own
  truth and measurement noise with numpy (``sim.simulate_truth``, ``sim.simulate_measurements``, an
  initial error, one generator per run), then filterpy + NEES. This is the end-to-end reference for
  ``run_campaign``, which also simulates. Its random numbers differ from the batched campaign's, so it
  is checked statistically only (its time-averaged NEES/NIS against the campaign's and the band).

Ratios printed (loop time / batched time):

* ``batch_filter / A`` -- batched filter + NEES/NIS vs loop A: the same work on the same data;
* ``run_campaign / B`` -- end to end vs end to end (both simulate, filter, NEES/NIS);
* ``run_campaign / A`` -- end to end vs a loop that is given its data (the conservative ratio: the
  batched side does strictly more work).

Timings are process CPU time (``time.process_time``: on a shared machine wall time mostly measures the
neighbours), best of ``--repeat`` runs for the batched code, one pass for each loop. ``--loop-runs``
times the loops on a subset of runs and scales them per run (said in the output).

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
    """Loop A: per-run filterpy campaign on res's data; returns (seconds, nees (runs, T), nis (runs, T))."""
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


def filterpy_loop_simulated(runs, steps, seed, gate, init_error_cov, P0):
    """Loop B: each run simulates its own world (numpy draws per run), then filterpy + NEES.

    Same scenario as ``run_campaign(runs, steps, seed)``'s defaults: CV model (q = 0.1, r = 1), start
    [0, 1, 0, 1], initial error ~ N(0, init_error_cov), filter prior covariance P0, honest noise.
    Returns (seconds, nees (runs, T), nis (runs, T))."""
    model = sim.constant_velocity()
    L0 = np.linalg.cholesky(init_error_cov)
    nees, nis = np.empty((runs, steps)), np.empty((runs, steps))
    t0 = time.process_time()
    for i, child in enumerate(np.random.SeedSequence(seed).spawn(runs)):
        rng = np.random.default_rng(child)
        truth = sim.simulate_truth(model, steps, rng)                       # x0 = [0, 1, 0, 1]
        z = sim.simulate_measurements(truth, model.H, model.R, rng)
        x_hat0 = truth[0] - L0 @ rng.standard_normal(4)                     # truth - estimate ~ N(0, C0)
        run = sim.run_filter(model, z, x_hat0, P0, gate=gate)
        nees[i] = run.nees(truth)
        nis[i] = run.nis
    return time.process_time() - t0, nees, nis


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--loop-runs", type=int, default=None,
                    help="time the filterpy loops on this many runs and scale per run (default: all)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    loop_runs = a.runs if a.loop_runs is None else min(a.loop_runs, a.runs)
    scale = a.runs / loop_runs

    print(f"campaign: {a.runs} runs x {a.steps} steps, 4-state CV filter, 2-D position measurements")
    if loop_runs < a.runs:
        print(f"filterpy loops timed on {loop_runs} runs and scaled per run to {a.runs} runs")
    rows = []
    for label, gate in (("no gate (shared P)", None), ("gate 0.99 (per-run P)", 0.99)):
        belief = campaign.Belief(gate=gate)
        t_campaign, res = best_of(lambda belief=belief: campaign.run_campaign(a.runs, a.steps, a.seed, belief=belief),
                                  a.repeat)
        c = res.config
        t_batch, _ = best_of(lambda res=res, c=c, gate=gate: campaign.batch_filter(
            res.measurements, c["F"], c["H"], c["Q_filter"], c["R_filter"], c["initial_estimates"], c["P0"],
            gate=gate, truth=res.truth), a.repeat)
        t_a, nees_ref, nis_ref = filterpy_loop(res, loop_runs, gate)
        t_b, nees_b, nis_b = filterpy_loop_simulated(loop_runs, a.steps, a.seed + 1, gate,  # own seeds
                                                     c["initial_error_cov"], c["P0"])
        t_a, t_b = t_a * scale, t_b * scale
        d_nees = float(np.max(np.abs(res.nees[:loop_runs] - nees_ref)))
        d_nis = float(np.nanmax(np.abs(res.nis[:loop_runs] - nis_ref)))
        same_mask = bool(np.array_equal(np.isnan(res.nis[:loop_runs]), np.isnan(nis_ref)))
        stats_b = (float(nees_b.mean()), float(np.nanmean(nis_b)))
        stats_c = (float(res.nees[:loop_runs].mean()), float(np.nanmean(res.nis[:loop_runs])))
        rejected = float(1.0 - res.accepted.mean())
        rows.append(dict(label=label, t_a=t_a, t_b=t_b, t_batch=t_batch, t_campaign=t_campaign,
                         d_nees=d_nees, d_nis=d_nis, same=same_mask, rejected=rejected,
                         stats_b=stats_b, stats_c=stats_c))

    steps_total = a.runs * a.steps
    head = (f"{'configuration':<24}{'loop A':>9}{'loop B':>9}{'batch_filter':>14}{'run_campaign':>14}"
            f"{'batch_filter/A':>16}{'run_campaign/B':>16}{'run_campaign/A':>16}")
    print()
    print("times: process CPU seconds; ratios: loop time / batched time")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['label']:<24}{r['t_a']:>8.2f}s{r['t_b']:>8.2f}s{r['t_batch']:>13.3f}s"
              f"{r['t_campaign']:>13.3f}s{r['t_a'] / r['t_batch']:>15.0f}x"
              f"{r['t_b'] / r['t_campaign']:>15.0f}x{r['t_a'] / r['t_campaign']:>15.0f}x")
    print()
    head2 = (f"{'configuration':<24}{'A us/step':>10}{'B us/step':>10}{'max|dNEES| vs A':>17}"
             f"{'max|dNIS| vs A':>16}{'rejected':>10}{'NEES/NIS campaign':>19}{'NEES/NIS loop B':>17}")
    print(head2)
    print("-" * len(head2))
    for r in rows:
        print(f"{r['label']:<24}{r['t_a'] / steps_total * 1e6:>10.1f}{r['t_b'] / steps_total * 1e6:>10.1f}"
              f"{r['d_nees']:>17.1e}{r['d_nis']:>16.1e}{r['rejected']:>9.2%}"
              f"{r['stats_c'][0]:>11.3f}/{r['stats_c'][1]:.3f}{r['stats_b'][0]:>9.3f}/{r['stats_b'][1]:.3f}")
    print()
    print("loop A: filterpy loop on the campaign's own truth and measurements (agreement check);")
    print("loop B: filterpy loop in which every run simulates its own truth and noise (numpy, per run);")
    print("batch_filter: batched filter + NEES/NIS on the given measurements (like for like with A);")
    print("run_campaign: end to end, also simulating truth and measurements (like for like with B).")
    print("targets (issue): >= 300x without gate, >= 100x with gate")

    for r in rows:
        assert r["same"], "missing-NIS pattern differs between batched and loop"
        assert r["d_nees"] < 1e-9 and r["d_nis"] < 1e-9, "batched campaign disagrees with the filterpy loop"
        if r["rejected"] == 0.0:      # honest and ungated: loop B's own world gives NEES ~ 4, NIS ~ 2
            assert abs(r["stats_b"][0] - 4.0) < 0.5 and abs(r["stats_b"][1] - 2.0) < 0.3, \
                "loop B is not the same (honest) campaign"


if __name__ == "__main__":
    main()
