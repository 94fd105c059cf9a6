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


@wrong("two-sided z for a one-sided spec", loses=["breakeven_drift"],
       hint="Only errors that are too large fail the spec: how many tails does the quantile you need leave out?")
def breakeven_drift(length, sd, radius, target=0.95):
    z = stats.norm.ppf(1 - (1 - target) / 2)
    return float((radius - z * sd) / length)


@wrong("drift in percent instead of a fraction", loses=["mission_pass_probability"])
def mission_pass_probability(drift_fraction, length, sd, radius):
    return float(stats.norm.cdf((radius - drift_fraction / 100 * length) / sd))


@wrong("headroom as a ratio, without the minus one", loses=["drift_headroom"],
       hint="Headroom is growth the spec can still absorb: what should it be when today's drift is exactly the "
            "breakeven?")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return breakeven_drift(length, sd, radius, target) / drift_fraction


# near miss (issue 22, item 5): the breakeven minus today's drift, in percentage points of distance. Its own
# variants (z = 1.645 or the exact quantile, the breakeven rounded to the book's 1.089 %) spread by less than
# 3e-4; it equals the right headroom at exactly 1 % drift, so only a check at another drift shows it.
@wrong("headroom in percentage points", loses=["drift_headroom"], tol=0.001,
       hint="Is the headroom a growth relative to today's drift, or a distance between two drifts?")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return 100 * (breakeven_drift(length, sd, radius, target) - drift_fraction)


@wrong("spread taken as the RMS of the terminal errors", loses=["margin_estimates", "margin_decision"],
       hint="The spread that decides the tail is the errors' scatter around what: zero, or their mean?")
def mission_margin(terminal_errors, length, radius, target=0.95):
    e = np.asarray(terminal_errors, float)
    mean, sd = e.mean(), math.sqrt(np.mean(e**2))
    p = stats.norm.cdf((radius - mean) / sd)
    b = (radius - stats.norm.ppf(target) * sd) / length
    return {"drift": mean / length, "sd": sd, "pass_probability": p, "verdict": "pass" if p >= target else "fail",
            "headroom": b / (mean / length) - 1}


@wrong("margin headroom in percentage points", loses=["margin_decision"], tol=0.001,
       hint="Is the headroom a growth relative to today's drift, or a distance between two drifts?")
def mission_margin(terminal_errors, length, radius, target=0.95):
    e = np.asarray(terminal_errors, float)
    mean, sd = e.mean(), e.std(ddof=1)
    p = stats.norm.cdf((radius - mean) / sd)
    b = (radius - stats.norm.ppf(target) * sd) / length
    return {"drift": mean / length, "sd": sd, "pass_probability": p, "verdict": "pass" if p >= target else "fail",
            "headroom": 100 * (b - mean / length)}


@wrong("two-sided z in the release decision", loses=["margin_decision"],
       hint="Only errors that are too large fail the spec: how many tails does the quantile you need leave out?")
def mission_margin(terminal_errors, length, radius, target=0.95):
    e = np.asarray(terminal_errors, float)
    mean, sd = e.mean(), e.std(ddof=1)
    p = stats.norm.cdf((radius - mean) / sd)
    b = (radius - stats.norm.ppf(1 - (1 - target) / 2) * sd) / length
    return {"drift": mean / length, "sd": sd, "pass_probability": p, "verdict": "pass" if p >= target else "fail",
            "headroom": b / (mean / length) - 1}
