"""The statistics behind a verdict: time correlation, bands, p-values, coverage, and their combination.

* One run (protocol step 5 of :mod:`lessonkit.check.analysis`): a filter's NEES samples are correlated
  in time, so the run average is judged against ``chi2(n N_eff) / N_eff`` with ``N_eff = N / tau``;
  ``tau`` comes from a vector autoregression of the whitened errors (:func:`nees_autocorrelation_time`).
* Several runs of one scenario (step 6, :func:`across_runs_stats`): the per-time average across runs
  against ``chi2(R n) / R`` and the grand average against ``chi2(n N_eff) / N_eff``, ``N_eff = R T / tau``.
* Coverage (step 7): the share of samples inside the 95 % ellipsoid with a Wilson interval
  (:func:`lessonkit.trials.wilson_interval`) on the effective count.
* One decision per log (:func:`run_verdict`): the blocks' p-values combined by Holm's step-down
  correction (:func:`holm`).

Bands are :func:`lessonkit.consistency.chi2_band`.
"""
from __future__ import annotations

import math

import numpy as np

# scipy.stats (behind chi2_band and wilson_interval too) is imported on first use: a log without a
# covariance (a TUM pair) never needs it, and it is most of the command's start-up time


def chi2_band(dof, runs, confidence):
    from ..consistency import chi2_band as band

    return band(dof, runs=runs, confidence=confidence)


def wilson_interval(k, n, confidence):
    from ..trials import wilson_interval as interval

    return interval(k, n, confidence)


def _chi2():
    from scipy.stats import chi2

    return chi2

__all__ = ["integrated_autocorrelation_time", "nees_autocorrelation_time", "single_run_stats", "across_runs_stats",
           "holm", "run_verdict", "VERDICTS"]

VERDICTS = ("consistent", "overconfident", "underconfident")


def _acf(x):
    y = x - x.mean()
    var = float(y @ y)
    if var <= 0:
        return None
    size = 1 << (2 * x.size - 1).bit_length()
    f = np.fft.rfft(y, size)
    return np.fft.irfft(f * np.conj(f), size)[: x.size] / var


def integrated_autocorrelation_time(x, c=5.0):
    """``tau = 1 + 2 sum_k rho_k`` of a series, the larger of two standard estimates (so the band errs wide).

    ``rho_k`` is the sample autocorrelation (FFT, biased estimator). Sokal's automatic window sums up
    to the smallest lag M with ``M >= c tau(M)``; Geyer's initial positive sequence sums pairs
    ``rho_2k + rho_2k+1`` while they stay positive (made monotone). From one short run both tend to
    underestimate tau, so the maximum is returned (a float in [1, N]).
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 4:
        return 1.0
    acf = _acf(x)
    if acf is None:
        return 1.0
    taus = 1.0 + 2.0 * np.cumsum(acf[1:])
    M = np.arange(1, n)
    ok = M >= c * taus
    sokal = taus[int(np.argmax(ok)) if ok.any() else n - 2]
    m = (n - 1) // 2
    G = acf[0:2 * m:2] + acf[1:2 * m + 1:2]
    neg = np.flatnonzero(G <= 0)
    G = np.minimum.accumulate(G[: neg[0] if neg.size else m])
    geyer = -1.0 + 2.0 * float(G.sum())
    return float(max(1.0, min(max(sokal, geyer), n)))


def _autocov(y, maxlag):
    """``Gamma_j = (1/N) sum_t y_t y_{t-j}^T`` for j = 0..maxlag (the biased estimator, whose block
    Toeplitz matrix is positive definite, so the Yule-Walker fit below is stable)."""
    N = y.shape[0]
    return np.stack([y[j:].T @ y[:N - j] / N for j in range(maxlag + 1)])


def _block_toeplitz(G, pmax):
    """The block Toeplitz matrix of ``G[0..pmax-1]`` (n pmax, n pmax), block (i, k) = E[y_{t-i} y_{t-k}^T] =
    Gamma_{k-i}, and ``[Gamma_1 .. Gamma_pmax]`` (n, n pmax): built once, every order's fit takes its
    leading blocks."""
    n = G.shape[1]
    lag = np.arange(pmax)[None, :] - np.arange(pmax)[:, None]      # k - i
    blocks = np.where((lag >= 0)[:, :, None, None], G[np.abs(lag)], G[np.abs(lag)].transpose(0, 1, 3, 2))
    big = blocks.transpose(0, 2, 1, 3).reshape(n * pmax, n * pmax)
    return big, np.hstack([G[j] for j in range(1, pmax + 1)])


def _yule_walker(G, p, toeplitz=None):
    """VAR(p) coefficients ``[A_1 .. A_p]`` (n, n p) and innovation covariance from ``G[0..p]``
    (``toeplitz``: :func:`_block_toeplitz` of ``G`` for an order >= p, else built here)."""
    n = G.shape[1]
    if p == 0:
        return np.zeros((n, 0)), G[0]
    big, rhs = toeplitz if toeplitz is not None else _block_toeplitz(G, p)
    big = np.ascontiguousarray(big[:n * p, :n * p])
    rhs = np.ascontiguousarray(rhs[:, :n * p])
    A = np.linalg.solve(big.T, rhs.T).T       # A big = [Gamma_1 .. Gamma_p]
    sigma = G[0] - A @ rhs.T
    return A, (sigma + sigma.T) / 2


def nees_autocorrelation_time(w, pmax=None):
    """Integrated autocorrelation time of the NEES series ``q_t = |w_t|^2`` of whitened errors ``w`` (N, n).

    For Gaussian ``w`` (Isserlis' theorem) ``Cov(q_t, q_{t-k}) = 2 ||Gamma_k||_F^2``, so
    ``tau = 1 + 2 sum_{k>=1} ||Gamma_k||_F^2 / ||Gamma_0||_F^2`` with ``Gamma_k`` the lag-k autocovariance
    of ``w`` (mean removed, so a bias shows in the NEES mean and not as correlation). ``Gamma_k`` is the
    sample value up to the order p of a vector autoregression fitted by Yule-Walker (p <= ``pmax``,
    default ``min(10 log10 N, 40, 96 / n)``, chosen by BIC) and the model's recursion
    ``Gamma_k = sum_i A_i Gamma_{k-i}`` beyond it. Linear statistics of ``w`` estimate the correlation far
    more steadily than the sample autocorrelation of ``q``. Returns ``(tau, p)``, tau in [1, N].

    Example: an AR(1) ``w`` with coefficient phi gives ``tau = (1 + phi^2) / (1 - phi^2)``.
    """
    w = np.asarray(w, dtype=float)
    if w.ndim == 1:
        w = w[:, None]
    if w.ndim != 2 or w.shape[0] < 4:
        return 1.0, 0
    N, n = w.shape
    y = w - w.mean(axis=0)
    if pmax is None:
        pmax = int(max(1, min(10 * math.log10(N), (N - 1) // (4 * n), 40, 96 // n)))
    G = _autocov(y, pmax)
    g0 = float(np.sum(G[0] ** 2))
    if not np.all(np.isfinite(G)) or g0 <= 0:
        return 1.0, 0
    best, bic_best = 0, np.inf
    toeplitz = _block_toeplitz(G, pmax) if pmax else None
    for p in range(pmax + 1):
        sign, logdet = np.linalg.slogdet(_yule_walker(G, p, toeplitz)[1])
        if sign <= 0:
            break
        bic = logdet + math.log(N) * p * n * n / N
        if bic < bic_best:
            best, bic_best = p, bic
    p = best
    tau = 1.0 + 2.0 * sum(float(np.sum(G[j] ** 2)) for j in range(1, p + 1)) / g0
    if p:
        A, _ = _yule_walker(G, p, toeplitz)
        Ai = [A[:, i * n:(i + 1) * n] for i in range(p)]
        last = [G[j] for j in range(1, p + 1)]   # Gamma_{k-p} .. Gamma_{k-1}
        for _ in range(p + 1, N):
            g = sum(Ai[i] @ last[-1 - i] for i in range(p))
            r = float(np.sum(g * g)) / g0
            tau += 2.0 * r
            last.append(g)
            last.pop(0)
            if r < 1e-10 or tau >= N:
                break
    return float(min(max(tau, 1.0), N)), int(p)


def _runs(n_eff):
    """The whole number of independent samples a band (and its p-value) is built for."""
    return max(1, int(math.floor(n_eff)))


def _band(dof, n_eff, confidence):
    return chi2_band(dof, runs=_runs(n_eff), confidence=confidence)


def _p_value(mean, dof, n_eff):
    """Two-sided p-value of a mean of ``floor(n_eff)`` chi2(``dof``) samples: the test whose 1 - a
    acceptance region is exactly :func:`_band` (``p < a`` if and only if the mean is outside it)."""
    runs = _runs(n_eff)
    x = mean * runs
    p = 2.0 * min(float(_chi2().cdf(x, dof * runs)), float(_chi2().sf(x, dof * runs)))
    return min(1.0, p)


def holm(p_values, alpha=0.05):
    """Holm's step-down correction: ``(reject (k,) bool, adjusted (k,))`` for ``k`` p-values.

    Sort the p-values ascending, ``p_(1) <= ... <= p_(k)``; the adjusted values are
    ``max_{j <= i} min(1, (k - j + 1) p_(j))`` (made monotone), and a hypothesis is rejected when its
    adjusted p-value is at most ``alpha``, i.e. the procedure stops at the first ``p_(i) > alpha / (k - i + 1)``.
    It controls the family-wise error rate at ``alpha`` whatever the dependence between the tests.
    Equals ``statsmodels.stats.multitest.multipletests(p, alpha, method="holm")[:2]`` (a test checks it).
    """
    p = np.asarray(p_values, dtype=float)
    if p.ndim != 1 or not np.all((p >= 0) & (p <= 1)):
        raise ValueError(f"p_values: expected a 1-D list of probabilities in [0, 1], got {p_values!r}")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha: expected a level in (0, 1), got {alpha!r}")
    k = p.size
    order = np.argsort(p, kind="stable")
    steps = np.minimum(1.0, (k - np.arange(k)) * p[order])
    adjusted = np.empty(k)
    adjusted[order] = np.maximum.accumulate(steps)
    return adjusted <= alpha, adjusted


def run_verdict(verdicts, confidence=0.95):
    """One verdict for the whole log from the per-block tests, with Holm's step-down correction.

    ``verdicts`` maps a block name to a dict with ``verdict`` and ``p_value`` (blocks without a
    p-value, e.g. "not assessed", are left out). Each block alone is a ``confidence`` test, so an honest
    filter with k blocks collects at least one flag far more often than ``1 - confidence``; Holm's
    method (:func:`holm`, valid whatever the dependence between the blocks, e.g. position and full
    pose) keeps the chance that an honest log fails the run verdict at most ``1 - confidence``. Returns
    ``{"verdict", "tests", "rejected", "method", "adjusted_p"}``: ``verdict`` is ``'consistent'``, the
    common direction of the rejected blocks, or ``'inconsistent'`` when they disagree (one over-, one
    underconfident).
    """
    names = [n for n, v in verdicts.items() if v.get("p_value") is not None]
    if not names:
        return {"verdict": "not assessed", "tests": 0, "rejected": [], "method": "none", "adjusted_p": {}}
    alpha = 1.0 - float(confidence)
    reject, adjusted = holm([verdicts[n]["p_value"] for n in names], alpha=alpha)
    rejected = [n for n, r in zip(names, reject) if r]
    directions = {verdicts[n]["verdict"] for n in rejected}
    if not rejected:
        word = "consistent"
    elif len(directions) == 1:
        word = directions.pop()
    else:
        word = "inconsistent"
    return {"verdict": word, "tests": len(names), "rejected": rejected,
            "method": f"Holm across {len(names)} test(s) at {confidence:g}",
            "adjusted_p": {n: float(a) for n, a in zip(names, adjusted)}}


def _verdict(mean, band):
    if mean > band[1]:
        return "overconfident"
    if mean < band[0]:
        return "underconfident"
    return "consistent"


def single_run_stats(q, dof, *, confidence=0.95, window=None, white=None):
    """Statistics of one NEES/NIS series ``q`` (N,) with ``dof`` degrees of freedom (see module doc).

    ``white`` (N, dof): the whitened errors behind ``q``; tau then comes from
    :func:`nees_autocorrelation_time` (the calibrated estimate). Without them tau falls back on
    :func:`integrated_autocorrelation_time` of ``q`` itself.
    """
    q = np.asarray(q, dtype=float)
    N = q.size
    if white is not None:
        tau, order = nees_autocorrelation_time(white)
        tau_method = f"VAR({order}) of the whitened errors, Yule-Walker, BIC (Isserlis)"
    else:
        tau, tau_method = integrated_autocorrelation_time(q), "Sokal/Geyer on the NEES series"
    n_eff = max(1.0, N / tau)
    mean = float(q.mean())
    band = _band(dof, n_eff, confidence)
    naive = chi2_band(dof, runs=N, confidence=confidence)
    gate = float(_chi2().ppf(0.95, dof))
    inside = float(np.mean(q <= gate))
    # a Wilson interval on the coverage, counted on the whole number of independent samples the band
    # uses (lessonkit.trials, Chapter 7)
    n_ind = _runs(n_eff)
    cov_lo, cov_hi = wilson_interval(int(round(inside * n_ind)), n_ind, confidence)
    if window is None:
        window = int(max(10, min(N // 40, 2000)))
    window = int(max(1, min(window, N)))
    nw = N // window
    wmeans = q[: nw * window].reshape(nw, window).mean(axis=1) if nw else np.empty(0)
    wband = _band(dof, max(1.0, window / tau), confidence)
    return {
        "dof": int(dof), "samples": int(N), "mean": mean, "median": float(np.median(q)),
        "tau": tau, "tau_method": tau_method, "n_eff": n_eff, "band": list(band), "band_if_independent": list(naive),
        "verdict": _verdict(mean, band), "p_value": _p_value(mean, dof, n_eff),
        "verdict_if_independent": _verdict(mean, naive),
        "coverage95": inside, "coverage95_interval": [cov_lo, cov_hi],
        "window": window, "window_band": list(wband),
        "windows_outside": int(np.count_nonzero((wmeans < wband[0]) | (wmeans > wband[1]))),
        "windows": int(nw), "_window_means": wmeans,
    }


def across_runs_stats(Q, dof, taus, *, confidence=0.95):
    """Statistics of R runs' NEES ``Q`` (R, T) (aligned by sample index) with per-run ``taus`` (R,)."""
    Q = np.asarray(Q, dtype=float)
    R, T = Q.shape
    per_time = Q.mean(axis=0)
    band = chi2_band(dof, runs=R, confidence=confidence)
    inside = (per_time >= band[0]) & (per_time <= band[1])
    # runs are independent, so the spread of the run means measures the time correlation directly:
    # var(run mean) = var(sample) tau / T; the larger of that and the runs' own tau is used
    tau_runs = float(np.mean(taus))
    var_q = float(np.var(Q))
    tau_between = float(np.var(Q.mean(axis=1), ddof=1) * T / var_q) if R > 1 and var_q > 0 else 1.0
    tau = max(1.0, tau_runs, tau_between)
    n_eff = float(R * T / tau)
    grand = float(Q.mean())
    gband = _band(dof, n_eff, confidence)
    gate = float(_chi2().ppf(0.95, dof))
    return {
        "dof": int(dof), "runs": int(R), "steps": int(T), "band_per_time": list(band),
        "fraction_inside_band": float(inside.mean()), "mean": grand, "n_eff": n_eff, "band": list(gband),
        "verdict": _verdict(grand, gband), "p_value": _p_value(grand, dof, n_eff),
        "coverage95": float(np.mean(Q <= gate)),
        "tau_within_runs": tau_runs, "tau_between_runs": tau_between,
        "_per_time": per_time,
    }
