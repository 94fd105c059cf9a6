"""Honest mistakes of ch04-crlb: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts], hint="...?")``: ``name`` says the mistake; ``loses`` lists exactly the
parts where it is made (a later part whose function calls the replaced one and is right on top of it
keeps its points: error carried forward); ``hint`` is the question asked when a student's values are
recognised as this mistake, aimed at its failure mode. The function's name is the contract function
it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("information adds even for correlated receivers", loses=["fused_correlated"],
       hint="When two receivers share part of their error, is the second one still a fresh source of information?")
def fused_variance(noise_cov):
    return float(1.0 / np.sum(1.0 / np.diag(noise_cov)))


@wrong("explicit inverse of the noise covariance", loses=["fused_independent", "fused_correlated"],
       hint="The value is right: which operation does the course rule out, and what replaces it?")
def fused_variance(noise_cov):
    return float(1.0 / np.sum(np.linalg.inv(noise_cov)))


@wrong("CRLB as a standard deviation", loses=["crlb_gaussian_mean"],
       hint="Is the bound a floor on a variance or on a standard deviation?")
def crlb_gaussian_mean(n, sigma):
    return float(sigma / math.sqrt(n))


@wrong("efficiency upside down", loses=["efficiency"],
       hint="Can an unbiased estimator have an efficiency above 1?")
def efficiency(crlb, variance):
    return float(variance / crlb)


@wrong("efficient only when the measured efficiency is exactly 1", loses=["estimator_verdict"],
       hint="Would a perfect estimator's variance, measured on a few thousand trials, come out exactly at "
            "the bound?")
def judge_estimator(estimates, n, sigma):
    crlb = sigma**2 / n
    eff = crlb / np.var(estimates, ddof=1)
    verdict = "efficient" if eff == 1 else "beats_bound" if eff > 1 else "inefficient"
    return {"efficiency": float(eff), "verdict": verdict}


@wrong("a fixed 10 % margin around the bound, whatever the number of trials", loses=["estimator_verdict"],
       hint="How precisely does a variance measured on K trials pin down the true variance, and does that "
            "depend on K?")
def judge_estimator(estimates, n, sigma):
    crlb = sigma**2 / n
    eff = crlb / np.var(estimates, ddof=1)
    verdict = "efficient" if abs(eff - 1) <= 0.1 else "beats_bound" if eff > 1 else "inefficient"
    return {"efficiency": float(eff), "verdict": verdict}


@wrong("efficiency as a ratio of standard deviations", loses=["estimator_efficiency"],
       hint="Is efficiency defined on variances or on standard deviations?")
def judge_estimator(estimates, n, sigma):
    x = np.asarray(estimates, float)
    crlb = sigma**2 / n
    var = np.var(x, ddof=1)
    lo, hi = stats.chi2.ppf([0.005, 0.995], x.size - 1)
    stat = (x.size - 1) * var / crlb
    verdict = "inefficient" if stat > hi else "beats_bound" if stat < lo else "efficient"
    return {"efficiency": float(np.sqrt(crlb / var)), "verdict": verdict}
