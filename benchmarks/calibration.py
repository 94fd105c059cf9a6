"""Calibration figures: how often the course's tests flag what is honest, over many fresh repetitions.

The test suite checks each of these claims with the repetitions its assertion needs (see the tests named
below); this script runs the larger counts that the README quotes and prints the figures, so they are
measured rather than remembered.

* ``lessonkit check``'s single-run verdict (README, "Calibration"): 200 fresh honest 600-sample runs of
  the course's filters (seeds 20000-20199), position and heading blocks: how many of the 400 verdicts
  the tau-corrected test flags, how many the band for independent samples flags, how many runs any block
  flags, and how many the run verdict (Holm across position, heading, pose and NIS) fails.
  Test: tests/check/test_check_analysis.py::test_the_single_run_verdict_flags_about_5_percent_of_honest_runs.

Run: ``.venv/bin/python benchmarks/calibration.py`` (a few minutes of CPU).
"""
from __future__ import annotations

import argparse
import time

from scipy import stats

from lessonkit.check import analysis as A
from lessonkit.check.synth import simulated_logs


def check_single_run(runs=200, first_seed=20_000, steps=600):
    """The figures of the README's calibration paragraph, from ``runs`` fresh honest runs."""
    verdicts, naive, any_flag, run_failed = 0, 0, 0, 0
    flagged = 0
    for seed in range(first_seed, first_seed + runs):
        T, E = simulated_logs("honest", seed=seed, steps=steps)
        cons = A.analyse_pair(T, E, align_mode="none").summary["consistency"]
        nis = A.nis_stats(E)
        run = A.run_verdict({**cons, "NIS": nis})
        for block in ("position", "orientation"):
            verdicts += 1
            flagged += cons[block]["verdict"] != "consistent"
            naive += cons[block]["verdict_if_independent"] != "consistent"
        any_flag += any(cons[b]["verdict"] != "consistent" for b in ("position", "orientation", "pose")) \
            or nis["verdict"] != "consistent"
        run_failed += run["verdict"] != "consistent"
    lo, hi = stats.binom.ppf([0.0005, 0.9995], verdicts, 0.05)
    return {"runs": runs, "verdicts": verdicts, "flagged": flagged, "flagged_pct": 100 * flagged / verdicts,
            "central_99.9": (int(lo), int(hi)), "naive": naive, "naive_pct": 100 * naive / verdicts,
            "any_block_runs": any_flag, "run_verdict_failed": run_failed}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200, help="honest runs for lessonkit check (default 200)")
    args = ap.parse_args(argv)
    t0, c0 = time.perf_counter(), time.process_time()
    r = check_single_run(args.runs)
    print(f"lessonkit check, single-run verdict, {r['runs']} fresh honest {600}-sample runs "
          f"({r['verdicts']} position and heading verdicts):")
    print(f"  tau-corrected test flagged {r['flagged']} ({r['flagged_pct']:.1f} %, nominal 5 %; "
          f"central 99.9 % of Binomial({r['verdicts']}, 0.05): {r['central_99.9'][0]} to {r['central_99.9'][1]})")
    print(f"  band for independent samples flagged {r['naive']} ({r['naive_pct']:.0f} %)")
    print(f"  runs with any block flagged (position, heading, pose, NIS): {r['any_block_runs']} of {r['runs']}")
    print(f"  run verdict (Holm) failed: {r['run_verdict_failed']} of {r['runs']}")
    print(f"  ({time.process_time() - c0:.0f} s CPU, {time.perf_counter() - t0:.0f} s wall)")


if __name__ == "__main__":
    main()
