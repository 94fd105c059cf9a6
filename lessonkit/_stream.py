"""The streamed result of a campaign: per-step sums that add across chunks, and what they summarise (internal).

:func:`lessonkit.run_filter_campaign` with ``stream=True`` folds :func:`chunk_sums` of each chunk with
:func:`add_sums`, in chunk order, and :func:`streamed_result` turns the total into a
:class:`StreamedCampaign` (public through :mod:`lessonkit.campaign`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from scipy import stats

from . import _timeseries

#: NEES/NIS histogram bin edges, in units of the degrees of freedom (value / dof); the last bin is open
HIST_EDGES = np.concatenate([np.linspace(0.0, 5.0, 51), [np.inf]])


def chunk_sums(a, confidence):
    """Per-time-step sums of one chunk (they add across chunks): moments, NEES/NIS, coverage, histograms."""
    e, n = a["errors"], a["errors"].shape[-1]
    q_nees = stats.chi2.ppf(confidence, n)
    s = {
        "count": np.full(e.shape[1], e.shape[0], dtype=np.int64),
        "e_sum": e.sum(axis=0),                                   # (T, n)
        "ee_sum": np.einsum("mti,mtj->tij", e, e),                # (T, n, n)
        "P_sum": a["P"].sum(axis=0),                              # (T, n, n)
        "nees_sum": a["nees"].sum(axis=0),
        "nees_inside": (a["nees"] <= q_nees).sum(axis=0),
        "nees_hist": hist_counts(a["nees"] / n),
        "nees_lags": _timeseries.lag_sums(a["nees"], _timeseries.max_lag(e.shape[1])),
    }
    if a["nis"] is not None:
        m = a["innovations"].shape[-1]
        ok = np.isfinite(a["nis"])
        s["nis_count"] = ok.sum(axis=0)
        s["nis_sum"] = np.where(ok, a["nis"], 0.0).sum(axis=0)
        s["nis_inside"] = (np.where(ok, a["nis"], np.inf) <= stats.chi2.ppf(confidence, m)).sum(axis=0)
        s["nis_hist"] = hist_counts(np.where(ok, a["nis"] / m, np.nan))
        s["nis_lags"] = _timeseries.lag_sums(a["nis"], _timeseries.max_lag(e.shape[1]))
        s["m"] = m
    return s


def hist_counts(v):
    """Counts (T, bins) of v (M, T) over HIST_EDGES; NaN is not counted."""
    idx = np.searchsorted(HIST_EDGES, v, side="right") - 1
    T, B = v.shape[1], len(HIST_EDGES) - 1
    out = np.zeros((T, B), dtype=np.int64)
    ok = np.isfinite(v)
    t = np.broadcast_to(np.arange(T), v.shape)
    np.add.at(out, (t[ok], np.clip(idx[ok], 0, B - 1)), 1)
    return out


def add_sums(acc, s):
    if acc is None:
        return dict(s)
    for k, v in s.items():
        if k != "m":
            acc[k] = acc[k] + v
    return acc



# --------------------------------------------------------------------------------------------------
# the streamed result
# --------------------------------------------------------------------------------------------------
@dataclass
class StreamedCampaign(_timeseries.TimeAverageVerdicts):
    """Per-time-step summaries of a campaign too big to hold (``run_filter_campaign(..., stream=True)``).

    All arrays have time as their first axis (T steps), n states, m measurement components:
    ``nees_mean`` and ``nis_mean`` (T,) (``nis_mean`` is None when the filter exposes no innovations);
    ``nis_count`` (T,) the measurements present per step; ``rmse`` (T,) over ``rmse_axes`` (all state
    components unless given: mixed units add as numbers); ``rmse_per_axis`` (T, n); ``mean_error``
    (T, n); ``empirical_covariance`` (T, n, n) (about the mean, ddof 1) and ``predicted_covariance``
    (T, n, n) (the mean of P); ``nees_coverage`` and ``nis_coverage`` (T,), the fraction of runs inside
    the ``confidence`` quantile; ``nees_hist`` and ``nis_hist`` (T, bins), counts of NEES/n (NIS/m)
    over :data:`HIST_EDGES`; ``nees_lags``/``nis_lags`` the lagged sums of the per-run series
    (:mod:`lessonkit._timeseries`); ``runs``, ``n``, ``m``.

    Verdicts: :meth:`verdict`, :meth:`time_averaged`, :meth:`integrated_autocorrelation`,
    :meth:`time_average_band` and ``verdict(..., per_step=True)`` work as on
    :class:`~lessonkit.CampaignResult` and give the same answers on the same campaign: the streamed
    sums carry the per-step means and counts, and the lagged products of each run's series up to
    lag ``min(T - 1, 100)``, from which the time correlation is recovered exactly. What a stream cannot
    do: anything per run (per-run RMSE, paired differences between filters, the NEES of a subset of
    the state, percentile bands of the error), or a lag beyond the kept ones.
    """

    runs: int
    n: int
    m: int
    confidence: float
    rmse_axes: tuple
    nees_mean: np.ndarray
    nis_mean: np.ndarray
    rmse: np.ndarray
    rmse_per_axis: np.ndarray
    mean_error: np.ndarray
    empirical_covariance: np.ndarray
    predicted_covariance: np.ndarray
    nees_coverage: np.ndarray
    nis_coverage: np.ndarray
    nees_hist: np.ndarray
    nis_hist: np.ndarray
    nis_count: Optional[np.ndarray] = None
    nees_lags: Optional[np.ndarray] = field(default=None, repr=False)
    nis_lags: Optional[np.ndarray] = field(default=None, repr=False)
    config: dict = field(default_factory=dict)

    @property
    def steps(self):
        return self.nees_mean.shape[0]

    def _dof(self, statistic):
        if statistic == "nees":
            return self.n
        if statistic == "nis":
            if self.nis_mean is None:
                raise ValueError("statistic: 'nis' needs a filter that exposes its innovations y and S")
            return self.m
        raise ValueError(f"statistic: expected 'nees' or 'nis', got {statistic!r}")

    def _series(self, statistic):
        return self.nees_mean if statistic == "nees" else self.nis_mean

    def _counts(self, statistic):
        return np.full(self.steps, self.runs) if statistic == "nees" else self.nis_count

    def _lag_sums(self, statistic):
        return self.nees_lags if statistic == "nees" else self.nis_lags

    def band(self, statistic="nees", confidence=0.95):
        """Two-sided band of one step's ``runs``-run average: ``chi2.ppf([a/2, 1-a/2], runs*dof) / runs``."""
        from .consistency import chi2_band

        return chi2_band(self._dof(statistic), runs=self.runs, confidence=confidence)


def streamed_result(acc, runs, n, confidence, rmse_axes, config):
    cnt = acc["count"].astype(float)
    mean_e = acc["e_sum"] / cnt[:, None]
    msq = np.einsum("tii->ti", acc["ee_sum"]) / cnt[:, None]
    axes = tuple(range(n)) if rmse_axes is None else tuple(rmse_axes)
    cov = (acc["ee_sum"] - cnt[:, None, None] * mean_e[:, :, None] * mean_e[:, None, :]) / np.maximum(cnt - 1, 1)[:, None, None]
    has_nis = "nis_sum" in acc
    nis_cnt = acc.get("nis_count", np.zeros_like(acc["count"])).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        nis_mean = acc["nis_sum"] / nis_cnt if has_nis else None
        nis_cov = acc["nis_inside"] / nis_cnt if has_nis else None
    return StreamedCampaign(
        runs=runs, n=n, m=acc.get("m", 0), confidence=confidence, rmse_axes=axes,
        nees_mean=acc["nees_sum"] / cnt, nis_mean=nis_mean,
        rmse=np.sqrt(msq[:, list(axes)].sum(axis=1)), rmse_per_axis=np.sqrt(msq), mean_error=mean_e,
        empirical_covariance=cov, predicted_covariance=acc["P_sum"] / cnt[:, None, None],
        nees_coverage=acc["nees_inside"] / cnt, nis_coverage=nis_cov,
        nees_hist=acc["nees_hist"], nis_hist=acc.get("nis_hist"),
        nis_count=acc["nis_count"] if has_nis else None, nees_lags=acc["nees_lags"],
        nis_lags=acc.get("nis_lags"), config=config)
