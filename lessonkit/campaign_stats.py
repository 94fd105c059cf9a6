"""Chapter 5's statistics: what turns a campaign into evidence, and the result object they work on.

:class:`CampaignResult` holds everything a campaign logged (see :func:`lessonkit.run_campaign`); its
methods call the functions below: RMSE bands over runs, empirical vs predicted covariance, confidence
intervals on MSE and RMSE, how many runs a target interval needs, paired comparisons.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from typing import Optional

from . import _timeseries, sim
from ._records import Record
from ._validate import as_array, check_count, check_positive, two_sided_z

__all__ = [
    "CampaignResult",
    "CampaignSummary",
    "Overlay",
    "MseInterval",
    "PairedDifference",
    "VarianceRatio",
    "RmseBand",
    "rmse_band",
    "empirical_covariance",
    "mse_confidence_interval",
    "runs_for_ci_width",
    "paired_difference",
    "paired_variance",
    "variance_ratio",
]


@dataclass(frozen=True, eq=False)
class CampaignSummary(Record):
    """Headline numbers of a campaign (:meth:`CampaignResult.summary`), plain floats and strings.

    ``nees``/``nis``: the time average over steps ``k >= start`` of the run-averaged statistic;
    ``nees_verdict``/``nis_verdict``: judged against ``nees_time_band``/``nis_time_band``, the band of
    that time average (tau ``nees_tau``/``nis_tau`` accounted for); ``nees_band``/``nis_band``: one
    step's M-run band ``chi2_band(d, M)`` (the per-step judgement's). ``rmse`` over the chosen axes
    and steps; ``rejected_fraction`` of the measurements (gate or missing). NEES fields are None
    without truth, NIS fields without innovations.
    """

    runs: int
    steps: int
    nees: Optional[float]
    nees_band: Optional[tuple]
    nees_time_band: Optional[tuple]
    nees_tau: Optional[float]
    nees_verdict: Optional[str]
    nis: Optional[float]
    nis_band: Optional[tuple]
    nis_time_band: Optional[tuple]
    nis_tau: Optional[float]
    nis_verdict: Optional[str]
    rmse: Optional[float]
    rejected_fraction: float


@dataclass(frozen=True, eq=False)
class Overlay(Record):
    """The consistency overlay at one step (:meth:`CampaignResult.overlay`): ``errors`` (M, k),
    ``predicted`` and ``empirical`` covariances (k, k), per-axis ``ratio`` and ``sigma_factor`` (see
    :func:`variance_ratio`), and ``nees_average``, the M-run average NEES at that step."""

    errors: np.ndarray
    predicted: np.ndarray
    empirical: np.ndarray
    ratio: np.ndarray
    sigma_factor: np.ndarray
    nees_average: float


@dataclass(eq=False)
class CampaignResult(_timeseries.TimeAverageVerdicts):
    """Everything a campaign logged. Shapes: M runs, T steps, n states, m measurement components.

    Arrays: ``truth``, ``estimates``, ``errors`` (= truth - estimates) (M, T, n); ``P`` (M, T, n, n);
    ``nees`` (M, T); ``measurements``, ``innovations`` (M, T, m); ``S`` (M, T, m, m); ``nis`` (M, T);
    ``accepted`` (M, T) bool. Missing measurements give NaN innovations and NIS. When
    ``shared_covariance`` is True, ``P`` and ``S`` are read-only broadcast views of one (T, ...)
    sequence. The arrays are (M, T, ...) views of time-major buffers (not C-contiguous; copy with
    ``np.ascontiguousarray`` if a run-major layout matters). ``config`` records the true and assumed noise, P0, the initial-error covariance, the gate
    and the seed.
    """

    truth: np.ndarray
    estimates: np.ndarray
    measurements: np.ndarray
    errors: np.ndarray
    P: np.ndarray
    nees: np.ndarray
    innovations: np.ndarray
    S: np.ndarray
    nis: np.ndarray
    accepted: np.ndarray
    shared_covariance: bool
    config: dict = field(default_factory=dict)

    def __repr__(self):
        kind = "shared" if self.shared_covariance else "per-run"
        gate = self.config.get("gate")
        return (f"CampaignResult(runs={self.runs}, steps={self.steps}, n={self.n}, m={self.m}, "
                f"covariance={kind}, gate={gate!r}, seed={self.config.get('seed')!r})")

    def summary(self, confidence=0.95, start=0, axes=None):
        """Headline numbers: time-averaged NEES/NIS with their bands and verdicts, and the RMSE.

        ``axes`` restricts the RMSE to some components (e.g. ``sim.POSITION_AXES``); ``start`` skips an
        initial transient. Returns a :class:`CampaignSummary` (plain floats and strings, handy for
        glueing into prose).
        """
        out = {"runs": self.runs, "steps": self.steps}
        for stat in ("nees", "nis"):
            if getattr(self, stat) is None:
                out.update({stat: None, f"{stat}_band": None, f"{stat}_time_band": None, f"{stat}_tau": None,
                            f"{stat}_verdict": None})
                continue
            out[stat] = self.time_averaged(stat, start)
            out[f"{stat}_band"] = self.band(stat, confidence)
            out[f"{stat}_time_band"] = self.time_average_band(stat, confidence, start)
            out[f"{stat}_tau"] = self.integrated_autocorrelation(stat, start)
            out[f"{stat}_verdict"] = self.verdict(stat, confidence, start)
        out["rmse"] = None
        if self.errors is not None:
            e = self._axes(axes)[:, start:, :]
            out["rmse"] = float(np.sqrt(np.einsum("mtj,mtj->", e, e) / (e.shape[0] * e.shape[1])))
        out["rejected_fraction"] = float(1.0 - self.accepted.mean()) if self.accepted is not None else float("nan")
        return CampaignSummary(**out)

    @property
    def runs(self):
        return self.estimates.shape[0]

    @property
    def steps(self):
        return self.estimates.shape[1]

    @property
    def n(self):
        return self.estimates.shape[2]

    @property
    def m(self):
        return self.innovations.shape[2]

    # -- consistency -------------------------------------------------------------------------------
    def average_nees(self):
        """Run-averaged NEES per step, ``mean_i NEES[i, k]``, shape (T,). Honest: ~ chi2(M n)/M."""
        return self.nees.mean(axis=0)

    def average_nis(self):
        """Run-averaged NIS per step over the measurements present, shape (T,) (NaN if none present).

        Rejected measurements are included (their NIS is what the gate saw)."""
        present = np.isfinite(self.nis)
        cnt = present.sum(axis=0)
        tot = np.where(present, self.nis, 0.0).sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)

    def band(self, statistic="nees", confidence=0.95):
        """One step's chi-square band of an M-run average: ``chi2.ppf([a/2, 1-a/2], M d) / M``, d = n or m."""
        from .consistency import chi2_band
        return chi2_band(self._dof(statistic), runs=self.runs, confidence=confidence)

    def _dof(self, statistic):
        if statistic == "nees":
            if self.nees is None:
                raise ValueError("statistic: 'nees' needs the truth (this campaign has none)")
            return self.n
        if statistic == "nis":
            if self.nis is None:
                raise ValueError("statistic: 'nis' needs a filter that exposes its innovations y and S")
            return self.m
        raise ValueError(f"statistic: expected 'nees' or 'nis', got {statistic!r}")

    def _series(self, statistic):
        return self.average_nees() if statistic == "nees" else self.average_nis()

    def _counts(self, statistic):
        if statistic == "nees":
            return np.full(self.steps, self.runs)
        return np.isfinite(self.nis).sum(axis=0)

    def _lag_sums(self, statistic):
        x = self.nees if statistic == "nees" else self.nis
        return _timeseries.lag_sums(x, _timeseries.max_lag(self.steps))

    def fraction_inside(self, statistic="nees", confidence=0.95, start=0):
        """Fraction of steps whose run-averaged statistic lies inside its M-run band (honest ~ confidence)."""
        lo, hi = self.band(statistic, confidence)
        k0 = check_count(start, "start", minimum=0, maximum=self.steps - 1)
        a = self._series(statistic)[k0:]
        a = a[np.isfinite(a)]
        return float(np.mean((a >= lo) & (a <= hi)))

    # time_averaged, integrated_autocorrelation, time_average_band and verdict(..., per_step) come from
    # lessonkit._timeseries.TimeAverageVerdicts, shared with StreamedCampaign

    # -- accuracy --------------------------------------------------------------------------------------
    def _axes(self, axes):
        if axes is None:
            return self.errors
        return self.errors[..., list(axes)]

    def rmse_band(self, percentiles=(5, 50, 95), axes=None):
        """:func:`rmse_band` of the errors restricted to ``axes`` (e.g. ``sim.POSITION_AXES``)."""
        return rmse_band(self._axes(axes), percentiles)

    def squared_error(self, step=-1, axes=None):
        """Per-run squared error norm at one step, shape (M,) (e.g. terminal MSE samples)."""
        e = self._axes(axes)[:, step, :]
        return np.einsum("ij,ij->i", e, e)

    def per_run_rmse(self, axes=None, start=0):
        """Per-run RMSE over steps ``k >= start``: ``sqrt(mean_k |e_k|^2)``, shape (M,)."""
        e = self._axes(axes)[:, start:, :]
        return np.sqrt(np.einsum("mtj,mtj->m", e, e) / e.shape[1])

    def empirical_covariance(self, step, axes=None):
        """Sample covariance of the M error vectors at ``step`` (see :func:`empirical_covariance`)."""
        return empirical_covariance(self._axes(axes)[:, step, :])

    def predicted_covariance(self, step, axes=None):
        """The filter's claimed covariance at ``step``, averaged over runs (shared P: exactly P_k)."""
        P = self.P[0, step] if self.shared_covariance else self.P[:, step].mean(axis=0)
        if axes is not None:
            ix = list(axes)
            P = P[np.ix_(ix, ix)]
        return np.array(P)

    def overlay(self, step, axes=sim.POSITION_AXES):
        """The consistency overlay at one step: the cloud of errors across runs with the filter's
        predicted covariance and the cloud's empirical covariance (default: the two positions).

        Returns an :class:`Overlay`.
        """
        emp = self.empirical_covariance(step, axes)
        pred = self.predicted_covariance(step, axes)
        vr = variance_ratio(np.diag(emp), np.diag(pred))
        return Overlay(errors=np.array(self._axes(axes)[:, step, :]), predicted=pred, empirical=emp,
                       ratio=vr.ratio, sigma_factor=vr.sigma_factor, nees_average=float(self.nees[:, step].mean()))

    def variance_ratio(self, step, axes=None):
        """:func:`variance_ratio` of empirical vs predicted per-axis variance at ``step``."""
        return variance_ratio(np.diag(self.empirical_covariance(step, axes)),
                              np.diag(self.predicted_covariance(step, axes)))


@dataclass(frozen=True)
class RmseBand:
    """Per-step error spread over runs: ``bands[i]`` is the ``percentiles[i]``-th percentile of the error
    norm ``|e_k|`` across runs (T,); ``rmse`` is ``sqrt(mean_runs |e_k|^2)`` (T,)."""

    percentiles: tuple
    bands: np.ndarray
    rmse: np.ndarray

    @property
    def lo(self):
        """The lowest percentile's curve (the band's lower edge), (T,)."""
        return self.bands[int(np.argmin(self.percentiles))]

    @property
    def hi(self):
        """The highest percentile's curve (the band's upper edge), (T,)."""
        return self.bands[int(np.argmax(self.percentiles))]

    @property
    def median(self):
        """The 50th-percentile curve, (T,) (AttributeError when 50 was not computed)."""
        try:
            return self[50]
        except KeyError:
            raise AttributeError("median: the 50th percentile was not computed") from None

    def __getitem__(self, p):
        """``band[50]`` -> the median curve; ``band["rmse"]`` (or "lo", "median", "hi") by name."""
        if isinstance(p, str):
            if p in ("rmse", "lo", "median", "hi", "bands", "percentiles"):
                try:
                    return getattr(self, p)
                except AttributeError as exc:
                    raise KeyError(str(exc)) from None
            raise KeyError(f"{p!r}: expected a computed percentile or one of rmse, lo, median, hi")
        for q, row in zip(self.percentiles, self.bands):
            if q == p:
                return row
        raise KeyError(f"percentile {p!r} not computed; have {self.percentiles}")


@dataclass(frozen=True)
class MseInterval(Record):
    """:func:`mse_confidence_interval`'s result: ``mse``, its across-run ``s`` and standard error ``se``,
    ``mse_ci`` (lo, hi), ``rmse`` and ``rmse_ci``, ``runs`` and the normal quantile ``z``."""

    mse: float
    s: float
    se: float
    mse_ci: tuple
    rmse: float
    rmse_ci: tuple
    runs: int
    z: float


@dataclass(frozen=True)
class PairedDifference(Record):
    """:func:`paired_difference`'s result (see there for the formulas)."""

    mean_difference: float
    ci: tuple
    se_paired: float
    ci_unpaired: tuple
    se_unpaired: float
    var_a: float
    var_b: float
    cov_ab: float
    rho: float
    var_paired: float
    var_unpaired: float
    variance_reduction: float
    runs: int


@dataclass(frozen=True, eq=False)
class VarianceRatio(Record):
    """:func:`variance_ratio`'s result: ``ratio`` = empirical / predicted variance and ``sigma_factor`` =
    its square root (floats for scalar input, else (n,) arrays)."""

    ratio: object
    sigma_factor: object


def rmse_band(errors, percentiles=(5, 50, 95)):
    """The RMSE-over-time band of a campaign.

    ``norm[i, k] = |e[i, k, :]|``; ``bands[j, k] = percentile_j over runs i of norm[i, k]``;
    ``rmse[k] = sqrt(mean_i norm[i, k]^2)``. Pass only components that share a unit (e.g. positions).

    Parameters
    ----------
    errors : array_like (M, T, n), or (M, T) for a scalar error.
    percentiles : sequence of numbers in [0, 100].

    Returns
    -------
    RmseBand with ``bands`` (len(percentiles), T) and ``rmse`` (T,), in the errors' unit.

    Examples
    --------
    >>> e = np.array([[[3.0, 4.0]], [[0.0, 0.0]]])          # 2 runs, 1 step: norms 5 and 0
    >>> b = rmse_band(e, percentiles=(50,))
    >>> float(b[50][0]), round(float(b.rmse[0]), 4)          # median 2.5, RMSE sqrt(25/2)
    (2.5, 3.5355)
    """
    E = as_array(errors, "errors", min_ndim=2)
    if E.ndim > 3:
        raise ValueError(f"errors: expected shape (M, T, n) or (M, T), got {E.shape}")
    norms = np.abs(E) if E.ndim == 2 else np.sqrt(np.einsum("mtj,mtj->mt", E, E))
    p = as_array(percentiles, "percentiles", ndim=1)
    if np.any((p < 0) | (p > 100)):
        raise ValueError(f"percentiles: expected values in [0, 100], got {p.tolist()}")
    bands = np.percentile(norms, p, axis=0)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    return RmseBand(percentiles=tuple(np.asarray(percentiles).tolist()), bands=bands, rmse=rmse)


def empirical_covariance(errors_at_t):
    """Unbiased sample covariance of M error vectors: ``C = sum_i (e_i - mean)(e_i - mean)^T / (M - 1)``.

    Parameters
    ----------
    errors_at_t : array_like (M, n), M >= 2: the errors of every run at one step (state units).

    Returns
    -------
    ndarray (n, n), state units squared. Equals ``np.cov(errors_at_t, rowvar=False)``.

    Examples
    --------
    >>> empirical_covariance([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]]).tolist()
    [[0.6666666666666666, 0.0], [0.0, 2.6666666666666665]]
    """
    E = as_array(errors_at_t, "errors_at_t", ndim=2)
    M = E.shape[0]
    if M < 2:
        raise ValueError(f"errors_at_t: expected at least 2 runs (rows) for a sample covariance, got {M}")
    D = E - E.mean(axis=0)
    return D.T @ D / (M - 1)


def mse_confidence_interval(squared_errors, confidence=0.95):
    """Normal-approximation confidence interval on a campaign's MSE, and the RMSE interval it implies.

    ``mse = mean(sq)``, ``s = std(sq, ddof=1)``, ``se = s / sqrt(M)``, ``mse_ci = mse -/+ z se`` with
    ``z = Phi^-1((1 + confidence) / 2)`` (1.96 at 95%). RMSE: ``sqrt(mse)`` and the square roots of the
    endpoints (sqrt is monotone, so coverage carries over; a negative lower end is clipped to 0).

    Parameters
    ----------
    squared_errors : array_like (M,), M >= 2, one squared error per run (units^2).

    Returns
    -------
    MseInterval with ``mse, s, se, mse_ci, rmse, rmse_ci, runs, z``.

    Examples
    --------
    >>> out = mse_confidence_interval([0.15, 0.35] * 25)            # mean 0.25, M = 50
    >>> round(out.mse, 4), round(out.rmse, 4)
    (0.25, 0.5)
    """
    sq = as_array(squared_errors, "squared_errors", ndim=1)
    if np.any(sq < 0):
        raise ValueError("squared_errors: expected non-negative values")
    M = sq.shape[0]
    if M < 2:
        raise ValueError(f"squared_errors: expected at least 2 runs, got {M}")
    z = two_sided_z(confidence)
    mse = float(sq.mean())
    s = float(sq.std(ddof=1))
    se = s / math.sqrt(M)
    lo, hi = mse - z * se, mse + z * se
    return MseInterval(mse=mse, s=s, se=se, mse_ci=(lo, hi), rmse=math.sqrt(mse),
                       rmse_ci=(math.sqrt(max(lo, 0.0)), math.sqrt(hi)), runs=M, z=z)


def runs_for_ci_width(half_width=None, *, s=None, confidence=0.95, current_runs=None, shrink=None):
    """How many runs a campaign needs for a target confidence-interval width.

    Two forms, both from ``half_width = z s / sqrt(M)``:

    * absolute: ``M = ceil((z s / half_width)^2)`` from the across-run standard deviation ``s`` of the
      per-run metric (e.g. of the squared errors) and the target half-width (same unit as the metric);
    * relative: to make the current interval ``shrink`` times narrower, ``M = current_runs * shrink^2``
      (width goes as 1/sqrt(M): halving costs 4x the runs).

    Returns
    -------
    int

    Examples
    --------
    >>> runs_for_ci_width(current_runs=50, shrink=2), runs_for_ci_width(current_runs=50, shrink=4)
    (200, 800)
    >>> runs_for_ci_width(0.02772 / 2, s=0.10)       # halve the lesson's 50-run half-width
    200
    """
    if shrink is not None or current_runs is not None:
        if half_width is not None or s is not None:
            raise ValueError("shrink: pass either (half_width, s) or (current_runs, shrink), not both")
        if current_runs is None or shrink is None:
            raise ValueError("current_runs: the relative form needs both current_runs and shrink")
        M0 = check_count(current_runs, "current_runs", minimum=1)
        f = check_positive(shrink, "shrink")
        need = M0 * f * f
    else:
        if half_width is None or s is None:
            raise ValueError("half_width: pass (half_width, s=...) or (current_runs=..., shrink=...)")
        h = check_positive(half_width, "half_width")
        sd = check_positive(s, "s")
        need = (two_sided_z(confidence) * sd / h) ** 2
    # tolerate float round-off of an exact integer (e.g. 200.0000000001 -> 200)
    return max(1, int(math.ceil(need - 1e-6 * max(1.0, need))))


def paired_variance(var_a, var_b, rho):
    """Variance of a per-seed difference ``D = A - B``: ``Var(A) + Var(B) - 2 rho sqrt(Var(A) Var(B))``.

    ``rho = 0`` is the unpaired (independent campaigns) case, ``Var(A) + Var(B)``.

    >>> round(paired_variance(0.01, 0.01, 0.9), 6), round(paired_variance(0.01, 0.01, 0.0), 6)
    (0.002, 0.02)
    """
    va = check_positive(var_a, "var_a", allow_zero=True)
    vb = check_positive(var_b, "var_b", allow_zero=True)
    if isinstance(rho, bool) or not np.isfinite(rho) or not -1.0 <= float(rho) <= 1.0:
        raise ValueError(f"rho: expected a correlation in [-1, 1], got {rho!r}")
    return va + vb - 2.0 * float(rho) * math.sqrt(va * vb)


def paired_difference(a, b, confidence=0.95):
    """Compare two paired campaigns (same seeds) through their per-run metrics.

    ``d_i = a_i - b_i``; ``mean_difference = mean(d)``; ``se_paired = std(d, ddof=1) / sqrt(M)``; the
    interval is ``mean -/+ z se`` (normal approximation). For comparison, the unpaired interval treats
    the two columns as independent campaigns: ``se_unpaired = sqrt((var_a + var_b) / M)``. The sample
    variances satisfy the identity ``var_paired = var_a + var_b - 2 cov_ab`` exactly.

    Parameters
    ----------
    a, b : array_like (M,), M >= 2, the same metric per seed for the two filters.

    Returns
    -------
    PairedDifference
        Fields ``mean_difference``, ``ci``, ``se_paired``, ``ci_unpaired``, ``se_unpaired``, ``var_a``,
        ``var_b``, ``cov_ab``, ``rho``, ``var_paired``, ``var_unpaired``, ``variance_reduction``
        (= var_unpaired / var_paired) and ``runs``.

    Examples
    --------
    >>> out = paired_difference([0.50, 0.60, 0.70], [0.45, 0.56, 0.64])
    >>> round(out.mean_difference, 4), out.ci[0] > 0, out.ci_unpaired[0] > 0
    (0.05, True, False)
    """
    A = as_array(a, "a", ndim=1)
    B = as_array(b, "b", ndim=1)
    if A.shape != B.shape:
        raise ValueError(f"b: expected the same number of paired runs as a ({A.shape[0]}), got {B.shape[0]}")
    M = A.shape[0]
    if M < 2:
        raise ValueError(f"a: expected at least 2 paired runs, got {M}")
    z = two_sided_z(confidence)
    d = A - B
    C = np.cov(A, B, ddof=1)
    var_a, var_b, cov_ab = float(C[0, 0]), float(C[1, 1]), float(C[0, 1])
    var_d = float(d.var(ddof=1))
    mean = float(d.mean())
    se_p = math.sqrt(var_d / M)
    var_u = var_a + var_b
    se_u = math.sqrt(var_u / M)
    rho = cov_ab / math.sqrt(var_a * var_b) if var_a > 0 and var_b > 0 else float("nan")
    return PairedDifference(mean_difference=mean, ci=(mean - z * se_p, mean + z * se_p), se_paired=se_p,
                            ci_unpaired=(mean - z * se_u, mean + z * se_u), se_unpaired=se_u, var_a=var_a,
                            var_b=var_b, cov_ab=cov_ab, rho=rho, var_paired=var_d, var_unpaired=var_u,
                            variance_reduction=var_u / var_d if var_d > 0 else float("inf"), runs=M)


def variance_ratio(empirical, predicted):
    """Per-axis covariance diagnosis: ``ratio = empirical variance / predicted variance``,
    ``sigma_factor = sqrt(ratio)``.

    A ratio of 4 means the actual spread is twice the claimed sigma on that axis (overconfident: that
    axis's noise model is too optimistic); below 1, underconfident.

    Parameters
    ----------
    empirical, predicted : scalars, (n,) variances, or (n, n) covariances (their diagonals are used);
        same shape, predicted > 0.

    Returns
    -------
    VarianceRatio with ``ratio`` and ``sigma_factor`` (floats for scalar input, else (n,) arrays).

    Examples
    --------
    >>> out = variance_ratio(0.36, 0.09)
    >>> round(out.ratio, 6), round(out.sigma_factor, 6)
    (4.0, 2.0)
    """
    E = as_array(empirical, "empirical")
    P = as_array(predicted, "predicted")
    if E.shape != P.shape:
        raise ValueError(f"predicted: expected the same shape as empirical {E.shape}, got {P.shape}")
    if E.ndim == 2:
        E, P = np.diag(E), np.diag(P)
    elif E.ndim > 2:
        raise ValueError(f"empirical: expected a scalar, (n,) variances or an (n, n) matrix, got {E.shape}")
    if np.any(P <= 0):
        raise ValueError("predicted: expected positive variances")
    if np.any(E < 0):
        raise ValueError("empirical: expected non-negative variances")
    ratio = E / P
    sig = np.sqrt(ratio)
    if ratio.ndim == 0:
        return VarianceRatio(ratio=float(ratio), sigma_factor=float(sig))
    return VarianceRatio(ratio=ratio, sigma_factor=sig)
