"""Honest mistakes of ch02-nees: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("explicit inverse", loses=["nees"])
def nees(e, P):
    e = np.asarray(e, float)
    return float(e @ np.linalg.inv(P) @ e)


@wrong("diagonal of P only", loses=["nees"])
def nees(e, P):
    e = np.asarray(e, float)
    return float(np.sum(e**2 / np.diag(P)))


@wrong("whitening by standard deviations", loses=["whiten"])
def whiten(e, P):
    return [float(x) for x in np.asarray(e, float) / np.sqrt(np.diag(P))]


@wrong("band not divided by runs", loses=["nees_band"])
def nees_band(dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)
    return float(lo), float(hi)


@wrong("single-run band for a campaign average", loses=["nees_verdict"])
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = nees_band(dof, 1, confidence)
    return 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
