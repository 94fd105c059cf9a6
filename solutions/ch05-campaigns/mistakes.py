"""Honest mistakes of ch05-campaigns: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("standard error divided by the runs, not their square root", loses=["standard_error"],
       hint="Does the uncertainty of a mean fall as fast as the runs grow, or more slowly?")
def standard_error(s, runs):
    return s / runs


@wrong("runs scale linearly with CI shrink", loses=["runs_for_ci_shrink"],
       hint="If an interval narrows more slowly than the runs grow, what does a given narrowing cost in runs?")
def runs_for_ci_shrink(runs, factor):
    return int(math.ceil(runs * factor))


@wrong("forgot the factor 2 of the covariance term", loses=["paired_difference_variance"],
       hint="How many times does the covariance of A and B appear when you expand the variance of their difference?")
def paired_difference_variance(var_a, var_b, rho):
    return var_a + var_b, var_a + var_b - rho * math.sqrt(var_a * var_b)


@wrong("RMSE CI from the square root of the half-width", loses=["mse_rmse_ci"],
       hint="What does a monotone map act on: an interval's ends, or its half-width?")
def mse_rmse_ci(mse, s, runs, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    half = z * s / math.sqrt(runs)
    r = math.sqrt(mse)
    return (mse - half, mse + half), (r - math.sqrt(half), r + math.sqrt(half))


#: the recognition tolerance of the ratio of standard deviations: three times the largest spread of its own
#: variants (1/M or 1/(M-1), the mean over runs removed at each step or not; tests/grading/test_judgment_ch05_07.py)
SD_RATIO_TOL = 0.035


@wrong("ratio of standard deviations, not of variances", loses=["campaign_variance_ratios"],
       hint="What kind of quantity does P's diagonal hold, and is the quantity you compare with it of the "
            "same kind?", tol=SD_RATIO_TOL)
def campaign_variance_ratios(errors, P):
    e = np.asarray(errors, float)
    rms = np.sqrt(np.mean(e**2, axis=(0, 1)))
    return list(rms / np.sqrt(np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)))


@wrong("one run's errors taken for the campaign's", loses=["campaign_variance_ratios"],
       hint="Over what does a campaign's empirical variance pool its samples: one run's steps, or every run?")
def campaign_variance_ratios(errors, P):
    e = np.asarray(errors, float)[0]
    return list(np.mean(e**2, axis=0) / np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0))


@wrong("variance ratio upside down", loses=["variance_ratio"],
       hint="Which of the two variances is the measurement, and which the claim it is held against?")
def variance_ratio(empirical_var, predicted_var):
    r = predicted_var / empirical_var
    return r, math.sqrt(r)


@wrong("RMSE of the components, not of the error norm", loses=["rmse_band"],
       hint="Is one sample of the band one error component, or the size of the whole error vector?")
def rmse_band(errors, percentiles=(5, 95)):
    e = np.asarray(errors, float)
    norms = np.sqrt(np.sum(e**2, axis=2))
    lo, hi = np.percentile(norms, list(percentiles), axis=0)
    rmse = np.sqrt(np.mean(e**2, axis=(0, 2)))
    return {"rmse": list(rmse), "lo": list(lo), "hi": list(hi)}


@wrong("band as the RMSE plus or minus two standard deviations", loses=["rmse_band"],
       hint="Is an error norm's spread across runs symmetric, and what do percentiles report that a standard deviation does not?")
def rmse_band(errors, percentiles=(5, 95)):
    norms = np.linalg.norm(np.asarray(errors, float), axis=2)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    sd = np.std(norms, axis=0, ddof=1)
    return {"rmse": list(rmse), "lo": list(rmse - 2 * sd), "hi": list(rmse + 2 * sd)}


@wrong("paired runs compared as independent campaigns", loses=["paired_interval", "paired_verdict"],
       hint="What did giving both filters the same seeds cancel, and did your interval keep it cancelled?")
def paired_comparison(a, b, confidence=0.95):
    a, b = np.asarray(a, float), np.asarray(b, float)
    z = stats.norm.ppf(0.5 + confidence / 2)
    diff = float(a.mean() - b.mean())
    half = z * math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / a.size)
    verdict = "a_larger" if diff - half > 0 else "b_larger" if diff + half < 0 else "not_established"
    return {"difference": diff, "ci": (diff - half, diff + half), "verdict": verdict}


@wrong("interval of one run's difference (no square root of the runs)",
       loses=["paired_interval", "paired_verdict"],
       hint="Is your interval for one run's difference, or for the mean over the runs?")
def paired_comparison(a, b, confidence=0.95):
    d = np.asarray(a, float) - np.asarray(b, float)
    z = stats.norm.ppf(0.5 + confidence / 2)
    half = z * d.std(ddof=1)
    m = float(d.mean())
    verdict = "a_larger" if m - half > 0 else "b_larger" if m + half < 0 else "not_established"
    return {"difference": m, "ci": (m - half, m + half), "verdict": verdict}


@wrong("the size of the innovations alone, always blamed on R", loses=["mystery_filter"],
       hint="Two different mistunings make the innovations too big for the S the filter claims: which "
            "property of the innovation stream, besides its size, tells them apart?")
def mystery_tuning(errors, P, nu, S):
    nis = np.asarray(nu, float)[..., 0] ** 2 / np.asarray(S, float)[None, :, 0, 0]
    return {"parameter": "R", "direction": "too_small" if nis.mean() > 1 else "too_large"}


@wrong("the whole run judged at once, start-up included", loses=["mystery_filter"],
       hint="Which of the three settings does a filter forget as it runs, and where in a run would its "
            "trace be?")
def mystery_tuning(errors, P, nu, S):
    nu = np.asarray(nu, float)[..., 0] / np.sqrt(np.asarray(S, float)[None, :, 0, 0])
    scale = np.mean(nu**2)
    lag1 = np.sum(nu[:, 1:] * nu[:, :-1]) / np.sum(nu**2)
    if lag1 > 0:
        return {"parameter": "Q", "direction": "too_small"} if scale > 1 else {"parameter": "R", "direction": "too_large"}
    return {"parameter": "R", "direction": "too_small"} if scale > 1 else {"parameter": "Q", "direction": "too_large"}


@wrong("direction read backwards: innovations too big taken for a noise model too large",
       loses=["mystery_filter"],
       hint="When a filter's noise model is too optimistic, is the S it claims smaller or larger than the "
            "spread its innovations really have?")
def mystery_tuning(errors, P, nu, S):
    w = np.asarray(nu, float)[..., 0] / np.sqrt(np.asarray(S, float)[None, :, 0, 0])
    T = w.shape[1]
    late = w[:, T // 2:]
    scale = np.mean(late**2)
    lag1 = np.sum(late[:, 1:] * late[:, :-1]) / np.sum(late**2)
    if abs(scale - 1) < 0.15 and abs(lag1) < 0.1:
        return {"parameter": "P0", "direction": "too_large" if np.mean(w[:, :3] ** 2) > 1 else "too_small"}
    if lag1 > 0:
        return {"parameter": "Q", "direction": "too_large"} if scale > 1 else {"parameter": "R", "direction": "too_small"}
    return {"parameter": "R", "direction": "too_large"} if scale > 1 else {"parameter": "Q", "direction": "too_small"}
