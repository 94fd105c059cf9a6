"""Chapters 8 and 10: what a wrong noise model costs, and how much margin a mission really has.

Three small calculators:

* :func:`fusion_step_1d` - one scalar Kalman update whose assumed measurement variance differs from
  the true one: the gain the filter picks, the variance it reports, and the variance it actually gets.
* :func:`mission_pass_probability` - the chance that a drifting navigator ends inside the goal radius.
* :func:`breakeven_drift` - the drift rate at which that chance equals the specification exactly.

All variances are in squared state units (e.g. m^2); lengths, radii and standard deviations in the
same length unit (e.g. m); drift is a *fraction* of distance travelled (0.01 = 1 %).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from ._records import Record
from ._validate import as_array, check_positive, check_probability

__all__ = ["FusionStep", "fusion_step_1d", "mission_pass_probability", "breakeven_drift"]


@dataclass(frozen=True)
class FusionStep(Record):
    """:func:`fusion_step_1d`'s result: gain ``K``, ``reported`` and ``actual`` posterior variance, and
    their ``ratio`` (the expected 1-DOF NEES)."""

    K: float
    reported: float
    actual: float
    ratio: float


def fusion_step_1d(prior, r_assumed, r_true):
    """One scalar Kalman measurement update under an assumed measurement variance.

    The filter weighs the measurement with the variance it *believes*, ``r_assumed``, while the
    measurement really has variance ``r_true``. With prior variance ``prior`` (the error of the
    prior is independent of the measurement noise)::

        K        = prior / (prior + r_assumed)                 gain the filter chooses
        reported = (1 - K) * prior                             variance it prints
        actual   = (1 - K)**2 * prior + K**2 * r_true          variance of its error, exactly
        ratio    = actual / reported                           expected NEES (1 DOF); 1 when honest

    ``actual`` is the variance of ``(1 - K) e_prior - K v`` with ``Var e_prior = prior`` and
    ``Var v = r_true``; it is minimised by the honest gain ``prior / (prior + r_true)``, so an
    overconfident filter is not only mislabelled but also less accurate.

    Parameters
    ----------
    prior : float > 0
        Prior error variance (units^2).
    r_assumed : float > 0
        Measurement variance the filter assumes (units^2).
    r_true : float >= 0
        Measurement variance the sensor really has (units^2).

    Returns
    -------
    FusionStep with float fields ``K``, ``reported``, ``actual``, ``ratio``.

    Examples
    --------
    >>> out = fusion_step_1d(1.0, 1.0, 4.0)          # trusts a noisy sensor 4x too much
    >>> [round(v, 4) for v in (out.K, out.reported, out.actual, out.ratio)]
    [0.5, 0.5, 1.25, 2.5]
    >>> honest = fusion_step_1d(1.0, 4.0, 4.0)
    >>> round(honest.K, 4), round(honest.reported, 4), round(honest.actual, 4)
    (0.2, 0.8, 0.8)
    """
    prior = check_positive(prior, "prior")
    r_assumed = check_positive(r_assumed, "r_assumed")
    r_true = check_positive(r_true, "r_true", allow_zero=True)
    total = prior + r_assumed
    gain = prior / total
    keep = r_assumed / total  # 1 - K, computed without cancellation when r_assumed << prior
    reported = keep * prior
    actual = keep**2 * prior + gain**2 * r_true
    ratio = keep + gain * r_true / r_assumed  # = actual / reported, without dividing by a tiny number
    return FusionStep(K=gain, reported=reported, actual=actual, ratio=ratio)


def _check_drift(drift_fraction):
    d = as_array(drift_fraction, "drift_fraction")
    if np.any(d < 0) or np.any(d > 1):
        raise ValueError(
            "drift_fraction: expected a fraction of distance travelled in [0, 1] (0.01 = 1 %), "
            f"got values in [{d.min():g}, {d.max():g}]"
        )
    return d


def mission_pass_probability(drift_fraction, length, sd, radius):
    """Probability that a mission ends within ``radius`` of the goal, under a drift model.

    Model (one-sided Gaussian): the terminal error is Gaussian with mean ``drift_fraction * length``
    (drift accumulates with distance) and standard deviation ``sd`` (the run-to-run spread, e.g.
    from a Monte Carlo campaign). The mission passes when the error is below ``radius``::

        P(pass) = Phi((radius - drift_fraction * length) / sd)

    with Phi the standard normal CDF. The model ignores the (negligible when mean >> sd) mass of
    errors below zero; it is a margin calculator, not a full error model.

    Parameters
    ----------
    drift_fraction : float or array_like in [0, 1]
        Drift as a fraction of distance (0.01 = 1 %). An array gives an array of probabilities.
    length : float > 0
        Mission length (m).
    sd : float > 0
        Standard deviation of the terminal error (m).
    radius : float > 0
        Goal radius in the specification (m).

    Returns
    -------
    float (or ndarray with the shape of ``drift_fraction``).

    Examples
    --------
    >>> round(mission_pass_probability(0.01, 200, 0.5, 3), 4)     # mean 2 m, z = 2
    0.9772
    >>> round(mission_pass_probability(0.0125, 200, 0.5, 3), 4)   # 25 % more drift: z = 1
    0.8413
    """
    d = _check_drift(drift_fraction)
    length = check_positive(length, "length")
    sd = check_positive(sd, "sd")
    radius = check_positive(radius, "radius")
    p = stats.norm.cdf((radius - d * length) / sd)
    return float(p) if p.ndim == 0 else p


def breakeven_drift(length, sd, radius, target=0.95):
    """Drift fraction at which :func:`mission_pass_probability` equals ``target`` exactly.

    Solving ``Phi((radius - d * length) / sd) = target`` for ``d``::

        d* = (radius - Phi^-1(target) * sd) / length

    Any drift above ``d*`` fails the specification. Raises ``ValueError`` (naming ``radius``) when
    ``d*`` would be negative, i.e. the spread alone already breaks the spec with zero drift.

    Parameters
    ----------
    length : float > 0
        Mission length (m).
    sd : float > 0
        Standard deviation of the terminal error (m).
    radius : float > 0
        Goal radius (m).
    target : float in (0, 1)
        Required pass probability.

    Returns
    -------
    float: the drift as a fraction of distance (multiply by 100 for percent).

    Examples
    --------
    >>> round(breakeven_drift(200, 0.5, 3), 6)     # 1.0888 % of distance
    0.010888
    """
    length = check_positive(length, "length")
    sd = check_positive(sd, "sd")
    radius = check_positive(radius, "radius")
    target = check_probability(target, "target")
    z = stats.norm.ppf(target)
    d = (radius - z * sd) / length
    if d < 0:
        raise ValueError(
            f"radius: expected a radius larger than Phi^-1(target) * sd = {z * sd:.4g} so that some drift "
            f"is allowed, got {radius:g} (the spec fails even with zero drift)"
        )
    if d > 1:
        raise ValueError(
            f"radius: expected radius - Phi^-1(target) * sd <= length so that the breakeven is a fraction "
            f"in [0, 1], got breakeven {d:.4g}"
        )
    return float(d)
