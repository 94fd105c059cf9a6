"""Chapter 1: accuracy metrics that do not mislead.

Every function here measures *accuracy* - how far the estimate sits from the truth. None of them looks
at the filter's covariance; that is the job of :mod:`lessonkit.consistency`.

Conventions
-----------
Arrays are rows: the **trailing axis is the state component** (length ``n``), and every leading axis is
a batch axis - typically ``(T, n)`` for one run of ``T`` steps, or ``(M, T, n)`` for ``M`` runs. Errors
are ``truth - est`` in the units of the state (metres for position, radians for heading...). Do not mix
units in one combined RMSE: slice the state into blocks (position, velocity, heading) first.

Worked example (the lesson's five-step run)::

    >>> import numpy as np
    >>> ex = [0.3, -0.4, 0.5, 0.2, -0.1]; ey = [0.1, 0.2, -0.3, 0.4, 0.0]
    >>> truth = np.zeros((5, 2)); est = -np.column_stack([ex, ey])
    >>> np.round(rmse_per_axis(truth, est), 5).tolist(), round(rmse(truth, est), 5)
    ([0.33166, 0.24495], 0.41231)
    >>> round(terminal_error(truth, est), 5)
    0.1
"""
from __future__ import annotations

import numbers

from dataclasses import dataclass

import numpy as np

from ._records import Record
from ._validate import as_array, check_same_shape

__all__ = [
    "error_signal",
    "rmse_per_axis",
    "rmse",
    "error_over_time",
    "terminal_error",
    "mae",
    "time_outside_envelope",
    "wrap_angle",
    "aggregate_runs",
    "RunAggregate",
    "FiveNumberSummary",
    "five_number_summary",
    "ecdf",
]

_TWO_PI = 2.0 * np.pi


def _scalar_or_array(a):
    """A 0-d result becomes a Python float; anything else stays an ndarray."""
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def wrap_angle(a):
    """Wrap angles (radians) into the half-open interval ``[-pi, pi)``.

    Formula: ``((a + pi) mod 2 pi) - pi``; ``pi`` maps to ``-pi``. Works element-wise on any shape and
    returns a Python float for a scalar. Use it on heading *differences* before squaring or averaging:
    359 deg vs 1 deg is a 2 deg error, not 358 deg.

    >>> round(float(np.rad2deg(wrap_angle(np.deg2rad(359.0) - np.deg2rad(1.0)))), 6)
    -2.0
    >>> wrap_angle(np.pi) == -np.pi
    True
    """
    x = as_array(a, "a", allow_empty=True)
    w = np.mod(x + np.pi, _TWO_PI) - np.pi
    # Rounding can land a hair below -pi + 2 pi (i.e. on +pi) for inputs just below an odd multiple
    # of pi; fold those back so the interval really is half-open.
    w = np.where(w >= np.pi, w - _TWO_PI, w)
    return _scalar_or_array(w)


def error_signal(truth, est, *, angle_axes=None):
    """Error signal ``e = truth - est``, same shape as the inputs.

    Parameters
    ----------
    truth, est : array_like, shape (..., n)
        True and estimated states, same shape, finite, in the state's units.
    angle_axes : sequence of int, optional
        Indices of state components that are angles (radians); their errors are wrapped into
        ``[-pi, pi)`` with :func:`wrap_angle`.

    Returns
    -------
    ndarray, shape (..., n)

    Examples
    --------
    >>> error_signal([1.0, 2.0], [0.5, 2.5]).tolist()
    [0.5, -0.5]
    """
    t = as_array(truth, "truth", min_ndim=1)
    e = as_array(est, "est", min_ndim=1)
    check_same_shape(t, e, "truth", "est")
    err = t - e
    if angle_axes is not None:
        n = err.shape[-1]
        idx = []
        for i in np.atleast_1d(np.asarray(angle_axes, dtype=object)).tolist():
            if isinstance(i, bool) or not isinstance(i, numbers.Integral) or not -n <= i < n:
                raise ValueError(f"angle_axes: expected component indices in [-{n}, {n}), got {angle_axes!r}")
            idx.append(int(i))
        err[..., idx] = wrap_angle(err[..., idx])
    return err


def _batched_error(truth, est, what):
    t = as_array(truth, "truth")
    if t.ndim < 2:
        raise ValueError(
            f"truth: expected shape (..., T, n) with at least 2 dimensions for {what}, got shape {t.shape}; "
            "pass a scalar signal as shape (T, 1)"
        )
    return error_signal(t, est)


def rmse_per_axis(truth, est):
    """Root-mean-square error of each state component over every leading (time, run) axis.

    Formula: ``RMSE_j = sqrt(mean_{runs, t} e_j^2)`` with ``e = truth - est``.

    Parameters
    ----------
    truth, est : array_like, shape (..., T, n)
        At least 2-D; all axes but the last are averaged over.

    Returns
    -------
    ndarray, shape (n,), in the state's units.

    Examples
    --------
    >>> rmse_per_axis([[0.0, 0.0], [0.0, 0.0]], [[3.0, 1.0], [-3.0, 1.0]]).tolist()
    [3.0, 1.0]
    """
    err = _batched_error(truth, est, "an RMSE")
    n = err.shape[-1]
    return np.sqrt(np.mean(err.reshape(-1, n) ** 2, axis=0))


def rmse(truth, est):
    """Combined RMSE: ``sqrt(mean_{runs, t} ||e||^2)``.

    Equals the Pythagorean sum of the per-axis RMSEs, ``hypot(RMSE_x, RMSE_y, ...)``, because the mean
    of a sum is the sum of the means. Only meaningful when every component shares one unit.

    Parameters
    ----------
    truth, est : array_like, shape (..., T, n)

    Returns
    -------
    float, in the state's units.

    Examples
    --------
    >>> rmse([[0.0, 0.0]], [[3.0, 4.0]])
    5.0
    """
    err = _batched_error(truth, est, "an RMSE")
    return float(np.sqrt(np.mean(np.sum(err**2, axis=-1))))


def error_over_time(truth, est):
    """Euclidean error norm at every step, ``||e_t||``.

    Parameters
    ----------
    truth, est : array_like, shape (T, n) or (M, T, n)
        Any number of leading axes is allowed; only the trailing state axis is reduced.

    Returns
    -------
    ndarray, shape (T,) for one run, (M, T) for M runs: the input's shape without its last axis.

    Examples
    --------
    >>> error_over_time([[0.0, 0.0], [0.0, 0.0]], [[3.0, 4.0], [0.0, 1.0]]).tolist()
    [5.0, 1.0]
    """
    err = _batched_error(truth, est, "an error curve")
    return np.linalg.norm(err, axis=-1)


def terminal_error(truth, est):
    """Norm of the error at the last time step, ``||e_T||``.

    A report that quotes only this number is blind to everything that happened mid-run.

    Parameters
    ----------
    truth, est : array_like, shape (T, n) or (M, T, n)
        The second-to-last axis is time.

    Returns
    -------
    float for one run; ndarray of shape (M,) (the leading axes) for several runs.

    Examples
    --------
    >>> terminal_error([[0.0, 0.0], [0.0, 0.0]], [[3.0, 4.0], [0.0, 1.0]])
    1.0
    """
    err = _batched_error(truth, est, "a terminal error")
    return _scalar_or_array(np.linalg.norm(err[..., -1, :], axis=-1))


def mae(truth, est):
    """Mean absolute error of the error vector: the mean of the error-over-time curve, ``mean_t ||e_t||``.

    On a plot of ``||e_t||`` this is the height of the "MAE" line; the RMSE line,
    ``sqrt(mean_t ||e_t||^2)``, is never below it (Jensen), and the gap grows with the spikes.

    Parameters
    ----------
    truth, est : array_like, shape (T, n) or (M, T, n)
        The second-to-last axis is time.

    Returns
    -------
    float for one run; ndarray of shape (M,) (the leading axes) for several runs. Same unit as the state.

    Examples
    --------
    >>> mae([[0.0, 0.0], [0.0, 0.0]], [[3.0, 4.0], [0.0, 1.0]])
    3.0
    """
    err = _batched_error(truth, est, "an MAE")
    return _scalar_or_array(np.mean(np.linalg.norm(err, axis=-1), axis=-1))


def time_outside_envelope(truth, est, envelope):
    """Fraction of the run's time steps whose error norm is strictly above a safety envelope.

    ``mean_t [ ||e_t|| > envelope ]``: with equally spaced steps, the fraction of mission time spent
    outside the envelope. A run can score a small terminal error and a modest RMSE while spending a
    large share of its time out here (the Chapter 1 transient).

    Parameters
    ----------
    truth, est : array_like, shape (T, n) or (M, T, n)
    envelope : float > 0, or array_like of positive values with shape (T,)
        The allowed error norm (same unit as the state); an array gives a per-step envelope.

    Returns
    -------
    float in [0, 1] for one run; ndarray of shape (M,) for several runs.

    Examples
    --------
    >>> time_outside_envelope(np.zeros((4, 1)), [[0.2], [1.5], [-2.0], [0.9]], 1.0)
    0.5
    """
    norms = error_over_time(truth, est)
    if np.ndim(envelope) == 0:
        env = _finite_real(envelope, "envelope")
        if env <= 0:
            raise ValueError(f"envelope: expected a value > 0, got {env}")
    else:
        env = as_array(envelope, "envelope", ndim=1)
        if env.shape[0] != norms.shape[-1]:
            raise ValueError(f"envelope: expected a scalar or shape ({norms.shape[-1]},) (one per step), got {env.shape}")
        if np.any(env <= 0):
            raise ValueError(f"envelope: expected values > 0, got minimum {env.min()}")
    return _scalar_or_array(np.mean(norms > env, axis=-1))


def _finite_real(x, name):
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not np.isfinite(x):
        raise ValueError(f"{name}: expected a finite real number, got {x!r}")
    return float(x)


@dataclass(frozen=True)
class RunAggregate(Record):
    """:func:`aggregate_runs`'s result (see there)."""

    runs: int
    median: float
    mean: float
    min: float
    max: float
    failures: int
    failure_rate: float
    median_passing: float
    mean_passing: float


def aggregate_runs(values, fail_threshold):
    """Summarise one metric (e.g. per-run RMSE) across runs without hiding the tail.

    Parameters
    ----------
    values : array_like, shape (M,)
        One finite value per run (e.g. metres of RMSE).
    fail_threshold : float
        A run counts as a failure when its value is strictly greater than this (same units).

    Returns
    -------
    RunAggregate with fields
        ``runs`` (M), ``median``, ``mean``, ``min``, ``max``, ``failures`` (count above the threshold),
        ``failure_rate`` (failures / M), and ``median_passing`` / ``mean_passing``: the same statistics
        over the runs that did not fail (NaN when every run failed).

    Examples
    --------
    >>> r = aggregate_runs([0.3, 0.3, 4.0], fail_threshold=1.0)
    >>> r.median, r.failures, r.runs
    (0.3, 1, 3)
    """
    v = as_array(values, "values", ndim=1)
    thr = _finite_real(fail_threshold, "fail_threshold")
    failed = v > thr
    passing = v[~failed]
    return RunAggregate(
        runs=int(v.size),
        median=float(np.median(v)),
        mean=float(np.mean(v)),
        min=float(np.min(v)),
        max=float(np.max(v)),
        failures=int(np.count_nonzero(failed)),
        failure_rate=float(np.count_nonzero(failed) / v.size),
        median_passing=float(np.median(passing)) if passing.size else float("nan"),
        mean_passing=float(np.mean(passing)) if passing.size else float("nan"),
    )


@dataclass(frozen=True, eq=False)
class FiveNumberSummary(Record):
    """:func:`five_number_summary`'s result: floats, ``outliers`` a sorted ndarray."""

    min: float
    q1: float
    median: float
    q3: float
    max: float
    iqr: float
    lower_fence: float
    upper_fence: float
    whisker_low: float
    whisker_high: float
    outliers: np.ndarray


def five_number_summary(x):
    """The box plot's numbers: min, Q1, median, Q3, max, plus Tukey's 1.5 IQR fences.

    Quartiles use numpy's default linear interpolation (``np.quantile(x, [0.25, 0.5, 0.75])``).
    ``iqr = q3 - q1``; ``lower_fence = q1 - 1.5 iqr``; ``upper_fence = q3 + 1.5 iqr``. Values strictly
    beyond a fence are ``outliers`` (sorted). ``whisker_low`` / ``whisker_high`` are the most extreme data
    points still inside the fences - where a box plot's whiskers end.

    Parameters
    ----------
    x : array_like, shape (M,)

    Returns
    -------
    FiveNumberSummary of floats (``outliers`` is an ndarray).

    Examples
    --------
    >>> s = five_number_summary([1.0, 2.0, 3.0, 4.0, 100.0])
    >>> s.median, s.q3, s.outliers.tolist()
    (3.0, 4.0, [100.0])
    """
    v = as_array(x, "x", ndim=1)
    q1, med, q3 = np.quantile(v, [0.25, 0.5, 0.75])
    iqr = q3 - q1
    lo_f, hi_f = q1 - 1.5 * iqr, q3 + 1.5 * iqr
    inside = v[(v >= lo_f) & (v <= hi_f)]
    return FiveNumberSummary(
        min=float(v.min()),
        q1=float(q1),
        median=float(med),
        q3=float(q3),
        max=float(v.max()),
        iqr=float(iqr),
        lower_fence=float(lo_f),
        upper_fence=float(hi_f),
        whisker_low=float(inside.min()),
        whisker_high=float(inside.max()),
        outliers=np.sort(v[(v < lo_f) | (v > hi_f)]),
    )


def ecdf(x):
    """Empirical CDF as plotting points: the sorted data and the fraction ``k/N`` at the k-th point.

    ``F(x_(k)) = k / N`` for ``k = 1..N``. With ties, the step function's value at a tied point is the
    last of its fractions (the fraction of data <= that value), which is what ``scipy.stats.ecdf``
    reports.

    Parameters
    ----------
    x : array_like, shape (N,)

    Returns
    -------
    (x_sorted, fractions) : two ndarrays of shape (N,)

    Examples
    --------
    >>> xs, F = ecdf([0.3, 0.1, 0.2, 0.4])
    >>> xs.tolist(), F.tolist()
    ([0.1, 0.2, 0.3, 0.4], [0.25, 0.5, 0.75, 1.0])
    """
    v = as_array(x, "x", ndim=1)
    n = v.size
    return np.sort(v), np.arange(1, n + 1) / n
