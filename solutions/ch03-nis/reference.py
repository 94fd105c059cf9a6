"""Reference implementation of ch03-nis's graded functions (numpy and scipy only, never lessonkit).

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


def nis(nu, S):
    """Normalized Innovation Squared ``nu^T S^-1 nu`` (without forming ``S^-1``).

    nu : innovation, shape (m,); S : innovation covariance, shape (m, m). Returns a float.

    >>> round(nis(np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])), 4)
    1.0514
    """
    nu = np.asarray(nu, dtype=float)
    return float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))


def nis_band(H, window=1, confidence=0.95):
    """Two-sided ``confidence`` band for the NIS averaged over ``window`` steps, for a filter with
    measurement matrix ``H`` of shape (m, n). Returns (lo, hi) floats.

    >>> H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])   # 4-state CV model, 2-D position fixes
    >>> [round(b, 3) for b in nis_band(H, window=100)]
    [1.627, 2.411]
    """
    m = np.asarray(H).shape[0]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    return float(lo), float(hi)


def gate_accepts(nu, S, probability=0.99):
    """Validation gate at ``probability``: does it accept the measurement with innovation ``nu``
    (shape (m,)) and innovation covariance ``S`` (m, m)? Returns a bool.

    >>> gate_accepts(np.array([2.0]), np.array([[0.25]]))     # NIS 16: rejected
    False
    """
    nu = np.asarray(nu, dtype=float)
    q = float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))
    return bool(q <= stats.chi2.ppf(probability, nu.shape[0]))


def first_alarm(nis_values, m, window, confidence=0.95):
    """First step at which the windowed-average NIS leaves its ``confidence`` band, or -1.

    The window ending at step t (0-based) averages the ``window`` values up to and including t; steps
    before the first full window never alarm; an average strictly outside the band is an alarm.
    nis_values : 1-D array of per-step NIS; m : measurement dimension; window : int. Returns an int.

    >>> first_alarm(np.r_[np.full(10, 2.0), np.full(10, 6.0)], m=2, window=5)
    12
    """
    x = np.asarray(nis_values, dtype=float)
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    means = np.convolve(x, np.ones(window) / window, mode="valid")  # means[i] ends at step i+window-1
    out = np.flatnonzero((means < lo) | (means > hi))
    return int(out[0] + window - 1) if out.size else -1


def diagnose_stream(innovations, S, window, confidence=0.99):
    """Diagnose a recorded innovation stream: when does a windowed NIS monitor first alarm, and what
    kind of fault raised it?

    innovations : array (T, m), the innovation of each step; S : (m, m), the innovation covariance the
    filter claims at every step (a filter in steady state); window : the monitor's window length K;
    confidence : of the monitor's band. Returns a dict: ``alarm``, the first step (0-based) whose full
    window average is outside the band, or -1; and ``fault``: ``'none'`` when there is no alarm,
    ``'noise'`` when the innovations scatter more (or less) than S claims but stay centred on zero,
    ``'bias'`` when they are offset from zero.

    >>> diagnose_stream(np.zeros((30, 2)), np.eye(2), 10)     # innovations far too small for S
    {'alarm': 9, 'fault': 'noise'}
    """
    nu = np.asarray(innovations, dtype=float)
    S = np.asarray(S, dtype=float)
    m = S.shape[0]
    q = np.sum(nu * np.linalg.solve(S, nu.T).T, axis=1)          # NIS of every step
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    means = np.convolve(q, np.ones(window) / window, mode="valid")
    out = np.flatnonzero((means < lo) | (means > hi))
    if not out.size:
        return {"alarm": -1, "fault": "none"}
    alarm = int(out[0] + window - 1)
    # from the window that raised the alarm on: is each channel's mean zero, within its standard error?
    seg = nu[alarm - window + 1:]
    z = seg.mean(axis=0) / np.sqrt(np.diag(S) / seg.shape[0])
    fault = "bias" if np.max(np.abs(z)) > stats.norm.ppf(1.0 - a / 2.0) else "noise"
    return {"alarm": alarm, "fault": fault}


FUNCTIONS = [nis, nis_band, gate_accepts, first_alarm, diagnose_stream]
