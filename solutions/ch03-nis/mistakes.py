"""Honest mistakes of ch03-nis: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("state dimension as the NIS DOF", loses=["nis_band"])
def nis_band(H, window=1, confidence=0.95):
    n = np.asarray(H).shape[1]
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * n) / window
    return float(lo), float(hi)


@wrong("gate on the Mahalanobis distance (square root)", loses=["gate_accepts"])
def gate_accepts(nu, S, probability=0.99):
    nu = np.asarray(nu, float)
    d = np.sqrt(nu @ np.linalg.solve(S, nu))
    return bool(d <= stats.chi2.ppf(probability, len(nu)))


@wrong("gate with one degree of freedom whatever the measurement", loses=["gate_accepts"])
def gate_accepts(nu, S, probability=0.99):
    nu = np.asarray(nu, float)
    return bool(nu @ np.linalg.solve(S, nu) <= stats.chi2.ppf(probability, 1))


@wrong("explicit inverse", loses=["nis"])
def nis(nu, S):
    nu = np.asarray(nu, float)
    return float(nu @ np.linalg.inv(S) @ nu)


@wrong("diagonal of S only", loses=["nis"])
def nis(nu, S):
    nu = np.asarray(nu, float)
    return float(np.sum(nu**2 / np.diag(S)))


@wrong("single-step band for the window average", loses=["first_alarm"])
def first_alarm(nis_values, m, window, confidence=0.95):
    x = np.asarray(nis_values, float)
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], m)
    for t in range(window - 1, len(x)):
        w = x[t - window + 1:t + 1].mean()
        if w < lo or w > hi:
            return t
    return -1
