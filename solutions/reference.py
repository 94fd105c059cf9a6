"""Reference implementations of every graded function of the ten assignments.

Plain numpy/scipy only (never lessonkit): the grader evaluates these in its own process to obtain
the expected value of every check, and ``solutions/_build_sources.py`` copies each function's source
into the source notebook as the solution (the body between ``### BEGIN SOLUTION`` and
``### END SOLUTION`` is what the release removes). So these docstrings are written for students:
formula, shapes, units, a tiny example.

Conventions: vectors are 1-D arrays, trajectories are rows ``(T, d)``, covariances ``(n, n)``;
quadratic forms use ``np.linalg.solve`` / Cholesky, never an explicit inverse. Functions return plain
Python floats / ints / bools / strings, tuples of them, or dicts of them.

``FUNCTIONS[assignment]`` lists, in notebook order, the functions of each assignment; a function may
call only functions listed before it in the same assignment (that is what the student's notebook
holds too).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


# ==================================================================================================
# ch01-error-metrics
# ==================================================================================================
def rmse_per_axis(truth, est):
    """Root-mean-square error of each state component over time.

    Formula: ``rmse_j = sqrt( (1/T) * sum_t (truth[t, j] - est[t, j])**2 )``.

    truth, est : arrays of shape (T, n), same units per column (e.g. metres).
    Returns a list of n floats (one RMSE per axis, same units).

    >>> rmse_per_axis([[0, 0], [0, 0]], [[3, 0], [-3, 4]])
    [3.0, 2.8284271247461903]
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=0))]


def rmse_combined(truth, est):
    """Combined (position) RMSE: the root of the mean squared error *norm* over time.

    Formula: ``sqrt( (1/T) * sum_t ||truth[t] - est[t]||**2 )``, which equals
    ``sqrt(sum_j rmse_j**2)`` (the Pythagorean sum of the per-axis RMSEs, not their mean).

    truth, est : arrays of shape (T, n), all columns in the same unit. Returns a float.

    >>> rmse_combined([[0, 0], [0, 0]], [[3, 4], [0, 0]])
    3.5355339059327378
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def terminal_error(truth, est):
    """Norm of the error at the last time step: ``||truth[-1] - est[-1]||``.

    truth, est : arrays of shape (T, n). Returns a float (same unit as the columns).

    >>> terminal_error([[0, 0], [1, 1]], [[5, 5], [1, 0]])
    1.0
    """
    err = np.asarray(truth, dtype=float)[-1] - np.asarray(est, dtype=float)[-1]
    return float(np.linalg.norm(err))


def aggregate_runs(run_values, fail_threshold):
    """Summarise one metric across runs without hiding the tail.

    run_values : 1-D array of per-run values (e.g. per-run RMSE in metres).
    fail_threshold : a run *fails* when its value is strictly greater than this.
    Returns a dict with keys ``median``, ``mean``, ``max`` (floats) and ``failures`` (int count).

    >>> aggregate_runs([0.3, 0.3, 4.0], 1.0)
    {'median': 0.3, 'mean': 1.5333333333333332, 'max': 4.0, 'failures': 1}
    """
    v = np.asarray(run_values, dtype=float)
    return {
        "median": float(np.median(v)),
        "mean": float(np.mean(v)),
        "max": float(np.max(v)),
        "failures": int(np.count_nonzero(v > fail_threshold)),
    }


def angle_error(truth, est):
    """Heading error ``truth - est`` wrapped into ``[-pi, pi)`` (radians).

    Formula: ``((truth - est + pi) mod 2 pi) - pi``. truth, est: floats or arrays (radians),
    broadcast together. Returns a float for scalars, else a list of floats.

    >>> round(angle_error(np.deg2rad(1.0), np.deg2rad(359.0)), 6)   # 2 degrees, not -358
    0.034907
    """
    d = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    w = np.mod(d + np.pi, 2.0 * np.pi) - np.pi
    return float(w) if w.ndim == 0 else [float(x) for x in w.ravel()]


# ==================================================================================================
# ch02-nees
# ==================================================================================================
def nees(e, P):
    """Normalized Estimation Error Squared ``e^T P^-1 e``, computed with ``np.linalg.solve``.

    e : error vector, shape (n,) (truth minus estimate). P : claimed covariance, shape (n, n).
    Returns a float; for an honest filter it is chi-square distributed with n degrees of freedom.

    >>> nees(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    5.0
    """
    e = np.asarray(e, dtype=float)
    return float(e @ np.linalg.solve(np.asarray(P, dtype=float), e))


def whiten(e, P):
    """Whitened error ``u = L^-1 e`` with ``P = L L^T`` the lower Cholesky factor; ``u @ u`` is NEES.

    e : shape (n,), P : shape (n, n). Returns a list of n floats (dimensionless).

    >>> whiten(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    [1.0, -2.0]
    """
    from scipy.linalg import solve_triangular

    L = np.linalg.cholesky(np.asarray(P, dtype=float))
    u = solve_triangular(L, np.asarray(e, dtype=float), lower=True)
    return [float(x) for x in u]


def nees_band(dof, runs, confidence=0.95):
    """Two-sided band for the *average* NEES of ``runs`` independent runs of a ``dof``-state filter.

    The sum of ``runs`` independent chi2(dof) values is chi2(runs * dof), so with a = 1 - confidence::

        lo, hi = chi2.ppf([a/2, 1 - a/2], runs * dof) / runs

    Returns a tuple (lo, hi) of floats.

    >>> [round(b, 4) for b in nees_band(2, 50)]
    [1.4844, 2.5912]
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    return float(lo), float(hi)


def nees_verdict(average, dof, runs, confidence=0.95):
    """Verdict for a campaign-averaged NEES: ``'overconfident'`` above the band (P too small),
    ``'underconfident'`` below it (P too large), ``'consistent'`` inside (edges count as inside).

    >>> nees_verdict(7.1, 2, 50)
    'overconfident'
    """
    lo, hi = nees_band(dof, runs, confidence)
    if average > hi:
        return "overconfident"
    if average < lo:
        return "underconfident"
    return "consistent"


# ==================================================================================================
# ch03-nis
# ==================================================================================================
def nis(nu, S):
    """Normalized Innovation Squared ``nu^T S^-1 nu`` (via ``np.linalg.solve``).

    nu : innovation, shape (m,); S : innovation covariance ``H P H^T + R``, shape (m, m).
    Returns a float; chi-square with m (measurement, not state) degrees of freedom when honest.

    >>> round(nis(np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])), 4)
    1.0514
    """
    nu = np.asarray(nu, dtype=float)
    return float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))


def nis_band(H, window=1, confidence=0.95):
    """Band for the average NIS over ``window`` steps, for measurement matrix ``H`` of shape (m, n).

    The degrees of freedom are m = H.shape[0], the *measurement* dimension::

        lo, hi = chi2.ppf([a/2, 1 - a/2], window * m) / window,   a = 1 - confidence

    Returns a tuple (lo, hi) of floats.

    >>> H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])   # 4-state CV model, 2-D position fixes
    >>> [round(b, 3) for b in nis_band(H, window=100)]
    [1.627, 2.411]
    """
    m = np.asarray(H).shape[0]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    return float(lo), float(hi)


def gate_accepts(nu, S, probability=0.99):
    """Validation gate: accept the measurement when its NIS is at most ``chi2.ppf(probability, m)``.

    nu : shape (m,), S : shape (m, m). Returns a bool. Note the statistic is the *squared*
    Mahalanobis distance (filterpy's ``kf.mahalanobis`` is its square root).

    >>> gate_accepts(np.array([2.0]), np.array([[0.25]]))     # NIS 16 > 6.63: rejected
    False
    """
    nu = np.asarray(nu, dtype=float)
    q = float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))
    return bool(q <= stats.chi2.ppf(probability, nu.shape[0]))


def first_alarm(nis_values, m, window, confidence=0.95):
    """First step at which the windowed-average NIS leaves its band, or -1 if it never does.

    The window ending at step t (0-based, t >= window - 1) averages ``nis_values[t-window+1 : t+1]``;
    its band is ``chi2.ppf([a/2, 1-a/2], window * m) / window``; an average strictly outside the band
    is an alarm. Steps before the first full window never alarm.

    nis_values : 1-D array of per-step NIS; m : measurement dimension; window : int.
    Returns an int (the step index t of the first alarm) or -1.

    >>> first_alarm(np.r_[np.full(10, 2.0), np.full(10, 6.0)], m=2, window=5)
    12
    """
    x = np.asarray(nis_values, dtype=float)
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    means = np.convolve(x, np.ones(window) / window, mode="valid")  # means[i] ends at step i+window-1
    out = np.flatnonzero((means < lo) | (means > hi))
    return int(out[0] + window - 1) if out.size else -1


# ==================================================================================================
# ch04-crlb
# ==================================================================================================
def crlb_gaussian_mean(n, sigma):
    """Cramer-Rao lower bound on the variance of an unbiased estimate of a Gaussian mean.

    Each sample carries Fisher information 1/sigma**2 and information adds over n independent
    samples, so ``I = n / sigma**2`` and ``CRLB = 1 / I = sigma**2 / n`` (units of sigma squared).

    >>> crlb_gaussian_mean(25, 2.0)
    0.16
    """
    return float(sigma) ** 2 / n


def efficiency(crlb, variance):
    """Efficiency of an estimator: ``CRLB / variance`` (1.0 = efficient, extracts all information).

    >>> round(efficiency(0.16, 0.4), 6)   # mean of the first 10 of 25 samples
    0.4
    """
    return float(crlb) / float(variance)


def fused_variance(noise_cov):
    """Smallest variance for a common quantity seen by k receivers with joint noise covariance C.

    With z = 1 a + v, v ~ N(0, C): Fisher information ``I = 1^T C^-1 1`` (computed with solve), so the
    bound is ``1 / I``. Independent receivers (diagonal C) give ``1 / sum(1/sigma_i**2)``; correlated
    noise adds much less information. noise_cov : shape (k, k). Returns a float (units squared).

    >>> fused_variance(np.diag([4.0, 4.0]))        # two independent sigma = 2 receivers
    2.0
    """
    C = np.asarray(noise_cov, dtype=float)
    ones = np.ones(C.shape[0])
    return float(1.0 / (ones @ np.linalg.solve(C, ones)))


# ==================================================================================================
# ch05-campaigns
# ==================================================================================================
def standard_error(s, runs):
    """Standard error of a campaign mean: ``s / sqrt(runs)`` (s = across-run standard deviation).

    >>> round(standard_error(0.10, 50), 5)
    0.01414
    """
    return float(s) / math.sqrt(runs)


def mse_rmse_ci(mse, s, runs, confidence=0.95):
    """Normal-approximation CI on the MSE, and the RMSE CI obtained by square-rooting its ends.

    ``mse +/- z * s / sqrt(runs)`` with ``z = norm.ppf(1 - (1 - confidence)/2)`` (1.96 at 95 %);
    the square root is monotone, so ``(sqrt(lo), sqrt(hi))`` is the RMSE interval.
    mse, s in squared units (m^2). Returns ``((mse_lo, mse_hi), (rmse_lo, rmse_hi))``.

    >>> [[round(v, 4) for v in pair] for pair in mse_rmse_ci(0.25, 0.10, 50)]
    [[0.2223, 0.2777], [0.4715, 0.527]]
    """
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    half = z * s / math.sqrt(runs)
    lo, hi = mse - half, mse + half
    return (float(lo), float(hi)), (math.sqrt(lo), math.sqrt(hi))


def runs_for_ci_shrink(runs, factor):
    """Runs needed to make a CI ``factor`` times narrower: width ~ 1/sqrt(M), so ``ceil(runs * factor**2)``.

    >>> runs_for_ci_shrink(50, 2)
    200
    """
    return int(math.ceil(runs * factor**2 - 1e-9))


def variance_ratio(empirical_var, predicted_var):
    """Empirical over predicted error variance on one axis, and the implied sigma factor.

    Returns ``(ratio, sqrt(ratio))``; a ratio of 4 means the filter's sigma is 2x too small
    (overconfident) on that axis.

    >>> variance_ratio(0.36, 0.09)
    (4.0, 2.0)
    """
    r = float(empirical_var) / float(predicted_var)
    return r, math.sqrt(r)


def paired_difference_variance(var_a, var_b, rho):
    """Variance of a per-run difference A - B for independent versus paired (same-seed) campaigns.

    Unpaired: ``var_a + var_b``; paired: ``var_a + var_b - 2 * rho * sqrt(var_a * var_b)``.
    Returns ``(unpaired, paired)``.

    >>> [round(v, 6) for v in paired_difference_variance(0.01, 0.01, 0.9)]
    [0.02, 0.002]
    """
    unpaired = float(var_a) + float(var_b)
    return unpaired, unpaired - 2.0 * rho * math.sqrt(var_a * var_b)


# ==================================================================================================
# ch06-trajectories
# ==================================================================================================
def umeyama_2d(gt, est):
    """Rigid 2-D alignment (Umeyama, no scale): rotation R and translation t minimising
    ``sum_t ||gt_t - (R @ est_t + t)||**2`` with det(R) = +1 (a rotation, never a reflection).

    Centre both point sets, ``Sigma = (gt - mu_g)^T (est - mu_e) / T``, SVD ``Sigma = U D V^T``,
    ``S = diag(1, sign(det U det V))``, ``R = U S V^T``, ``t = mu_g - R mu_e``.
    gt, est : (T, 2) metres. Returns ``(R, t)`` as a 2x2 nested list and a list of 2 floats.

    >>> gt = np.array([[0.0, 0], [2, 0], [2, 1]])
    >>> R, t = umeyama_2d(gt, gt - [1.0, 0.0])
    >>> np.allclose(R, np.eye(2)), np.round(t, 6).tolist()
    (True, [1.0, 0.0])
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    mu_g, mu_e = g.mean(axis=0), e.mean(axis=0)
    sigma = (g - mu_g).T @ (e - mu_e) / len(g)
    U, _, Vt = np.linalg.svd(sigma)
    S = np.diag([1.0, np.sign(np.linalg.det(U) * np.linalg.det(Vt))])
    R = U @ S @ Vt
    t = mu_g - R @ mu_e
    return R.tolist(), t.tolist()


def ate(gt, est, align="se"):
    """Absolute trajectory error: RMSE of the per-pose position errors after aligning the estimate.

    ``align`` says which transform is applied to ``est`` first:

    * ``"first"``: anchor the first pose (translate ``est`` so that ``est[0]`` lands on ``gt[0]``),
      the protocol for the lesson's Z and D, which both start at the truth's start;
    * ``"se"`` (the default, as ``lessonkit.ate``): the least-squares rotation and translation
      (:func:`umeyama_2d`), which forgives every error one rigid motion explains;
    * ``None``: no transform (the estimate is already in the truth's frame).

    Then ``sqrt( (1/T) sum_t ||aligned_t - gt_t||**2 )``; gt, est: (T, 2) in metres. Returns a float (m).

    >>> round(ate(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 0.2]]), align="first"), 6)
    0.141421
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    if align == "first":
        e = e + (g[0] - e[0])
    elif align == "se":
        R, t = umeyama_2d(g, e)
        e = e @ np.asarray(R).T + np.asarray(t)
    elif align is not None:
        raise ValueError(f"align: expected 'first', 'se' or None, got {align!r}")
    d = e - g
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def rpe(gt, est, delta=1):
    """Relative pose (translation) error over steps of ``delta`` frames; needs no alignment.

    Increments ``de_t = est[t+delta] - est[t]`` and ``dg_t = gt[t+delta] - gt[t]``;
    ``RPE = sqrt(mean_t ||de_t - dg_t||**2)``. gt, est: (T, d) metres. Returns a float (m).

    >>> rpe(np.array([[0.0, 0], [1, 0], [2, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2]]))
    0.1
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    diff = (e[delta:] - e[:-delta]) - (g[delta:] - g[:-delta])
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


def drift_rate(gt, est):
    """Terminal error as a percentage of the distance travelled along the ground truth.

    ``100 * ||est[-1] - gt[-1]|| / sum_t ||gt[t+1] - gt[t]||`` (path length, not start-to-end distance).

    >>> drift_rate(np.array([[0.0, 0], [20, 0], [40, 0]]), np.array([[0.0, 0], [20, 0], [40, 0.4]]))
    1.0
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    length = np.sum(np.linalg.norm(np.diff(g, axis=0), axis=1))
    return float(100.0 * np.linalg.norm(e[-1] - g[-1]) / length)


# ==================================================================================================
# ch07-trials
# ==================================================================================================
def wilson(k, n, confidence=0.95):
    """Wilson score interval for a success rate k/n.

    With p = k/n and z = norm.ppf(1 - (1 - confidence)/2)::

        centre = (p + z**2/(2n)) / (1 + z**2/n)
        half   = z * sqrt(p(1-p)/n + z**2/(4 n**2)) / (1 + z**2/n)

    Returns ``(centre - half, centre + half)``, always inside [0, 1].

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
    """Success weighted by Path Length over episodes ``[(success, shortest, actual), ...]``.

    ``SPL = (1/N) sum_i success_i * shortest_i / max(shortest_i, actual_i)``; failures count 0 and
    the average is over *all* N episodes. Returns a float in [0, 1].

    >>> round(spl([(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]), 4)
    0.4167
    """
    terms = [s * short / max(short, act) for s, short, act in episodes]
    return float(sum(terms) / len(terms))


def binomial_range(p, n, confidence=0.95):
    """Central range of success *counts* a robot with true rate p produces in n trials.

    ``(binom.ppf(a/2, n, p), binom.ppf(1 - a/2, n, p))`` with a = 1 - confidence; a tuple of ints.

    >>> binomial_range(0.75, 20)
    (11, 18)
    """
    a = 1.0 - confidence
    lo, hi = stats.binom.ppf([a / 2.0, 1.0 - a / 2.0], n, p)
    return int(lo), int(hi)


def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    """Trials per robot to detect true rates p1 vs p2 with a two-sided two-proportion z-test.

    Pooled variance under H0, unpooled under H1 (no continuity correction), ``pbar = (p1 + p2)/2``::

        n = ( z_{1-alpha/2} sqrt(2 pbar (1-pbar)) + z_{power} sqrt(p1(1-p1) + p2(1-p2)) )**2 / (p1-p2)**2

    rounded up to an int.

    >>> trials_per_arm(0.85, 0.70)
    121
    """
    za = stats.norm.ppf(1.0 - alpha / 2.0)
    zb = stats.norm.ppf(power)
    pbar = 0.5 * (p1 + p2)
    root = za * math.sqrt(2.0 * pbar * (1.0 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil(root**2 / (p1 - p2) ** 2 - 1e-9))


# ==================================================================================================
# ch08-lab
# ==================================================================================================
def fusion_step_1d(prior, r_assumed, r_true):
    """One scalar Kalman update that assumes measurement variance ``r_assumed`` (truth: ``r_true``).

    ``K = prior / (prior + r_assumed)``, ``reported = (1 - K) prior``,
    ``actual = (1 - K)**2 prior + K**2 r_true``, ``ratio = actual / reported`` (expected NEES, 1 DOF).
    Returns a dict with float entries ``K``, ``reported``, ``actual``, ``ratio``.

    >>> fusion_step_1d(1.0, 1.0, 4.0)
    {'K': 0.5, 'reported': 0.5, 'actual': 1.25, 'ratio': 2.5}
    """
    K = prior / (prior + r_assumed)
    reported = (1.0 - K) * prior
    actual = (1.0 - K) ** 2 * prior + K**2 * r_true
    return {"K": float(K), "reported": float(reported), "actual": float(actual), "ratio": float(actual / reported)}


def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    """Does a ``runs``-run campaign's *expected* average NEES (the ``ratio`` of the mismatched step)
    fall outside the 1-DOF band ``chi2.ppf([a/2, 1-a/2], runs) / runs``? Returns a bool.

    >>> campaign_detects(1.0, 1.0, 4.0, runs=1), campaign_detects(1.0, 1.0, 4.0, runs=50)
    (False, True)
    """
    ratio = fusion_step_1d(prior, r_assumed, r_true)["ratio"]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs) / runs
    return bool(ratio < lo or ratio > hi)


def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    """Name the regime a lab readout shows: ``'consistent'``, ``'overconfident'``, ``'underconfident'``
    or ``'compensating'`` (the lab's badge calls the consistent regime HONEST).

    Band: ``chi2.ppf([a/2, 1-a/2], runs * dof) / runs``. Inside (edges included) -> consistent; above ->
    overconfident; below -> compensating when the RMSE is within ``rmse_tolerance`` (relative) of the
    honest filter's RMSE (Q and R scaled up together: same gain, inflated P), else underconfident.

    >>> lab_regime(0.3, 1, 50, rmse=0.50, honest_rmse=0.50)
    'compensating'
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    if average_nees > hi:
        return "overconfident"
    if average_nees >= lo:
        return "consistent"
    if abs(rmse / honest_rmse - 1.0) <= rmse_tolerance:
        return "compensating"
    return "underconfident"


# ==================================================================================================
# ch09-drills
# ==================================================================================================
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    """The 60-second drill: verdict, band, and how far off the claimed covariance is.

    band = ``chi2.ppf([a/2, 1-a/2], runs * dof) / runs``; verdict ``'overconfident'`` above,
    ``'underconfident'`` below, ``'consistent'`` inside (edges inside);
    ``variance_factor = dof / average`` (how many times P exceeds the actual error variance) and
    ``gate_width_factor = sqrt(variance_factor)`` (how many times too wide the gates are).
    Returns a dict with keys ``verdict``, ``band`` (lo, hi), ``variance_factor``, ``gate_width_factor``.

    >>> d = diagnose_average_nees(0.4, 2, 100)
    >>> d["verdict"], [round(b, 3) for b in d["band"]], round(d["variance_factor"], 3)
    ('underconfident', [1.627, 2.411], 5.0)
    """
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs * dof) / runs
    verdict = "overconfident" if average > hi else "underconfident" if average < lo else "consistent"
    factor = dof / average
    return {"verdict": verdict, "band": (float(lo), float(hi)), "variance_factor": float(factor),
            "gate_width_factor": math.sqrt(factor)}


def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    """The bounds sheet: for each run count N the band ``chi2.ppf([a/2, 1-a/2], N*dof) / N``.

    Returns a dict ``{N: (lo, hi)}`` keyed by the run counts (the shape of ``lessonkit.bounds_sheet``).

    >>> sheet = bounds_sheet(2, (1, 100))
    >>> [round(b, 3) for b in sheet[100]]
    [1.627, 2.411]
    """
    a = 1.0 - confidence
    out = {}
    for N in run_counts:
        lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], N * dof) / N
        out[int(N)] = (float(lo), float(hi))
    return out


def wilson_overlap(k1, n1, k2, n2, confidence=0.95):
    """Do the Wilson intervals of k1/n1 and k2/n2 overlap? (If they do, the claim "A beats B" is not
    supported by these counts.) Returns a bool.

    >>> wilson_overlap(17, 20, 14, 20)
    True
    """
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)

    def interval(k, n):
        p = k / n
        den = 1.0 + z * z / n
        centre = (p + z * z / (2.0 * n)) / den
        half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den
        return centre - half, centre + half

    lo1, hi1 = interval(k1, n1)
    lo2, hi2 = interval(k2, n2)
    return bool(lo1 <= hi2 and lo2 <= hi1)


# ==================================================================================================
# ch10-mission-margin
# ==================================================================================================
def mission_pass_probability(drift_fraction, length, sd, radius):
    """Chance a mission ends within ``radius`` of the goal when the terminal error is Gaussian with
    mean ``drift_fraction * length`` and standard deviation ``sd``:
    ``Phi((radius - drift_fraction * length) / sd)``. drift_fraction is a fraction (0.01 = 1 %);
    length, sd, radius in metres. Returns a float.

    >>> round(mission_pass_probability(0.01, 200, 0.5, 3), 4)
    0.9772
    """
    return float(stats.norm.cdf((radius - drift_fraction * length) / sd))


def breakeven_drift(length, sd, radius, target=0.95):
    """Drift fraction at which the pass probability equals ``target`` exactly:
    ``(radius - norm.ppf(target) * sd) / length`` (a fraction; x100 for percent).

    >>> round(breakeven_drift(200, 0.5, 3), 6)
    0.010888
    """
    return float((radius - stats.norm.ppf(target) * sd) / length)


def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    """How much the drift may grow, relative to today, before the spec fails:
    ``breakeven_drift(length, sd, radius, target) / drift_fraction - 1`` (0.089 = 8.9 % more drift).

    >>> round(drift_headroom(0.01, 200, 0.5, 3), 4)
    0.0888
    """
    return breakeven_drift(length, sd, radius, target) / drift_fraction - 1.0


FUNCTIONS = {
    "ch01-error-metrics": [rmse_per_axis, rmse_combined, terminal_error, aggregate_runs, angle_error],
    "ch02-nees": [nees, whiten, nees_band, nees_verdict],
    "ch03-nis": [nis, nis_band, gate_accepts, first_alarm],
    "ch04-crlb": [crlb_gaussian_mean, efficiency, fused_variance],
    "ch05-campaigns": [standard_error, mse_rmse_ci, runs_for_ci_shrink, variance_ratio,
                       paired_difference_variance],
    "ch06-trajectories": [umeyama_2d, ate, rpe, drift_rate],
    "ch07-trials": [wilson, spl, binomial_range, trials_per_arm],
    "ch08-lab": [fusion_step_1d, campaign_detects, lab_regime],
    "ch09-drills": [diagnose_average_nees, bounds_sheet, wilson_overlap],
    "ch10-mission-margin": [mission_pass_probability, breakeven_drift, drift_headroom],
}

REFERENCE = {fn.__name__: fn for fns in FUNCTIONS.values() for fn in fns}
