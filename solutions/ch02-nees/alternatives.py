"""Legitimate solutions of ch02-nees: correct implementations that differ from ``reference.py``.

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


@legit("Cholesky then a triangular solve, numpy scalar")
def nees(e, P):
    L = np.linalg.cholesky(P)
    u = np.linalg.solve(L, e)
    return u @ u


@legit("scipy cho_solve; the result is called inv")
def nees(e, P):
    inv = scipy.linalg.cho_solve(scipy.linalg.cho_factor(P), e)
    return float(np.dot(e, inv))


@legit("np.linalg.solve on the lower factor, numpy array")
def whiten(e, P):
    return np.linalg.solve(np.linalg.cholesky(P), e)


@legit("scipy's lower Cholesky factor, tuple result")
def whiten(e, P):
    L = scipy.linalg.cholesky(P, lower=True)
    return tuple(scipy.linalg.solve_triangular(L, e, lower=True))


@legit("chi2.interval, numpy array result")
def nees_band(dof, runs, confidence=0.95):
    return np.array(stats.chi2(runs * dof).interval(confidence)) / runs


@legit("isf for the upper end, namedtuple result")
def nees_band(dof, runs, confidence=0.95):
    Band = collections.namedtuple("Band", "lo hi")
    a = 1 - confidence
    return Band(stats.chi2.ppf(a / 2, dof * runs) / runs, stats.chi2.isf(a / 2, dof * runs) / runs)


@legit("numpy.str_ from np.where")
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = nees_band(dof, runs, confidence)
    return np.where(average > hi, "overconfident", np.where(average < lo, "underconfident", "consistent"))[()]


@legit("comparison on the sum against the chi2 of the sum")
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = stats.chi2.interval(confidence, dof * runs)
    total = average * runs
    if total > hi:
        return "overconfident"
    return "underconfident" if total < lo else "consistent"


@legit("step by step with nees_verdict, the most common verdict; factor from the per-run means")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    runs, steps = x.shape
    votes = collections.Counter(nees_verdict(float(x[:, t].mean()), dof, runs, confidence) for t in range(steps))
    verdict = votes.most_common(1)[0][0]
    return {"verdict": verdict, "factor": float(np.mean(x.mean(axis=1)) / dof)}


@legit("the run count as the independent unit: the overall average against the M-run band")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    lo, hi = stats.chi2.interval(confidence, x.shape[0] * dof)
    total = x.mean() * x.shape[0]
    verdict = "overconfident" if total > hi else "underconfident" if total < lo else "consistent"
    return dict(verdict=np.str_(verdict), factor=np.float64(x.sum() / (x.size * dof)))
