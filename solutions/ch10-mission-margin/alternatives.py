"""Legitimate solutions of ch10-mission-margin: correct implementations that differ from ``reference.py``.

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


@legit("survival function of the error")
def mission_pass_probability(drift_fraction, length, sd, radius):
    return 1 - stats.norm.sf(radius, loc=drift_fraction * length, scale=sd)


@legit("erf")
def mission_pass_probability(drift_fraction, length, sd, radius):
    z = (radius - drift_fraction * length) / sd
    return 0.5 * (1 + math.erf(z / math.sqrt(2)))


@legit("z = 1.645 as the lesson writes it")
def breakeven_drift(length, sd, radius, target=0.95):
    z = 1.645 if target == 0.95 else stats.norm.ppf(target)
    return (radius - z * sd) / length


@legit("root finding on the pass probability")
def breakeven_drift(length, sd, radius, target=0.95):
    f = lambda d: stats.norm.cdf((radius - d * length) / sd) - target  # noqa: E731 - as a student would write it
    return scipy.optimize.brentq(f, -1.0, 1.0, xtol=1e-14)


@legit("calls breakeven_drift")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return (breakeven_drift(length, sd, radius, target) - drift_fraction) / drift_fraction


@legit("z = 1.645, self-contained")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    z = 1.645 if target == 0.95 else stats.norm.ppf(target)
    return (radius - z * sd) / (drift_fraction * length) - 1


@legit("statistics.stdev, calls mission_pass_probability and drift_headroom")
def mission_margin(terminal_errors, length, radius, target=0.95):
    e = [float(v) for v in terminal_errors]
    drift, sd = statistics.fmean(e) / length, statistics.stdev(e)
    p = mission_pass_probability(drift, length, sd, radius)
    return {"drift": drift, "sd": sd, "pass_probability": p, "verdict": "pass" if p >= target else "fail",
            "headroom": drift_headroom(drift, length, sd, radius, target)}


@legit("numpy, z = 1.645 as the lesson writes it, headroom from the distances")
def mission_margin(terminal_errors, length, radius, target=0.95):
    e = np.asarray(terminal_errors)
    m = e.mean()
    s = np.sqrt(np.sum((e - m) ** 2) / (e.size - 1))
    z = 1.645 if target == 0.95 else stats.norm.ppf(target)
    p = stats.norm.sf((m - radius) / s)
    return {"drift": m / length, "sd": s, "pass_probability": p, "verdict": np.str_("pass" if p >= target else "fail"),
            "headroom": (radius - z * s - m) / m}
