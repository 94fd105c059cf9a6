"""Honest mistakes of ch07-trials: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("Wald interval instead of Wilson", loses=["wilson"])
def wilson(k, n, confidence=0.95):
    p = k / n
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(p * (1 - p) / n)
    return p - h, p + h


@wrong("statsmodels instead of the formula", loses=["wilson"])
def wilson(k, n, confidence=0.95):
    from statsmodels.stats.proportion import proportion_confint
    return proportion_confint(k, n, alpha=1 - confidence, method='wilson')


@wrong("SPL averaged over successes only", loses=["spl"])
def spl(episodes):
    terms = [short / max(short, act) for s, short, act in episodes if s]
    return sum(terms) / len(terms) if terms else 0.0


@wrong("normal approximation to the success counts", loses=["binomial_range"])
def binomial_range(p, n, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(n * p * (1 - p))
    return round(n * p - h), round(n * p + h)


@wrong("one-sided z in the sample size", loses=["trials_per_arm"])
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    za, zb = stats.norm.ppf(1 - alpha), stats.norm.ppf(power)
    pbar = (p1 + p2) / 2
    root = za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil(root**2 / (p1 - p2)**2))
