"""Honest wrong attempts: plausible mistakes a student makes, as real functions (one per mistake).

Each function is decorated with ``@wrong(assignment, name, loses=[...])``: ``name`` says the mistake,
``loses`` lists exactly the parts that lose points (including later parts whose function calls the
replaced one, as in a real notebook). The function's name is the contract function it replaces; its
source (read with ``inspect.getsource``, decorator removed) is what a student would write in that
solution cell. ``MISCONCEPTIONS[assignment]`` holds ``{"name", "replaces", "source",
"expected_lost_parts"}`` for the grader (which names a mistake it recognises in the feedback) and the
tests (each must lose exactly its parts through the real evaluator, earn the points of the checks it
passes, fail a visible check of each part it loses, and never be called a copy).

Functions here may use ``np``, ``stats``, ``math`` and the assignment's earlier functions; they are
never called from this module, only read.
"""
from __future__ import annotations

import inspect
import math  # noqa: F401 - the functions' namespace
import textwrap

import numpy as np  # noqa: F401
from scipy import stats  # noqa: F401

MISCONCEPTIONS: dict = {}


def source_of(fn) -> str:
    """The function's source without its decorator lines."""
    lines = textwrap.dedent(inspect.getsource(fn)).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(("def ", "async def ")))
    return "\n".join(lines[start:]) + "\n"


def wrong(assignment, name, loses):
    def register(fn):
        src = source_of(fn)
        compile(src, f"<misconception {name}>", "exec")  # fails loudly on a broken one
        MISCONCEPTIONS.setdefault(assignment, []).append(
            {"name": name, "replaces": fn.__name__, "source": src, "expected_lost_parts": list(loses)})
        return fn
    return register


# ---- ch01-error-metrics ---------------------------------------------------------------------------
@wrong("ch01-error-metrics", "terminal error reported as RMSE", loses=["rmse_combined"])
def rmse_combined(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.linalg.norm(err[-1]))


@wrong("ch01-error-metrics", "combined RMSE as the mean of the per-axis RMSEs", loses=["rmse_combined"])
def rmse_combined(truth, est):  # noqa: F811
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.mean(np.sqrt(np.mean(err**2, axis=0))))


@wrong("ch01-error-metrics", "RMSE averaged over axes instead of time", loses=["rmse_per_axis"])
def rmse_per_axis(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=1))]


@wrong("ch01-error-metrics", "worst step instead of the last step", loses=["terminal_error"])
def terminal_error(truth, est):
    err = np.asarray(truth, float) - np.asarray(est, float)
    return float(np.max(np.linalg.norm(err, axis=1)))


@wrong("ch01-error-metrics", "failed run dropped before aggregating", loses=["aggregate_runs"])
def aggregate_runs(run_values, fail_threshold):
    v = np.asarray(run_values, float)
    ok = v[v <= fail_threshold]
    return {"median": float(np.median(ok)), "mean": float(np.mean(ok)),
            "max": float(np.max(ok)), "failures": int(np.sum(v > fail_threshold))}


@wrong("ch01-error-metrics", "raw angle difference, no wrapping", loses=["angle_error"])
def angle_error(truth, est):
    d = np.asarray(truth, float) - np.asarray(est, float)
    return float(d) if d.ndim == 0 else [float(x) for x in d]


# ---- ch02-nees ------------------------------------------------------------------------------------
@wrong("ch02-nees", "explicit inverse", loses=["nees"])
def nees(e, P):
    e = np.asarray(e, float)
    return float(e @ np.linalg.inv(P) @ e)


@wrong("ch02-nees", "diagonal of P only", loses=["nees"])
def nees(e, P):  # noqa: F811
    e = np.asarray(e, float)
    return float(np.sum(e**2 / np.diag(P)))


@wrong("ch02-nees", "whitening by standard deviations", loses=["whiten"])
def whiten(e, P):
    return [float(x) for x in np.asarray(e, float) / np.sqrt(np.diag(P))]


@wrong("ch02-nees", "band not divided by runs", loses=["nees_band", "nees_verdict"])
def nees_band(dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)
    return float(lo), float(hi)


@wrong("ch02-nees", "single-run band for a campaign average", loses=["nees_verdict"])
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = nees_band(dof, 1, confidence)
    return 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'


# ---- ch03-nis -------------------------------------------------------------------------------------
@wrong("ch03-nis", "state dimension as the NIS DOF", loses=["nis_band"])
def nis_band(H, window=1, confidence=0.95):
    n = np.asarray(H).shape[1]
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * n) / window
    return float(lo), float(hi)


@wrong("ch03-nis", "gate on the Mahalanobis distance (square root)", loses=["gate_accepts"])
def gate_accepts(nu, S, probability=0.99):
    nu = np.asarray(nu, float)
    d = np.sqrt(nu @ np.linalg.solve(S, nu))
    return bool(d <= stats.chi2.ppf(probability, len(nu)))


@wrong("ch03-nis", "gate with one degree of freedom whatever the measurement", loses=["gate_accepts"])
def gate_accepts(nu, S, probability=0.99):  # noqa: F811
    nu = np.asarray(nu, float)
    return bool(nu @ np.linalg.solve(S, nu) <= stats.chi2.ppf(probability, 1))


@wrong("ch03-nis", "explicit inverse", loses=["nis"])
def nis(nu, S):
    nu = np.asarray(nu, float)
    return float(nu @ np.linalg.inv(S) @ nu)


@wrong("ch03-nis", "diagonal of S only", loses=["nis"])
def nis(nu, S):  # noqa: F811
    nu = np.asarray(nu, float)
    return float(np.sum(nu**2 / np.diag(S)))


@wrong("ch03-nis", "single-step band for the window average", loses=["first_alarm"])
def first_alarm(nis_values, m, window, confidence=0.95):
    x = np.asarray(nis_values, float)
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], m)
    for t in range(window - 1, len(x)):
        w = x[t - window + 1:t + 1].mean()
        if w < lo or w > hi:
            return t
    return -1


# ---- ch04-crlb ------------------------------------------------------------------------------------
@wrong("ch04-crlb", "information adds even for correlated receivers", loses=["fused_correlated"])
def fused_variance(noise_cov):
    return float(1.0 / np.sum(1.0 / np.diag(noise_cov)))


@wrong("ch04-crlb", "explicit inverse of the noise covariance", loses=["fused_independent", "fused_correlated"])
def fused_variance(noise_cov):  # noqa: F811
    return float(1.0 / np.sum(np.linalg.inv(noise_cov)))


@wrong("ch04-crlb", "CRLB as a standard deviation", loses=["crlb_gaussian_mean"])
def crlb_gaussian_mean(n, sigma):
    return float(sigma / math.sqrt(n))


@wrong("ch04-crlb", "efficiency upside down", loses=["efficiency"])
def efficiency(crlb, variance):
    return float(variance / crlb)


# ---- ch05-campaigns -------------------------------------------------------------------------------
@wrong("ch05-campaigns", "standard error divided by the runs, not their square root", loses=["standard_error"])
def standard_error(s, runs):
    return s / runs


@wrong("ch05-campaigns", "runs scale linearly with CI shrink", loses=["runs_for_ci_shrink"])
def runs_for_ci_shrink(runs, factor):
    return int(math.ceil(runs * factor))


@wrong("ch05-campaigns", "forgot the factor 2 of the covariance term", loses=["paired_difference_variance"])
def paired_difference_variance(var_a, var_b, rho):
    return var_a + var_b, var_a + var_b - rho * math.sqrt(var_a * var_b)


@wrong("ch05-campaigns", "RMSE CI from the square root of the half-width", loses=["mse_rmse_ci"])
def mse_rmse_ci(mse, s, runs, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    half = z * s / math.sqrt(runs)
    r = math.sqrt(mse)
    return (mse - half, mse + half), (r - math.sqrt(half), r + math.sqrt(half))


@wrong("ch05-campaigns", "ratio of standard deviations, not of variances", loses=["campaign_variance_ratios"])
def campaign_variance_ratios(errors, P):
    e = np.asarray(errors, float)
    rms = np.sqrt(np.mean(e**2, axis=(0, 1)))
    return list(rms / np.sqrt(np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)))


@wrong("ch05-campaigns", "one run's errors taken for the campaign's", loses=["campaign_variance_ratios"])
def campaign_variance_ratios(errors, P):  # noqa: F811
    e = np.asarray(errors, float)[0]
    return list(np.mean(e**2, axis=0) / np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0))


@wrong("ch05-campaigns", "variance ratio upside down", loses=["variance_ratio"])
def variance_ratio(empirical_var, predicted_var):
    r = predicted_var / empirical_var
    return r, math.sqrt(r)


@wrong("ch05-campaigns", "RMSE of the components, not of the error norm", loses=["rmse_band"])
def rmse_band(errors, percentiles=(5, 95)):
    e = np.asarray(errors, float)
    norms = np.sqrt(np.sum(e**2, axis=2))
    lo, hi = np.percentile(norms, list(percentiles), axis=0)
    rmse = np.sqrt(np.mean(e**2, axis=(0, 2)))
    return {"rmse": list(rmse), "lo": list(lo), "hi": list(hi)}


@wrong("ch05-campaigns", "band as the RMSE plus or minus two standard deviations", loses=["rmse_band"])
def rmse_band(errors, percentiles=(5, 95)):  # noqa: F811
    norms = np.linalg.norm(np.asarray(errors, float), axis=2)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    sd = np.std(norms, axis=0, ddof=1)
    return {"rmse": list(rmse), "lo": list(rmse - 2 * sd), "hi": list(rmse + 2 * sd)}


@wrong("ch05-campaigns", "paired runs compared as independent campaigns", loses=["paired_interval", "paired_verdict"])
def paired_comparison(a, b, confidence=0.95):
    a, b = np.asarray(a, float), np.asarray(b, float)
    z = stats.norm.ppf(0.5 + confidence / 2)
    diff = float(a.mean() - b.mean())
    half = z * math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / a.size)
    verdict = "a_larger" if diff - half > 0 else "b_larger" if diff + half < 0 else "not_established"
    return {"difference": diff, "ci": (diff - half, diff + half), "verdict": verdict}


@wrong("ch05-campaigns", "interval of one run's difference (no square root of the runs)",
       loses=["paired_interval", "paired_verdict"])
def paired_comparison(a, b, confidence=0.95):  # noqa: F811
    d = np.asarray(a, float) - np.asarray(b, float)
    z = stats.norm.ppf(0.5 + confidence / 2)
    half = z * d.std(ddof=1)
    m = float(d.mean())
    verdict = "a_larger" if m - half > 0 else "b_larger" if m + half < 0 else "not_established"
    return {"difference": m, "ci": (m - half, m + half), "verdict": verdict}


# ---- ch06-trajectories ----------------------------------------------------------------------------
@wrong("ch06-trajectories", "no determinant fix in Umeyama", loses=["umeyama_2d"])
def umeyama_2d(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    mg, me = g.mean(0), e.mean(0)
    U, _, Vt = np.linalg.svd((g - mg).T @ (e - me) / len(g))
    R = U @ Vt
    return R.tolist(), (mg - R @ me).tolist()


@wrong("ch06-trajectories", "alignment ignored: the estimate is taken as already aligned",
       loses=["ate", "ate_for_question"])
def ate(gt, est, align="se"):
    d = np.asarray(est, float) - np.asarray(gt, float)
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("ch06-trajectories", "ATE as the mean of the error norms", loses=["ate", "ate_for_question"])
def ate(gt, est, align="se"):  # noqa: F811
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if align == "first":
        e = e + (g[0] - e[0])
    elif align == "se":
        R, t = umeyama_2d(g, e)
        e = e @ np.asarray(R).T + np.asarray(t)
    return float(np.mean(np.linalg.norm(e - g, axis=1)))


@wrong("ch06-trajectories", "RPE on absolute positions", loses=["rpe", "rpe_over_distance"])
def rpe(gt, est, delta=1):
    d = np.asarray(est, float)[delta:] - np.asarray(gt, float)[delta:]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("ch06-trajectories", "RPE ignores delta", loses=["rpe", "rpe_over_distance"])
def rpe(gt, est, delta=1):  # noqa: F811
    g, e = np.asarray(gt, float), np.asarray(est, float)
    diff = np.diff(e, axis=0) - np.diff(g, axis=0)
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


@wrong("ch06-trajectories", "drift over start-to-end distance", loses=["drift_rate"])
def drift_rate(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    return float(100 * np.linalg.norm(e[-1] - g[-1]) / np.linalg.norm(g[-1] - g[0]))


@wrong("ch06-trajectories", "full alignment whatever the question", loses=["ate_for_question"])
def ate_for_question(gt, est, question):
    return {"align": "se", "ate": ate(gt, est, align="se")}


@wrong("ch06-trajectories", "anchored at the first pose whatever the question", loses=["ate_for_question"])
def ate_for_question(gt, est, question):  # noqa: F811
    return {"align": "first", "ate": ate(gt, est, align="first")}


@wrong("ch06-trajectories", "metres used as frames for delta", loses=["rpe_over_distance"])
def rpe_over_distance(gt, est, distance):
    delta = max(1, int(round(distance)))
    return {"delta": delta, "rpe": rpe(gt, est, delta=delta)}


@wrong("ch06-trajectories", "per-frame RPE whatever the distance", loses=["rpe_over_distance"])
def rpe_over_distance(gt, est, distance):  # noqa: F811
    return {"delta": 1, "rpe": rpe(gt, est, delta=1)}


# ---- ch07-trials ----------------------------------------------------------------------------------
@wrong("ch07-trials", "Wald interval instead of Wilson", loses=["wilson"])
def wilson(k, n, confidence=0.95):
    p = k / n
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(p * (1 - p) / n)
    return p - h, p + h


@wrong("ch07-trials", "statsmodels instead of the formula", loses=["wilson"])
def wilson(k, n, confidence=0.95):  # noqa: F811
    from statsmodels.stats.proportion import proportion_confint
    return proportion_confint(k, n, alpha=1 - confidence, method='wilson')


@wrong("ch07-trials", "SPL averaged over successes only", loses=["spl"])
def spl(episodes):
    terms = [short / max(short, act) for s, short, act in episodes if s]
    return sum(terms) / len(terms) if terms else 0.0


@wrong("ch07-trials", "normal approximation to the success counts", loses=["binomial_range"])
def binomial_range(p, n, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)
    h = z * math.sqrt(n * p * (1 - p))
    return round(n * p - h), round(n * p + h)


@wrong("ch07-trials", "one-sided z in the sample size", loses=["trials_per_arm"])
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    za, zb = stats.norm.ppf(1 - alpha), stats.norm.ppf(power)
    pbar = (p1 + p2) / 2
    root = za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil(root**2 / (p1 - p2)**2))


# ---- ch08-lab -------------------------------------------------------------------------------------
@wrong("ch08-lab", "actual variance computed with the assumed R", loses=["mismatched_step", "campaign_detects"])
def fusion_step_1d(prior, r_assumed, r_true):
    K = prior / (prior + r_assumed)
    reported = (1 - K) * prior
    actual = (1 - K)**2 * prior + K**2 * r_assumed
    return {'K': K, 'reported': reported, 'actual': actual, 'ratio': actual / reported}


@wrong("ch08-lab", "reported variance K times the prior", loses=["mismatched_step", "honest_step", "campaign_detects"])
def fusion_step_1d(prior, r_assumed, r_true):  # noqa: F811
    K = prior / (prior + r_assumed)
    reported = K * prior
    actual = (1 - K)**2 * prior + K**2 * r_true
    return {'K': K, 'reported': reported, 'actual': actual, 'ratio': actual / reported}


@wrong("ch08-lab", "every low NEES called underconfident", loses=["lab_regime", "lab_data_regime"])
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    return 'overconfident' if average_nees > hi else 'underconfident' if average_nees < lo else 'consistent'


@wrong("ch08-lab", "single-step band for a campaign", loses=["campaign_detects"])
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    ratio = fusion_step_1d(prior, r_assumed, r_true)['ratio']
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], 1)
    return bool(ratio < lo or ratio > hi)


@wrong("ch08-lab", "campaign RMSE as the mean of the per-run RMSEs", loses=["lab_evidence"])
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    x = np.asarray(nees_runs, float)
    M = x.size
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], M * dof) / M
    rmse = float(np.mean(np.sqrt(sq_err_runs)))
    honest = float(np.mean(np.sqrt(honest_sq_err_runs)))
    return {"average_nees": float(x.mean()), "band": (float(lo), float(hi)), "rmse": rmse, "honest_rmse": honest,
            "regime": lab_regime(float(x.mean()), dof, M, rmse, honest, confidence, rmse_tolerance)}


@wrong("ch08-lab", "single-step band for the campaign average", loses=["lab_evidence", "lab_data_regime"])
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):  # noqa: F811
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


# ---- ch09-drills ----------------------------------------------------------------------------------
@wrong("ch09-drills", "variance factor upside down", loses=["drill_factors"])
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = average / dof
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}


@wrong("ch09-drills", "band not divided by runs", loses=["drill_verdict", "drill_band", "interview_diagnosis",
                                                     "interview_consequence", "interview_fix"])
def diagnose_average_nees(average, dof, runs, confidence=0.95):  # noqa: F811
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)
    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'
    f = dof / average
    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}


@wrong("ch09-drills", "bounds sheet not divided by the run count", loses=["bounds_sheet"])
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    a = 1 - confidence
    return {N: tuple(stats.chi2.ppf([a / 2, 1 - a / 2], N * dof)) for N in run_counts}


@wrong("ch09-drills", "Wald intervals for the claim check", loses=["wilson_overlap"])
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    z = stats.norm.ppf(1 - (1 - confidence) / 2)

    def iv(k, n):
        p = k / n
        h = z * math.sqrt(p * (1 - p) / n)
        return p - h, p + h
    (a, b), (c, d) = iv(k1, n1), iv(k2, n2)
    return bool(a <= d and c <= b)


@wrong("ch09-drills", "single-run band for a campaign average",
       loses=["interview_diagnosis", "interview_consequence", "interview_fix"])
def interview_drill(average, dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], dof)
    verdict = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    return {"diagnosis": verdict,
            "consequence": {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide"}.get(verdict, "none"),
            "fix": {"overconfident": "raise_noise", "underconfident": "lower_noise"}.get(verdict, "keep")}


@wrong("ch09-drills", "an inflated covariance taken to make the gates narrow", loses=["interview_consequence"])
def interview_drill(average, dof, runs, confidence=0.95):  # noqa: F811
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_wide", "underconfident": "gates_too_narrow", "consistent": "none"}
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


@wrong("ch09-drills", "a low NEES fixed by adding noise", loses=["interview_fix"])
def interview_drill(average, dof, runs, confidence=0.95):  # noqa: F811
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
    fix = {"overconfident": "lower_noise", "underconfident": "raise_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


@wrong("ch09-drills", "reported interval checked against the Wald interval", loses=["red_flags"])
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


@wrong("ch09-drills", "only the single-sample band counted as the wrong band", loses=["red_flags"])
def red_flags(report):  # noqa: F811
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


# ---- ch10-mission-margin --------------------------------------------------------------------------
@wrong("ch10-mission-margin", "two-sided z for a one-sided spec", loses=["breakeven_drift", "drift_headroom"])
def breakeven_drift(length, sd, radius, target=0.95):
    z = stats.norm.ppf(1 - (1 - target) / 2)
    return float((radius - z * sd) / length)


@wrong("ch10-mission-margin", "drift in percent instead of a fraction", loses=["mission_pass_probability"])
def mission_pass_probability(drift_fraction, length, sd, radius):
    return float(stats.norm.cdf((radius - drift_fraction / 100 * length) / sd))


@wrong("ch10-mission-margin", "headroom as a ratio, without the minus one", loses=["drift_headroom"])
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return breakeven_drift(length, sd, radius, target) / drift_fraction
