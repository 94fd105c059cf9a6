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
