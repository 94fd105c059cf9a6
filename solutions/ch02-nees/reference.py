"""Reference implementation of ch02-nees's graded functions (numpy and scipy only, never lessonkit).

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


def nees(e, P):
    """Normalized Estimation Error Squared ``e^T P^-1 e`` (without forming ``P^-1``).

    e : error vector, shape (n,) (truth minus estimate). P : claimed covariance, shape (n, n).
    Returns a float; for an honest filter it is chi-square distributed with n degrees of freedom.

    >>> nees(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    5.0
    """
    e = np.asarray(e, dtype=float)
    return float(e @ np.linalg.solve(np.asarray(P, dtype=float), e))


def whiten(e, P):
    """Whitened error ``u`` with ``u @ u`` equal to the NEES, using the lower Cholesky factor of P.

    e : shape (n,), P : shape (n, n). Returns n floats (dimensionless).

    >>> whiten(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    [1.0, -2.0]
    """
    from scipy.linalg import solve_triangular

    L = np.linalg.cholesky(np.asarray(P, dtype=float))
    u = solve_triangular(L, np.asarray(e, dtype=float), lower=True)
    return [float(x) for x in u]


def nees_band(dof, runs, confidence=0.95):
    """Two-sided ``confidence`` band for the *average* NEES of ``runs`` independent runs of a
    ``dof``-state filter. Returns (lo, hi) floats.

    >>> [round(b, 4) for b in nees_band(2, 50)]
    [1.4844, 2.5912]
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    return float(lo), float(hi)


def nees_verdict(average, dof, runs, confidence=0.95):
    """Verdict for a campaign-averaged NEES: ``'overconfident'`` above the band (P too small),
    ``'underconfident'`` below it (P too large), ``'consistent'`` inside (edges count as inside).

    >>> nees_verdict(7.1, 2, 50)
    'overconfident'
    """
    lo, hi = nees_band(dof, runs, confidence)
    if average > hi:
        return "overconfident"
    if average < lo:
        return "underconfident"
    return "consistent"


def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    """Diagnose a filter from the NEES of its Monte Carlo campaign.

    nees_runs : array of shape (M, T), the NEES of M independent runs at each of T steps (one row per
    run); dof : the state dimension n; confidence : of the bands you use.
    Returns a dict: ``verdict``, one of ``'overconfident'``, ``'underconfident'``, ``'consistent'``, and
    ``factor``, a float k such that the covariance k P would describe the errors honestly (k > 1 when
    P is too small).

    >>> campaign_diagnosis(np.full((40, 30), 4.0), 2)
    {'verdict': 'overconfident', 'factor': 2.0}
    """
    x = np.asarray(nees_runs, dtype=float)
    runs = x.shape[0]
    # the runs at one step are independent; the steps of one run are not: judge each step across runs
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    per_step = x.mean(axis=0)
    if np.mean(per_step > hi) > 0.5:
        verdict = "overconfident"
    elif np.mean(per_step < lo) > 0.5:
        verdict = "underconfident"
    else:
        verdict = "consistent"
    # errors from N(0, k P) give an expected NEES of k * dof
    return {"verdict": verdict, "factor": float(x.mean() / dof)}


FUNCTIONS = [nees, whiten, nees_band, nees_verdict, campaign_diagnosis]
