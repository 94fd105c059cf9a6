"""Legitimate solutions of ch03-nis: correct implementations that differ from ``reference.py``.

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


@legit("lstsq")
def nis(nu, S):
    x = np.linalg.lstsq(S, nu, rcond=None)[0]
    return float(nu @ x)


@legit("Cholesky whitening, numpy scalar")
def nis(nu, S):
    u = scipy.linalg.solve_triangular(np.linalg.cholesky(S), nu, lower=True)
    return np.sum(u**2)


@legit("chi2.interval, list result")
def nis_band(H, window=1, confidence=0.95):
    m = len(H)
    lo, hi = stats.chi2.interval(confidence, window * m)
    return [lo / window, hi / window]


@legit("gamma distribution (chi2(k) is gamma(k/2, scale 2))")
def nis_band(H, window=1, confidence=0.95):
    k = np.shape(H)[0] * window
    a = 1 - confidence
    return tuple(stats.gamma.ppf([a / 2, 1 - a / 2], k / 2, scale=2) / window)


@legit("chi2.cdf of the NIS, numpy bool")
def gate_accepts(nu, S, probability=0.99):
    q = nu @ np.linalg.solve(S, nu)
    return stats.chi2.cdf(q, len(nu)) <= probability


@legit("Mahalanobis distance squared against the gate")
def gate_accepts(nu, S, probability=0.99):
    d = scipy.spatial.distance.mahalanobis(nu, np.zeros(len(nu)), np.linalg.solve(S, np.eye(len(nu))))
    return bool(d**2 <= stats.chi2.ppf(probability, len(nu)))


@legit("window sums against the chi2 of the sum")
def first_alarm(nis_values, m, window, confidence=0.95):
    lo, hi = stats.chi2.interval(confidence, window * m)
    for t in range(window - 1, len(nis_values)):
        s = sum(nis_values[t - window + 1:t + 1])
        if s < lo or s > hi:
            return t
    return -1


@legit("cumulative sums, numpy integer")
def first_alarm(nis_values, m, window, confidence=0.95):
    c = np.concatenate([[0.0], np.cumsum(nis_values)])
    means = (c[window:] - c[:-window]) / window
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * m) / window
    bad = np.nonzero((means < lo) | (means > hi))[0]
    return bad[0] + window - 1 if len(bad) else -1
