"""Honest mistakes of ch09-drills: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("variance factor upside down", loses=["drill_factors"],
       hint="Below the band the errors are smaller than P says: is P then too large or too small, and "
            "which way round does that make the factor?")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = average / dof
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}


@wrong("band not divided by runs", loses=["drill_verdict", "drill_band"])
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = dof / average
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}


@wrong("bounds sheet not divided by the run count", loses=["bounds_sheet"])
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    a = 1 - confidence
    return {N: tuple(stats.chi2.ppf([a / 2, 1 - a / 2], N * dof)) for N in run_counts}


@wrong("Wald intervals for the claim check", loses=["wilson_overlap"])
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)

    def iv(k, n):
        p = k / n
        h = z * math.sqrt(p * (1 - p) / n)
        return p - h, p + h
    (a, b), (c, d) = iv(k1, n1), iv(k2, n2)
    return bool(a <= d and c <= b)


@wrong("single-run band for a campaign average",
       loses=["interview_diagnosis"])
def interview_drill(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], dof)
    verdict = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    return {"diagnosis": verdict,
            "consequence": {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide"}.get(verdict, "none"),
            "fix": {"overconfident": "raise_noise", "underconfident": "lower_noise"}.get(verdict, "keep")}


@wrong("an inflated covariance taken to make the gates narrow", loses=["interview_consequence"])
def interview_drill(average, dof, runs, confidence=0.95):
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_wide", "underconfident": "gates_too_narrow", "consistent": "none"}
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


@wrong("a low NEES fixed by adding noise", loses=["interview_fix"])
def interview_drill(average, dof, runs, confidence=0.95):
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
    fix = {"overconfident": "lower_noise", "underconfident": "raise_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


@wrong("reported interval checked against the Wald interval", loses=["red_flags"])
def red_flags(report):
    flags = []
    accuracy = report["metric"] in ("rmse", "ate", "rpe")
    rate = report["metric"] == "success_rate"
    c = report["consistency"]
    if report["runs"] < 2:
        flags.append("single_run")
    if (accuracy or rate) and report["interval"] is None:
        flags.append("no_interval")
    if accuracy and c is None:
        flags.append("accuracy_only")
    if c is not None:
        if c["band_for"] != c["averaged_over"]:
            flags.append("wrong_band")
        if c["statistic"] == "nis":
            flags.append("nis_only")
    if rate and report["interval"] is not None:
        p, n = report["successes"] / report["runs"], report["runs"]
        wald_lo = max(0.0, p - 1.96 * math.sqrt(p * (1 - p) / n))
        if report["interval"][0] > wald_lo + 0.005:
            flags.append("interval_too_narrow")
    if report["tuned_for"] == "rmse":
        flags.append("tuned_on_rmse")
    return sorted(flags)


@wrong("only the single-sample band counted as the wrong band", loses=["red_flags"])
def red_flags(report):
    flags = []
    accuracy = report["metric"] in ("rmse", "ate", "rpe")
    rate = report["metric"] == "success_rate"
    c = report["consistency"]
    if report["runs"] < 2:
        flags.append("single_run")
    if (accuracy or rate) and report["interval"] is None:
        flags.append("no_interval")
    if accuracy and c is None:
        flags.append("accuracy_only")
    if c is not None:
        if c["band_for"] == 1 and c["averaged_over"] > 1:
            flags.append("wrong_band")
        if c["statistic"] == "nis":
            flags.append("nis_only")
    if rate and report["interval"] is not None:
        k, n = report["successes"], report["runs"]
        z = 1.96
        low = (k + z * z / 2 - z * math.sqrt(k * (n - k) / n + z * z / 4)) / (n + z * z)
        if report["interval"][0] > low + 0.005:
            flags.append("interval_too_narrow")
    if report["tuned_for"] == "rmse":
        flags.append("tuned_on_rmse")
    return sorted(flags)


# ---- near misses recognised within their own spread (issue 22, item 5) -------------------------------------
# tol: the variants of one mistake differ from each other by the digits a student reads off the sheet (the
# single-run band to three decimals: 0.0005) or by rounding the factor; 3x that spread.
@wrong("single-run band for the drill's average", loses=["drill_verdict", "drill_band"], tol=0.003,
       hint="Whose spread does your band describe: one run's NEES, or an average over all the runs?")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], dof)
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = dof / average
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}


@wrong("gate factor without the square root", loses=["drill_factors"], tol=0.01,
       hint="A gate is a region in measurement space: does its width grow like a variance or like a "
            "standard deviation?")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = dof / average
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': f}


# ---- the mystery campaigns ------------------------------------------------------------------------------
@wrong("single-run band for the campaign's average", loses=["campaign_diagnosis"],
       hint="Whose spread does your band describe: one run's NEES, or the average over the campaign's runs?")
def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    avg = float(np.mean(nees_runs))
    lo, hi = stats.chi2.interval(confidence, dof)
    d = "overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}[d]
    return {"diagnosis": d, "gate_factor": math.sqrt(meas_dim / np.mean(nis_runs)), "fix": fix}


# tol: sqrt(n / NEES) from the mean or from the rounded mean of the runs differ by far less than 0.5 %
@wrong("gate factor guessed from the NEES", loses=["campaign_gate"], tol=0.005,
       hint="A gate is sized from the innovation covariance S, not from P: which of the campaign's statistics "
            "compares the innovations with S?")
def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    avg = float(np.mean(nees_runs))
    M = len(nees_runs)
    lo, hi = stats.chi2.ppf([(1 - confidence) / 2, (1 + confidence) / 2], M * dof) / M
    d = "overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}[d]
    return {"diagnosis": d, "gate_factor": math.sqrt(dof / avg), "fix": fix}


@wrong("campaign gate factor without the square root", loses=["campaign_gate"], tol=0.005,
       hint="A gate is a region in measurement space: does its width grow like a variance or like a "
            "standard deviation?")
def campaign_interview(nees_runs, nis_runs, dof, meas_dim, confidence=0.95):
    avg = float(np.mean(nees_runs))
    M = len(nees_runs)
    lo, hi = stats.chi2.ppf([(1 - confidence) / 2, (1 + confidence) / 2], M * dof) / M
    d = "overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}[d]
    return {"diagnosis": d, "gate_factor": meas_dim / float(np.mean(nis_runs)), "fix": fix}


# ---- the claimed results --------------------------------------------------------------------------------
@wrong("quoted band compared digit for digit", loses=["audit_claim"],
       hint="A band quoted to three digits and the one you computed to sixteen: are they different bands?")
def audit_claim(claim):
    flags = []
    if claim["average_nees"] is not None:
        M, dof = claim["runs"], claim["dof"]
        lo, hi = stats.chi2.interval(0.95, M * dof)
        lo, hi = lo / M, hi / M
        if list(claim["band"]) != [lo, hi]:
            flags.append("wrong_band")
        avg = claim["average_nees"]
        if claim["verdict"] != ("overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"):
            flags.append("verdict_unsupported")
    if claim["successes"] is not None:
        k, n, z = claim["successes"], claim["trials"], stats.norm.ppf(0.975)
        c = (k + z * z / 2) / (n + z * z)
        h = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
        wlo, whi = c - h, c + h
        qlo, qhi = claim["success_interval"]
        if qlo > wlo + 0.005 or qhi < whi - 0.005:
            flags.append("interval_too_narrow")
    return sorted(flags)


@wrong("verdict checked against the report's own band", loses=["audit_claim"],
       hint="Does a verdict follow from the band the report used, or from the band its average really has?")
def audit_claim(claim):
    flags = []
    if claim["average_nees"] is not None:
        M, dof = claim["runs"], claim["dof"]
        lo, hi = stats.chi2.interval(0.95, M * dof)
        lo, hi = lo / M, hi / M
        qlo, qhi = claim["band"]
        if abs(qlo - lo) > 0.01 * lo or abs(qhi - hi) > 0.01 * hi:
            flags.append("wrong_band")
        avg = claim["average_nees"]
        if claim["verdict"] != ("overconfident" if avg > qhi else "underconfident" if avg < qlo else "consistent"):
            flags.append("verdict_unsupported")
    if claim["successes"] is not None:
        k, n, z = claim["successes"], claim["trials"], stats.norm.ppf(0.975)
        c = (k + z * z / 2) / (n + z * z)
        h = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
        wlo, whi = c - h, c + h
        qlo, qhi = claim["success_interval"]
        if qlo > wlo + 0.005 or qhi < whi - 0.005:
            flags.append("interval_too_narrow")
    return sorted(flags)


@wrong("quoted success interval checked against the Wald interval", loses=["audit_claim"],
       hint="Near the edge of [0, 1], with twenty trials, which interval keeps its promised coverage?")
def audit_claim(claim):
    flags = []
    if claim["average_nees"] is not None:
        M, dof = claim["runs"], claim["dof"]
        lo, hi = stats.chi2.interval(0.95, M * dof)
        lo, hi = lo / M, hi / M
        qlo, qhi = claim["band"]
        if abs(qlo - lo) > 0.01 * lo or abs(qhi - hi) > 0.01 * hi:
            flags.append("wrong_band")
        avg = claim["average_nees"]
        if claim["verdict"] != ("overconfident" if avg > hi else "underconfident" if avg < lo else "consistent"):
            flags.append("verdict_unsupported")
    if claim["successes"] is not None:
        p, n = claim["successes"] / claim["trials"], claim["trials"]
        h = 1.96 * math.sqrt(p * (1 - p) / n)
        qlo, qhi = claim["success_interval"]
        if qlo > max(0.0, p - h) + 0.005 or qhi < min(1.0, p + h) - 0.005:
            flags.append("interval_too_narrow")
    return sorted(flags)
