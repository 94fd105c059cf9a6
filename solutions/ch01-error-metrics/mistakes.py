"""Honest mistakes of ch01-error-metrics: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts])``: ``name`` says the mistake; ``loses`` lists exactly the parts that lose
points, including later parts whose function calls the replaced one (as in a notebook). The
function's name is the contract function it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("terminal error reported as RMSE", loses=["rmse_combined"])
def rmse_combined(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.linalg.norm(err[-1]))


@wrong("combined RMSE as the mean of the per-axis RMSEs", loses=["rmse_combined"])
def rmse_combined(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.mean(np.sqrt(np.mean(err**2, axis=0))))


@wrong("RMSE averaged over axes instead of time", loses=["rmse_per_axis"])
def rmse_per_axis(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=1))]


@wrong("worst step instead of the last step", loses=["terminal_error"])
def terminal_error(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.max(np.linalg.norm(err, axis=1)))


@wrong("failed run dropped before aggregating", loses=["aggregate_runs"])
def aggregate_runs(run_values, fail_threshold):
    v = np.asarray(run_values, float)
    ok = v[v <= fail_threshold]
    return {"median": float(np.median(ok)), "mean": float(np.mean(ok)),
            "max": float(np.max(ok)), "failures": int(np.sum(v > fail_threshold))}


@wrong("raw angle difference, no wrapping", loses=["angle_error"])
def angle_error(truth, est):
    d = np.asarray(truth, float) - np.asarray(est, float)
    return float(d) if d.ndim == 0 else [float(x) for x in d]
