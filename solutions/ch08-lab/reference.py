"""Reference implementation of ch08-lab's graded functions (numpy and scipy only, never lessonkit).

The grader runs these in its own process for every check's expected value; the builder copies each
one into the source notebook as its solution (the body between ``### BEGIN SOLUTION`` and
``### END SOLUTION`` is what the release removes), so the docstrings are written for students:
formula, shapes, units, a tiny example. ``FUNCTIONS`` lists them in notebook order; a function
calls only functions listed before it (that is what the student's notebook holds too).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def fusion_step_1d(prior, r_assumed, r_true):
    """One scalar Kalman update with prior variance ``prior`` that assumes measurement variance
    ``r_assumed`` while the sensor's is ``r_true``. Returns a dict of floats: ``K`` (gain),
    ``reported`` (the variance the filter reports), ``actual`` (the variance of its real error) and
    ``ratio`` = actual / reported (the expected NEES).

    >>> fusion_step_1d(1.0, 1.0, 4.0)
    {'K': 0.5, 'reported': 0.5, 'actual': 1.25, 'ratio': 2.5}
    """
    K = prior / (prior + r_assumed)
    reported = (1.0 - K) * prior
    actual = (1.0 - K) ** 2 * prior + K**2 * r_true
    return {"K": float(K), "reported": float(reported), "actual": float(actual), "ratio": float(actual / reported)}


def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    """Does a ``runs``-run campaign's *expected* average NEES (the ``ratio`` of the mismatched
    step) fall outside its 1-DOF ``confidence`` band? Returns a bool.

    >>> campaign_detects(1.0, 1.0, 4.0, runs=1), campaign_detects(1.0, 1.0, 4.0, runs=50)
    (False, True)
    """
    ratio = fusion_step_1d(prior, r_assumed, r_true)["ratio"]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs) / runs
    return bool(ratio < lo or ratio > hi)


def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    """Name the regime a lab readout shows: ``'consistent'``, ``'overconfident'``,
    ``'underconfident'`` or ``'compensating'`` (the lab's badge calls the consistent regime HONEST).

    average_nees over ``runs`` runs of a ``dof``-state filter, its ``rmse`` and the honest filter's
    ``honest_rmse``; two RMSEs within ``rmse_tolerance`` (relative) count as the same. Returns a str.

    >>> lab_regime(0.3, 1, 50, rmse=0.50, honest_rmse=0.50)
    'compensating'
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    if average_nees > hi:
        return "overconfident"
    if average_nees >= lo:
        return "consistent"
    if abs(rmse / honest_rmse - 1.0) <= rmse_tolerance:
        return "compensating"
    return "underconfident"


def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    """Name the regime of one lab configuration from its campaign's data, and show the evidence.

    nees_runs : (M,) each run's NEES averaged over its steps (after the transient), for a
    ``dof``-state filter; sq_err_runs : (M,) each run's mean squared position error per axis (m^2);
    honest_sq_err_runs : (M,) the same for the honestly tuned filter in the same world (same seeds).
    Returns a dict: ``average_nees`` (over all runs), ``band`` (lo, hi) for an M-run average at
    ``confidence``, ``rmse`` and ``honest_rmse`` (metres, over all runs and steps) and ``regime``
    (the words of :func:`lab_regime`).

    >>> out = lab_evidence([1.1, 0.9], [0.25, 0.25], [0.25, 0.25], 1)
    >>> out["regime"], [round(b, 4) for b in out["band"]], out["rmse"]
    ('consistent', [0.0253, 3.6889], 0.5)
    """
    x = np.asarray(nees_runs, dtype=float)
    M = x.size
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], M * dof) / M
    average = float(np.mean(x))
    rmse = math.sqrt(float(np.mean(sq_err_runs)))
    honest_rmse = math.sqrt(float(np.mean(honest_sq_err_runs)))
    regime = lab_regime(average, dof, M, rmse=rmse, honest_rmse=honest_rmse, confidence=confidence,
                        rmse_tolerance=rmse_tolerance)
    return {"average_nees": average, "band": (float(lo), float(hi)), "rmse": rmse, "honest_rmse": honest_rmse,
            "regime": regime}


def lab_mystery(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    """A mystery configuration of the lab, known only by its campaign: name its regime and the knob that
    was turned.

    The arguments are those of :func:`lab_evidence` (per run: the time-averaged NEES of a ``dof``-state
    filter, its mean squared position error per axis and the honest filter's on the same seeds); two
    RMSEs within ``rmse_tolerance`` (relative) count as the same. Returns a dict: ``regime`` (the words
    of :func:`lab_regime`) and ``knob``: ``'none'`` (nothing is wrong), ``'scale'`` (the overall scale of
    the assumed noise, Q and R together, is wrong) or ``'balance'`` (the balance between the assumed Q
    and R is wrong).

    >>> lab_mystery([4.1, 3.9], [0.25, 0.25], [0.25, 0.25], 4)
    {'regime': 'consistent', 'knob': 'none'}
    """
    x = np.asarray(nees_runs, dtype=float)
    M = x.size
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], M * dof) / M
    average = float(np.mean(x))
    same_rmse = abs(math.sqrt(float(np.mean(sq_err_runs)) / float(np.mean(honest_sq_err_runs))) - 1.0) <= rmse_tolerance
    if average > hi:
        regime = "overconfident"
    elif average >= lo:
        regime = "consistent"
    else:
        regime = "compensating" if same_rmse else "underconfident"
    knob = "balance" if not same_rmse else "none" if regime == "consistent" else "scale"
    return {"regime": regime, "knob": knob}


FUNCTIONS = [fusion_step_1d, campaign_detects, lab_regime, lab_evidence, lab_mystery]
