"""Honest mistakes of ch07-trials: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts], hint=..., tol=...)``: ``name`` says the mistake; ``loses`` lists the parts
where it is made (error carried forward: a later part whose function calls the replaced one earns its
points when it is right on top of it); ``hint`` is the question asked when a student's
values are recognised as this mistake, ``tol`` the recognition tolerance from its variants' spread. The
function's name is the contract function it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("Wald interval instead of Wilson", loses=["wilson"],
       hint="Which standard deviation does your interval plug in, and what becomes of it at 0/n and n/n?")
def wilson(k, n, confidence=0.95):
    p = k / n
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(p * (1 - p) / n)
    return p - h, p + h


@wrong("statsmodels instead of the formula", loses=["wilson"],
       hint="May a graded function call a ready-made interval, or must it build one from the chapter's formula?")
def wilson(k, n, confidence=0.95):
    from statsmodels.stats.proportion import proportion_confint
    return proportion_confint(k, n, alpha=1 - confidence, method='wilson')


@wrong("SPL averaged over successes only", loses=["spl"],
       hint="What does a failed episode contribute to SPL, and is it still in the average?")
def spl(episodes):
    terms = [short / max(short, act) for s, short, act in episodes if s]
    return sum(terms) / len(terms) if terms else 0.0


@wrong("normal approximation to the success counts", loses=["binomial_range"],
       hint="Are success counts continuous, and which distribution gives their quantiles exactly?")
def binomial_range(p, n, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(n * p * (1 - p))
    return round(n * p - h), round(n * p + h)


@wrong("one-sided z in the sample size", loses=["trials_per_arm"],
       hint="Does the test look for a difference in one direction, or in either?")
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    za, zb = stats.norm.ppf(1 - alpha), stats.norm.ppf(power)
    pbar = (p1 + p2) / 2
    root = za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil(root**2 / (p1 - p2)**2))


@wrong("overlapping Wilson intervals taken for no difference", loses=["trial_comparison"],
       hint="What can two overlapping intervals show about the difference between the two rates, and what "
            "can they not?")
def trial_verdict(a, b):
    n = len(a)
    ka, kb = int(np.sum(a)), int(np.sum(b))
    (lo_a, hi_a), (lo_b, hi_b) = wilson(ka, n), wilson(kb, n)
    if lo_a > hi_b:
        return {"verdict": "a_better", "more_trials": 0}
    if lo_b > hi_a:
        return {"verdict": "b_better", "more_trials": 0}
    return {"verdict": "not_established", "more_trials": max(0, trials_per_arm(ka / n, kb / n) - n)}


@wrong("the sample size taken for the trials still to run", loses=["trial_comparison"],
       hint="What does a sample size count: the trials still to run, or every trial the comparison needs?")
def trial_verdict(a, b):
    n = len(a)
    ka, kb = int(np.sum(a)), int(np.sum(b))
    if stats.fisher_exact([[ka, n - ka], [kb, n - kb]]).pvalue < 0.05:
        return {"verdict": "a_better" if ka > kb else "b_better", "more_trials": 0}
    return {"verdict": "not_established", "more_trials": trials_per_arm(ka / n, kb / n)}
