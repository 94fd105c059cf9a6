"""Legitimate solutions of ch07-trials: correct implementations that differ from ``reference.py``.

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


@legit("z = 1.96 as the lesson writes it")
def wilson(k, n, confidence=0.95):
    z = 1.96 if confidence == 0.95 else stats.norm.ppf(1 - (1 - confidence) / 2)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@legit("counts form, list result")
def wilson(k, n, confidence=0.95):
    z = stats.norm.isf((1 - confidence) / 2)
    p = k / n
    c = (k + z * z / 2) / (n + z * z)
    h = z * n ** 0.5 / (n + z * z) * (p * (1 - p) + z * z / (4 * n)) ** 0.5
    return [c - h, c + h]


@legit("numpy vectors")
def spl(episodes):
    s, short, act = np.asarray(episodes, float).T
    return np.mean(s * short / np.maximum(short, act))


@legit("loop with failures as zeros")
def spl(episodes):
    total = 0.0
    for success, shortest, actual in episodes:
        if success:
            total += shortest / max(shortest, actual)
    return total / len(episodes)


@legit("binom.interval")
def binomial_range(p, n, confidence=0.95):
    return tuple(int(x) for x in stats.binom(n, p).interval(confidence))


@legit("numpy integers in a list")
def binomial_range(p, n, confidence=0.95):
    a = 1 - confidence
    return list(stats.binom.ppf([a / 2, 1 - a / 2], n, p).astype(np.int64))


@legit("z-scores with isf")
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    za, zb = stats.norm.isf(alpha / 2), stats.norm.isf(1 - power)
    pbar = (p1 + p2) / 2
    n = (za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2 / (p1 - p2) ** 2
    return math.ceil(n - 1e-9)


@legit("numpy, numpy integer")
def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    z = stats.norm.ppf([1 - alpha / 2, power])
    pbar = np.mean([p1, p2])
    sd = np.array([np.sqrt(2 * pbar * (1 - pbar)), np.sqrt(p1 * (1 - p1) + p2 * (1 - p2))])
    return np.ceil(np.round((z @ sd) ** 2 / (p1 - p2) ** 2, 9)).astype(int)


@legit("two-proportion z-test (pooled), the sample size of the formula above")
def trial_verdict(a, b):
    a, b = np.asarray(a), np.asarray(b)
    n = len(a)
    pa, pb = a.mean(), b.mean()
    pool = (a.sum() + b.sum()) / (2 * n)
    z = (pa - pb) / math.sqrt(pool * (1 - pool) * 2 / n)
    if 2 * stats.norm.sf(abs(z)) < 0.05:
        return {"verdict": "a_better" if pa > pb else "b_better", "more_trials": 0}
    return {"verdict": "not_established", "more_trials": max(0, int(trials_per_arm(pa, pb)) - n)}


@legit("chi-square test of the 2 x 2 table, arcsine (Cohen's h) sample size, numpy results")
def trial_verdict(a, b):
    n = len(a)
    ka, kb = int(np.sum(a)), int(np.sum(b))
    table = np.array([[ka, n - ka], [kb, n - kb]])
    p_value = stats.chi2_contingency(table, correction=False)[1]
    if p_value < 0.05:
        return {"verdict": np.str_("a_better" if ka > kb else "b_better"), "more_trials": np.int64(0)}
    h = abs(2 * np.arcsin(np.sqrt(ka / n)) - 2 * np.arcsin(np.sqrt(kb / n)))
    need = int(np.ceil(2 * ((stats.norm.ppf(0.975) + stats.norm.ppf(0.8)) / h) ** 2))
    return {"verdict": np.str_("not_established"), "more_trials": np.int64(max(0, need - n))}
