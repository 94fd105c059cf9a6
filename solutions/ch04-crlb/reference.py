"""Reference implementation of ch04-crlb's graded functions (numpy and scipy only, never lessonkit).

The grader runs these in its own process for every check's expected value; the builder copies each
one into the source notebook as its solution (the body between ``### BEGIN SOLUTION`` and
``### END SOLUTION`` is what the release removes), so the docstrings are written for students:
formula, shapes, units, a tiny example. ``FUNCTIONS`` lists them in notebook order; a function
calls only functions listed before it (that is what the student's notebook holds too).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def crlb_gaussian_mean(n, sigma):
    """Cramer-Rao lower bound on the variance of an unbiased estimate of the mean of ``n``
    independent Gaussian samples of standard deviation ``sigma``. Returns a float (units of sigma
    squared).

    >>> crlb_gaussian_mean(25, 2.0)
    0.16
    """
    return float(sigma) ** 2 / n


def efficiency(crlb, variance):
    """Efficiency of an estimator with variance ``variance`` against the bound ``crlb``
    (1.0 = efficient, never more). Returns a float.

    >>> round(efficiency(0.16, 0.4), 6)   # mean of the first 10 of 25 samples
    0.4
    """
    return float(crlb) / float(variance)


def fused_variance(noise_cov):
    """Smallest variance of an unbiased estimate of one quantity seen by k receivers whose
    noises have joint covariance ``noise_cov`` (k, k). Returns a float (units squared).

    >>> fused_variance(np.diag([4.0, 4.0]))        # two independent sigma = 2 receivers
    2.0
    """
    C = np.asarray(noise_cov, dtype=float)
    ones = np.ones(C.shape[0])
    return float(1.0 / (ones @ np.linalg.solve(C, ones)))


def judge_estimator(estimates, n, sigma):
    """Judge an estimator of a Gaussian mean from its Monte Carlo trials.

    estimates : 1-D array, the estimator's output on each of K independent simulated data sets, each
    data set ``n`` samples with noise standard deviation ``sigma``. Returns a dict: ``efficiency``
    (float, the CRLB over the estimates' variance) and ``verdict``: ``'efficient'`` (it attains the
    bound), ``'inefficient'`` (its variance is above the bound) or ``'beats_bound'`` (its variance is
    below the bound, which no unbiased estimator using only these data can achieve).

    >>> judge_estimator(np.array([2.0, 4.0] * 500), 25, 2.0)["verdict"]      # variance 1.0 against 0.16
    'inefficient'
    """
    x = np.asarray(estimates, dtype=float)
    crlb = float(sigma) ** 2 / n
    var = float(np.var(x, ddof=1))
    # a variance measured on K trials is itself uncertain: (K - 1) s^2 / CRLB ~ chi2(K - 1) if efficient
    k = x.size
    lo, hi = stats.chi2.ppf([0.005, 0.995], k - 1)
    stat = (k - 1) * var / crlb
    verdict = "inefficient" if stat > hi else "beats_bound" if stat < lo else "efficient"
    return {"efficiency": crlb / var, "verdict": verdict}


FUNCTIONS = [crlb_gaussian_mean, efficiency, fused_variance, judge_estimator]
