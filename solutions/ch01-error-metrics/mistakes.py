"""Honest mistakes of ch01-error-metrics: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts], hint="...?")``: ``name`` says the mistake; ``loses`` lists exactly the
parts where it is made (a later part whose function calls the replaced one and is right on top of it
keeps its points: error carried forward); ``hint`` is the question asked when a student's values are
recognised as this mistake, aimed at its failure mode. The function's name is the contract function
it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("terminal error reported as RMSE", loses=["rmse_combined"],
       hint="Does a root-mean-square error look at one step or at the whole run?")
def rmse_combined(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.linalg.norm(err[-1]))


@wrong("combined RMSE as the mean of the per-axis RMSEs", loses=["rmse_combined"],
       hint="What adds up across axes: the RMSEs themselves, or their squares?")
def rmse_combined(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.mean(np.sqrt(np.mean(err**2, axis=0))))


@wrong("RMSE averaged over axes instead of time", loses=["rmse_per_axis"],
       hint="How many numbers should a per-axis RMSE give for a run with two axes?")
def rmse_per_axis(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=1))]


@wrong("worst step instead of the last step", loses=["terminal_error"],
       hint="Which moment of the run does the terminal error describe?")
def terminal_error(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.max(np.linalg.norm(err, axis=1)))


@wrong("failed run dropped before aggregating", loses=["aggregate_runs"],
       hint="If the failed run is left out of the median, mean and max, what do they describe?")
def aggregate_runs(run_values, fail_threshold):
    v = np.asarray(run_values, float)
    ok = v[v <= fail_threshold]
    return {"median": float(np.median(ok)), "mean": float(np.mean(ok)),
            "max": float(np.max(ok)), "failures": int(np.sum(v > fail_threshold))}


@wrong("raw angle difference, no wrapping", loses=["angle_error"],
       hint="Are two headings a whole turn apart different headings?")
def angle_error(truth, est):
    d = np.asarray(truth, float) - np.asarray(est, float)
    return float(d) if d.ndim == 0 else [float(x) for x in d]


@wrong("the mean per-run RMSE for every question", loses=["better_filter"],
       hint="Does one summary answer all three questions, or does each question care about a different "
            "part of the logs: the ordinary missions, the failed ones, the time spent outside?")
def better_filter(errors_a, errors_b, question, limit):
    ra = np.sqrt(np.mean(np.asarray(errors_a, float) ** 2, axis=1))
    rb = np.sqrt(np.mean(np.asarray(errors_b, float) ** 2, axis=1))
    return "a" if ra.mean() < rb.mean() else "b"


@wrong("a mission counted as failed when any single step leaves the limit", loses=["better_filter"],
       hint="What makes a mission a failure in this assignment: one bad step, or the run as a whole?")
def better_filter(errors_a, errors_b, question, limit):
    def score(e):
        e = np.asarray(e, float)
        per_run = np.sqrt(np.mean(e**2, axis=1))
        if question == "typical":
            return np.median(per_run)
        if question == "failures":
            return np.sum(np.any(e > limit, axis=1))
        return np.mean(e > limit)
    return "a" if score(errors_a) < score(errors_b) else "b"
