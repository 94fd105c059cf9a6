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



FUNCTIONS = [mission_pass_probability, breakeven_drift, drift_headroom]
