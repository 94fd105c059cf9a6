"""Honest mistakes of ch10-mission-margin: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts])``: ``name`` says the mistake; ``loses`` lists exactly the parts that lose
points, including later parts whose function calls the replaced one (as in a notebook). The
function's name is the contract function it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("two-sided z for a one-sided spec", loses=["breakeven_drift"])
def breakeven_drift(length, sd, radius, target=0.95):
    z = stats.norm.ppf(1 - (1 - target) / 2)
    return float((radius - z * sd) / length)


@wrong("drift in percent instead of a fraction", loses=["mission_pass_probability"])
def mission_pass_probability(drift_fraction, length, sd, radius):
    return float(stats.norm.cdf((radius - drift_fraction / 100 * length) / sd))


@wrong("headroom as a ratio, without the minus one", loses=["drift_headroom"])
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return breakeven_drift(length, sd, radius, target) / drift_fraction
