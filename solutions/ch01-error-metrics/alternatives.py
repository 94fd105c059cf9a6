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
