"""Honest mistakes of ch04-crlb: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("information adds even for correlated receivers", loses=["fused_correlated"])
def fused_variance(noise_cov):
    return float(1.0 / np.sum(1.0 / np.diag(noise_cov)))


@wrong("explicit inverse of the noise covariance", loses=["fused_independent", "fused_correlated"])
def fused_variance(noise_cov):
    return float(1.0 / np.sum(np.linalg.inv(noise_cov)))


@wrong("CRLB as a standard deviation", loses=["crlb_gaussian_mean"])
def crlb_gaussian_mean(n, sigma):
    return float(sigma / math.sqrt(n))


@wrong("efficiency upside down", loses=["efficiency"])
def efficiency(crlb, variance):
    return float(variance / crlb)
