"""Association, alignment and the consistency / accuracy analysis behind ``lessonkit check``.

Protocol (every choice below is written into the JSON summary and the report):

1. **Association**: by default each pose of the shorter track is paired with the nearest stamp of the
   longer one when ``|dt| <= t_max_diff`` (the same rule and tie-break as evo's ``--t_max_diff``);
   unpaired poses are counted. With ``interpolate=True`` (``--interpolate``) the truth is instead
   evaluated at every estimate stamp that lies between two truth stamps each within ``t_max_diff`` of
   it (so the bracketing gap is at most ``2 t_max_diff``): position linearly, orientation by slerp
   (scipy's ``Slerp``); an estimate stamp equal to a truth stamp takes that pose. The position error of
   linear interpolation is at most ``a h^2 / 8`` for a path with acceleration ``a`` and gap ``h``.
2. **Alignment** of the estimate onto the truth: ``none``; ``first`` (the first estimated pose is moved
   onto the first true pose, evo's ``--align_origin``); ``se`` / ``sim`` (Umeyama on the associated
   positions, without / with scale). The estimate's covariance is rotated with it:
   ``P' = J P J^T``, ``J = blockdiag(s R, R)`` (position block also scaled by ``s``).
3. **Errors**: position ``e_p = p_true - p_est`` (world frame, metres); orientation
   ``e_r = Log(R_true R_est^T)``, a rotation vector about the world axes (rad), the small-angle
   counterpart of the ROS covariance's roll/pitch/yaw block. Planar data (z, roll and pitch zero in
   both tracks) use x, y and yaw only.
4. **NEES** per sample for position (3 DoF, 2 planar), orientation (3 DoF, heading 1 planar) and the
   full pose (6, 3 planar), each ``e^T P^-1 e`` over its own block.
5. **One run**: NEES samples of a filter are correlated in time, so the run average is judged against
   ``chi2(n N_eff) / N_eff`` with ``N_eff = N / tau``, ``tau = 1 + 2 sum_k rho_k`` the integrated
   autocorrelation time of the NEES series. tau is not estimated from the NEES series itself (a squared,
   heavy-tailed series whose sample autocorrelations are too noisy on a short run: with Sokal's and
   Geyer's estimates it flagged 7.2 % of 1,200 honest 600-sample verdicts, more on some seed sets) but
   from the whitened errors ``w = L^-1 e`` (``P = L L^T``): for Gaussian errors Isserlis' theorem
   gives ``rho_k = ||Gamma_k||_F^2 / ||Gamma_0||_F^2`` with ``Gamma_k`` the lag-k autocovariance of ``w``, and ``Gamma_k`` comes from a vector autoregression of ``w`` fitted by
   Yule-Walker, its order chosen by BIC (:func:`nees_autocorrelation_time`). On honest 600-sample runs of
   the course's filters the test then flagged 3.8 to 6.2 % on three sets of fresh seeds (400 to 600
   verdicts each; ``tests/check`` asserts a Binomial(400, 0.05) tolerance on one of them). The
   windowed averages use the same correction (``W_eff = W / tau``). Each block (position, orientation,
   pose, NIS) is its own 5 % test, so the blocks together flag an honest filter more often (about 10 % of
   honest runs get at least one flag); the *run verdict*, which ``--fail-on`` uses, combines them with
   Holm's correction (:func:`run_verdict`), which keeps an honest log's chance of failing it at 5 %.
6. **Campaign** (R runs of one scenario): the per-time average across runs against
   ``chi2(R n) / R`` (runs are independent), and the grand average against ``chi2(n N_eff) / N_eff``
   with ``N_eff = R T / tau``, tau the larger of the runs' mean tau and the one implied by the spread
   of the run means (``var(run mean) = var(NEES) tau / T``, which independent runs measure without a model).
7. **Coverage**: the fraction of samples inside the 95 % ellipsoid (``NEES <= chi2.ppf(0.95, n)``).
8. **NIS** when innovations ``nu`` and their ``S`` are logged (no truth needed), same statistics, tau
   from the whitened innovations. Only CSV carries them (the estimate's ``nu_*``/``S_*_*`` columns, or a
   separate ``--innovations`` file beside a bag): no ROS pose message has a field for them.
9. **No truth** (``against``): the difference ``d = p_a - p_b`` with covariance ``P_a + P_b``, which
   assumes the two estimators' errors are independent (shared sensors make that covariance too large
   and the verdict lean to underconfident).
10. **Accuracy**: ATE (RMSE of aligned position errors), RPE (translation part, 1-frame increments in the
    local frame, as evo's ``RPE(translation_part)`` with ``delta=1``) and drift (terminal error / path
    length), all computed on the aligned estimate, the alignment stated.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.spatial.transform import Rotation

from ..consistency import chi2_band
from ..trajectory import umeyama
from .readers import CheckError
from .track import DIMS, Track

__all__ = ["associate", "interpolate_truth", "align", "alignment_transform", "is_planar", "errors", "nees_blocks", "whiten",
           "integrated_autocorrelation_time", "nees_autocorrelation_time", "single_run_stats", "campaign_stats", "analyse_pair",
           "analyse_against", "nis_stats", "accuracy", "run_verdict", "VERDICTS"]

VERDICTS = ("consistent", "overconfident", "underconfident")


# ------------------------------------------------------------------------------------------------
# 1. association
# ------------------------------------------------------------------------------------------------
def associate(t_a, t_b, t_max_diff=0.01):
    """Indices ``(ia, ib)`` pairing stamps of ``t_a`` and ``t_b`` (both sorted, seconds).

    The shorter list is matched into the longer one by nearest stamp, kept when ``|dt| <= t_max_diff``;
    on a tie the earlier stamp wins. This is evo's ``matching_time_indices`` rule, vectorised.
    """
    if not (isinstance(t_max_diff, (int, float)) and math.isfinite(t_max_diff) and t_max_diff >= 0):
        raise CheckError(f"--t-max-diff: expected a time >= 0 in seconds, got {t_max_diff!r}")
    swap = len(t_b) < len(t_a)
    s, l = (t_b, t_a) if swap else (t_a, t_b)
    j = np.searchsorted(l, s, side="right")
    j = np.minimum(j, len(l) - 1)
    ub = l[j] - s
    lb = np.where(j > 0, s - l[np.maximum(j - 1, 0)], np.inf)
    inside = (s >= l[0] - t_max_diff) & (s <= l[-1] + t_max_diff)
    pick_ub = (ub <= t_max_diff) & (ub < lb)
    pick_lb = ~pick_ub & (lb <= t_max_diff) & (lb <= ub)
    keep = inside & (pick_ub | pick_lb)
    js = np.where(pick_ub, j, j - 1)[keep]
    ks = np.flatnonzero(keep)
    return (js, ks) if swap else (ks, js)


def interpolate_truth(truth, t, t_max_diff=0.01):
    """``(keep, poses)``: the truth evaluated at the stamps ``t[keep]`` (a Track with ``t[keep]``).

    A stamp is kept when it lies in ``[t_i, t_{i+1}]`` of two consecutive truth stamps that are both
    within ``t_max_diff`` of it (an exact match needs only itself). Position: linear interpolation;
    orientation (when the truth has one): spherical linear interpolation (``scipy...Slerp``).
    """
    from scipy.spatial.transform import Slerp

    if not (isinstance(t_max_diff, (int, float)) and math.isfinite(t_max_diff) and t_max_diff >= 0):
        raise CheckError(f"--t-max-diff: expected a time >= 0 in seconds, got {t_max_diff!r}")
    tt = truth.t
    t = np.asarray(t, dtype=float)
    j = np.searchsorted(tt, t, side="right")           # tt[j-1] <= t < tt[j]
    exact = (j > 0) & (tt[np.maximum(j - 1, 0)] == t)
    inner = (j > 0) & (j < tt.size)
    lo = tt[np.clip(j - 1, 0, tt.size - 1)]
    hi = tt[np.clip(j, 0, tt.size - 1)]
    keep = exact | (inner & (t - lo <= t_max_diff) & (hi - t <= t_max_diff))
    tk = t[keep]
    p = np.column_stack([np.interp(tk, tt, truth.p[:, d]) for d in range(3)])
    q = None
    if truth.q is not None:
        q = Slerp(tt, Rotation.from_quat(truth.q))(np.clip(tk, tt[0], tt[-1])).as_quat()
        ex = exact[keep]
        q[ex] = truth.q[j[keep][ex] - 1]               # exact stamps: the logged quaternion itself
    out = Track(t=tk.copy(), p=p, q=q, source=truth.source, kind=truth.kind, exclusions=dict(truth.exclusions))
    return keep, out


# ------------------------------------------------------------------------------------------------
# 2. alignment
# ------------------------------------------------------------------------------------------------
def is_planar(*tracks, tol=1e-9):
    """True when z, roll and pitch are zero (within ``tol``) in every track: the data live in the plane."""
    for tr in tracks:
        if np.any(np.abs(tr.p[:, 2]) > tol):
            return False
        if tr.q is not None and np.any(np.abs(tr.q[:, :2]) > tol):
            return False
    return True


def alignment_transform(truth, est, mode, planar=False):
    """``(R (3, 3), t (3,), s)`` that maps the associated estimate onto the truth for ``mode``."""
    if mode == "none":
        return np.eye(3), np.zeros(3), 1.0
    if mode == "first":
        if truth.q is not None and est.q is not None:
            R = (Rotation.from_quat(truth.q[0]) * Rotation.from_quat(est.q[0]).inv()).as_matrix()
        else:
            R = np.eye(3)
        return R, truth.p[0] - R @ est.p[0], 1.0
    if mode not in ("se", "sim"):
        raise CheckError(f"--align: expected none, first, se or sim, got {mode!r}")
    if len(truth) < 3:
        raise CheckError(f"--align {mode}: needs at least 3 associated poses, got {len(truth)}")
    d = 2 if planar else 3
    try:
        R2, t2, s = umeyama(truth.p[:, :d], est.p[:, :d], with_scale=(mode == "sim"))
    except ValueError as exc:
        raise CheckError(f"--align {mode}: {exc}") from None
    R, t = np.eye(3), np.zeros(3)
    R[:d, :d], t[:d] = R2, t2
    return R, t, float(s)


def align(est, R, t, s):
    """The estimate moved by ``p -> s R p + t``, orientation ``R R_est`` and covariance ``J P J^T``."""
    from dataclasses import replace

    out = replace(est, exclusions=dict(est.exclusions))   # new arrays below; the others are shared, not copied
    if s == 1.0 and np.array_equal(R, np.eye(3)) and not np.any(t):
        return out
    out.p = s * est.p @ R.T + t
    if est.q is not None:
        out.q = (Rotation.from_matrix(R) * Rotation.from_quat(est.q)).as_quat()
    if est.cov is not None:
        J = np.zeros((6, 6))
        J[:3, :3], J[3:, 3:] = s * R, R
        out.cov = J @ est.cov @ J.T
    return out


# ------------------------------------------------------------------------------------------------
# 3-4. errors and NEES
# ------------------------------------------------------------------------------------------------
def errors(truth, est):
    """``(e_p (N, 3), e_r (N, 3) or None)``: position and world-frame rotation-vector errors."""
    e_p = truth.p - est.p
    e_r = None
    if truth.q is not None and est.q is not None:
        e_r = (Rotation.from_quat(truth.q) * Rotation.from_quat(est.q).inv()).as_rotvec()
    return e_p, e_r


def block_dims(planar):
    """The dimension indices (ROS order) of the position, orientation and pose blocks."""
    if planar:
        return {"position": [0, 1], "orientation": [5], "pose": [0, 1, 5]}
    return {"position": [0, 1, 2], "orientation": [3, 4, 5], "pose": [0, 1, 2, 3, 4, 5]}


def _contiguous(dims):
    return list(dims) == list(range(dims[0], dims[-1] + 1))


def _block(C, dims):
    """``C[:, dims][:, :, dims]`` of a stack of matrices, a view when ``dims`` is a range."""
    if _contiguous(dims):
        return C[:, dims[0]:dims[-1] + 1, dims[0]:dims[-1] + 1]
    idx = np.asarray(dims)
    return C[:, idx[:, None], idx]


def whiten(v, P):
    """``w = L^-1 v`` with ``P = L L^T`` (Cholesky), batched over rows: ``v`` (N, n), ``P`` (N, n, n).

    ``w^T w = v^T P^-1 v`` is the NEES (or NIS); under an honest ``P`` the rows of ``w`` have identity
    covariance, which is what :func:`nees_autocorrelation_time` models.
    """
    L = np.linalg.cholesky(P)
    n = v.shape[1]
    w = np.empty_like(v, dtype=float)
    for i in range(n):   # forward substitution, vectorised over the rows (n <= 6 here)
        acc = v[:, i] - np.einsum("nj,nj->n", L[:, i, :i], w[:, :i]) if i else v[:, i]
        w[:, i] = acc / L[:, i, i]
    return w


def nees_blocks(e_p, e_r, cov, covered, planar, *, white=None):
    """``{block: (nees (N,), dof)}`` for every block whose errors and covariance are available.

    When ``white`` is a dict it receives ``{block: w (N, dof)}``, the whitened errors (see :func:`whiten`).
    """
    out = {}
    if cov is None or covered is None:
        return out
    e = np.concatenate([e_p, e_r if e_r is not None else np.full_like(e_p, np.nan)], axis=1)
    for name, dims in block_dims(planar).items():
        if not all(covered[d] for d in dims):
            continue
        if e_r is None and any(d >= 3 for d in dims):
            continue
        P, v = _block(cov, dims), e[:, dims[0]:dims[-1] + 1] if _contiguous(dims) else e[:, dims]
        # the covariances were validated (symmetric, positive definite) by readers.check_covariances;
        # e^T P^-1 e = |L^-1 e|^2 (a test checks it equals lessonkit.nees)
        w = whiten(v, P)
        out[name] = (np.einsum("ni,ni->n", w, w), len(dims))
        if white is not None:
            white[name] = w
    return out


# ------------------------------------------------------------------------------------------------
# 5-7. statistics
# ------------------------------------------------------------------------------------------------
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


def _yule_walker(G, p):
    """VAR(p) coefficients ``[A_1 .. A_p]`` (n, n p) and innovation covariance from ``G[0..p]``."""
    n = G.shape[1]
    if p == 0:
        return np.zeros((n, 0)), G[0]
    big = np.empty((n * p, n * p))            # block (i, k) = E[y_{t-i} y_{t-k}^T] = Gamma_{k-i}
    for i in range(p):
        for k in range(p):
            big[i * n:(i + 1) * n, k * n:(k + 1) * n] = G[k - i] if k >= i else G[i - k].T
    rhs = np.hstack([G[j] for j in range(1, p + 1)])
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
    for p in range(pmax + 1):
        sign, logdet = np.linalg.slogdet(_yule_walker(G, p)[1])
        if sign <= 0:
            break
        bic = logdet + math.log(N) * p * n * n / N
        if bic < bic_best:
            best, bic_best = p, bic
    p = best
    tau = 1.0 + 2.0 * sum(float(np.sum(G[j] ** 2)) for j in range(1, p + 1)) / g0
    if p:
        A, _ = _yule_walker(G, p)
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
    p = 2.0 * min(float(stats.chi2.cdf(x, dof * runs)), float(stats.chi2.sf(x, dof * runs)))
    return min(1.0, p)


def run_verdict(verdicts, confidence=0.95):
    """One verdict for the whole log from the per-block tests, with Holm's step-down correction.

    ``verdicts`` maps a block name to a dict with ``verdict`` and ``p_value`` (blocks without a
    p-value, e.g. "not assessed", are left out). Each block alone is a ``confidence`` test, so an honest
    filter with k blocks collects at least one flag far more often than ``1 - confidence``; Holm's
    method (``statsmodels.stats.multitest.multipletests``, valid whatever the dependence between the
    blocks, e.g. position and full pose) keeps the chance that an honest log fails the run verdict at
    most ``1 - confidence``. Returns ``{"verdict", "tests", "rejected", "method", "adjusted_p"}``:
    ``verdict`` is ``'consistent'``, the common direction of the rejected blocks, or ``'inconsistent'``
    when they disagree (one over-, one underconfident).
    """
    from statsmodels.stats.multitest import multipletests
    names = [n for n, v in verdicts.items() if v.get("p_value") is not None]
    if not names:
        return {"verdict": "not assessed", "tests": 0, "rejected": [], "method": "none", "adjusted_p": {}}
    alpha = 1.0 - float(confidence)
    reject, adjusted, _, _ = multipletests([verdicts[n]["p_value"] for n in names], alpha=alpha, method="holm")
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
    gate = float(stats.chi2.ppf(0.95, dof))
    inside = float(np.mean(q <= gate))
    # a Wilson interval on the coverage with the effective count
    z = stats.norm.ppf(0.5 + confidence / 2)
    ne = n_eff
    centre = (inside + z * z / (2 * ne)) / (1 + z * z / ne)
    half = z * math.sqrt(inside * (1 - inside) / ne + z * z / (4 * ne * ne)) / (1 + z * z / ne)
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
        "coverage95": inside, "coverage95_interval": [max(0.0, centre - half), min(1.0, centre + half)],
        "window": window, "window_band": list(wband),
        "windows_outside": int(np.count_nonzero((wmeans < wband[0]) | (wmeans > wband[1]))),
        "windows": int(nw), "_window_means": wmeans,
    }


def campaign_stats(Q, dof, taus, *, confidence=0.95):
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
    gate = float(stats.chi2.ppf(0.95, dof))
    return {
        "dof": int(dof), "runs": int(R), "steps": int(T), "band_per_time": list(band),
        "fraction_inside_band": float(inside.mean()), "mean": grand, "n_eff": n_eff, "band": list(gband),
        "verdict": _verdict(grand, gband), "p_value": _p_value(grand, dof, n_eff),
        "coverage95": float(np.mean(Q <= gate)),
        "tau_within_runs": tau_runs, "tau_between_runs": tau_between,
        "_per_time": per_time,
    }


def nis_stats(track, *, confidence=0.95, window=None):
    """NIS statistics of a track that logs innovations; None when it does not."""
    if track.nu is None:
        return None
    has = np.all(np.isfinite(track.nu), axis=1)
    bad_s = has & ~np.all(np.isfinite(track.S), axis=(1, 2))
    has &= ~bad_s
    if has.sum() < 2:
        return None
    w = whiten(track.nu[has], track.S[has])
    q = np.einsum("ni,ni->n", w, w)
    st = single_run_stats(q, track.nu.shape[1], confidence=confidence, window=window, white=w)
    st["rows_without_update"] = int(np.count_nonzero(~has) - np.count_nonzero(bad_s))
    st["rows_excluded_nan_S"] = int(np.count_nonzero(bad_s))
    st["_t"] = track.t[has]
    st["_q"] = q
    return st


# ------------------------------------------------------------------------------------------------
# 10. accuracy
# ------------------------------------------------------------------------------------------------
def _poses(p, q):
    P = np.tile(np.eye(4), (len(p), 1, 1))
    if q is not None:
        P[:, :3, :3] = Rotation.from_quat(q).as_matrix()
    P[:, :3, 3] = p
    return P


def accuracy(truth, est):
    """ATE, RPE (1 frame, translation part, local frame) and drift of an aligned, associated estimate."""
    err = np.linalg.norm(truth.p - est.p, axis=1)
    ate = float(np.sqrt(np.mean(err**2)))
    Pg, Pe = _poses(truth.p, truth.q), _poses(est.p, est.q)
    if truth.q is not None and est.q is not None:
        # inv(P_i) P_{i+1}, translation part: R_i^T (t_{i+1} - t_i)
        lg = np.einsum("nba,nb->na", Pg[:-1, :3, :3], np.diff(truth.p, axis=0))
        le = np.einsum("nba,nb->na", Pe[:-1, :3, :3], np.diff(est.p, axis=0))
    else:
        lg, le = np.diff(truth.p, axis=0), np.diff(est.p, axis=0)
    rerr = np.linalg.norm(le - lg, axis=1)
    rpe = float(np.sqrt(np.mean(rerr**2)))
    length = float(np.sum(np.linalg.norm(np.diff(truth.p, axis=0), axis=1)))
    drift = float(err[-1] / length * 100.0) if length > 0 else float("nan")
    return {"ate_rmse_m": ate, "ate_max_m": float(err.max()), "rpe_rmse_m": rpe, "rpe_delta": "1 frame",
            "drift_percent": drift, "path_length_m": length, "terminal_error_m": float(err[-1]),
            "_ate_errors": err}


# ------------------------------------------------------------------------------------------------
# one estimate against truth, or against another estimate
# ------------------------------------------------------------------------------------------------
@dataclass
class PairResult:
    """Everything computed for one estimate against its truth (or a second estimate)."""

    summary: dict
    truth: Track
    est: Track
    e_p: np.ndarray
    e_r: np.ndarray | None
    nees: dict
    planar: bool
    labels: tuple = ("truth", "estimate (aligned)", "error (truth − estimate)", "claimed ±2σ")


def _assoc(truth, est, t_max_diff, tname, ename, interpolate=False):
    if interpolate:
        keep, tr = interpolate_truth(truth, est.t, t_max_diff)
        ie = np.flatnonzero(keep)
        it = ie    # for the messages below: the count of pairs
    else:
        it, ie = associate(truth.t, est.t, t_max_diff)
    if it.size == 0:
        raise CheckError(
            f"no {ename} stamp lies within {t_max_diff} s of a {tname} stamp: {ename} covers "
            f"[{est.t[0]:.3f}, {est.t[-1]:.3f}] s, {tname} [{truth.t[0]:.3f}, {truth.t[-1]:.3f}] s "
            f"(different clocks? raise --t-max-diff or use --t-offset)")
    if it.size < 2:
        raise CheckError(f"only {it.size} {ename} pose lies within {t_max_diff} s of a {tname} stamp; need >= 2")
    info = {"method": "interpolated (linear position, slerp orientation)" if interpolate else "nearest stamp",
            "t_max_diff_s": t_max_diff, f"{ename}_poses": len(est), f"{tname}_poses": len(truth),
            "pairs": int(it.size), f"{ename}_unpaired": int(len(est) - it.size)}
    if interpolate:
        j = np.searchsorted(truth.t, est.t[ie], side="right")
        gap = truth.t[np.minimum(j, len(truth) - 1)] - truth.t[j - 1]
        info["max_truth_gap_s"] = float(np.max(np.where(truth.t[j - 1] == est.t[ie], 0.0, gap)))
        return tr, est.take(ie), info
    info["max_abs_dt_s"] = float(np.max(np.abs(truth.t[it] - est.t[ie])))
    every = lambda idx, tr: idx.size == len(tr) and idx[0] == 0 and idx[-1] == len(tr) - 1  # noqa: E731
    # all poses paired in order: no copy needed
    return (truth if every(it, truth) else truth.take(it)), (est if every(ie, est) else est.take(ie)), info


def analyse_pair(truth, est, *, align_mode="se", t_max_diff=0.01, dims="auto", confidence=0.95, window=None,
                 interpolate=False):
    """Associate (or interpolate the truth), align, and compute the NEES / accuracy statistics of ``est``."""
    tr, es, assoc = _assoc(truth, est, t_max_diff, "truth", "estimate", interpolate)
    planar = is_planar(tr, es) if dims == "auto" else dims == "2d"
    R, t, s = alignment_transform(tr, es, align_mode, planar)
    al = align(es, R, t, s)
    e_p, e_r = errors(tr, al)
    white = {}
    blocks = nees_blocks(e_p, e_r, al.cov, al.covered, planar, white=white)
    cons = {}
    for name, (q, dof) in blocks.items():
        cons[name] = single_run_stats(q, dof, confidence=confidence, window=window, white=white[name])
    acc = accuracy(tr, al)
    notes = []
    if not al.has_cov:
        notes.append("The estimate carries no covariance: only the accuracy part (ATE, RPE, drift) is reported; "
                     "no consistency verdict is possible.")
    elif e_r is None and al.covered[3:].any():
        notes.append("Orientation covariance present but the truth has no orientation: orientation NEES skipped.")
    missing = [b for b in block_dims(planar) if b not in blocks]
    if al.has_cov and missing:
        notes.append("Not assessed (no covariance or no orientation for these dimensions): " + ", ".join(missing) + ".")
    summary = {
        "association": assoc,
        "alignment": {"mode": align_mode, "R": R.tolist(), "t_m": t.tolist(), "scale": s,
                      "covariance": "rotated with the estimate: P' = J P J^T, J = blockdiag(s R, R)"},
        "planar": planar,
        "dims": {k: [DIMS[d] for d in v] for k, v in block_dims(planar).items()},
        "accuracy": acc,
        "consistency": cons,
        "notes": notes,
    }
    return PairResult(summary=summary, truth=tr, est=al, e_p=e_p, e_r=e_r,
                      nees={k: v for k, v in blocks.items()}, planar=planar)


def analyse_against(a, b, *, t_max_diff=0.01, dims="auto", confidence=0.95, window=None):
    """Consistency of the difference of two estimators (no truth): ``d = p_a - p_b``, ``P_a + P_b``."""
    ta, tb, assoc = _assoc(b, a, t_max_diff, "other", "estimate")
    if not (ta.has_cov and tb.has_cov):
        raise CheckError("--against needs a covariance on both topics (the difference's covariance is P_a + P_b)")
    planar = is_planar(ta, tb) if dims == "auto" else dims == "2d"
    e_p, e_r = errors(ta, tb)  # ta is the *other* estimate in the truth slot: d = p_other - p_est
    covered = ta.covered & tb.covered
    white = {}
    blocks = nees_blocks(e_p, e_r, ta.cov + tb.cov, covered, planar, white=white)
    cons = {name: single_run_stats(q, dof, confidence=confidence, window=window, white=white[name])
            for name, (q, dof) in blocks.items()}
    if not cons:
        raise CheckError("--against: the two topics share no covariance block (position / orientation)")
    diff_rms = float(np.sqrt(np.mean(np.sum(e_p**2, axis=1))))
    summary = {
        "association": assoc,
        "alignment": {"mode": "none", "note": "both estimates are taken to be in the same frame"},
        "planar": planar,
        "dims": {k: [DIMS[d] for d in v] for k, v in block_dims(planar).items()},
        "difference": {"rms_position_difference_m": diff_rms,
                       "assumption": "the two estimators' errors are independent, so Cov(p_a - p_b) = P_a + P_b; "
                                     "shared sensors or a common prior correlate them and make this covariance too "
                                     "large (the verdict then leans to underconfident)"},
        "consistency": cons,
        "notes": ["No truth: this tests whether the two estimators' disagreement is explained by their claimed "
                  "covariances, not whether either is right."],
    }
    shown = tb.take(np.arange(len(tb)))       # the estimate, carrying the difference's covariance for plots
    shown.cov, shown.covered = ta.cov + tb.cov, covered
    return PairResult(summary=summary, truth=ta, est=shown, e_p=e_p, e_r=e_r, nees=blocks, planar=planar,
                      labels=("other estimate", "estimate", "difference (other − estimate)", "±2σ of P_est + P_other"))
