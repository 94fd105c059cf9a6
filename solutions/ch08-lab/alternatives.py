"""Legitimate solutions of ch08-lab: correct implementations that differ from ``reference.py``.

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


@legit("Joseph form for the actual variance, numpy scalars")
def fusion_step_1d(prior, r_assumed, r_true):
    K = np.float64(prior) / (prior + r_assumed)
    reported = prior * r_assumed / (prior + r_assumed)
    actual = (1 - K) * prior * (1 - K) + K * r_true * K
    return dict(K=K, reported=reported, actual=actual, ratio=actual / reported)


@legit("information form for the reported variance")
def fusion_step_1d(prior, r_assumed, r_true):
    reported = 1 / (1 / prior + 1 / r_assumed)
    K = reported / r_assumed
    actual = (1 - K) ** 2 * prior + K ** 2 * r_true
    return {"K": K, "reported": reported, "actual": actual, "ratio": actual / reported, "units": "variance"}


@legit("chi2.interval on the sum, numpy bool")
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    ratio = fusion_step_1d(prior, r_assumed, r_true)["ratio"]
    lo, hi = stats.chi2.interval(confidence, runs)
    return np.logical_or(ratio * runs < lo, ratio * runs > hi)


@legit("not inside the band")
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    step = fusion_step_1d(prior, r_assumed, r_true)
    a = 1 - confidence
    lo = stats.chi2.ppf(a / 2, runs) / runs
    hi = stats.chi2.ppf(1 - a / 2, runs) / runs
    return not (lo <= step["ratio"] <= hi)


@legit("band via chi2.interval, numpy.str_")
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    lo, hi = np.array(stats.chi2.interval(confidence, runs * dof)) / runs
    if average_nees > hi:
        return np.str_("overconfident")
    if average_nees >= lo:
        return np.str_("consistent")
    same = abs(rmse - honest_rmse) <= rmse_tolerance * honest_rmse
    return np.str_("compensating" if same else "underconfident")


@legit("a lookup table of outcomes")
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    side = "above" if average_nees > hi else "below" if average_nees < lo else "inside"
    worse = rmse > honest_rmse * (1 + rmse_tolerance) or rmse < honest_rmse * (1 - rmse_tolerance)
    return {"above": "overconfident", "inside": "consistent",
            "below": "underconfident" if worse else "compensating"}[side]


@legit("calls lab_regime, chi2.interval, numpy scalars")
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    M = len(nees_runs)
    band = np.array(stats.chi2.interval(confidence, M * dof)) / M
    avg = np.mean(nees_runs)
    rmse, honest = np.sqrt(np.mean(sq_err_runs)), np.sqrt(np.mean(honest_sq_err_runs))
    return {"average_nees": avg, "band": band, "rmse": rmse, "honest_rmse": honest,
            "regime": lab_regime(avg, dof, M, rmse, honest, confidence, rmse_tolerance)}


@legit("self-contained, judged on the sum of all NEES")
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    x = [float(v) for v in nees_runs]
    M = len(x)
    lo_sum, hi_sum = stats.chi2.ppf((1 - confidence) / 2, M * dof), stats.chi2.isf((1 - confidence) / 2, M * dof)
    rmse = math.sqrt(sum(sq_err_runs) / len(sq_err_runs))
    honest = math.sqrt(sum(honest_sq_err_runs) / len(honest_sq_err_runs))
    total = sum(x)
    if total > hi_sum:
        regime = "overconfident"
    elif total >= lo_sum:
        regime = "consistent"
    elif abs(rmse - honest) <= rmse_tolerance * honest:
        regime = "compensating"
    else:
        regime = "underconfident"
    return {"average_nees": total / M, "band": [lo_sum / M, hi_sum / M], "rmse": rmse, "honest_rmse": honest,
            "regime": regime}


@legit("calls lab_evidence, then reads the RMSEs it returns")
def lab_mystery(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    ev = lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence, rmse_tolerance)
    gain_changed = abs(ev["rmse"] - ev["honest_rmse"]) > rmse_tolerance * ev["honest_rmse"]
    if gain_changed:
        knob = "balance"
    elif ev["regime"] == "consistent":
        knob = "none"
    else:
        knob = "scale"
    return {"regime": ev["regime"], "knob": knob}


@legit("self-contained, the sum of the runs against the chi2 of the sum, numpy.str_")
def lab_mystery(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    x = np.asarray(nees_runs, float)
    lo, hi = stats.chi2.interval(confidence, x.size * dof)
    ratio = np.sqrt(np.sum(sq_err_runs) / np.sum(honest_sq_err_runs))
    same = bool(abs(ratio - 1) <= rmse_tolerance)
    side = "above" if x.sum() > hi else "below" if x.sum() < lo else "inside"
    regime = {"above": "overconfident", "inside": "consistent",
              "below": "compensating" if same else "underconfident"}[side]
    knob = "balance" if not same else ("none" if side == "inside" else "scale")
    return {"regime": np.str_(regime), "knob": np.str_(knob)}
