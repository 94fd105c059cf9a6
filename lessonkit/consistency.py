"""Chapters 2-3: testing the filter's *claim* - NEES, NIS, chi-square bands and innovation checks.

A filter reports an estimate and a covariance. NEES asks whether the estimation error ``e`` is
plausible under the claimed ``P`` (needs ground truth); NIS asks the same of the innovation ``nu``
against its predicted covariance ``S`` (needs no truth - the deployable check). Both are quadratic
forms that, for an honest linear-Gaussian filter, follow a chi-square distribution:

* ``NEES = e^T P^-1 e ~ chi2(n)``, n the state dimension;
* ``NIS = nu^T S^-1 nu ~ chi2(m)``, m the *measurement* dimension (not the state's).

Averaging N independent samples of a chi2(k) statistic gives ``chi2(N k) / N``, which is why the band
for a run- or window-average is much tighter than the single-sample band.

Quadratic forms are computed through the Cholesky factor ``P = L L^T``: ``e^T P^-1 e = ||L^-1 e||^2``,
one triangular solve per vector and never an explicit inverse.

Shapes: vectors are rows ``(..., n)`` and matrices ``(..., n, n)``; leading (batch) axes broadcast.

>>> nees([0.3, -0.4], [[0.09, 0.02], [0.02, 0.04]])  # doctest: +ELLIPSIS
7.12...
>>> [round(b, 4) for b in chi2_band(2, runs=50)]
[1.4844, 2.5912]
"""
from __future__ import annotations


from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.linalg import solve_triangular

from ._records import Record
from ._validate import as_array, check_count, check_covariance, check_positive, check_probability

__all__ = [
    "nees",
    "nis",
    "nees_2x2_adjugate",
    "chi2_band",
    "time_average_band",
    "bounds_sheet",
    "validation_gate",
    "consistency_verdict",
    "NISMonitor",
    "MonitorStep",
    "Whiteness",
    "MeanTest",
    "innovation_autocorrelation",
    "innovation_mean_test",
]


# --------------------------------------------------------------------------------------------------
# Quadratic forms
# --------------------------------------------------------------------------------------------------
def _mahalanobis_squared(v, M, vname, mname):
    """``v^T M^-1 v`` over broadcast batch axes via the Cholesky factor of M."""
    x = as_array(v, vname, min_ndim=1)
    mshape = np.shape(M)
    if x.ndim >= 2 and x.shape[-1] == 1 and len(mshape) >= 2 and mshape[-1] == x.shape[-2] != 1:
        # filterpy and textbooks keep column vectors (m, 1); lessonkit uses rows (..., m)
        raise ValueError(
            f"{vname}: got shape {x.shape}, which looks like a column vector; lessonkit uses row vectors "
            f"(..., {mshape[-1]}): pass {vname}.ravel() (or {vname}[..., 0] for a batch)"
        )
    A, L = check_covariance(M, mname, n=x.shape[-1])
    try:
        batch = np.broadcast_shapes(x.shape[:-1], A.shape[:-2])
    except ValueError:
        raise ValueError(
            f"{mname}: batch shape {A.shape[:-2]} does not broadcast with {vname}'s batch shape {x.shape[:-1]}"
        ) from None
    n = x.shape[-1]
    if L.ndim == 2:
        # one covariance for every vector: a single triangular solve with all vectors as columns
        u = solve_triangular(L, x.reshape(-1, n).T, lower=True, check_finite=False)
        q = np.einsum("ij,ij->j", u, u).reshape(x.shape[:-1])
    else:
        Lb = np.broadcast_to(L, batch + (n, n))
        xb = np.broadcast_to(x, batch + (n,))
        # L is lower-triangular; a batched general solve on it is exact and keeps every batch axis
        u = np.linalg.solve(Lb, xb[..., None])[..., 0]
        q = np.einsum("...i,...i->...", u, u)
    return float(q) if q.ndim == 0 else q


def nees(e, P):
    """Normalised Estimation Error Squared, ``NEES = e^T P^-1 e``.

    Parameters
    ----------
    e : array_like, shape (..., n)
        Estimation error ``x_true - x_est`` (state units), finite.
    P : array_like, shape (..., n, n)
        The filter's claimed error covariance (state units squared), symmetric positive definite.
        Batch axes of ``e`` and ``P`` broadcast (e.g. one P for many errors).

    Returns
    -------
    float for a single vector, else ndarray of the broadcast batch shape. Dimensionless; for an honest
    filter ~ chi2(n) with mean n.

    Examples
    --------
    >>> nees([0.3, -0.4], [[0.09, 0.0], [0.0, 0.04]])  # doctest: +ELLIPSIS
    5.0...
    >>> nees([0.5], [[0.0025]])  # Chapter 0's liar: a 0.5 m error against a claimed 0.05 m sigma
    100.0
    """
    return _mahalanobis_squared(e, P, "e", "P")


def nis(nu, S):
    """Normalised Innovation Squared, ``NIS = nu^T S^-1 nu``.

    Parameters
    ----------
    nu : array_like, shape (..., m)
        Innovation ``z - H x_pred`` (measurement units).
    S : array_like, shape (..., m, m)
        Predicted innovation covariance ``H P H^T + R``, symmetric positive definite.

    Returns
    -------
    float for a single innovation, else ndarray of the broadcast batch shape; ~ chi2(m) when honest,
    m being the measurement dimension.

    Examples
    --------
    >>> round(nis([1.2, -0.8], [[4.0, 1.0], [1.0, 2.0]]), 4)
    1.0514
    """
    return _mahalanobis_squared(nu, S, "nu", "S")


def nees_2x2_adjugate(e, P):
    """Teaching version of NEES for one 2-vector: invert the 2x2 by its adjugate, as done by hand.

    ``P^-1 = [[d, -b], [-c, a]] / (a d - b c)`` for ``P = [[a, b], [c, d]]``, then ``e . (P^-1 e)``.
    Fine for a hand check of a well-conditioned 2x2; use :func:`nees` for real work (it validates,
    batches, and uses a Cholesky solve).

    Parameters
    ----------
    e : array_like, shape (2,)
    P : array_like, shape (2, 2), symmetric positive definite

    Examples
    --------
    >>> round(nees_2x2_adjugate([0.3, -0.4], [[0.09, 0.02], [0.02, 0.04]]), 6)
    7.125
    """
    x = as_array(e, "e", ndim=1, last_dim=2)
    A, _ = check_covariance(P, "P", n=2)
    if A.ndim != 2:
        raise ValueError(f"P: expected one 2x2 matrix, got shape {A.shape}")
    a, b, c, d = A[0, 0], A[0, 1], A[1, 0], A[1, 1]
    det = a * d - b * c
    adj = np.array([[d, -b], [-c, a]])
    Pinv_e = adj @ x / det
    return float(x @ Pinv_e)


# --------------------------------------------------------------------------------------------------
# Chi-square bands and verdicts
# --------------------------------------------------------------------------------------------------
def chi2_band(dof, runs=1, confidence=0.95):
    """Two-sided band for the average of ``runs`` independent chi2(dof) statistics.

    Formula: ``(lo, hi) = chi2.ppf([a/2, 1 - a/2], runs * dof) / runs`` with ``a = 1 - confidence``.
    Use ``dof = n`` (state dimension) for NEES and ``dof = m`` (measurement dimension) for NIS;
    ``runs`` is the number of Monte Carlo runs averaged, or the window length of a windowed NIS.

    Returns
    -------
    (lo, hi) : tuple of float

    Examples
    --------
    >>> [round(b, 4) for b in chi2_band(2)]
    [0.0506, 7.3778]
    >>> [round(b, 4) for b in chi2_band(2, runs=100)]
    [1.6273, 2.4106]
    """
    k = check_count(dof, "dof", minimum=1)
    N = check_count(runs, "runs", minimum=1)
    c = check_probability(confidence, "confidence")
    a = 1.0 - c
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], N * k) / N
    return float(lo), float(hi)


def time_average_band(dof, runs, steps, tau=1.0, confidence=0.95):
    """Band for the time average, over ``steps`` steps, of ``runs``-run averaged chi2(dof) statistics.

    A campaign verdict often averages the per-step M-run average over T steps. That average has far
    less spread than one step's M-run average: it pools ``runs * steps`` chi2(dof) values, correlated
    in time within a run. With ``tau`` the integrated autocorrelation time of the per-run series
    (1 for white statistics), the pool counts as ``N_eff = runs * steps / tau`` independent values:

    ``(lo, hi) = chi2.ppf([a/2, 1 - a/2], N_eff * dof) / N_eff``, ``a = 1 - confidence``.

    ``chi2_band(dof, runs)`` (one step's band) is much wider: judging a time average against it is
    conservative (a value outside it is decisive, but a small bias inside it goes unnoticed).

    Examples
    --------
    >>> [round(b, 3) for b in time_average_band(2, runs=50, steps=350)]
    [1.97, 2.03]
    """
    k = check_count(dof, "dof", minimum=1)
    M = check_count(runs, "runs", minimum=1)
    T = check_count(steps, "steps", minimum=1)
    t = check_positive(tau, "tau")
    if t < 1.0 or t > T:
        raise ValueError(f"tau: expected an integrated autocorrelation time in [1, steps={T}], got {t!r}")
    c = check_probability(confidence, "confidence")
    a = 1.0 - c
    n_eff = M * T / t
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], n_eff * k) / n_eff
    return float(lo), float(hi)


def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    """The bounds sheet: ``{runs: chi2_band(dof, runs, confidence)}`` for each run count.

    >>> sheet = bounds_sheet(2)
    >>> [round(b, 3) for b in sheet[100]]
    [1.627, 2.411]
    """
    check_count(dof, "dof", minimum=1)
    if isinstance(run_counts, (str, bytes)) or not hasattr(run_counts, "__iter__"):
        raise ValueError(f"run_counts: expected a sequence of integers >= 1, got {run_counts!r}")
    counts = list(run_counts)
    if not counts:
        raise ValueError("run_counts: expected at least one run count, got an empty sequence")
    out = {}
    for r in counts:
        N = check_count(r, "run_counts", minimum=1)
        out[N] = chi2_band(dof, N, confidence)
    return out


def validation_gate(dof, p=0.99):
    """Per-measurement validation gate ``chi2.ppf(p, dof)``: reject a measurement whose NIS exceeds it.

    >>> round(validation_gate(1), 2), round(validation_gate(2), 2)
    (6.63, 9.21)
    """
    k = check_count(dof, "dof", minimum=1)
    q = check_probability(p, "p")
    return float(stats.chi2.ppf(q, k))


def consistency_verdict(average, dof, runs, confidence=0.95):
    """Classify a run- (or window-) averaged NEES/NIS against its chi-square band.

    Returns ``'overconfident'`` when ``average > hi`` (errors bigger than the claimed covariance allows:
    P or S too small), ``'underconfident'`` when ``average < lo`` (P or S inflated), else
    ``'consistent'`` (the band's edges count as inside).

    >>> consistency_verdict(7.1, dof=2, runs=50), consistency_verdict(0.4, dof=2, runs=100)
    ('overconfident', 'underconfident')
    """
    avg = check_positive(average, "average", allow_zero=True)
    lo, hi = chi2_band(dof, runs, confidence)
    if avg > hi:
        return "overconfident"
    if avg < lo:
        return "underconfident"
    return "consistent"


# --------------------------------------------------------------------------------------------------
# Online monitor
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MonitorStep(Record):
    """One :meth:`NISMonitor.update`: this step's ``nis``, the buffer's mean ``windowed``, the band
    ``lo``/``hi``, ``count`` in the buffer, ``steps`` since reset, ``full``, ``alarm``, ``gate`` and
    ``gated`` (this step's NIS above the gate)."""

    nis: float
    windowed: float
    lo: float
    hi: float
    count: int
    steps: int
    full: bool
    alarm: bool
    gate: float
    gated: bool


class NISMonitor:
    """Windowed-NIS health monitor: a ring buffer of the last ``window`` NIS values and their mean.

    Parameters
    ----------
    m : int
        Measurement dimension (the NIS degrees of freedom).
    window : int
        Number of most recent NIS values averaged (K). Short windows detect faults quickly but
        false-alarm more; long windows are calm but slow.
    confidence : float
        Two-sided confidence of the alarm band ``chi2_band(m, runs=window, confidence)``.
    gate_probability : float
        Probability of the per-measurement validation gate ``chi2.ppf(gate_probability, m)``.

    Notes
    -----
    Alarm policy (a decision, documented): the alarm is raised only once the buffer is **full**. The
    band ``[lo, hi]`` is the band of a ``window``-sample average; a half-filled buffer's mean has a wider
    spread, and judging it against the tight band would false-alarm on nearly every start-up (the very
    first honest sample, NIS 1.05 for the worked example, sits below lo = 1.627). Until then ``alarm``
    is False and ``full`` tells you the monitor is still warming up.

    ``update`` returns a :class:`MonitorStep` with ``nis`` (this step), ``windowed`` (mean of the buffer), ``lo``, ``hi``,
    ``count`` (values in the buffer), ``steps`` (updates since reset), ``full``, ``alarm`` (full and the
    windowed mean outside ``[lo, hi]``), ``gate`` and ``gated`` (this step's NIS above the gate).

    Examples
    --------
    >>> mon = NISMonitor(m=2)
    >>> r = mon.update([1.2, -0.8], [[4.0, 1.0], [1.0, 2.0]])
    >>> round(r.nis, 4), round(r.lo, 3), round(r.hi, 3), r.alarm
    (1.0514, 1.627, 2.411, False)
    """

    def __init__(self, m, window=100, confidence=0.95, gate_probability=0.99):
        self.m = check_count(m, "m", minimum=1)
        self.window = check_count(window, "window", minimum=1)
        self.confidence = check_probability(confidence, "confidence")
        self.lo, self.hi = chi2_band(self.m, self.window, self.confidence)
        self.gate = validation_gate(self.m, check_probability(gate_probability, "gate_probability"))
        self._buf = np.zeros(self.window)
        self.reset()

    def reset(self):
        """Empty the buffer (e.g. after a re-initialisation); the bounds are kept."""
        self._buf[:] = 0.0
        self._count = 0
        self._steps = 0

    @property
    def count(self):
        """Number of NIS values currently in the buffer (at most ``window``)."""
        return self._count

    @property
    def windowed(self):
        """Mean of the buffered NIS values (NaN before the first update)."""
        return float(np.mean(self._buf[: self._count])) if self._count else float("nan")

    def update(self, nu, S):
        """Add one innovation ``nu`` (m,) with its predicted covariance ``S`` (m, m); see the class doc."""
        x = as_array(nu, "nu", ndim=1, last_dim=self.m)
        A = as_array(S, "S", ndim=2)
        value = nis(x, A)
        self._buf[self._steps % self.window] = value
        self._steps += 1
        self._count = min(self._count + 1, self.window)
        win = self.windowed
        full = self._count == self.window
        return MonitorStep(nis=value, windowed=win, lo=self.lo, hi=self.hi, count=self._count,
                           steps=self._steps, full=full, alarm=bool(full and not (self.lo <= win <= self.hi)),
                           gate=self.gate, gated=bool(value > self.gate))


# --------------------------------------------------------------------------------------------------
# Innovation whiteness and bias
# --------------------------------------------------------------------------------------------------
def _innovation_matrix(innovations):
    x = as_array(innovations, "innovations", min_ndim=1)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"innovations: expected shape (N,) or (N, m), got shape {x.shape}")
    if x.shape[0] < 2:
        raise ValueError(f"innovations: expected at least 2 time steps, got {x.shape[0]}")
    return x


@dataclass(frozen=True, eq=False)
class Whiteness(Record):
    """:func:`innovation_autocorrelation`'s result: ``lags`` (K,), ``acf`` (K, m), ``bound``, ``outside``
    (m,), Ljung-Box ``q_stat`` and ``p_value`` (m,), ``white`` (m,) bool."""

    lags: np.ndarray
    acf: np.ndarray
    bound: float
    outside: np.ndarray
    q_stat: np.ndarray
    p_value: np.ndarray
    white: np.ndarray


@dataclass(frozen=True, eq=False)
class MeanTest(Record):
    """:func:`innovation_mean_test`'s result: ``mean``, ``se``, ``z``, ``p_value``, ``biased`` (each (m,)),
    ``n`` and ``method`` ('claimed' or 'sample')."""

    mean: np.ndarray
    se: np.ndarray
    z: np.ndarray
    p_value: np.ndarray
    biased: np.ndarray
    n: int
    method: str


def innovation_autocorrelation(innovations, max_lag, confidence=0.95):
    """Whiteness check: normalised autocorrelation of each innovation channel at lags 1..max_lag.

    Formula (per channel, the standard biased estimator, as ``statsmodels.tsa.stattools.acf``):
    ``r_k = sum_{t=0}^{N-1-k} d_t d_{t+k} / sum_t d_t^2`` with ``d = x - mean(x)``. For white noise each
    ``r_k`` is approximately N(0, 1/N), so ``bound = z_{1-a/2} / sqrt(N)`` (1.96/sqrt(N) at 95%).

    Verdict: with many lags, about 5% of a white sequence's ``r_k`` fall outside the bound by chance, so
    "every lag inside" would call most white streams coloured. ``white`` is therefore decided by the
    Ljung-Box portmanteau test over lags 1..max_lag, ``Q = N (N + 2) sum_k r_k^2 / (N - k) ~ chi2(max_lag)``:
    white when its p-value is at least ``1 - confidence``. The per-lag exceedances are reported too.

    Parameters
    ----------
    innovations : array_like, shape (N,) or (N, m)
        Innovation sequence in time order; a 1-D array is one channel.
    max_lag : int, 1 <= max_lag <= N - 1
    confidence : float in (0, 1)

    Returns
    -------
    Whiteness with ``lags`` (max_lag,), ``acf`` (max_lag, m), ``bound`` (float), ``outside`` (m,) count of
    lags beyond the bound, ``q_stat`` (m,), ``p_value`` (m,), ``white`` (m,) bool.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> res = innovation_autocorrelation(rng.normal(size=(500, 2)), max_lag=10)
    >>> res.acf.shape, round(res.bound, 4)
    ((10, 2), 0.0877)
    """
    x = _innovation_matrix(innovations)
    N = x.shape[0]
    K = check_count(max_lag, "max_lag", minimum=1, maximum=N - 1)
    c = check_probability(confidence, "confidence")
    d = x - x.mean(axis=0)
    denom = np.sum(d * d, axis=0)
    if np.any(denom <= 0):
        bad = np.flatnonzero(denom <= 0).tolist()
        raise ValueError(f"innovations: channel(s) {bad} are constant; autocorrelation is undefined")
    lags = np.arange(1, K + 1)
    acf = np.stack([np.sum(d[:-k] * d[k:], axis=0) for k in lags]) / denom
    bound = float(stats.norm.ppf(1.0 - (1.0 - c) / 2.0) / np.sqrt(N))
    q = N * (N + 2) * np.sum(acf**2 / (N - lags)[:, None], axis=0)
    p = stats.chi2.sf(q, K)
    return Whiteness(lags=lags, acf=acf, bound=bound, outside=np.count_nonzero(np.abs(acf) > bound, axis=0),
                     q_stat=q, p_value=p, white=p >= 1.0 - c)


def innovation_mean_test(innovations, S=None, confidence=0.95):
    """Bias check: is each innovation channel's mean zero?

    With ``S`` given (the filter's claim), the standard error of channel j's mean uses the claimed
    variances, assuming white innovations: ``se_j = sqrt(sum_t S_t[j, j]) / N``; ``z_j = mean_j / se_j``
    and a two-sided normal p-value. This tests the mean against what the filter *says* its innovations
    scatter by. Without ``S``, the sample standard deviation is used (``se_j = s_j / sqrt(N)``) with a
    Student-t p-value on N - 1 degrees of freedom - identical to ``scipy.stats.ttest_1samp``.

    ``biased_j`` is ``p_j < 1 - confidence``. With m channels each is tested separately at that level
    (no multiple-comparison correction).

    Parameters
    ----------
    innovations : array_like, shape (N,) or (N, m)
    S : array_like, shape (m, m) or (N, m, m), optional
        Predicted innovation covariance, one for all steps or one per step.
    confidence : float in (0, 1)

    Returns
    -------
    MeanTest with ``mean``, ``se``, ``z``, ``p_value`` (each (m,)), ``biased`` (m,) bool, ``n`` (N) and
    ``method`` (``'claimed'`` or ``'sample'``).

    Examples
    --------
    >>> r = innovation_mean_test([[0.1], [0.3], [0.2], [0.2]], S=[[0.04]])
    >>> round(float(r.mean[0]), 3), round(float(r.z[0]), 3)
    (0.2, 2.0)
    """
    x = _innovation_matrix(innovations)
    N, m = x.shape
    c = check_probability(confidence, "confidence")
    mean = x.mean(axis=0)
    if S is not None:
        A, _ = check_covariance(S, "S", n=m)
        if A.ndim == 2:
            var_sum = N * np.diag(A)
        elif A.ndim == 3 and A.shape[0] == N:
            var_sum = np.einsum("tjj->j", A)
        else:
            raise ValueError(f"S: expected shape ({m}, {m}) or ({N}, {m}, {m}), got {A.shape}")
        se = np.sqrt(var_sum) / N
        z = mean / se
        p = 2.0 * stats.norm.sf(np.abs(z))
        method = "claimed"
    else:
        s = x.std(axis=0, ddof=1)
        if np.any(s <= 0):
            bad = np.flatnonzero(s <= 0).tolist()
            raise ValueError(f"innovations: channel(s) {bad} are constant; pass S to test against the claim")
        se = s / np.sqrt(N)
        z = mean / se
        p = 2.0 * stats.t.sf(np.abs(z), N - 1)
        method = "sample"
    return MeanTest(mean=mean, se=se, z=z, p_value=p, biased=p < 1.0 - c, n=int(N), method=method)
