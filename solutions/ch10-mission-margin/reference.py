"""Reference implementation of ch10-mission-margin's graded functions (numpy and scipy only, never lessonkit).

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


def mission_pass_probability(drift_fraction, length, sd, radius):
    """Chance a mission ends within ``radius`` of the goal when the terminal error is
    Gaussian with mean ``drift_fraction * length`` and standard deviation ``sd``. drift_fraction is a
    fraction (0.01 = 1 %); length, sd, radius in metres. Returns a float.

    >>> round(mission_pass_probability(0.01, 200, 0.5, 3), 4)
    0.9772
    """
    return float(stats.norm.cdf((radius - drift_fraction * length) / sd))


def breakeven_drift(length, sd, radius, target=0.95):
    """Drift fraction at which the pass probability equals ``target`` exactly (a fraction;
    x100 for percent).

    >>> round(breakeven_drift(200, 0.5, 3), 6)
    0.010888
    """
    return float((radius - stats.norm.ppf(target) * sd) / length)


def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    """How much the drift may grow, relative to today's ``drift_fraction``, before the spec
    fails (0.089 = 8.9 % more drift). Returns a float.

    >>> round(drift_headroom(0.01, 200, 0.5, 3), 4)
    0.0888
    """
    return breakeven_drift(length, sd, radius, target) / drift_fraction - 1.0


def mission_margin(terminal_errors, length, radius, target=0.95):
    """The release decision from a campaign: each run's terminal error (m, distance from the goal) on
    missions of ``length`` m, and a spec asking that a fraction ``target`` of missions end within
    ``radius`` m. The terminal error is taken as Gaussian, its drift growing with the distance.

    Returns a dict: ``drift`` (the drift the campaign shows, a fraction of the distance), ``sd`` (the
    run-to-run spread, m: the sample standard deviation with M - 1 in the denominator, as Chapter 10's
    interval for it assumes), ``pass_probability``, ``verdict`` (``'pass'`` or ``'fail'``) and
    ``headroom`` (the relative growth of today's drift the spec can absorb, as :func:`drift_headroom`;
    negative when the drift must shrink).

    >>> out = mission_margin([1.5, 2.0, 2.5], 200, 3)
    >>> round(out["drift"], 4), round(out["sd"], 4), round(out["pass_probability"], 4), out["verdict"]
    (0.01, 0.5, 0.9772, 'pass')
    """
    e = np.asarray(terminal_errors, dtype=float)
    mean, sd = float(e.mean()), float(e.std(ddof=1))
    drift = mean / length
    p = float(stats.norm.cdf((radius - mean) / sd))
    breakeven = (radius - stats.norm.ppf(target) * sd) / length
    return {"drift": drift, "sd": sd, "pass_probability": p, "verdict": "pass" if p >= target else "fail",
            "headroom": float(breakeven / drift - 1.0)}



FUNCTIONS = [mission_pass_probability, breakeven_drift, drift_headroom, mission_margin]
