"""Legitimate solutions of ch09-drills: correct implementations that differ from ``reference.py``.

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


@legit("chi2.interval, namedtuple band, numpy scalars")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    Drill = collections.namedtuple("Drill", "lo hi")
    band = Drill(*(np.array(stats.chi2.interval(confidence, runs * dof)) / runs))
    verdict = "overconfident" if average > band.hi else "underconfident" if average < band.lo else "consistent"
    factor = np.float64(dof) / average
    return {"verdict": verdict, "band": band, "variance_factor": factor, "gate_width_factor": np.sqrt(factor)}


@legit("sum against the chi2 of the sum")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    lo, hi = stats.chi2.interval(confidence, runs * dof)
    total = average * runs
    verdict = "consistent"
    if total > hi:
        verdict = "overconfident"
    elif total < lo:
        verdict = "underconfident"
    return dict(verdict=verdict, band=[lo / runs, hi / runs], variance_factor=dof / average,
                gate_width_factor=(dof / average) ** 0.5)


@legit("dict comprehension with numpy keys and arrays")
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    counts = np.asarray(run_counts)
    return {N: np.array(stats.chi2.interval(confidence, N * dof)) / N for N in counts}


@legit("a loop and tuples")
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    a = 1 - confidence
    sheet = {}
    for N in run_counts:
        sheet[N] = (stats.chi2.ppf(a / 2, N * dof) / N, stats.chi2.isf(a / 2, N * dof) / N)
    return sheet


@legit("Wilson with z = 1.96, max of the lows against min of the highs")
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(1 - (1 - confidence) / 2)

    def wilson(k, n):
        c = (k + z * z / 2) / (n + z * z)
        h = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
        return c - h, c + h
    a, b = wilson(k1, n1), wilson(k2, n2)
    return max(a[0], b[0]) <= min(a[1], b[1])


@legit("numpy intervals, numpy bool")
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    z = stats.norm.ppf(0.5 + confidence / 2)
    k, n = np.array([k1, k2], float), np.array([n1, n2], float)
    p = k / n
    c = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    h = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return np.logical_and(c[0] - h[0] <= c[1] + h[1], c[1] - h[1] <= c[0] + h[0])


@legit("self-contained band, one table of answers")
def interview_drill(average, dof, runs, confidence=0.95):
    lo, hi = np.array(stats.chi2.interval(confidence, runs * dof)) / runs
    side = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    answers = {"overconfident": ("gates_too_narrow", "raise_noise"),
               "underconfident": ("gates_too_wide", "lower_noise"),
               "consistent": ("none", "keep")}
    consequence, fix = answers[side]
    return {"diagnosis": np.str_(side), "consequence": consequence, "fix": fix}


@legit("calls diagnose_average_nees, if/elif, extra key")
def interview_drill(average, dof, runs, confidence=0.95):
    d = diagnose_average_nees(average, dof, runs, confidence)
    if d["verdict"] == "underconfident":
        out = {"consequence": "gates_too_wide", "fix": "lower_noise"}
    elif d["verdict"] == "overconfident":
        out = {"consequence": "gates_too_narrow", "fix": "raise_noise"}
    else:
        out = {"consequence": "none", "fix": "keep"}
    out["diagnosis"] = d["verdict"]
    out["variance_factor"] = d["variance_factor"]
    return out


@legit("rule table, Wilson with z = 1.96, tuple result")
def red_flags(report):
    r = report
    acc = r["metric"] in {"rmse", "ate", "rpe"}
    c = r["consistency"] or {}

    def wilson_low(k, n, z=1.96):
        return (k + z * z / 2 - z * math.sqrt(k * (n - k) / n + z * z / 4)) / (n + z * z)
    rules = {
        "single_run": r["runs"] < 2,
        "no_interval": (acc or r["metric"] == "success_rate") and r["interval"] is None,
        "accuracy_only": acc and not c,
        "wrong_band": bool(c) and c["band_for"] != c["averaged_over"],
        "nis_only": c.get("statistic") == "nis",
        "interval_too_narrow": r["metric"] == "success_rate" and r["interval"] is not None
        and r["interval"][0] > wilson_low(r["successes"], r["runs"]) + 0.005,
        "tuned_on_rmse": r["tuned_for"] == "rmse",
    }
    return tuple(sorted(k for k, hit in rules.items() if hit))


@legit("flags collected in a set, Wilson via wilson_overlap's formula with scipy z")
def red_flags(report):
    flags = set()
    metric, interval, c = report["metric"], report["interval"], report["consistency"]
    if report["runs"] <= 1:
        flags.add("single_run")
    if metric in ("rmse", "ate", "rpe"):
        if interval is None:
            flags.add("no_interval")
        if c is None:
            flags.add("accuracy_only")
    if metric == "success_rate":
        if interval is None:
            flags.add("no_interval")
        else:
            n, p = report["runs"], report["successes"] / report["runs"]
            z = stats.norm.isf(0.025)
            low = (p + z**2 / (2 * n) - z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))) / (1 + z**2 / n)
            if interval[0] - low > 0.005:
                flags.add("interval_too_narrow")
    if c is not None:
        if c["averaged_over"] != c["band_for"]:
            flags.add("wrong_band")
        if c["statistic"] == "nis":
            flags.add("nis_only")
    if report["tuned_for"] == "rmse":
        flags.add("tuned_on_rmse")
    return sorted(flags)


@legit("the sum of the runs against the chi2 of the sum, a table of answers")
def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    total, M = float(np.sum(nees_runs)), len(nees_runs)
    lo, hi = stats.chi2.interval(confidence, M * dof)
    side = "overconfident" if total > hi else "underconfident" if total < lo else "consistent"
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}
    gate = np.sqrt(meas_dim * len(nis_runs) / np.sum(nis_runs))
    return {"diagnosis": np.str_(side), "gate_factor": gate, "fix": fix[side]}


@legit("calls diagnose_average_nees and interview_drill, statistics.fmean")
def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    avg = statistics.fmean(float(v) for v in nees_runs)
    said = interview_drill(avg, dof, len(nees_runs), confidence)
    return {"diagnosis": said["diagnosis"], "fix": said["fix"],
            "gate_factor": math.sqrt(meas_dim / statistics.fmean(float(v) for v in nis_runs))}


@legit("relative deviation of the quoted band, Wilson with z = 1.96, a set")
def audit_claim(claim):
    flags = set()
    if claim["average_nees"] is not None:
        M = claim["runs"]
        band = np.array(stats.chi2.interval(0.95, M * claim["dof"])) / M
        if np.max(np.abs(np.array(claim["band"]) / band - 1)) > 0.01:
            flags.add("wrong_band")
        avg = claim["average_nees"]
        said = "overconfident" if avg > band[1] else "underconfident" if avg < band[0] else "consistent"
        if said != claim["verdict"]:
            flags.add("verdict_unsupported")
    if claim["successes"] is not None:
        k, n, z = claim["successes"], claim["trials"], 1.96
        c = (k + z * z / 2) / (n + z * z)
        h = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
        lo, hi = claim["success_interval"]
        if lo - (c - h) > 0.005 or (c + h) - hi > 0.005:
            flags.add("interval_too_narrow")
    return sorted(flags)


@legit("calls bounds_sheet and wilson_overlap's interval by hand, tuple result")
def audit_claim(claim):
    out = []
    if claim["average_nees"] is not None:
        lo, hi = bounds_sheet(claim["dof"], (claim["runs"],))[claim["runs"]]
        qlo, qhi = claim["band"]
        if not (math.isclose(qlo, lo, rel_tol=0.01) and math.isclose(qhi, hi, rel_tol=0.01)):
            out.append("wrong_band")
        a = claim["average_nees"]
        if claim["verdict"] != ("consistent" if lo <= a <= hi else "overconfident" if a > hi else "underconfident"):
            out.append("verdict_unsupported")
    if claim["successes"] is not None:
        n, p = claim["trials"], claim["successes"] / claim["trials"]
        z = stats.norm.ppf(0.975)
        d = 1 + z**2 / n
        c, h = (p + z**2 / (2 * n)) / d, z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / d
        qlo, qhi = claim["success_interval"]
        if qlo > c - h + 0.005 or qhi < c + h - 0.005:
            out.append("interval_too_narrow")
    return tuple(sorted(out))
