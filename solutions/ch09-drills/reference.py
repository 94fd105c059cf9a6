"""Reference implementation of ch09-drills's graded functions (numpy and scipy only, never lessonkit).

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


def diagnose_average_nees(average, dof, runs, confidence=0.95):
    """The 60-second drill for an average NEES over ``runs`` runs of a ``dof``-state filter.

    Returns a dict: ``verdict`` (``'overconfident'`` / ``'underconfident'`` / ``'consistent'``, edges
    inside), ``band`` (lo, hi) at ``confidence``, ``variance_factor`` (how many times P exceeds the
    actual error variance) and ``gate_width_factor`` (how many times too wide the gates would be *if*
    the innovation covariance S scaled with P, as when Q, R and P0 are all inflated by one factor;
    the gate a filter really uses is read from NIS, Chapter 9, 'What the gate really sees').

    >>> d = diagnose_average_nees(0.4, 2, 100)
    >>> d["verdict"], [round(b, 3) for b in d["band"]], round(d["variance_factor"], 3)
    ('underconfident', [1.627, 2.411], 5.0)
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    verdict = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    factor = dof / average
    return {"verdict": verdict, "band": (float(lo), float(hi)), "variance_factor": float(factor),
            "gate_width_factor": math.sqrt(factor)}


def interview_drill(average, dof, runs, confidence=0.95):
    """The interview answer to "our tracker's NEES, averaged over ``runs`` runs, is ``average``":
    diagnosis, consequence and fix direction, each one word of a fixed vocabulary.

    Returns a dict of three strings:

    * ``diagnosis``: ``'overconfident'`` (above the ``runs``-run band of a ``dof``-state filter),
      ``'underconfident'`` (below it) or ``'consistent'`` (inside, edges included);
    * ``consequence``: ``'gates_too_narrow'`` (P and S too small: the gates reject good measurements
      and every consumer trusts the estimate more than it should), ``'gates_too_wide'`` (P and S too
      large: clutter and wrong associations get in, planners and fusion over-buffer) or ``'none'``;
    * ``fix``: ``'raise_noise'`` (the assumed noise is too small: raise it), ``'lower_noise'`` (too
      large: bring Q and R down together, then re-run the same campaign) or ``'keep'`` (inside the
      band: sampling noise is no reason to retune).

    >>> interview_drill(0.4, 2, 100)
    {'diagnosis': 'underconfident', 'consequence': 'gates_too_wide', 'fix': 'lower_noise'}
    """
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    """The interview answer for a mystery filter, from its campaign's numbers.

    nees_runs : (M,) each run's NEES averaged over its steps, for a ``dof``-state filter;
    nis_runs : (M,) each run's NIS averaged over the same steps, ``meas_dim``-dimensional measurements.
    Returns a dict: ``diagnosis`` (``'overconfident'`` / ``'underconfident'`` / ``'consistent'``),
    ``gate_factor`` (how many times too wide the filter's validation gates are; below 1: too narrow)
    and ``fix`` (``'raise_noise'`` / ``'lower_noise'`` / ``'keep'``, the vocabulary of
    :func:`interview_drill`).

    >>> out = campaign_interview([2.2, 1.8], [1.1, 0.9], 2, 1)
    >>> out["diagnosis"], out["fix"], round(out["gate_factor"], 3)
    ('consistent', 'keep', 1.0)
    """
    nees = np.asarray(nees_runs, dtype=float)
    nis = np.asarray(nis_runs, dtype=float)
    M = nees.size
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], M * dof) / M
    average = float(nees.mean())
    diagnosis = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}[diagnosis]
    return {"diagnosis": diagnosis, "gate_factor": math.sqrt(meas_dim / float(nis.mean())), "fix": fix}


def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    """The bounds sheet: the average-NEES band of a ``dof``-state filter for each run count.

    Returns a dict ``{N: (lo, hi)}`` keyed by the run counts (the shape of ``lessonkit.bounds_sheet``).

    >>> sheet = bounds_sheet(2, (1, 100))
    >>> [round(b, 3) for b in sheet[100]]
    [1.627, 2.411]
    """
    a = 1.0 - confidence
    out = {}
    for N in run_counts:
        lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], N * dof) / N
        out[int(N)] = (float(lo), float(hi))
    return out


def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    """Do the Wilson intervals of k1/n1 and k2/n2 at ``confidence`` overlap? (If they do, the
    claim "A beats B" is not supported by these counts.) Returns a bool.

    >>> wilson_overlap(17, 20, 14, 20)
    True
    """
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)

    def interval(k, n):
        p = k / n
        den = 1.0 + z * z / n
        centre = (p + z * z / (2.0 * n)) / den
        half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den
        return centre - half, centre + half

    lo1, hi1 = interval(k1, n1)
    lo2, hi2 = interval(k2, n2)
    return bool(lo1 <= hi2 and lo2 <= hi1)


def red_flags(report):
    """The red flags a claimed evaluation shows, as a sorted list of words (empty for a sound report).

    ``report`` is a dict with every key present:
    ``metric`` (the headline: ``'rmse'``, ``'ate'``, ``'rpe'``, ``'nees'``, ``'nis'`` or
    ``'success_rate'``), ``value``, ``interval`` ([lo, hi] quoted with it, or None), ``runs`` (the
    independent runs or trials behind it), ``successes`` (for a success rate, else None),
    ``consistency`` (None, or the consistency evidence ``{"statistic": "nees" or "nis", "average",
    "dof", "averaged_over": how many samples the average has, "band_for": how many samples the band it
    was judged against was built for}``) and ``tuned_for`` (``'rmse'`` when Q and R were tuned for
    minimal RMSE, else None).

    The flags: ``'single_run'`` (fewer than 2 runs); ``'no_interval'`` (an accuracy metric -
    rmse, ate, rpe - or a success rate without an interval); ``'accuracy_only'`` (an accuracy metric
    with no consistency evidence); ``'wrong_band'`` (an average judged against a band built for
    another number of samples); ``'nis_only'`` (consistency argued from NIS alone);
    ``'interval_too_narrow'`` (a success-rate interval whose lower end lies more than 0.005 above the
    95 % Wilson interval's); ``'tuned_on_rmse'``.

    >>> red_flags({"metric": "rmse", "value": 0.45, "interval": None, "runs": 1, "successes": None,
    ...            "consistency": None, "tuned_for": None})
    ['accuracy_only', 'no_interval', 'single_run']
    """
    flags = []
    accuracy = report["metric"] in ("rmse", "ate", "rpe")
    rate = report["metric"] == "success_rate"
    if report["runs"] < 2:
        flags.append("single_run")
    if (accuracy or rate) and report["interval"] is None:
        flags.append("no_interval")
    c = report["consistency"]
    if accuracy and c is None:
        flags.append("accuracy_only")
    if c is not None:
        if c["band_for"] != c["averaged_over"]:
            flags.append("wrong_band")
        if c["statistic"] == "nis":
            flags.append("nis_only")
    if rate and report["interval"] is not None:
        k, n = report["successes"], report["runs"]
        z = stats.norm.ppf(0.975)
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        if report["interval"][0] > centre - half + 0.005:
            flags.append("interval_too_narrow")
    if report["tuned_for"] == "rmse":
        flags.append("tuned_on_rmse")
    return sorted(flags)


def audit_claim(claim):
    """The red flags a claimed result shows when its own numbers are checked, as a sorted list of
    words (empty when every claim holds).

    ``claim`` is a dict with every key present (None where the report makes no such claim):
    ``average_nees`` (a NEES averaged over ``runs`` runs of a ``dof``-state filter), ``dof``, ``runs``,
    ``band`` (the [lo, hi] the report judged the average against, quoted to a few digits), ``verdict``
    (the report's word for it: ``'overconfident'`` / ``'underconfident'`` / ``'consistent'``),
    ``successes`` and ``trials`` (a success count) and ``success_interval`` (the 95 % [lo, hi] quoted
    with it). The words: ``'wrong_band'``, ``'verdict_unsupported'``, ``'interval_too_narrow'``.

    >>> audit_claim({"average_nees": 2.1, "dof": 2, "runs": 100, "band": [1.63, 2.41],
    ...              "verdict": "consistent", "successes": None, "trials": None, "success_interval": None})
    []
    """
    flags = []
    if claim["average_nees"] is not None:
        M, dof = claim["runs"], claim["dof"]
        lo, hi = stats.chi2.ppf([0.025, 0.975], M * dof) / M
        qlo, qhi = claim["band"]
        if abs(qlo - lo) > 0.01 * lo or abs(qhi - hi) > 0.01 * hi:
            flags.append("wrong_band")
        avg = claim["average_nees"]
        verdict = "overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"
        if claim["verdict"] != verdict:
            flags.append("verdict_unsupported")
    if claim["successes"] is not None:
        k, n = claim["successes"], claim["trials"]
        z = stats.norm.ppf(0.975)
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        qlo, qhi = claim["success_interval"]
        if qlo > centre - half + 0.005 or qhi < centre + half - 0.005:
            flags.append("interval_too_narrow")
    return sorted(flags)


FUNCTIONS = [diagnose_average_nees, interview_drill, campaign_interview, bounds_sheet, wilson_overlap, red_flags,
             audit_claim]
