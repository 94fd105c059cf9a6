"""Legitimate solutions: correct implementations that differ from ``reference.py`` (another formula,
a rounded constant the lesson uses such as z = 1.96, an allowed library, another return type: numpy
scalars and arrays, tuples, lists, namedtuples, ``numpy.str_``, int-keyed dicts).

Each is decorated with ``@legit(assignment)`` and named after the contract function it implements; its
source (``inspect.getsource``, decorator removed) is what a student could write in that cell. The
tests grade every one of them through the real evaluator (kernel-side ``check`` records, the
grader's verdict) and require full marks; the parts' tolerances in ``cases.TOL`` are set from their
spread (tests/grading/test_library.py).
"""
from __future__ import annotations

import collections  # noqa: F401 - the functions' namespace
import math  # noqa: F401
import statistics  # noqa: F401

import numpy as np  # noqa: F401
import scipy  # noqa: F401
import scipy.linalg  # noqa: F401
import scipy.optimize  # noqa: F401
import scipy.spatial  # noqa: F401
from scipy import stats  # noqa: F401

from misconceptions import source_of

ALTERNATIVES: dict = {}


#: imports a student would put at the top of the cell, added when the function's source uses them
_IMPORTS = {"scipy.": "import scipy.linalg\nimport scipy.optimize\nimport scipy.spatial\n",
            "collections.": "import collections\n", "statistics.": "import statistics\n"}


def legit(assignment, note=""):
    def register(fn):
        src = source_of(fn)
        src = "".join(imp for key, imp in _IMPORTS.items() if key in src) + src
        compile(src, f"<alternative {fn.__name__}>", "exec")
        ALTERNATIVES.setdefault(assignment, []).append(
            {"name": f"{fn.__name__}: {note}" if note else fn.__name__, "replaces": fn.__name__, "source": src})
        return fn
    return register


# ---- ch01 -----------------------------------------------------------------------------------------
@legit("ch01-error-metrics", "numpy array result, sum / T")
def rmse_per_axis(truth, est):
    d = np.array(truth) - np.array(est)
    return np.sqrt((d * d).sum(axis=0) / len(d))


@legit("ch01-error-metrics", "plain Python loops, tuple result")
def rmse_per_axis(truth, est):  # noqa: F811
    T, n = len(truth), len(truth[0])
    return tuple(math.sqrt(sum((truth[t][j] - est[t][j]) ** 2 for t in range(T)) / T) for j in range(n))


@legit("ch01-error-metrics", "Pythagorean sum of per-axis RMSEs, numpy scalar")
def rmse_combined(truth, est):
    d = np.asarray(truth, float) - np.asarray(est, float)
    return np.sqrt(np.sum(np.mean(d**2, axis=0)))


@legit("ch01-error-metrics", "norms with np.linalg.norm")
def rmse_combined(truth, est):  # noqa: F811
    norms = np.linalg.norm(np.subtract(truth, est), axis=1)
    return float(np.sqrt(np.mean(norms**2)))


@legit("ch01-error-metrics", "hypot of the last row")
def terminal_error(truth, est):
    d = np.subtract(truth, est)[-1]
    return math.hypot(*d)


@legit("ch01-error-metrics", "sqrt of a dot product, numpy scalar")
def terminal_error(truth, est):  # noqa: F811
    d = np.asarray(est, float)[-1] - np.asarray(truth, float)[-1]
    return np.sqrt(d @ d)


@legit("ch01-error-metrics", "statistics module, extra key")
def aggregate_runs(run_values, fail_threshold):
    v = list(run_values)
    return dict(median=statistics.median(v), mean=statistics.fmean(v), max=max(v),
                failures=sum(x > fail_threshold for x in v), note="extra keys are ignored")


@legit("ch01-error-metrics", "numpy scalars in the dict")
def aggregate_runs(run_values, fail_threshold):  # noqa: F811
    v = np.sort(np.asarray(run_values, float))
    return {"median": np.median(v), "mean": v.mean(), "max": v[-1], "failures": np.sum(v > fail_threshold)}


@legit("ch01-error-metrics", "arctan2 of sin and cos, array result")
def angle_error(truth, est):
    d = np.asarray(truth) - np.asarray(est)
    return np.arctan2(np.sin(d), np.cos(d))


@legit("ch01-error-metrics", "math.remainder")
def angle_error(truth, est):  # noqa: F811
    d = np.subtract(truth, est)
    if np.ndim(d) == 0:
        return math.remainder(float(d), 2 * math.pi)
    return [math.remainder(x, 2 * math.pi) for x in d]


# ---- ch02 -----------------------------------------------------------------------------------------
@legit("ch02-nees", "Cholesky then a triangular solve, numpy scalar")
def nees(e, P):
    L = np.linalg.cholesky(P)
    u = np.linalg.solve(L, e)
    return u @ u


@legit("ch02-nees", "scipy cho_solve; the result is called inv")
def nees(e, P):  # noqa: F811
    inv = scipy.linalg.cho_solve(scipy.linalg.cho_factor(P), e)
    return float(np.dot(e, inv))


@legit("ch02-nees", "np.linalg.solve on the lower factor, numpy array")
def whiten(e, P):
    return np.linalg.solve(np.linalg.cholesky(P), e)


@legit("ch02-nees", "scipy's lower Cholesky factor, tuple result")
def whiten(e, P):  # noqa: F811
    L = scipy.linalg.cholesky(P, lower=True)
    return tuple(scipy.linalg.solve_triangular(L, e, lower=True))


@legit("ch02-nees", "chi2.interval, numpy array result")
def nees_band(dof, runs, confidence=0.95):
    return np.array(stats.chi2(runs * dof).interval(confidence)) / runs


@legit("ch02-nees", "isf for the upper end, namedtuple result")
def nees_band(dof, runs, confidence=0.95):  # noqa: F811
    Band = collections.namedtuple("Band", "lo hi")
    a = 1 - confidence
    return Band(stats.chi2.ppf(a / 2, dof * runs) / runs, stats.chi2.isf(a / 2, dof * runs) / runs)


@legit("ch02-nees", "numpy.str_ from np.where")
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = nees_band(dof, runs, confidence)
    return np.where(average > hi, "overconfident", np.where(average < lo, "underconfident", "consistent"))[()]


@legit("ch02-nees", "comparison on the sum against the chi2 of the sum")
def nees_verdict(average, dof, runs, confidence=0.95):  # noqa: F811
    lo, hi = stats.chi2.interval(confidence, dof * runs)
    total = average * runs
    if total > hi:
        return "overconfident"
    return "underconfident" if total < lo else "consistent"


# ---- ch03 -----------------------------------------------------------------------------------------
@legit("ch03-nis", "lstsq")
def nis(nu, S):
    x = np.linalg.lstsq(S, nu, rcond=None)[0]
    return float(nu @ x)


@legit("ch03-nis", "Cholesky whitening, numpy scalar")
def nis(nu, S):  # noqa: F811
    u = scipy.linalg.solve_triangular(np.linalg.cholesky(S), nu, lower=True)
    return np.sum(u**2)


@legit("ch03-nis", "chi2.interval, list result")
def nis_band(H, window=1, confidence=0.95):
    m = len(H)
    lo, hi = stats.chi2.interval(confidence, window * m)
    return [lo / window, hi / window]


@legit("ch03-nis", "gamma distribution (chi2(k) is gamma(k/2, scale 2))")
def nis_band(H, window=1, confidence=0.95):  # noqa: F811
    k = np.shape(H)[0] * window
    a = 1 - confidence
    return tuple(stats.gamma.ppf([a / 2, 1 - a / 2], k / 2, scale=2) / window)


@legit("ch03-nis", "chi2.cdf of the NIS, numpy bool")
def gate_accepts(nu, S, probability=0.99):
    q = nu @ np.linalg.solve(S, nu)
    return stats.chi2.cdf(q, len(nu)) <= probability


@legit("ch03-nis", "Mahalanobis distance squared against the gate")
def gate_accepts(nu, S, probability=0.99):  # noqa: F811
    d = scipy.spatial.distance.mahalanobis(nu, np.zeros(len(nu)), np.linalg.solve(S, np.eye(len(nu))))
    return bool(d**2 <= stats.chi2.ppf(probability, len(nu)))


@legit("ch03-nis", "window sums against the chi2 of the sum")
def first_alarm(nis_values, m, window, confidence=0.95):
    lo, hi = stats.chi2.interval(confidence, window * m)
    for t in range(window - 1, len(nis_values)):
        s = sum(nis_values[t - window + 1:t + 1])
        if s < lo or s > hi:
            return t
    return -1


@legit("ch03-nis", "cumulative sums, numpy integer")
def first_alarm(nis_values, m, window, confidence=0.95):  # noqa: F811
    c = np.concatenate([[0.0], np.cumsum(nis_values)])
    means = (c[window:] - c[:-window]) / window
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * m) / window
    bad = np.nonzero((means < lo) | (means > hi))[0]
    return bad[0] + window - 1 if len(bad) else -1


# ---- ch04 -----------------------------------------------------------------------------------------
@legit("ch04-crlb", "information first")
def crlb_gaussian_mean(n, sigma):
    information = n * (1 / sigma**2)
    return 1 / information


@legit("ch04-crlb", "numpy scalar")
def crlb_gaussian_mean(n, sigma):  # noqa: F811
    return np.square(sigma) / np.float64(n)


@legit("ch04-crlb", "division")
def efficiency(crlb, variance):
    return crlb / variance


@legit("ch04-crlb", "numpy scalar via true_divide")
def efficiency(crlb, variance):  # noqa: F811
    return np.true_divide(crlb, variance)


@legit("ch04-crlb", "Cholesky solve of C x = 1")
def fused_variance(noise_cov):
    ones = np.ones(len(noise_cov))
    x = scipy.linalg.cho_solve(scipy.linalg.cho_factor(noise_cov), ones)
    return 1 / x.sum()


@legit("ch04-crlb", "best linear unbiased weights, numpy scalar")
def fused_variance(noise_cov):  # noqa: F811
    C = np.asarray(noise_cov, float)
    w = np.linalg.solve(C, np.ones(len(C)))
    w = w / w.sum()
    return w @ C @ w


# ---- ch05 -----------------------------------------------------------------------------------------
@legit("ch05-campaigns", "numpy")
def standard_error(s, runs):
    return np.float64(s) / np.sqrt(runs)


@legit("ch05-campaigns", "sqrt of the variance of the mean")
def standard_error(s, runs):  # noqa: F811
    return math.sqrt(s**2 / runs)


@legit("ch05-campaigns", "z = 1.96 as the lesson writes it, nested tuples")
def mse_rmse_ci(mse, s, runs, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(0.5 + confidence / 2)
    half = z * s / math.sqrt(runs)
    return (mse - half, mse + half), (math.sqrt(mse - half), math.sqrt(mse + half))


@legit("ch05-campaigns", "norm.interval, numpy arrays")
def mse_rmse_ci(mse, s, runs, confidence=0.95):  # noqa: F811
    ci = np.array(stats.norm.interval(confidence, loc=mse, scale=s / np.sqrt(runs)))
    return [ci, np.sqrt(ci)]


@legit("ch05-campaigns", "round up with a relative guard")
def runs_for_ci_shrink(runs, factor):
    needed = runs * factor * factor
    return int(needed) if needed == int(needed) else int(needed) + 1


@legit("ch05-campaigns", "numpy ceil, numpy integer")
def runs_for_ci_shrink(runs, factor):  # noqa: F811
    return np.ceil(np.round(runs * np.square(factor), 9)).astype(np.int64)


@legit("ch05-campaigns", "list result")
def variance_ratio(empirical_var, predicted_var):
    r = empirical_var / predicted_var
    return [r, r**0.5]


@legit("ch05-campaigns", "sigma ratio first, numpy")
def variance_ratio(empirical_var, predicted_var):  # noqa: F811
    k = np.sqrt(empirical_var) / np.sqrt(predicted_var)
    return k**2, k


@legit("ch05-campaigns", "einsum over runs and steps, numpy array")
def campaign_variance_ratios(errors, P):
    M, T, n = errors.shape
    empirical = np.einsum("mtj,mtj->j", errors, errors) / (M * T)
    return empirical / (np.einsum("tjj->j", P) / T)


@legit("ch05-campaigns", "flatten runs and steps, empirical covariance matrix")
def campaign_variance_ratios(errors, P):  # noqa: F811
    flat = np.reshape(errors, (-1, errors.shape[-1]))
    C = flat.T @ flat / len(flat)
    return tuple(np.diag(C) / np.diag(np.mean(P, axis=0)))


@legit("ch05-campaigns", "covariance named explicitly")
def paired_difference_variance(var_a, var_b, rho):
    cov = rho * math.sqrt(var_a) * math.sqrt(var_b)
    return var_a + var_b, var_a + var_b - 2 * cov


@legit("ch05-campaigns", "a 2x2 covariance and the contrast vector, numpy")
def paired_difference_variance(var_a, var_b, rho):  # noqa: F811
    c = rho * np.sqrt(var_a * var_b)
    w = np.array([1.0, -1.0])
    return np.array([var_a + var_b, w @ np.array([[var_a, c], [c, var_b]]) @ w])


@legit("ch05-campaigns", "np.quantile on the norms, numpy arrays")
def rmse_band(errors, percentiles=(5, 95)):
    norms = np.linalg.norm(np.asarray(errors, float), axis=-1)
    q = np.quantile(norms, np.asarray(percentiles) / 100, axis=0)
    return {"rmse": np.sqrt((norms**2).mean(axis=0)), "lo": q[0], "hi": q[1]}


@legit("ch05-campaigns", "sorted samples with linear interpolation, step by step")
def rmse_band(errors, percentiles=(5, 95)):  # noqa: F811
    e = np.asarray(errors, float)
    M, T = e.shape[0], e.shape[1]
    out = {"rmse": [], "lo": [], "hi": []}
    for k in range(T):
        norms = sorted(math.sqrt(sum(x * x for x in e[i, k])) for i in range(M))
        out["rmse"].append(math.sqrt(sum(v * v for v in norms) / M))
        for key, pct in zip(("lo", "hi"), percentiles):
            pos = (M - 1) * pct / 100
            j = min(int(math.floor(pos)), M - 2) if M > 1 else 0
            frac = pos - j
            out[key].append(norms[j] + frac * (norms[min(j + 1, M - 1)] - norms[j]))
    return out


@legit("ch05-campaigns", "z = 1.96 as the lesson writes it, statistics module, tuple interval")
def paired_comparison(a, b, confidence=0.95):
    d = [x - y for x, y in zip(a, b)]
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(0.5 + confidence / 2)
    m = statistics.fmean(d)
    half = z * statistics.stdev(d) / math.sqrt(len(d))
    verdict = "not_established"
    if m - half > 0:
        verdict = "a_larger"
    elif m + half < 0:
        verdict = "b_larger"
    return {"difference": m, "ci": (m - half, m + half), "verdict": verdict}


@legit("ch05-campaigns", "norm.interval around the mean, scipy's sem, numpy.str_")
def paired_comparison(a, b, confidence=0.95):  # noqa: F811
    d = np.subtract(a, b)
    lo, hi = stats.norm.interval(confidence, loc=d.mean(), scale=stats.sem(d))
    word = np.where(lo > 0, "a_larger", np.where(hi < 0, "b_larger", "not_established"))[()]
    return dict(difference=d.mean(), ci=np.array([lo, hi]), verdict=word)


# ---- ch06 -----------------------------------------------------------------------------------------
@legit("ch06-trajectories", "closed-form angle, numpy results")
def umeyama_2d(gt, est):
    g = gt - gt.mean(0)
    e = est - est.mean(0)
    th = np.arctan2(np.sum(e[:, 0] * g[:, 1] - e[:, 1] * g[:, 0]), np.sum(e * g))
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return R, gt.mean(0) - R @ est.mean(0)


@legit("ch06-trajectories", "SVD with the reflection fixed on V")
def umeyama_2d(gt, est):  # noqa: F811
    mg, me = np.mean(gt, axis=0), np.mean(est, axis=0)
    U, _, Vt = np.linalg.svd((gt - mg).T @ (est - me))
    if np.linalg.det(U @ Vt) < 0:
        Vt[-1] *= -1
    R = U @ Vt
    return (R.tolist(), list(mg - R @ me))


@legit("ch06-trajectories", "align by the transform, numpy scalar")
def ate(gt, est, align="se"):
    gt, est = np.asarray(gt, float), np.asarray(est, float)
    if align == "se":
        R, t = umeyama_2d(gt, est)
        est = (np.asarray(R) @ est.T).T + t
    elif align == "first":
        est = est - est[0] + gt[0]
    return np.sqrt(np.mean(np.sum((est - gt) ** 2, axis=1)))


@legit("ch06-trajectories", "per-pose norms, then their RMS")
def ate(gt, est, align="se"):  # noqa: F811
    shift = np.zeros(2)
    R = np.eye(2)
    if align == "first":
        shift = np.asarray(gt[0], float) - np.asarray(est[0], float)
    elif align == "se":
        R, shift = (np.asarray(x) for x in umeyama_2d(gt, est))
    errors = [np.linalg.norm(R @ np.asarray(e) + shift - np.asarray(g)) for g, e in zip(gt, est)]
    return math.sqrt(sum(x * x for x in errors) / len(errors))


@legit("ch06-trajectories", "increments by slicing, numpy scalar")
def rpe(gt, est, delta=1):
    de = est[delta:] - est[:-delta]
    dg = gt[delta:] - gt[:-delta]
    return np.sqrt(np.mean(np.linalg.norm(de - dg, axis=1) ** 2))


@legit("ch06-trajectories", "loop over frame pairs")
def rpe(gt, est, delta=1):  # noqa: F811
    sq = []
    for i in range(len(gt) - delta):
        d = (np.asarray(est[i + delta]) - est[i]) - (np.asarray(gt[i + delta]) - gt[i])
        sq.append(float(d @ d))
    return math.sqrt(sum(sq) / len(sq))


@legit("ch06-trajectories", "fraction times 100, numpy scalar")
def drift_rate(gt, est):
    travelled = np.linalg.norm(np.diff(gt, axis=0), axis=1).sum()
    return np.linalg.norm(est[-1] - gt[-1]) / travelled * 100


@legit("ch06-trajectories", "hypot and a loop")
def drift_rate(gt, est):  # noqa: F811
    length = sum(math.hypot(*(np.asarray(b) - a)) for a, b in zip(gt[:-1], gt[1:]))
    return 100.0 * math.hypot(*(np.asarray(est[-1]) - gt[-1])) / length


@legit("ch06-trajectories", "if/else on the question, numpy scalar")
def ate_for_question(gt, est, question):
    if question == "navigation":
        align = "first"
    elif question == "map":
        align = "se"
    else:
        raise ValueError(f"question: expected 'navigation' or 'map', got {question!r}")
    return {"align": align, "ate": np.float64(ate(gt, est, align))}


@legit("ch06-trajectories", "self-contained: anchoring and Umeyama written out")
def ate_for_question(gt, est, question):  # noqa: F811
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if question == "navigation":
        moved = e - e[0] + g[0]
        align = "first"
    else:
        R, t = umeyama_2d(g, e)
        moved = e @ np.asarray(R).T + t
        align = "se"
    return {"ate": math.sqrt(np.mean(np.sum((moved - g) ** 2, axis=1))), "align": align}


@legit("ch06-trajectories", "spacing from the first and last step count, numpy integer")
def rpe_over_distance(gt, est, distance):
    g = np.asarray(gt, float)
    length = np.linalg.norm(g[1:] - g[:-1], axis=1).sum()
    delta = np.maximum(1, np.rint(distance * (len(g) - 1) / length)).astype(np.int64)
    return {"delta": delta, "rpe": rpe(gt, est, int(delta))}


@legit("ch06-trajectories", "a loop, self-contained")
def rpe_over_distance(gt, est, distance):  # noqa: F811
    steps = [math.dist(gt[i], gt[i + 1]) for i in range(len(gt) - 1)]
    delta = max(1, round(distance / (sum(steps) / len(steps))))
    sq = []
    for i in range(len(gt) - delta):
        de = np.subtract(est[i + delta], est[i])
        dg = np.subtract(gt[i + delta], gt[i])
        sq.append(float(np.sum((de - dg) ** 2)))
    return {"delta": delta, "rpe": math.sqrt(sum(sq) / len(sq))}


# ---- ch07 -----------------------------------------------------------------------------------------
@legit("ch07-trials", "z = 1.96 as the lesson writes it")
def wilson(k, n, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(1 - (1 - confidence) / 2)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@legit("ch07-trials", "counts form, list result")
def wilson(k, n, confidence=0.95):  # noqa: F811
    z = stats.norm.isf((1 - confidence) / 2)
    p = k / n
    c = (k + z * z / 2) / (n + z * z)
    h = z * n ** 0.5 / (n + z * z) * (p * (1 - p) + z * z / (4 * n)) ** 0.5
    return [c - h, c + h]


@legit("ch07-trials", "numpy vectors")
def spl(episodes):
    s, short, act = np.asarray(episodes, float).T
    return np.mean(s * short / np.maximum(short, act))


@legit("ch07-trials", "loop with failures as zeros")
def spl(episodes):  # noqa: F811
    total = 0.0
    for success, shortest, actual in episodes:
        if success:
            total += shortest / max(shortest, actual)
    return total / len(episodes)


@legit("ch07-trials", "binom.interval")
def binomial_range(p, n, confidence=0.95):
    return tuple(int(x) for x in stats.binom(n, p).interval(confidence))


@legit("ch07-trials", "numpy integers in a list")
def binomial_range(p, n, confidence=0.95):  # noqa: F811
    a = 1 - confidence
    return list(stats.binom.ppf([a / 2, 1 - a / 2], n, p).astype(np.int64))


@legit("ch07-trials", "z-scores with isf")
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    za, zb = stats.norm.isf(alpha / 2), stats.norm.isf(1 - power)
    pbar = (p1 + p2) / 2
    n = (za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2 / (p1 - p2) ** 2
    return math.ceil(n - 1e-9)


@legit("ch07-trials", "numpy, numpy integer")
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):  # noqa: F811
    z = stats.norm.ppf([1 - alpha / 2, power])
    pbar = np.mean([p1, p2])
    sd = np.array([np.sqrt(2 * pbar * (1 - pbar)), np.sqrt(p1 * (1 - p1) + p2 * (1 - p2))])
    return np.ceil(np.round((z @ sd) ** 2 / (p1 - p2) ** 2, 9)).astype(int)


# ---- ch08 -----------------------------------------------------------------------------------------
@legit("ch08-lab", "Joseph form for the actual variance, numpy scalars")
def fusion_step_1d(prior, r_assumed, r_true):
    K = np.float64(prior) / (prior + r_assumed)
    reported = prior * r_assumed / (prior + r_assumed)
    actual = (1 - K) * prior * (1 - K) + K * r_true * K
    return dict(K=K, reported=reported, actual=actual, ratio=actual / reported)


@legit("ch08-lab", "information form for the reported variance")
def fusion_step_1d(prior, r_assumed, r_true):  # noqa: F811
    reported = 1 / (1 / prior + 1 / r_assumed)
    K = reported / r_assumed
    actual = (1 - K) ** 2 * prior + K ** 2 * r_true
    return {"K": K, "reported": reported, "actual": actual, "ratio": actual / reported, "units": "variance"}


@legit("ch08-lab", "chi2.interval on the sum, numpy bool")
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    ratio = fusion_step_1d(prior, r_assumed, r_true)["ratio"]
    lo, hi = stats.chi2.interval(confidence, runs)
    return np.logical_or(ratio * runs < lo, ratio * runs > hi)


@legit("ch08-lab", "not inside the band")
def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):  # noqa: F811
    step = fusion_step_1d(prior, r_assumed, r_true)
    a = 1 - confidence
    lo = stats.chi2.ppf(a / 2, runs) / runs
    hi = stats.chi2.ppf(1 - a / 2, runs) / runs
    return not (lo <= step["ratio"] <= hi)


@legit("ch08-lab", "band via chi2.interval, numpy.str_")
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    lo, hi = np.array(stats.chi2.interval(confidence, runs * dof)) / runs
    if average_nees > hi:
        return np.str_("overconfident")
    if average_nees >= lo:
        return np.str_("consistent")
    same = abs(rmse - honest_rmse) <= rmse_tolerance * honest_rmse
    return np.str_("compensating" if same else "underconfident")


@legit("ch08-lab", "a lookup table of outcomes")
def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):  # noqa: F811
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs
    side = "above" if average_nees > hi else "below" if average_nees < lo else "inside"
    worse = rmse > honest_rmse * (1 + rmse_tolerance) or rmse < honest_rmse * (1 - rmse_tolerance)
    return {"above": "overconfident", "inside": "consistent",
            "below": "underconfident" if worse else "compensating"}[side]


@legit("ch08-lab", "calls lab_regime, chi2.interval, numpy scalars")
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    M = len(nees_runs)
    band = np.array(stats.chi2.interval(confidence, M * dof)) / M
    avg = np.mean(nees_runs)
    rmse, honest = np.sqrt(np.mean(sq_err_runs)), np.sqrt(np.mean(honest_sq_err_runs))
    return {"average_nees": avg, "band": band, "rmse": rmse, "honest_rmse": honest,
            "regime": lab_regime(avg, dof, M, rmse, honest, confidence, rmse_tolerance)}


@legit("ch08-lab", "self-contained, judged on the sum of all NEES")
def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):  # noqa: F811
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


# ---- ch09 -----------------------------------------------------------------------------------------
@legit("ch09-drills", "chi2.interval, namedtuple band, numpy scalars")
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    Drill = collections.namedtuple("Drill", "lo hi")
    band = Drill(*(np.array(stats.chi2.interval(confidence, runs * dof)) / runs))
    verdict = "overconfident" if average > band.hi else "underconfident" if average < band.lo else "consistent"
    factor = np.float64(dof) / average
    return {"verdict": verdict, "band": band, "variance_factor": factor, "gate_width_factor": np.sqrt(factor)}


@legit("ch09-drills", "sum against the chi2 of the sum")
def diagnose_average_nees(average, dof, runs, confidence=0.95):  # noqa: F811
    lo, hi = stats.chi2.interval(confidence, runs * dof)
    total = average * runs
    verdict = "consistent"
    if total > hi:
        verdict = "overconfident"
    elif total < lo:
        verdict = "underconfident"
    return dict(verdict=verdict, band=[lo / runs, hi / runs], variance_factor=dof / average,
                gate_width_factor=(dof / average) ** 0.5)


@legit("ch09-drills", "dict comprehension with numpy keys and arrays")
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    counts = np.asarray(run_counts)
    return {N: np.array(stats.chi2.interval(confidence, N * dof)) / N for N in counts}


@legit("ch09-drills", "a loop and tuples")
def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):  # noqa: F811
    a = 1 - confidence
    sheet = {}
    for N in run_counts:
        sheet[N] = (stats.chi2.ppf(a / 2, N * dof) / N, stats.chi2.isf(a / 2, N * dof) / N)
    return sheet


@legit("ch09-drills", "Wilson with z = 1.96, max of the lows against min of the highs")
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(1 - (1 - confidence) / 2)

    def wilson(k, n):
        c = (k + z * z / 2) / (n + z * z)
        h = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
        return c - h, c + h
    a, b = wilson(k1, n1), wilson(k2, n2)
    return max(a[0], b[0]) <= min(a[1], b[1])


@legit("ch09-drills", "numpy intervals, numpy bool")
def wilson_overlap(k1, n1, k2, n2, confidence=0.95):  # noqa: F811
    z = stats.norm.ppf(0.5 + confidence / 2)
    k, n = np.array([k1, k2], float), np.array([n1, n2], float)
    p = k / n
    c = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    h = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return np.logical_and(c[0] - h[0] <= c[1] + h[1], c[1] - h[1] <= c[0] + h[0])


@legit("ch09-drills", "self-contained band, one table of answers")
def interview_drill(average, dof, runs, confidence=0.95):
    lo, hi = np.array(stats.chi2.interval(confidence, runs * dof)) / runs
    side = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    answers = {"overconfident": ("gates_too_narrow", "raise_noise"),
               "underconfident": ("gates_too_wide", "lower_noise"),
               "consistent": ("none", "keep")}
    consequence, fix = answers[side]
    return {"diagnosis": np.str_(side), "consequence": consequence, "fix": fix}


@legit("ch09-drills", "calls diagnose_average_nees, if/elif, extra key")
def interview_drill(average, dof, runs, confidence=0.95):  # noqa: F811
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


@legit("ch09-drills", "rule table, Wilson with z = 1.96, tuple result")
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


@legit("ch09-drills", "flags collected in a set, Wilson via wilson_overlap's formula with scipy z")
def red_flags(report):  # noqa: F811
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


# ---- ch10 -----------------------------------------------------------------------------------------
@legit("ch10-mission-margin", "survival function of the error")
def mission_pass_probability(drift_fraction, length, sd, radius):
    return 1 - stats.norm.sf(radius, loc=drift_fraction * length, scale=sd)


@legit("ch10-mission-margin", "erf")
def mission_pass_probability(drift_fraction, length, sd, radius):  # noqa: F811
    z = (radius - drift_fraction * length) / sd
    return 0.5 * (1 + math.erf(z / math.sqrt(2)))


@legit("ch10-mission-margin", "z = 1.645 as the lesson writes it")
def breakeven_drift(length, sd, radius, target=0.95):
    z = 1.645 if target == 0.95 else stats.norm.ppf(target)
    return (radius - z * sd) / length


@legit("ch10-mission-margin", "root finding on the pass probability")
def breakeven_drift(length, sd, radius, target=0.95):  # noqa: F811
    f = lambda d: stats.norm.cdf((radius - d * length) / sd) - target  # noqa: E731
    return scipy.optimize.brentq(f, -1.0, 1.0, xtol=1e-14)


@legit("ch10-mission-margin", "calls breakeven_drift")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    return (breakeven_drift(length, sd, radius, target) - drift_fraction) / drift_fraction


@legit("ch10-mission-margin", "z = 1.645, self-contained")
def drift_headroom(drift_fraction, length, sd, radius, target=0.95):  # noqa: F811
    z = 1.645 if target == 0.95 else stats.norm.ppf(target)
    return (radius - z * sd) / (drift_fraction * length) - 1
