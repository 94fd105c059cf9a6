"""Chapter 7: honest statistics for small numbers of robot trials.

A success rate from 20 trials is not a number, it is an interval. This module gives

* :func:`wilson_interval` (and :func:`wilson_center_halfwidth`) - the score interval to report;
* :func:`wald_interval` - the textbook interval, kept to show how it fails at small n;
* :func:`binomial_range` - how many successes one robot produces from run to run;
* :func:`spl` - Success weighted by (normalised inverse) Path Length, for navigation episodes;
* :func:`poisson_rate_interval` and :func:`poisson_exposure_needed` - intervention rates;
* :func:`winners_curse` - what reporting the best of several batches does to the headline;
* :func:`two_proportion_sample_size` - how many trials per arm a comparison needs.

Counts must be integers (``17`` or ``17.0``; ``16.5`` is an error). Confidence levels are two-sided
and strictly inside (0, 1).
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ._records import Record
from ._validate import check_count, check_positive, check_probability, two_sided_z

__all__ = [
    "ExposureNeeded",
    "WinnersCurse",
    "wilson_interval",
    "wilson_center_halfwidth",
    "wald_interval",
    "binomial_range",
    "spl",
    "poisson_rate_interval",
    "poisson_exposure_needed",
    "winners_curse",
    "two_proportion_sample_size",
]


def _counts(k, n):
    n = check_count(n, "n", minimum=1)
    k = check_count(k, "k", minimum=0, maximum=n)
    return k, n


def wilson_center_halfwidth(k, n, confidence=0.95):
    """Centre and half-width of the Wilson score interval for ``k`` successes in ``n`` trials.

    With ``p = k / n`` and ``z`` the two-sided normal quantile (1.95996 for 95 %)::

        denom     = 1 + z^2 / n
        center    = (p + z^2 / (2 n)) / denom
        halfwidth = z * sqrt(p (1 - p) / n + z^2 / (4 n^2)) / denom

    The centre is the observed rate pulled towards 1/2, more strongly the smaller ``n`` is.

    Returns
    -------
    (center, halfwidth) : tuple of floats (proportions, not percent).

    Examples
    --------
    >>> c, h = wilson_center_halfwidth(17, 20)
    >>> round(c, 4), round(h, 5)
    (0.7936, 0.15403)
    """
    k, n = _counts(k, n)
    z = two_sided_z(confidence)
    p = k / n
    z2n = z * z / n
    denom = 1.0 + z2n
    center = (p + z2n / 2.0) / denom
    halfwidth = z * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / denom
    return center, halfwidth


def wilson_interval(k, n, confidence=0.95):
    """Wilson score interval ``(lo, hi)`` for a binomial proportion.

    ``lo, hi = center -/+ halfwidth`` from :func:`wilson_center_halfwidth`. The interval always lies
    in [0, 1] (at k = 0 the lower end is set to exactly 0 and at k = n the upper end to exactly 1,
    their mathematical values, so round-off cannot leak outside) and is asymmetric near the edges.
    Agrees with ``statsmodels.stats.proportion.proportion_confint(k, n, method="wilson")`` and
    ``scipy.stats.binomtest(k, n).proportion_ci(method="wilson")``.

    Parameters
    ----------
    k : int, 0 <= k <= n
        Successes.
    n : int >= 1
        Trials.
    confidence : float in (0, 1)
        Two-sided confidence level.

    Examples
    --------
    >>> lo, hi = wilson_interval(17, 20)
    >>> round(lo, 4), round(hi, 4)
    (0.6396, 0.9476)
    >>> [round(x, 2) for x in wilson_interval(14, 20)]
    [0.48, 0.85]
    """
    center, halfwidth = wilson_center_halfwidth(k, n, confidence)
    k, n = int(k), int(n)
    # at k = 0 (k = n) the lower (upper) end is exactly 0 (1); set it so round-off cannot leak
    lo = 0.0 if k == 0 else min(max(center - halfwidth, 0.0), 1.0)
    hi = 1.0 if k == n else min(max(center + halfwidth, 0.0), 1.0)
    return lo, hi


def wald_interval(k, n, confidence=0.95):
    """The textbook (Wald) interval ``p -/+ z sqrt(p (1 - p) / n)``, deliberately NOT clipped.

    Shown for contrast: it collapses to a point at k = 0 or k = n (20/20 gives [1, 1], claiming
    certainty from 20 trials) and can spill outside [0, 1] (e.g. 1/10 gives a negative lower end).
    Report :func:`wilson_interval` instead.

    Examples
    --------
    >>> wald_interval(20, 20)
    (1.0, 1.0)
    >>> lo, hi = wald_interval(1, 10)
    >>> lo < 0
    True
    """
    k, n = _counts(k, n)
    z = two_sided_z(confidence)
    p = k / n
    half = z * math.sqrt(p * (1.0 - p) / n)
    return p - half, p + half


def binomial_range(p, n, confidence=0.95):
    """Central range of success counts one robot with true rate ``p`` produces in ``n`` trials.

    ``(binom.ppf(a/2, n, p), binom.ppf(1 - a/2, n, p))`` with ``a = 1 - confidence``: at least
    ``confidence`` of experiments land inside (the binomial is discrete, so usually a bit more).

    Returns
    -------
    (lo, hi) : tuple of ints, successes (divide by ``n`` for rates).

    Examples
    --------
    >>> binomial_range(0.75, 20)          # a 75 % robot shows 55 % to 90 % over 20 trials
    (11, 18)
    """
    p = check_probability(p, "p", open_low=False, open_high=False)
    n = check_count(n, "n", minimum=1)
    confidence = check_probability(confidence, "confidence")
    a = 1.0 - confidence
    lo, hi = stats.binom.ppf([a / 2.0, 1.0 - a / 2.0], n, p)
    return int(lo), int(hi)


def spl(episodes: Iterable) -> float:
    """Success weighted by Path Length (Anderson et al. 2018) over navigation episodes.

    ``episodes`` is an iterable of ``(success, shortest, actual)``: success 0 or 1, the shortest
    path length to the goal and the length actually travelled (same length unit, both > 0)::

        SPL = (1 / N) * sum_i success_i * shortest_i / max(shortest_i, actual_i)

    A success by a path twice as long as needed counts as half a success; failures count zero.

    Examples
    --------
    >>> round(spl([(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]), 5)   # success rate 0.6
    0.41667
    """
    if isinstance(episodes, (str, bytes)):
        raise ValueError("episodes: expected an iterable of (success, shortest, actual) tuples, got a string")
    try:
        items = list(episodes)
    except TypeError:
        raise ValueError(
            f"episodes: expected an iterable of (success, shortest, actual) tuples, got {type(episodes).__name__}"
        ) from None
    if not items:
        raise ValueError("episodes: expected at least one episode, got none")
    total = 0.0
    for i, ep in enumerate(items):
        try:
            success, shortest, actual = ep
        except (TypeError, ValueError):
            raise ValueError(f"episodes: expected (success, shortest, actual) for episode {i}, got {ep!r}") from None
        success = check_count(success, f"episodes[{i}] success", minimum=0, maximum=1)
        shortest = check_positive(shortest, f"episodes[{i}] shortest")
        actual = check_positive(actual, f"episodes[{i}] actual")
        total += success * shortest / max(shortest, actual)
    return total / len(items)


def poisson_rate_interval(events, exposure, confidence=0.95):
    """Exact (Garwood) confidence interval for an event rate, e.g. interventions per km.

    With ``x`` events observed over ``exposure`` (km, hours, missions) and ``a = 1 - confidence``::

        lo = chi2.ppf(a/2, 2x) / (2 exposure)         (0 when x = 0)
        hi = chi2.ppf(1 - a/2, 2x + 2) / (2 exposure)

    The interval is "exact" in the sense of guaranteeing at least the nominal coverage. Agrees with
    ``statsmodels.stats.rates.confint_poisson(x, exposure, method="exact-c")``.

    Returns
    -------
    (lo, hi) : rate per unit of exposure.

    Examples
    --------
    >>> lo, hi = poisson_rate_interval(10, 1000)   # 10 interventions in 1000 km
    >>> round(lo * 100, 3), round(hi * 100, 3)     # per 100 km: 0.48 to 1.84, around 1.0
    (0.48, 1.839)
    """
    events = check_count(events, "events", minimum=0)
    exposure = check_positive(exposure, "exposure")
    confidence = check_probability(confidence, "confidence")
    a = 1.0 - confidence
    lo = 0.0 if events == 0 else stats.chi2.ppf(a / 2.0, 2 * events) / 2.0
    hi = stats.chi2.ppf(1.0 - a / 2.0, 2 * events + 2) / 2.0
    return float(lo) / exposure, float(hi) / exposure


@dataclass(frozen=True)
class ExposureNeeded(Record):
    """:func:`poisson_exposure_needed`'s result: ``events`` (int) and ``exposure`` (units of 1/rate)."""

    events: int
    exposure: float


def poisson_exposure_needed(rate, relative_halfwidth=0.5, confidence=0.95):
    """How much exposure it takes before a rate estimate is known to a given relative precision.

    Finds the smallest event count ``x`` whose exact interval (:func:`poisson_rate_interval`) has
    ``(hi - lo) / 2 <= relative_halfwidth * x`` (i.e. half-width relative to the estimate), and
    returns the exposure at which ``x`` events are expected, ``x / rate``. ``relative_halfwidth``
    = 0.5 is "one significant digit": a rate of 1 per 100 km known as 0.5 to 1.5 per 100 km.

    Parameters
    ----------
    rate : float > 0
        True event rate per unit exposure (e.g. 0.01 interventions per km).
    relative_halfwidth : float in (0, 1)
        Target half-width of the interval as a fraction of the estimate.
    confidence : float in (0, 1)

    Returns
    -------
    ExposureNeeded with ``events`` (int) and ``exposure`` (float, units of 1/rate).

    Examples
    --------
    >>> out = poisson_exposure_needed(0.01)        # 1 intervention per 100 km
    >>> out.events, round(out.exposure)            # thousands of km for one digit
    (18, 1800)
    """
    rate = check_positive(rate, "rate")
    relative_halfwidth = check_probability(relative_halfwidth, "relative_halfwidth")
    confidence = check_probability(confidence, "confidence")
    a = 1.0 - confidence
    # normal approximation x ~ (z / r)^2 is a good start; scan a generous window exactly around it
    z = stats.norm.ppf(1.0 - a / 2.0)
    guess = (z / relative_halfwidth) ** 2
    x = np.arange(1, int(4 * guess) + 50)
    lo = stats.chi2.ppf(a / 2.0, 2 * x) / 2.0
    hi = stats.chi2.ppf(1.0 - a / 2.0, 2 * x + 2) / 2.0
    ok = np.nonzero((hi - lo) / 2.0 <= relative_halfwidth * x)[0]
    events = int(x[ok[0]])
    return ExposureNeeded(events=events, exposure=events / rate)


@dataclass(frozen=True, eq=False)
class WinnersCurse(Record):
    """:func:`winners_curse`'s result (see there)."""

    mean_single: float
    mean_best: float
    bias: float
    prob_single_ge: float
    prob_best_ge: float
    threshold: float
    best_rates: np.ndarray


def winners_curse(p, n, batches, trials, rng=None, threshold=0.9):
    """Monte Carlo of reporting the best of ``batches`` independent ``n``-trial evaluations.

    Each of ``trials`` repetitions draws ``batches`` binomial(n, p) success counts, and records the
    first batch (an honest single evaluation) and the best one (the number that gets published).

    Parameters
    ----------
    p : float in [0, 1]
        True success rate.
    n : int >= 1
        Trials per batch.
    batches : int >= 1
        Batches run before picking the best.
    trials : int >= 1
        Monte Carlo repetitions.
    rng : numpy Generator, int seed or None
        Source of randomness (``np.random.default_rng(rng)``).
    threshold : float in [0, 1]
        Headline rate whose attainment is counted (0.9 = "90 %+").

    Returns
    -------
    WinnersCurse with ``mean_single`` and ``mean_best`` (mean reported rate), ``bias`` (mean_best - p),
    ``prob_single_ge`` and ``prob_best_ge`` (fraction of repetitions reaching ``threshold``),
    ``threshold``, and ``best_rates`` (ndarray (trials,), the published rate of each repetition).

    Examples
    --------
    >>> out = winners_curse(0.75, 20, 5, 20_000, rng=0)
    >>> out.mean_best > 0.80 > out.mean_single
    True
    """
    p = check_probability(p, "p", open_low=False, open_high=False)
    n = check_count(n, "n", minimum=1)
    batches = check_count(batches, "batches", minimum=1)
    trials = check_count(trials, "trials", minimum=1)
    threshold = check_probability(threshold, "threshold", open_low=False, open_high=False)
    gen = np.random.default_rng(rng)
    successes = gen.binomial(n, p, size=(trials, batches))
    rates = successes / n
    single = rates[:, 0]
    best = rates.max(axis=1)
    # compare counts, not rates, so that e.g. 18/20 >= 0.9 is not lost to round-off
    need = math.ceil(threshold * n - 1e-9)
    return WinnersCurse(
        mean_single=float(single.mean()),
        mean_best=float(best.mean()),
        bias=float(best.mean() - p),
        prob_single_ge=float(np.mean(successes[:, 0] >= need)),
        prob_best_ge=float(np.mean(successes.max(axis=1) >= need)),
        threshold=threshold,
        best_rates=best,
    )


def two_proportion_sample_size(p1, p2, alpha=0.05, power=0.8):
    """Trials per arm to detect success rates ``p1`` vs ``p2`` with a two-sided two-proportion z-test.

    Normal approximation, pooled variance under H0 and unpooled under H1 (Fleiss, without
    continuity correction), equal arms::

        pbar = (p1 + p2) / 2
        n = [ z_{1-alpha/2} sqrt(2 pbar (1 - pbar)) + z_{power} sqrt(p1 (1-p1) + p2 (1-p2)) ]^2 / (p1 - p2)^2

    rounded up; ``power`` must be in [0.5, 1). ``statsmodels`` (``NormalIndPower`` with the arcsine effect size
    ``proportion_effectsize``) uses a variance-stabilised version of the same test and lands within
    a few percent of this for moderate rates.

    Examples
    --------
    >>> two_proportion_sample_size(0.85, 0.70)     # "85 % vs 70 %": ~121 trials per robot
    121
    """
    p1 = check_probability(p1, "p1")
    p2 = check_probability(p2, "p2")
    if p1 == p2:
        raise ValueError(f"p2: expected a rate different from p1 = {p1} (no difference to detect)")
    alpha = check_probability(alpha, "alpha")
    power = check_probability(power, "power")
    if power < 0.5:
        raise ValueError(f"power: expected a value in [0.5, 1) (a test designed to miss more often than not "
                         f"is not a design), got {power}")
    z_a = stats.norm.ppf(1.0 - alpha / 2.0)
    z_b = stats.norm.ppf(power)
    pbar = 0.5 * (p1 + p2)
    root = z_a * math.sqrt(2.0 * pbar * (1.0 - pbar)) + z_b * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    n = root**2 / (p1 - p2) ** 2
    return int(math.ceil(n - 1e-9))
