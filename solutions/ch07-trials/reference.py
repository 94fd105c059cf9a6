"""Reference implementation of ch07-trials's graded functions (numpy and scipy only, never lessonkit).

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


def wilson(k, n, confidence=0.95):
    """Wilson score interval at ``confidence`` for a success rate of ``k`` successes in ``n`` trials.
    Returns (lo, hi), always inside [0, 1].

    >>> [round(b, 4) for b in wilson(17, 20)]
    [0.6396, 0.9476]
    """
    p = k / n
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    den = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / den
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den
    return float(centre - half), float(centre + half)


def spl(episodes):
    """Success weighted by Path Length over ``episodes = [(success, shortest, actual), ...]``
    (success 0 or 1, path lengths in metres). Returns a float in [0, 1].

    >>> round(spl([(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]), 4)
    0.4167
    """
    terms = [s * short / max(short, act) for s, short, act in episodes]
    return float(sum(terms) / len(terms))


def binomial_range(p, n, confidence=0.95):
    """Central ``confidence`` range of the success *counts* a robot with true rate ``p``
    produces in ``n`` trials. Returns (lo, hi) ints.

    >>> binomial_range(0.75, 20)
    (11, 18)
    """
    a = 1.0 - confidence
    lo, hi = stats.binom.ppf([a / 2.0, 1.0 - a / 2.0], n, p)
    return int(lo), int(hi)


def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    """Trials per robot to detect true rates p1 vs p2 with a two-sided two-proportion z-test at
    level ``alpha`` with ``power`` (pooled variance under the null hypothesis, separate variances
    under the alternative, no continuity correction). Returns an int (rounded up).

    >>> trials_per_arm(0.85, 0.70)
    121
    """
    za = stats.norm.ppf(1.0 - alpha / 2.0)
    zb = stats.norm.ppf(power)
    pbar = 0.5 * (p1 + p2)
    root = za * math.sqrt(2.0 * pbar * (1.0 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil(root**2 / (p1 - p2) ** 2 - 1e-9))



def trial_verdict(a, b):
    """Is one policy better than the other and, when that is not established, how many more trials
    would settle it?

    a, b : the outcomes of the two policies' trials on one task, 1 for a success and 0 for a failure,
    as many independent trials for each; their success rates differ. "Established" is at the 5 % level,
    two-sided; "settle" means a comparison with 80 % power at the rates observed so far. Returns a
    dict: ``verdict`` (``'a_better'``, ``'b_better'`` or ``'not_established'``) and ``more_trials``
    (int: the trials each policy still needs, 0 when the verdict is established).
    """
    a = np.asarray(a, dtype=int)
    b = np.asarray(b, dtype=int)
    n = a.size
    ka, kb = int(a.sum()), int(b.sum())
    # the direct test of the difference on the 2 x 2 table
    p_value = stats.fisher_exact([[ka, n - ka], [kb, n - kb]]).pvalue
    if p_value < 0.05:
        return {"verdict": "a_better" if ka > kb else "b_better", "more_trials": 0}
    return {"verdict": "not_established", "more_trials": max(0, trials_per_arm(ka / n, kb / n) - n)}


FUNCTIONS = [wilson, spl, binomial_range, trials_per_arm, trial_verdict]
