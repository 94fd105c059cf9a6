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


@legit("Part 4's first_alarm on the NIS values, then a t-test of each channel's mean")
def diagnose_stream(innovations, S, window, confidence=0.99):
    nu = np.asarray(innovations, float)
    q = [nis(v, S) for v in nu]
    alarm = first_alarm(np.array(q), len(S), window, confidence)
    if alarm == -1:
        return {"alarm": -1, "fault": "none"}
    after = nu[alarm + 1:]
    p = stats.ttest_1samp(after, 0.0).pvalue
    return {"alarm": alarm, "fault": "bias" if np.min(p) < 1 - confidence else "noise"}


@legit("whitened innovations (Cholesky), cumulative sums; the mean test on the steps from the fault's window on")
def diagnose_stream(innovations, S, window, confidence=0.99):
    nu = np.asarray(innovations, float)
    L = np.linalg.cholesky(S)
    u = scipy.linalg.solve_triangular(L, nu.T, lower=True).T
    c = np.concatenate([[0.0], np.cumsum(np.sum(u**2, axis=1))])
    means = (c[window:] - c[:-window]) / window
    lo, hi = stats.chi2.interval(confidence, window * len(S))
    bad = np.nonzero((means < lo / window) | (means > hi / window))[0]
    if len(bad) == 0:
        return dict(alarm=np.int64(-1), fault=np.str_("none"))
    alarm = bad[0] + window - 1
    seg = nu[alarm - window + 1:]
    z = seg.mean(axis=0) * np.sqrt(len(seg)) / np.sqrt(np.diag(S))
    limit = stats.norm.isf((1 - confidence) / 2)
    return dict(alarm=alarm, fault=np.str_("bias" if np.any(np.abs(z) > limit) else "noise"))
