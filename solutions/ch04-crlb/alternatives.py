"""Legitimate solutions of ch04-crlb: correct implementations that differ from ``reference.py``.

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


@legit("information first")
def crlb_gaussian_mean(n, sigma):
    information = n * (1 / sigma**2)
    return 1 / information


@legit("numpy scalar")
def crlb_gaussian_mean(n, sigma):
    return np.square(sigma) / np.float64(n)


@legit("division")
def efficiency(crlb, variance):
    return crlb / variance


@legit("numpy scalar via true_divide")
def efficiency(crlb, variance):
    return np.true_divide(crlb, variance)


@legit("Cholesky solve of C x = 1")
def fused_variance(noise_cov):
    ones = np.ones(len(noise_cov))
    x = scipy.linalg.cho_solve(scipy.linalg.cho_factor(noise_cov), ones)
    return 1 / x.sum()


@legit("best linear unbiased weights, numpy scalar")
def fused_variance(noise_cov):
    C = np.asarray(noise_cov, float)
    w = np.linalg.solve(C, np.ones(len(C)))
    w = w / w.sum()
    return w @ C @ w


@legit("z-test on the variance ratio: a variance from K trials has relative standard error sqrt(2 / (K - 1))")
def judge_estimator(estimates, n, sigma):
    x = np.asarray(estimates, float)
    crlb = crlb_gaussian_mean(n, sigma)
    ratio = x.var(ddof=1) / crlb
    z = (ratio - 1) / math.sqrt(2 / (x.size - 1))
    verdict = "inefficient" if z > 3 else "beats_bound" if z < -3 else "efficient"
    return {"efficiency": efficiency(crlb, x.var(ddof=1)), "verdict": verdict}


@legit("population variance, chi-square p-value of the variance test at 1 %, numpy types")
def judge_estimator(estimates, n, sigma):
    x = np.asarray(estimates, float)
    crlb = sigma**2 / n
    var = x.var()
    stat = x.size * var / crlb
    p_high = stats.chi2.sf(stat, x.size - 1)
    p_low = stats.chi2.cdf(stat, x.size - 1)
    verdict = np.str_("inefficient" if p_high < 0.005 else "beats_bound" if p_low < 0.005 else "efficient")
    return {"efficiency": np.float64(crlb / var), "verdict": verdict}
