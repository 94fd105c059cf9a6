"""Reference implementation of ch01-error-metrics's graded functions (numpy and scipy only, never lessonkit).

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


def rmse_per_axis(truth, est):
    """Root-mean-square error of each state component over time.

    truth, est : arrays of shape (T, n), same units per column (e.g. metres); the error is truth - est.
    Returns n floats, one RMSE per axis (same units).

    >>> rmse_per_axis([[0, 0], [0, 0]], [[3, 0], [-3, 4]])
    [3.0, 2.8284271247461903]
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=0))]


def rmse_combined(truth, est):
    """Combined (position) RMSE: one number for the whole error vector over time.

    truth, est : arrays of shape (T, n), all columns in the same unit. Returns a float (that unit).

    >>> rmse_combined([[0, 0], [0, 0]], [[3, 4], [0, 0]])
    3.5355339059327378
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def terminal_error(truth, est):
    """Size of the error at the last time step (Euclidean norm).

    truth, est : arrays of shape (T, n). Returns a float (same unit as the columns).

    >>> terminal_error([[0, 0], [1, 1]], [[5, 5], [1, 0]])
    1.0
    """
    err = np.asarray(truth, dtype=float)[-1] - np.asarray(est, dtype=float)[-1]
    return float(np.linalg.norm(err))


def aggregate_runs(run_values, fail_threshold):
    """Summarise one metric across runs without hiding the tail.

    run_values : 1-D array of per-run values (e.g. per-run RMSE in metres).
    fail_threshold : a run *fails* when its value is strictly greater than this.
    Returns a dict with keys ``median``, ``mean``, ``max`` (floats) and ``failures`` (int count).

    >>> aggregate_runs([0.3, 0.3, 4.0], 1.0)
    {'median': 0.3, 'mean': 1.5333333333333332, 'max': 4.0, 'failures': 1}
    """
    v = np.asarray(run_values, dtype=float)
    return {
        "median": float(np.median(v)),
        "mean": float(np.mean(v)),
        "max": float(np.max(v)),
        "failures": int(np.count_nonzero(v > fail_threshold)),
    }


def angle_error(truth, est):
    """Heading error ``truth - est`` in radians, wrapped into ``[-pi, pi)``.

    truth, est : floats or arrays (radians), broadcast together. Returns a float for scalars, else a
    list of floats (an array is fine too).

    >>> round(angle_error(np.deg2rad(1.0), np.deg2rad(359.0)), 6)   # 2 degrees, not -358
    0.034907
    """
    d = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    w = np.mod(d + np.pi, 2.0 * np.pi) - np.pi
    return float(w) if w.ndim == 0 else [float(x) for x in w.ravel()]


def better_filter(errors_a, errors_b, question, limit):
    """Which of two filters answers ``question`` better, from their campaigns' error logs.

    errors_a, errors_b : arrays of shape (M, T), the position-error norm (m) of each of M runs at each
    of T steps (the two filters may have different M and T). question : ``'typical'``,
    ``'failures'`` or ``'corridor'`` (the assignment says what each asks). limit : metres, as the
    question uses it. Returns ``'a'`` or ``'b'``.

    >>> better_filter(np.full((3, 4), 0.2), np.full((3, 4), 0.5), "typical", 1.0)
    'a'
    """
    def score(e):
        e = np.asarray(e, dtype=float)
        per_run = np.sqrt(np.mean(e**2, axis=1))          # each run's RMSE
        if question == "typical":
            return float(np.median(per_run))               # the ordinary mission, not the tail
        if question == "failures":
            return int(np.count_nonzero(per_run > limit))  # how many missions failed
        if question == "corridor":
            return float(np.mean(e > limit))               # share of the driving time outside
        raise ValueError(f"question: expected 'typical', 'failures' or 'corridor', got {question!r}")

    return "a" if score(errors_a) < score(errors_b) else "b"


FUNCTIONS = [rmse_per_axis, rmse_combined, terminal_error, aggregate_runs, angle_error, better_filter]
