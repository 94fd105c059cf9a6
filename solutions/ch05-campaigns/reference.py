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

    errors : (M, T, n) array, truth minus estimate of M runs over T steps. P : (T, n, n) the
    covariance the filter reported at each step (the same in every run). Returns n floats: for each
    axis, the campaign's empirical error variance over the mean (over the steps) of the variance P
    claims. Two readings of "empirical variance" are right and both are accepted: Chapter 5's sample
    covariance at each step (mean over runs removed, 1/(M - 1)), averaged over the steps, or the mean
    of the squared errors over runs and steps (an unbiased filter's errors have zero mean); they
    differ by sampling noise only.

    >>> e = np.array([[[0.6, 0.3]], [[-0.6, -0.3]]])          # 2 runs, 1 step, 2 axes
    >>> campaign_variance_ratios(e, np.array([0.09 * np.eye(2)]))
    [4.0, 1.0]
    """
    e = np.asarray(errors, dtype=float)
    P = np.asarray(P, dtype=float)
    empirical = np.mean(e**2, axis=(0, 1))
    predicted = np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)
    return [float(v) for v in empirical / predicted]


def mystery_tuning(errors, P, nu, S):
    """Which of a mystery filter's Q, R and P0 is wrong, and which way?

    The campaign of a filter in which exactly one of the process noise Q, the measurement noise R and
    the initial covariance P0 is mis-set (too small or too large); everything else matches the world.
    errors : (M, T, n) truth minus estimate; P : (T, n, n) the covariance it reported (the same in
    every run); nu : (M, T, m) its innovations; S : (T, m, m) the innovation covariance it claimed.
    Returns a dict: ``parameter`` (``'Q'``, ``'R'`` or ``'P0'``) and ``direction`` (``'too_small'`` or
    ``'too_large'``: the filter's setting compared with the world's).
    """
    nu = np.asarray(nu, dtype=float)
    S = np.asarray(S, dtype=float)
    M, T, m = nu.shape
    # whitened innovations w_k = L_k^-1 nu_k (S_k = L_k L_k^T): N(0, I) and white when the filter is honest
    w = np.linalg.solve(np.linalg.cholesky(S)[None], nu[..., None])[..., 0]
    nis = np.sum(w**2, axis=2) / m                           # (M, T), per measurement dof
    late = w[:, T // 2:]                                     # the second half: the start-up is over
    count = late.shape[0] * late.shape[1] * m
    scale = float(np.mean(nis[:, T // 2:]))
    lag1 = float(np.sum(late[:, 1:] * late[:, :-1]) / np.sum(late**2))
    lo, hi = stats.chi2.ppf([0.005, 0.995], count) / count
    white = abs(lag1) <= stats.norm.ppf(0.995) / math.sqrt(M * (late.shape[1] - 1) * m)
    if lo <= scale <= hi and white:
        # the filter forgot its mistake: only P0 does that; the first steps say which way
        start = float(np.mean(nis[:, :3]))
        return {"parameter": "P0", "direction": "too_small" if start > 1 else "too_large"}
    if lag1 > 0:
        # the gain is too small (positively correlated innovations): too little Q or too much R
        return {"parameter": "Q", "direction": "too_small"} if scale > 1 else {"parameter": "R", "direction": "too_large"}
    # the gain is too large: too much Q or too little R
    return {"parameter": "R", "direction": "too_small"} if scale > 1 else {"parameter": "Q", "direction": "too_large"}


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


FUNCTIONS = [standard_error, mse_rmse_ci, runs_for_ci_shrink, variance_ratio, campaign_variance_ratios, mystery_tuning,
             rmse_band,
             paired_difference_variance, paired_comparison]
