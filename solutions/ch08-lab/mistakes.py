"""Honest mistakes of ch08-lab: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("actual variance computed with the assumed R", loses=["mismatched_step"])
def fusion_step_1d(prior, r_assumed, r_true):
    K = prior / (prior + r_assumed)
    reported = (1 - K) * prior
    actual = (1 - K)**2 * prior + K**2 * r_assumed
    return {'K': K, 'reported': reported, 'actual': actual, 'ratio': actual / reported}


@wrong("reported variance K times the prior", loses=["mismatched_step", "honest_step"])
def fusion_step_1d(prior, r_assumed, r_true):
    K = prior / (prior + r_assumed)
    reported = K * prior
    actual = (1 - K)**2 * prior + K**2 * r_true
    return {'K': K, 'reported': reported, 'actual': actual, 'ratio': actual / reported}


@wrong("every low NEES called underconfident", loses=["lab_regime"])
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    return 'overconfident' if average_nees > hi else 'underconfident' if average_nees < lo else 'consistent'


@wrong("single-step band for a campaign", loses=["campaign_detects"])
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    ratio = fusion_step_1d(prior, r_assumed, r_true)['ratio']
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], 1)
    return bool(ratio < lo or ratio > hi)


@wrong("campaign RMSE as the mean of the per-run RMSEs", loses=["lab_evidence"])
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    x = np.asarray(nees_runs, float)
    M = x.size
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], M * dof) / M
    rmse = float(np.mean(np.sqrt(sq_err_runs)))
    honest = float(np.mean(np.sqrt(honest_sq_err_runs)))
    return {"average_nees": float(x.mean()), "band": (float(lo), float(hi)), "rmse": rmse, "honest_rmse": honest,
            "regime": lab_regime(float(x.mean()), dof, M, rmse, honest, confidence, rmse_tolerance)}


@wrong("single-step band for the campaign average", loses=["lab_evidence", "lab_data_regime"])
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    avg = float(np.mean(nees_runs))
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], dof)
    rmse, honest = math.sqrt(np.mean(sq_err_runs)), math.sqrt(np.mean(honest_sq_err_runs))
    if avg > hi:
        regime = "overconfident"
    elif avg >= lo:
        regime = "consistent"
    else:
        regime = "compensating" if abs(rmse / honest - 1) <= rmse_tolerance else "underconfident"
    return {"average_nees": avg, "band": (float(lo), float(hi)), "rmse": rmse, "honest_rmse": honest, "regime": regime}


@wrong("single-step band in the regime", loses=["lab_regime"],
       hint="Whose spread does your band describe: one step of one run, or an average over the campaign's runs?")
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    lo, hi = stats.chi2.interval(confidence, dof)
    if average_nees > hi:
        return "overconfident"
    if average_nees >= lo:
        return "consistent"
    return "compensating" if abs(rmse / honest_rmse - 1) <= rmse_tolerance else "underconfident"


# ---- the mystery configurations ---------------------------------------------------------------------------
@wrong("RMSE compared only below the band", loses=["mystery_knob"],
       hint="An overconfident filter can have the honest filter's errors too: what does an unchanged RMSE say "
            "about the gain, whichever side of the band the NEES is on?")
def lab_mystery(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    M = len(nees_runs)
    lo, hi = stats.chi2.ppf([(1 - confidence) / 2, (1 + confidence) / 2], M * dof) / M
    avg = float(np.mean(nees_runs))
    rmse, honest = math.sqrt(np.mean(sq_err_runs)), math.sqrt(np.mean(honest_sq_err_runs))
    if avg > hi:
        return {"regime": "overconfident", "knob": "balance"}
    if avg >= lo:
        return {"regime": "consistent", "knob": "none"}
    if abs(rmse / honest - 1) <= rmse_tolerance:
        return {"regime": "compensating", "knob": "scale"}
    return {"regime": "underconfident", "knob": "balance"}


@wrong("single-step band for the mystery campaign", loses=["mystery_regime", "mystery_knob"],
       hint="Whose spread does your band describe: one step of one run, or an average over the campaign's runs?")
def lab_mystery(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    lo, hi = stats.chi2.interval(confidence, dof)
    avg = float(np.mean(nees_runs))
    same = abs(math.sqrt(np.mean(sq_err_runs) / np.mean(honest_sq_err_runs)) - 1) <= rmse_tolerance
    regime = ("overconfident" if avg > hi else "consistent" if avg >= lo
              else "compensating" if same else "underconfident")
    return {"regime": regime, "knob": "balance" if not same else "none" if regime == "consistent" else "scale"}
