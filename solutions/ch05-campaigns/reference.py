"""Reference implementation of ch05-campaigns's graded functions (numpy and scipy only, never lessonkit).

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


def standard_error(s, runs):
    """Standard error of a campaign mean over ``runs`` runs whose across-run standard deviation
    is ``s``. Returns a float (units of s).

    >>> round(standard_error(0.10, 50), 5)
    0.01414
    """
    return float(s) / math.sqrt(runs)


def mse_rmse_ci(mse, s, runs, confidence=0.95):
    """Normal-approximation ``confidence`` interval on a campaign's MSE, and the RMSE interval
    that follows from it. mse, s (across-run standard deviation of the squared errors) in m^2.
    Returns ``((mse_lo, mse_hi), (rmse_lo, rmse_hi))``.

    >>> [[round(v, 4) for v in pair] for pair in mse_rmse_ci(0.25, 0.10, 50)]
    [[0.2223, 0.2777], [0.4715, 0.527]]
    """
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    half = z * s / math.sqrt(runs)
    lo, hi = mse - half, mse + half
    return (float(lo), float(hi)), (math.sqrt(lo), math.sqrt(hi))


def runs_for_ci_shrink(runs, factor):
    """Smallest number of runs that makes a ``runs``-run interval ``factor`` times narrower.
    Returns an int.

    >>> runs_for_ci_shrink(50, 2)
    200
    """
    return int(math.ceil(runs * factor**2 - 1e-9))


def variance_ratio(empirical_var, predicted_var):
    """Empirical over predicted error variance on one axis, and the implied factor on sigma.
    Returns ``(ratio, sigma factor)``.

    >>> variance_ratio(0.36, 0.09)
    (4.0, 2.0)
    """
    r = float(empirical_var) / float(predicted_var)
    return r, math.sqrt(r)


def campaign_variance_ratios(errors, P):
    """Empirical over predicted error variance, axis by axis, from a whole campaign's data.

    errors : (M, T, n) array, truth minus estimate of M runs over T steps (the errors of an unbiased
    filter have zero mean, so the empirical variance is the mean of the squared errors over runs and
    steps). P : (T, n, n) the covariance the filter reported at each step (the same in every run).
    Returns n floats: for each axis, the empirical variance over the mean predicted variance.

    >>> e = np.array([[[0.6, 0.3]], [[-0.6, -0.3]]])          # 2 runs, 1 step, 2 axes
    >>> campaign_variance_ratios(e, np.array([0.09 * np.eye(2)]))
    [4.0, 1.0]
    """
    e = np.asarray(errors, dtype=float)
    P = np.asarray(P, dtype=float)
    empirical = np.mean(e**2, axis=(0, 1))
    predicted = np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)
    return [float(v) for v in empirical / predicted]


def rmse_band(errors, percentiles=(5, 95)):
    """The RMSE-over-time band of a campaign, from its error array.

    errors : (M, T, n) array, truth minus estimate of M runs over T steps, n components sharing one
    unit (e.g. the two positions, in metres). At each step the error norm ``|e_ik|`` of every run i is
    one sample. Returns a dict of three T-long lists (metres): ``rmse`` (the root of the mean over runs
    of the squared norm), ``lo`` and ``hi`` (the ``percentiles[0]``-th and ``percentiles[1]``-th
    percentiles of the norm across runs, numpy's default linear interpolation).

    >>> e = np.array([[[3.0, 4.0]], [[0.0, 0.0]]])          # 2 runs, 1 step: norms 5 and 0
    >>> rmse_band(e, (0, 100))
    {'rmse': [3.5355339059327378], 'lo': [0.0], 'hi': [5.0]}
    """
    e = np.asarray(errors, dtype=float)
    norms = np.sqrt(np.sum(e**2, axis=2))                    # (M, T)
    lo, hi = np.percentile(norms, list(percentiles), axis=0)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    return {"rmse": [float(v) for v in rmse], "lo": [float(v) for v in lo], "hi": [float(v) for v in hi]}


def paired_difference_variance(var_a, var_b, rho):
    """Variance of the per-run difference A - B for independent campaigns and for
    paired (same-seed) ones whose per-run results have correlation ``rho``. Returns
    ``(unpaired, paired)``.

    >>> [round(v, 6) for v in paired_difference_variance(0.01, 0.01, 0.9)]
    [0.02, 0.002]
    """
    unpaired = float(var_a) + float(var_b)
    return unpaired, unpaired - 2.0 * rho * math.sqrt(var_a * var_b)


def paired_comparison(a, b, confidence=0.95):
    """Was the difference between two paired campaigns real?

    a, b : the same metric per run (e.g. per-run RMSE in metres) for filters A and B on the same M
    seeds (run i of A and run i of B met the same noise), M >= 2. The per-run differences
    ``d_i = a_i - b_i`` are the data. Returns a dict: ``difference`` (their mean), ``ci`` (lo, hi),
    the ``confidence`` interval of that mean (normal approximation, from the sample standard deviation
    of the d_i), and ``verdict``: ``'a_larger'`` when the whole interval lies above 0, ``'b_larger'``
    when it lies below 0, else ``'not_established'``.

    >>> out = paired_comparison([0.50, 0.60, 0.70], [0.45, 0.56, 0.64])
    >>> round(out["difference"], 4), out["verdict"]
    (0.05, 'a_larger')
    """
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    mean = float(np.mean(d))
    half = float(z * np.std(d, ddof=1) / math.sqrt(d.size))
    lo, hi = mean - half, mean + half
    verdict = "a_larger" if lo > 0 else "b_larger" if hi < 0 else "not_established"
    return {"difference": mean, "ci": (lo, hi), "verdict": verdict}


FUNCTIONS = [standard_error, mse_rmse_ci, runs_for_ci_shrink, variance_ratio, campaign_variance_ratios, rmse_band,
             paired_difference_variance, paired_comparison]
