"""Legitimate solutions of ch05-campaigns: correct implementations that differ from ``reference.py``.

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


@legit("numpy")
def standard_error(s, runs):
    return np.float64(s) / np.sqrt(runs)


@legit("sqrt of the variance of the mean")
def standard_error(s, runs):
    return math.sqrt(s**2 / runs)


@legit("z = 1.96 as the lesson writes it, nested tuples")
def mse_rmse_ci(mse, s, runs, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(0.5 + confidence / 2)
    half = z * s / math.sqrt(runs)
    return (mse - half, mse + half), (math.sqrt(mse - half), math.sqrt(mse + half))


@legit("norm.interval, numpy arrays")
def mse_rmse_ci(mse, s, runs, confidence=0.95):
    ci = np.array(stats.norm.interval(confidence, loc=mse, scale=s / np.sqrt(runs)))
    return [ci, np.sqrt(ci)]


@legit("round up with a relative guard")
def runs_for_ci_shrink(runs, factor):
    needed = runs * factor * factor
    return int(needed) if needed == int(needed) else int(needed) + 1


@legit("numpy ceil, numpy integer")
def runs_for_ci_shrink(runs, factor):
    return np.ceil(np.round(runs * np.square(factor), 9)).astype(np.int64)


@legit("list result")
def variance_ratio(empirical_var, predicted_var):
    r = empirical_var / predicted_var
    return [r, r**0.5]


@legit("sigma ratio first, numpy")
def variance_ratio(empirical_var, predicted_var):
    k = np.sqrt(empirical_var) / np.sqrt(predicted_var)
    return k**2, k


@legit("einsum over runs and steps, numpy array")
def campaign_variance_ratios(errors, P):
    M, T, n = errors.shape
    empirical = np.einsum("mtj,mtj->j", errors, errors) / (M * T)
    return empirical / (np.einsum("tjj->j", P) / T)


@legit("flatten runs and steps, empirical covariance matrix")
def campaign_variance_ratios(errors, P):
    flat = np.reshape(errors, (-1, errors.shape[-1]))
    C = flat.T @ flat / len(flat)
    return tuple(np.diag(C) / np.diag(np.mean(P, axis=0)))


@legit("covariance named explicitly")
def paired_difference_variance(var_a, var_b, rho):
    cov = rho * math.sqrt(var_a) * math.sqrt(var_b)
    return var_a + var_b, var_a + var_b - 2 * cov


@legit("a 2x2 covariance and the contrast vector, numpy")
def paired_difference_variance(var_a, var_b, rho):
    c = rho * np.sqrt(var_a * var_b)
    w = np.array([1.0, -1.0])
    return np.array([var_a + var_b, w @ np.array([[var_a, c], [c, var_b]]) @ w])


@legit("np.quantile on the norms, numpy arrays")
def rmse_band(errors, percentiles=(5, 95)):
    norms = np.linalg.norm(np.asarray(errors, float), axis=-1)
    q = np.quantile(norms, np.asarray(percentiles) / 100, axis=0)
    return {"rmse": np.sqrt((norms**2).mean(axis=0)), "lo": q[0], "hi": q[1]}


@legit("sorted samples with linear interpolation, step by step")
def rmse_band(errors, percentiles=(5, 95)):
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


@legit("z = 1.96 as the lesson writes it, statistics module, tuple interval")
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


@legit("norm.interval around the mean, scipy's sem, numpy.str_")
def paired_comparison(a, b, confidence=0.95):
    d = np.subtract(a, b)
    lo, hi = stats.norm.interval(confidence, loc=d.mean(), scale=stats.sem(d))
    word = np.where(lo > 0, "a_larger", np.where(hi < 0, "b_larger", "not_established"))[()]
    return dict(difference=d.mean(), ci=np.array([lo, hi]), verdict=word)


@legit("Chapter 5's sample covariance at each step (mean removed, 1/(M-1)), np.cov, averaged over the steps")
def campaign_variance_ratios(errors, P):
    e = np.asarray(errors, float)
    T = e.shape[1]
    C = np.array([np.atleast_2d(np.cov(e[:, k, :], rowvar=False)) for k in range(T)])   # (T, n, n)
    return list(np.diagonal(C, axis1=1, axis2=2).mean(axis=0) / np.diagonal(P, axis1=1, axis2=2).mean(axis=0))


@legit("per-step ratios of the mean-removed variance, averaged over the steps")
def campaign_variance_ratios(errors, P):
    e = np.asarray(errors, float)
    ratios = np.var(e, axis=0, ddof=1) / np.diagonal(np.asarray(P, float), axis1=1, axis2=2)   # (T, n)
    return ratios.mean(axis=0).tolist()


@legit("NEES for the scale, each run's own lag-1 autocorrelation, the first step's NEES for P0")
def mystery_tuning(errors, P, nu, S):
    e, P = np.asarray(errors, float), np.asarray(P, float)
    M, T, n = e.shape
    nees = np.einsum("mti,mti->mt", e, np.linalg.solve(P[None], e[..., None])[..., 0]) / n
    w = np.asarray(nu, float)[..., 0] / np.sqrt(np.asarray(S, float)[None, :, 0, 0])
    half = T // 2
    d = w[:, half:] - w[:, half:].mean(axis=1, keepdims=True)
    r1 = float(np.mean(np.sum(d[:, 1:] * d[:, :-1], axis=1) / np.sum(d**2, axis=1)))
    scale = float(nees[:, half:].mean())
    if abs(scale - 1) < 0.2 and abs(r1) < 0.1:
        return {"parameter": "P0", "direction": "too_small" if nees[:, 0].mean() > 1 else "too_large"}
    if r1 > 0:
        return {"parameter": "Q" if scale > 1 else "R", "direction": "too_small" if scale > 1 else "too_large"}
    return {"parameter": "R" if scale > 1 else "Q", "direction": "too_small" if scale > 1 else "too_large"}


@legit("variance ratios of the last third, np.corrcoef of the lagged innovations, the first two NIS")
def mystery_tuning(errors, P, nu, S):
    e = np.asarray(errors, float)
    T = e.shape[1]
    tail = slice(2 * T // 3, T)
    ratio = float(np.exp(np.mean(np.log(campaign_variance_ratios(e[:, tail], np.asarray(P, float)[tail])))))
    w = np.asarray(nu, float)[..., 0] / np.sqrt(np.asarray(S, float)[None, :, 0, 0])
    pairs = w[:, tail]
    r1 = float(np.corrcoef(pairs[:, 1:].ravel(), pairs[:, :-1].ravel())[0, 1])
    if 0.8 < ratio < 1.25 and abs(r1) < 0.1:
        first = float(np.mean(w[:, :2] ** 2))
        return {"parameter": "P0", "direction": "too_small" if first > 1 else "too_large"}
    words = {(True, True): ("Q", "too_small"), (True, False): ("R", "too_large"),
             (False, True): ("R", "too_small"), (False, False): ("Q", "too_large")}
    parameter, direction = words[(r1 > 0, ratio > 1)]
    return {"parameter": parameter, "direction": direction}
