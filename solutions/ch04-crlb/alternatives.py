"""Legitimate solutions of ch04-crlb: correct implementations that differ from ``reference.py``.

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


@legit("information first")
def crlb_gaussian_mean(n, sigma):
    information = n * (1 / sigma**2)
    return 1 / information


@legit("numpy scalar")
def crlb_gaussian_mean(n, sigma):
    return np.square(sigma) / np.float64(n)


@legit("division")
def efficiency(crlb, variance):
    return crlb / variance


@legit("numpy scalar via true_divide")
def efficiency(crlb, variance):
    return np.true_divide(crlb, variance)


@legit("Cholesky solve of C x = 1")
def fused_variance(noise_cov):
    ones = np.ones(len(noise_cov))
    x = scipy.linalg.cho_solve(scipy.linalg.cho_factor(noise_cov), ones)
    return 1 / x.sum()


@legit("best linear unbiased weights, numpy scalar")
def fused_variance(noise_cov):
    C = np.asarray(noise_cov, float)
    w = np.linalg.solve(C, np.ones(len(C)))
    w = w / w.sum()
    return w @ C @ w
