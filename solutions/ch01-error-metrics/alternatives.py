"""Legitimate solutions of ch01-error-metrics: correct implementations that differ from ``reference.py``.

Another formula, a rounded constant the lesson uses (z = 1.96), an allowed library, another return
type (numpy scalars and arrays, tuples, namedtuples, ``numpy.str_``, int-keyed dicts). Each
``@legit(note)`` function is named after the contract function it implements; the tests grade every
one through the real evaluator and require full marks with the tolerance's margin.
"""
from __future__ import annotations

import collections
import math
import statistics

import numpy as np
import scipy
import scipy.linalg
import scipy.optimize
import scipy.spatial
from scipy import stats

from autograder.authoring import legit


@legit("numpy array result, sum / T")
def rmse_per_axis(truth, est):
    d = np.array(truth) - np.array(est)
    return np.sqrt((d * d).sum(axis=0) / len(d))


@legit("plain Python loops, tuple result")
def rmse_per_axis(truth, est):
    T, n = len(truth), len(truth[0])
    return tuple(math.sqrt(sum((truth[t][j] - est[t][j]) ** 2 for t in range(T)) / T) for j in range(n))


@legit("Pythagorean sum of per-axis RMSEs, numpy scalar")
def rmse_combined(truth, est):
    d = np.asarray(truth, float) - np.asarray(est, float)
    return np.sqrt(np.sum(np.mean(d**2, axis=0)))


@legit("norms with np.linalg.norm")
def rmse_combined(truth, est):
    norms = np.linalg.norm(np.subtract(truth, est), axis=1)
    return float(np.sqrt(np.mean(norms**2)))


@legit("hypot of the last row")
def terminal_error(truth, est):
    d = np.subtract(truth, est)[-1]
    return math.hypot(*d)


@legit("sqrt of a dot product, numpy scalar")
def terminal_error(truth, est):
    d = np.asarray(est, float)[-1] - np.asarray(truth, float)[-1]
    return np.sqrt(d @ d)


@legit("statistics module, extra key")
def aggregate_runs(run_values, fail_threshold):
    v = list(run_values)
    return dict(median=statistics.median(v), mean=statistics.fmean(v), max=max(v),
                failures=sum(x > fail_threshold for x in v), note="extra keys are ignored")


@legit("numpy scalars in the dict")
def aggregate_runs(run_values, fail_threshold):
    v = np.sort(np.asarray(run_values, float))
    return {"median": np.median(v), "mean": v.mean(), "max": v[-1], "failures": np.sum(v > fail_threshold)}


@legit("arctan2 of sin and cos, array result")
def angle_error(truth, est):
    d = np.asarray(truth) - np.asarray(est)
    return np.arctan2(np.sin(d), np.cos(d))


@legit("math.remainder")
def angle_error(truth, est):
    d = np.subtract(truth, est)
    if np.ndim(d) == 0:
        return math.remainder(float(d), 2 * math.pi)
    return [math.remainder(x, 2 * math.pi) for x in d]


@legit("per-run RMSEs summarised with aggregate_runs (Part 4); the time outside per run, then averaged")
def better_filter(errors_a, errors_b, question, limit):
    def score(e):
        e = np.asarray(e, float)
        summary = aggregate_runs(np.sqrt((e**2).mean(axis=1)), limit)
        if question == "typical":
            return summary["median"]
        if question == "failures":
            return summary["failures"]
        return np.mean([np.mean(run > limit) for run in e])
    sa, sb = score(errors_a), score(errors_b)
    return np.str_("a" if sa < sb else "b")


@legit("plain Python: sorted per-run RMSEs, counts of steps outside")
def better_filter(errors_a, errors_b, question, limit):
    def score(e):
        rows = [list(map(float, run)) for run in e]
        rmse = sorted(math.sqrt(sum(x * x for x in run) / len(run)) for run in rows)
        if question == "typical":
            return statistics.median(rmse)
        if question == "failures":
            return sum(r > limit for r in rmse)
        outside = sum(x > limit for run in rows for x in run)
        return outside / sum(len(run) for run in rows)
    return min(("a", score(errors_a)), ("b", score(errors_b)), key=lambda kv: kv[1])[0]
