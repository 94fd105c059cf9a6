"""Time correlation of a campaign's per-run NEES/NIS series, from sums that add across chunks (internal).

Both campaign results judge a time average with it: :class:`lessonkit.CampaignResult` computes the sums
from its (M, T) arrays, :class:`lessonkit.StreamedCampaign` adds them up chunk by chunk, and both then
call the same functions, so the two verdicts agree.

The sums, for lags ``l = 0..L`` and steps ``t`` (pairs ``(t, t + l)`` of one run; ``w`` marks values
present, a missing measurement's NIS is NaN)::

    S[t, l] = sum_i w_it x_it w_i,t+l x_i,t+l     A[t, l] = sum_i w_it x_it w_i,t+l
    B[t, l] = sum_i w_it w_i,t+l x_i,t+l          N[t, l] = sum_i w_it w_i,t+l

From them, with the per-step mean over runs ``mu_t = A[t, 0] / N[t, 0]`` (which removes the transient's
time-varying mean), the pooled autocovariance over steps ``t >= start`` is exact::

    gamma(l) = sum_t (S - mu_t+l A - mu_t B + N mu_t mu_t+l)[t, l] / sum_t N[t, l],  rho(l) = gamma(l) / gamma(0)
"""
from __future__ import annotations

import numpy as np
from scipy import stats

#: the largest lag whose sums are kept (a window of 5 tau needs tau <= 20 to close inside it)
MAX_LAG = 100

#: Sokal's window constant: the sum stops at the first lag W with W >= C * tau(W)
SOKAL_C = 5.0


def max_lag(steps):
    """The number of lags kept for a ``steps``-long series: ``min(steps - 1, MAX_LAG)``."""
    return int(min(max(steps - 1, 0), MAX_LAG))


def lag_sums(x, lags):
    """The sums ``(S, A, B, N)`` of the module doc as one array (4, T, lags + 1); ``x`` is (M, T), NaN missing."""
    x = np.asarray(x, dtype=float)
    M, T = x.shape
    w = np.isfinite(x)
    wx = np.where(w, x, 0.0)
    wf = w.astype(float)
    out = np.zeros((4, T, lags + 1))
    for lag in range(lags + 1):
        a, b, wa, wb = wx[:, :T - lag], wx[:, lag:], wf[:, :T - lag], wf[:, lag:]
        out[0, :T - lag, lag] = np.einsum("it,it->t", a, b)
        out[1, :T - lag, lag] = np.einsum("it,it->t", a, wb)
        out[2, :T - lag, lag] = np.einsum("it,it->t", wa, b)
        out[3, :T - lag, lag] = np.einsum("it,it->t", wa, wb)
    return out


def autocorrelation(sums, start=0):
    """Pooled autocorrelation ``rho(l)``, l = 0..L, of the per-run series from step ``start`` on (NaN if flat)."""
    S, A, B, N = sums
    T, L1 = S.shape
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(N[:, 0] > 0, A[:, 0] / np.maximum(N[:, 0], 1), 0.0)
    gamma = np.full(L1, np.nan)
    for lag in range(min(L1, T - start)):
        t = slice(start, T - lag)
        mt, ml = mu[start:T - lag], mu[start + lag:T]
        num = S[t, lag] - ml * A[t, lag] - mt * B[t, lag] + N[t, lag] * mt * ml
        cnt = N[t, lag].sum()
        if cnt > 0:
            gamma[lag] = num.sum() / cnt
    if not np.isfinite(gamma[0]) or gamma[0] <= 0:
        return np.full(L1, np.nan)
    return gamma / gamma[0]


def integrated_time(rho):
    """``(tau, window)``: ``tau = 1 + 2 sum_{l=1}^{W} rho(l)`` with Sokal's automatic window.

    W is the first lag with ``W >= SOKAL_C * tau(W)`` (the window that balances the truncation bias of
    stopping early against the noise of summing many small, noisy lags; as in emcee's
    ``integrated_time``); when no lag within the kept ones satisfies it, the last kept lag is used."""
    r = np.asarray(rho, dtype=float)
    r = r[np.isfinite(r)]
    if r.size <= 1:
        return 1.0, 0
    taus = 2.0 * np.cumsum(r) - 1.0            # taus[W] = 1 + 2 sum_{l=1}^{W} rho(l)
    ok = np.arange(r.size) >= SOKAL_C * taus
    ok[0] = False
    W = int(np.argmax(ok)) if np.any(ok) else r.size - 1
    return float(taus[W]), W


def band(dof, values, tau, confidence):
    """The band of a time average of ``values`` pooled chi2(dof) values with autocorrelation time ``tau``.

    ``N_eff = values / max(tau, 1)`` (an anti-correlated series is judged as a white one: conservative);
    ``chi2.ppf([a/2, 1 - a/2], N_eff dof) / N_eff`` (= :func:`lessonkit.time_average_band`)."""
    from .consistency import time_average_band

    t = float(min(max(tau, 1.0), values))
    return time_average_band(dof, runs=1, steps=int(values), tau=t, confidence=confidence)


def classify(value, lo, hi):
    """``'overconfident'`` above ``hi``, ``'underconfident'`` below ``lo``, else ``'consistent'`` (edges inside)."""
    if value > hi:
        return "overconfident"
    if value < lo:
        return "underconfident"
    return "consistent"


def per_step_verdicts(means, counts, dof, confidence):
    """Per-step verdicts of the run-averaged statistic against ``chi2_band(dof, count_k)``; 'no data' if none."""
    a = 1.0 - confidence
    out = np.full(len(means), "no data", dtype="<U14")
    c = np.asarray(counts, dtype=float)
    have = c > 0
    lo = np.where(have, stats.chi2.ppf(a / 2.0, np.maximum(c, 1) * dof) / np.maximum(c, 1), np.nan)
    hi = np.where(have, stats.chi2.ppf(1.0 - a / 2.0, np.maximum(c, 1) * dof) / np.maximum(c, 1), np.nan)
    m = np.asarray(means, dtype=float)
    out[have] = "consistent"
    out[have & (m > hi)] = "overconfident"
    out[have & (m < lo)] = "underconfident"
    return out


class TimeAverageVerdicts:
    """The time-average judgement shared by :class:`~lessonkit.CampaignResult` and
    :class:`~lessonkit.StreamedCampaign`. A subclass provides ``runs``, ``steps``, ``_dof(statistic)``,
    ``_series(statistic)`` (the per-step run average, (T,)), ``_counts(statistic)`` (values per step,
    (T,)) and ``_lag_sums(statistic)`` (the sums of :func:`lag_sums`)."""

    def _start(self, start):
        from ._validate import check_count

        return check_count(start, "start", minimum=0, maximum=self.steps - 1)

    def time_averaged(self, statistic="nees", start=0):
        """Mean over steps ``k >= start`` of the run-averaged statistic (a scalar; honest ~ n or m)."""
        self._dof(statistic)
        k0 = self._start(start)
        a = self._series(statistic)[k0:]
        if not np.any(np.isfinite(a)):
            raise ValueError(f"statistic: no {statistic.upper()} values from step {k0} on (every measurement missing)")
        return float(np.nanmean(a))

    def integrated_autocorrelation(self, statistic="nees", start=0):
        """Integrated autocorrelation time ``tau`` of the per-run NEES (or NIS) series from step ``start`` on.

        ``tau = 1 + 2 sum_{l=1}^{W} rho(l)``: ``rho`` is the autocorrelation pooled over runs (each step
        centred on its mean across runs, so a transient's changing mean is not read as correlation),
        and the window W is Sokal's automatic one, the first lag with ``W >= 5 tau(W)`` (lags up to
        ``min(T - 1, 100)`` are kept). Pooling over M runs makes ``rho`` about sqrt(M) times less noisy
        than one run's. A white series has tau ~ 1; a campaign's time average counts as
        ``runs * steps / tau`` independent values.
        """
        self._dof(statistic)
        k0 = self._start(start)
        tau, _ = integrated_time(autocorrelation(self._lag_sums(statistic), k0))
        return tau

    def time_average_band(self, statistic="nees", confidence=0.95, start=0):
        """The band of :meth:`time_averaged`: ``time_average_band(d, M, T - start, tau)`` with tau from
        :meth:`integrated_autocorrelation` (taken as 1 when below 1: an anti-correlated series is judged
        as a white one, which is conservative). With missing measurements the pool is the NIS values
        present."""
        from ._validate import check_probability

        d = self._dof(statistic)
        c = check_probability(confidence, "confidence")
        k0 = self._start(start)
        values = int(np.sum(self._counts(statistic)[k0:]))
        if values < 1:
            raise ValueError(f"statistic: no {statistic.upper()} values from step {k0} on (every measurement missing)")
        return band(d, values, self.integrated_autocorrelation(statistic, k0), c)

    def verdict(self, statistic="nees", confidence=0.95, start=0, per_step=False):
        """``'consistent'``, ``'overconfident'`` or ``'underconfident'``.

        Default: the time average over steps ``k >= start`` of the run-averaged statistic against the
        time average's own band (:meth:`time_average_band`, the time correlation accounted for).
        ``per_step=True``: an array (T - start,) of verdicts, step k's M-run average against
        ``chi2_band(d, M)`` (for NIS, M = the measurements present at k; ``'no data'`` when none), as
        Chapter 2 judges: across runs, one step at a time. About ``1 - confidence`` of an honest
        filter's steps fall outside by chance.
        """
        from ._validate import check_probability

        c = check_probability(confidence, "confidence")
        d = self._dof(statistic)
        k0 = self._start(start)
        if per_step:
            return per_step_verdicts(self._series(statistic)[k0:], self._counts(statistic)[k0:], d, c)
        lo, hi = self.time_average_band(statistic, c, k0)
        return classify(self.time_averaged(statistic, k0), lo, hi)

