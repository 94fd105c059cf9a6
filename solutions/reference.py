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

    truth, est : arrays of shape (T, n), same units per column (e.g. metres); the error is truth - est.
    Returns n floats, one RMSE per axis (same units).

    >>> rmse_per_axis([[0, 0], [0, 0]], [[3, 0], [-3, 4]])
    [3.0, 2.8284271247461903]
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return [float(v) for v in np.sqrt(np.mean(err**2, axis=0))]


def rmse_combined(truth, est):
    """Combined (position) RMSE: one number for the whole error vector over time.

    truth, est : arrays of shape (T, n), all columns in the same unit. Returns a float (that unit).

    >>> rmse_combined([[0, 0], [0, 0]], [[3, 4], [0, 0]])
    3.5355339059327378
    """
    err = np.asarray(truth, dtype=float) - np.asarray(est, dtype=float)
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def terminal_error(truth, est):
    """Size of the error at the last time step (Euclidean norm).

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
    """Heading error ``truth - est`` in radians, wrapped into ``[-pi, pi)``.

    truth, est : floats or arrays (radians), broadcast together. Returns a float for scalars, else a
    list of floats (an array is fine too).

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
    """Normalized Estimation Error Squared ``e^T P^-1 e`` (without forming ``P^-1``).

    e : error vector, shape (n,) (truth minus estimate). P : claimed covariance, shape (n, n).
    Returns a float; for an honest filter it is chi-square distributed with n degrees of freedom.

    >>> nees(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    5.0
    """
    e = np.asarray(e, dtype=float)
    return float(e @ np.linalg.solve(np.asarray(P, dtype=float), e))


def whiten(e, P):
    """Whitened error ``u`` with ``u @ u`` equal to the NEES, using the lower Cholesky factor of P.

    e : shape (n,), P : shape (n, n). Returns n floats (dimensionless).

    >>> whiten(np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    [1.0, -2.0]
    """
    from scipy.linalg import solve_triangular

    L = np.linalg.cholesky(np.asarray(P, dtype=float))
    u = solve_triangular(L, np.asarray(e, dtype=float), lower=True)
    return [float(x) for x in u]


def nees_band(dof, runs, confidence=0.95):
    """Two-sided ``confidence`` band for the *average* NEES of ``runs`` independent runs of a
    ``dof``-state filter. Returns (lo, hi) floats.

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
    """Normalized Innovation Squared ``nu^T S^-1 nu`` (without forming ``S^-1``).

    nu : innovation, shape (m,); S : innovation covariance, shape (m, m). Returns a float.

    >>> round(nis(np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])), 4)
    1.0514
    """
    nu = np.asarray(nu, dtype=float)
    return float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))


def nis_band(H, window=1, confidence=0.95):
    """Two-sided ``confidence`` band for the NIS averaged over ``window`` steps, for a filter with
    measurement matrix ``H`` of shape (m, n). Returns (lo, hi) floats.

    >>> H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])   # 4-state CV model, 2-D position fixes
    >>> [round(b, 3) for b in nis_band(H, window=100)]
    [1.627, 2.411]
    """
    m = np.asarray(H).shape[0]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], window * m) / window
    return float(lo), float(hi)


def gate_accepts(nu, S, probability=0.99):
    """Validation gate at ``probability``: does it accept the measurement with innovation ``nu``
    (shape (m,)) and innovation covariance ``S`` (m, m)? Returns a bool.

    >>> gate_accepts(np.array([2.0]), np.array([[0.25]]))     # NIS 16: rejected
    False
    """
    nu = np.asarray(nu, dtype=float)
    q = float(nu @ np.linalg.solve(np.asarray(S, dtype=float), nu))
    return bool(q <= stats.chi2.ppf(probability, nu.shape[0]))


def first_alarm(nis_values, m, window, confidence=0.95):
    """First step at which the windowed-average NIS leaves its ``confidence`` band, or -1.

    The window ending at step t (0-based) averages the ``window`` values up to and including t; steps
    before the first full window never alarm; an average strictly outside the band is an alarm.
    nis_values : 1-D array of per-step NIS; m : measurement dimension; window : int. Returns an int.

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
    """Cramer-Rao lower bound on the variance of an unbiased estimate of the mean of ``n``
    independent Gaussian samples of standard deviation ``sigma``. Returns a float (units of sigma
    squared).

    >>> crlb_gaussian_mean(25, 2.0)
    0.16
    """
    return float(sigma) ** 2 / n


def efficiency(crlb, variance):
    """Efficiency of an estimator with variance ``variance`` against the bound ``crlb``
    (1.0 = efficient, never more). Returns a float.

    >>> round(efficiency(0.16, 0.4), 6)   # mean of the first 10 of 25 samples
    0.4
    """
    return float(crlb) / float(variance)


def fused_variance(noise_cov):
    """Smallest variance of an unbiased estimate of one quantity seen by k receivers whose
    noises have joint covariance ``noise_cov`` (k, k). Returns a float (units squared).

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
    """Standard error of a campaign mean over ``runs`` runs whose across-run standard deviation
    is ``s``. Returns a float (units of s).

    >>> round(standard_error(0.10, 50), 5)
    0.01414
    """
    return float(s) / math.sqrt(runs)


def mse_rmse_ci(mse, s, runs, confidence=0.95):
    """Normal-approximation ``confidence`` interval on a campaign's MSE, and the RMSE interval
    that follows from it. mse, s (across-run standard deviation of the squared errors) in m^2.
    Returns ``((mse_lo, mse_hi), (rmse_lo, rmse_hi))``.

    >>> [[round(v, 4) for v in pair] for pair in mse_rmse_ci(0.25, 0.10, 50)]
    [[0.2223, 0.2777], [0.4715, 0.527]]
    """
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    half = z * s / math.sqrt(runs)
    lo, hi = mse - half, mse + half
    return (float(lo), float(hi)), (math.sqrt(lo), math.sqrt(hi))


def runs_for_ci_shrink(runs, factor):
    """Smallest number of runs that makes a ``runs``-run interval ``factor`` times narrower.
    Returns an int.

    >>> runs_for_ci_shrink(50, 2)
    200
    """
    return int(math.ceil(runs * factor**2 - 1e-9))


def variance_ratio(empirical_var, predicted_var):
    """Empirical over predicted error variance on one axis, and the implied factor on sigma.
    Returns ``(ratio, sigma factor)``.

    >>> variance_ratio(0.36, 0.09)
    (4.0, 2.0)
    """
    r = float(empirical_var) / float(predicted_var)
    return r, math.sqrt(r)


def campaign_variance_ratios(errors, P):
    """Empirical over predicted error variance, axis by axis, from a whole campaign's data.

    errors : (M, T, n) array, truth minus estimate of M runs over T steps (the errors of an unbiased
    filter have zero mean, so the empirical variance is the mean of the squared errors over runs and
    steps). P : (T, n, n) the covariance the filter reported at each step (the same in every run).
    Returns n floats: for each axis, the empirical variance over the mean predicted variance.

    >>> e = np.array([[[0.6, 0.3]], [[-0.6, -0.3]]])          # 2 runs, 1 step, 2 axes
    >>> campaign_variance_ratios(e, np.array([0.09 * np.eye(2)]))
    [4.0, 1.0]
    """
    e = np.asarray(errors, dtype=float)
    P = np.asarray(P, dtype=float)
    empirical = np.mean(e**2, axis=(0, 1))
    predicted = np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)
    return [float(v) for v in empirical / predicted]


def rmse_band(errors, percentiles=(5, 95)):
    """The RMSE-over-time band of a campaign, from its error array.

    errors : (M, T, n) array, truth minus estimate of M runs over T steps, n components sharing one
    unit (e.g. the two positions, in metres). At each step the error norm ``|e_ik|`` of every run i is
    one sample. Returns a dict of three T-long lists (metres): ``rmse`` (the root of the mean over runs
    of the squared norm), ``lo`` and ``hi`` (the ``percentiles[0]``-th and ``percentiles[1]``-th
    percentiles of the norm across runs, numpy's default linear interpolation).

    >>> e = np.array([[[3.0, 4.0]], [[0.0, 0.0]]])          # 2 runs, 1 step: norms 5 and 0
    >>> rmse_band(e, (0, 100))
    {'rmse': [3.5355339059327378], 'lo': [0.0], 'hi': [5.0]}
    """
    e = np.asarray(errors, dtype=float)
    norms = np.sqrt(np.sum(e**2, axis=2))                    # (M, T)
    lo, hi = np.percentile(norms, list(percentiles), axis=0)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    return {"rmse": [float(v) for v in rmse], "lo": [float(v) for v in lo], "hi": [float(v) for v in hi]}


def paired_difference_variance(var_a, var_b, rho):
    """Variance of the per-run difference A - B for independent campaigns and for
    paired (same-seed) ones whose per-run results have correlation ``rho``. Returns
    ``(unpaired, paired)``.

    >>> [round(v, 6) for v in paired_difference_variance(0.01, 0.01, 0.9)]
    [0.02, 0.002]
    """
    unpaired = float(var_a) + float(var_b)
    return unpaired, unpaired - 2.0 * rho * math.sqrt(var_a * var_b)


def paired_comparison(a, b, confidence=0.95):
    """Was the difference between two paired campaigns real?

    a, b : the same metric per run (e.g. per-run RMSE in metres) for filters A and B on the same M
    seeds (run i of A and run i of B met the same noise), M >= 2. The per-run differences
    ``d_i = a_i - b_i`` are the data. Returns a dict: ``difference`` (their mean), ``ci`` (lo, hi),
    the ``confidence`` interval of that mean (normal approximation, from the sample standard deviation
    of the d_i), and ``verdict``: ``'a_larger'`` when the whole interval lies above 0, ``'b_larger'``
    when it lies below 0, else ``'not_established'``.

    >>> out = paired_comparison([0.50, 0.60, 0.70], [0.45, 0.56, 0.64])
    >>> round(out["difference"], 4), out["verdict"]
    (0.05, 'a_larger')
    """
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    z = stats.norm.ppf(1.0 - (1.0 - confidence) / 2.0)
    mean = float(np.mean(d))
    half = float(z * np.std(d, ddof=1) / math.sqrt(d.size))
    lo, hi = mean - half, mean + half
    verdict = "a_larger" if lo > 0 else "b_larger" if hi < 0 else "not_established"
    return {"difference": mean, "ci": (lo, hi), "verdict": verdict}


# ==================================================================================================
# ch06-trajectories
# ==================================================================================================
def umeyama_2d(gt, est):
    """Rigid 2-D alignment: the rotation R (det +1, never a reflection) and translation t that
    minimise ``sum_t ||gt_t - (R @ est_t + t)||**2``.

    gt, est : (T, 2) metres. Returns ``(R, t)``: a 2x2 nested list (or array) and 2 floats.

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


def ate_for_question(gt, est, question):
    """The ATE that answers ``question``, with the alignment the question calls for.

    question : ``'navigation'``: how far is the robot from where it believes it is? (what a controller
    navigating on this estimate inherits; the run starts at a known pose, so anchor the first pose and
    apply nothing else) or ``'map'``: how good is the trajectory's shape? (what a map built from it
    inherits; the least-squares rigid alignment of :func:`umeyama_2d` forgives one global rotation and
    translation). gt, est : (T, 2) metres. Returns a dict: ``align`` (``'first'`` or ``'se'``, the
    :func:`ate` option used) and ``ate`` (metres).

    >>> out = ate_for_question(np.array([[0.0, 0], [1, 0]]), np.array([[0.0, 0], [1, 0.2]]), "navigation")
    >>> out["align"], round(out["ate"], 6)
    ('first', 0.141421)
    """
    choice = {"navigation": "first", "map": "se"}
    if question not in choice:
        raise ValueError(f"question: expected 'navigation' or 'map', got {question!r}")
    return {"align": choice[question], "ate": ate(gt, est, align=choice[question])}


def rpe(gt, est, delta=1):
    """Relative pose (translation) error over steps of ``delta`` frames, in metres; needs no
    alignment. gt, est : (T, d) metres. Returns a float.

    >>> rpe(np.array([[0.0, 0], [1, 0], [2, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2]]))
    0.1
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    diff = (e[delta:] - e[:-delta]) - (g[delta:] - g[:-delta])
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


def drift_rate(gt, est):
    """Terminal error as a percentage of the distance travelled along the ground truth.
    gt, est : (T, d) metres. Returns a float (percent).

    >>> drift_rate(np.array([[0.0, 0], [20, 0], [40, 0]]), np.array([[0.0, 0], [20, 0], [40, 0.4]]))
    1.0
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    length = np.sum(np.linalg.norm(np.diff(g, axis=0), axis=1))
    return float(100.0 * np.linalg.norm(e[-1] - g[-1]) / length)


def rpe_over_distance(gt, est, distance):
    """RPE over a stated travel distance (e.g. the 2 m a controller drives between corrections).

    The poses are equally spaced along the ground truth: the spacing is the truth's path length over
    its T - 1 steps, and the frame step is ``delta = round(distance / spacing)`` (at least 1). gt, est :
    (T, d) metres; distance in metres. Returns a dict: ``delta`` (int, frames) and ``rpe`` (metres,
    :func:`rpe` at that delta).

    >>> gt = np.array([[0.0, 0], [0.5, 0], [1.0, 0], [1.5, 0]])
    >>> rpe_over_distance(gt, gt + [[0, 0], [0, 0.05], [0, 0.1], [0, 0.15]], 1.0)
    {'delta': 2, 'rpe': 0.1}
    """
    g = np.asarray(gt, dtype=float)
    spacing = np.sum(np.linalg.norm(np.diff(g, axis=0), axis=1)) / (len(g) - 1)
    delta = max(1, int(round(distance / spacing)))
    return {"delta": delta, "rpe": rpe(gt, est, delta=delta)}


# ==================================================================================================
# ch07-trials
# ==================================================================================================
def wilson(k, n, confidence=0.95):
    """Wilson score interval at ``confidence`` for a success rate of ``k`` successes in ``n`` trials.
    Returns (lo, hi), always inside [0, 1].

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
    """Success weighted by Path Length over ``episodes = [(success, shortest, actual), ...]``
    (success 0 or 1, path lengths in metres). Returns a float in [0, 1].

    >>> round(spl([(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]), 4)
    0.4167
    """
    terms = [s * short / max(short, act) for s, short, act in episodes]
    return float(sum(terms) / len(terms))


def binomial_range(p, n, confidence=0.95):
    """Central ``confidence`` range of the success *counts* a robot with true rate ``p``
    produces in ``n`` trials. Returns (lo, hi) ints.

    >>> binomial_range(0.75, 20)
    (11, 18)
    """
    a = 1.0 - confidence
    lo, hi = stats.binom.ppf([a / 2.0, 1.0 - a / 2.0], n, p)
    return int(lo), int(hi)


def trials_per_arm(p1, p2, alpha=0.05, power=0.8):
    """Trials per robot to detect true rates p1 vs p2 with a two-sided two-proportion z-test at
    level ``alpha`` with ``power`` (pooled variance under the null hypothesis, separate variances
    under the alternative, no continuity correction). Returns an int (rounded up).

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
    """One scalar Kalman update with prior variance ``prior`` that assumes measurement variance
    ``r_assumed`` while the sensor's is ``r_true``. Returns a dict of floats: ``K`` (gain),
    ``reported`` (the variance the filter reports), ``actual`` (the variance of its real error) and
    ``ratio`` = actual / reported (the expected NEES).

    >>> fusion_step_1d(1.0, 1.0, 4.0)
    {'K': 0.5, 'reported': 0.5, 'actual': 1.25, 'ratio': 2.5}
    """
    K = prior / (prior + r_assumed)
    reported = (1.0 - K) * prior
    actual = (1.0 - K) ** 2 * prior + K**2 * r_true
    return {"K": float(K), "reported": float(reported), "actual": float(actual), "ratio": float(actual / reported)}


def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):
    """Does a ``runs``-run campaign's *expected* average NEES (the ``ratio`` of the mismatched
    step) fall outside its 1-DOF ``confidence`` band? Returns a bool.

    >>> campaign_detects(1.0, 1.0, 4.0, runs=1), campaign_detects(1.0, 1.0, 4.0, runs=50)
    (False, True)
    """
    ratio = fusion_step_1d(prior, r_assumed, r_true)["ratio"]
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], runs) / runs
    return bool(ratio < lo or ratio > hi)


def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):
    """Name the regime a lab readout shows: ``'consistent'``, ``'overconfident'``,
    ``'underconfident'`` or ``'compensating'`` (the lab's badge calls the consistent regime HONEST).

    average_nees over ``runs`` runs of a ``dof``-state filter, its ``rmse`` and the honest filter's
    ``honest_rmse``; two RMSEs within ``rmse_tolerance`` (relative) count as the same. Returns a str.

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


def lab_evidence(nees_runs, sq_err_runs, honest_sq_err_runs, dof, confidence=0.95, rmse_tolerance=0.05):
    """Name the regime of one lab configuration from its campaign's data, and show the evidence.

    nees_runs : (M,) each run's NEES averaged over its steps (after the transient), for a
    ``dof``-state filter; sq_err_runs : (M,) each run's mean squared position error per axis (m^2);
    honest_sq_err_runs : (M,) the same for the honestly tuned filter in the same world (same seeds).
    Returns a dict: ``average_nees`` (over all runs), ``band`` (lo, hi) for an M-run average at
    ``confidence``, ``rmse`` and ``honest_rmse`` (metres, over all runs and steps) and ``regime``
    (the words of :func:`lab_regime`).

    >>> out = lab_evidence([1.1, 0.9], [0.25, 0.25], [0.25, 0.25], 1)
    >>> out["regime"], [round(b, 4) for b in out["band"]], out["rmse"]
    ('consistent', [0.0253, 3.6889], 0.5)
    """
    x = np.asarray(nees_runs, dtype=float)
    M = x.size
    a = 1.0 - confidence
    lo, hi = stats.chi2.ppf([a / 2.0, 1.0 - a / 2.0], M * dof) / M
    average = float(np.mean(x))
    rmse = math.sqrt(float(np.mean(sq_err_runs)))
    honest_rmse = math.sqrt(float(np.mean(honest_sq_err_runs)))
    regime = lab_regime(average, dof, M, rmse=rmse, honest_rmse=honest_rmse, confidence=confidence,
                        rmse_tolerance=rmse_tolerance)
    return {"average_nees": average, "band": (float(lo), float(hi)), "rmse": rmse, "honest_rmse": honest_rmse,
            "regime": regime}


# ==================================================================================================
# ch09-drills
# ==================================================================================================
def diagnose_average_nees(average, dof, runs, confidence=0.95):
    """The 60-second drill for an average NEES over ``runs`` runs of a ``dof``-state filter.

    Returns a dict: ``verdict`` (``'overconfident'`` / ``'underconfident'`` / ``'consistent'``, edges
    inside), ``band`` (lo, hi) at ``confidence``, ``variance_factor`` (how many times P exceeds the
    actual error variance) and ``gate_width_factor`` (how many times too wide the gates are).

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


def interview_drill(average, dof, runs, confidence=0.95):
    """The interview answer to "our tracker's NEES, averaged over ``runs`` runs, is ``average``":
    diagnosis, consequence and fix direction, each one word of a fixed vocabulary.

    Returns a dict of three strings:

    * ``diagnosis``: ``'overconfident'`` (above the ``runs``-run band of a ``dof``-state filter),
      ``'underconfident'`` (below it) or ``'consistent'`` (inside, edges included);
    * ``consequence``: ``'gates_too_narrow'`` (P and S too small: the gates reject good measurements
      and every consumer trusts the estimate more than it should), ``'gates_too_wide'`` (P and S too
      large: clutter and wrong associations get in, planners and fusion over-buffer) or ``'none'``;
    * ``fix``: ``'raise_noise'`` (the assumed noise is too small: raise it), ``'lower_noise'`` (too
      large: bring Q and R down together, then re-run the same campaign) or ``'keep'`` (inside the
      band: sampling noise is no reason to retune).

    >>> interview_drill(0.4, 2, 100)
    {'diagnosis': 'underconfident', 'consequence': 'gates_too_wide', 'fix': 'lower_noise'}
    """
    verdict = diagnose_average_nees(average, dof, runs, confidence)["verdict"]
    consequence = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
    fix = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}
    return {"diagnosis": verdict, "consequence": consequence[verdict], "fix": fix[verdict]}


def bounds_sheet(dof, run_counts=(1, 10, 50, 100), confidence=0.95):
    """The bounds sheet: the average-NEES band of a ``dof``-state filter for each run count.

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
    """Do the Wilson intervals of k1/n1 and k2/n2 at ``confidence`` overlap? (If they do, the
    claim "A beats B" is not supported by these counts.) Returns a bool.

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


def red_flags(report):
    """The red flags a claimed evaluation shows, as a sorted list of words (empty for a sound report).

    ``report`` is a dict with every key present:
    ``metric`` (the headline: ``'rmse'``, ``'ate'``, ``'rpe'``, ``'nees'``, ``'nis'`` or
    ``'success_rate'``), ``value``, ``interval`` ([lo, hi] quoted with it, or None), ``runs`` (the
    independent runs or trials behind it), ``successes`` (for a success rate, else None),
    ``consistency`` (None, or the consistency evidence ``{"statistic": "nees" or "nis", "average",
    "dof", "averaged_over": how many samples the average has, "band_for": how many samples the band it
    was judged against was built for}``) and ``tuned_for`` (``'rmse'`` when Q and R were tuned for
    minimal RMSE, else None).

    The flags: ``'single_run'`` (fewer than 2 runs); ``'no_interval'`` (an accuracy metric -
    rmse, ate, rpe - or a success rate without an interval); ``'accuracy_only'`` (an accuracy metric
    with no consistency evidence); ``'wrong_band'`` (an average judged against a band built for
    another number of samples); ``'nis_only'`` (consistency argued from NIS alone);
    ``'interval_too_narrow'`` (a success-rate interval whose lower end lies more than 0.005 above the
    95 % Wilson interval's); ``'tuned_on_rmse'``.

    >>> red_flags({"metric": "rmse", "value": 0.45, "interval": None, "runs": 1, "successes": None,
    ...            "consistency": None, "tuned_for": None})
    ['accuracy_only', 'no_interval', 'single_run']
    """
    flags = []
    accuracy = report["metric"] in ("rmse", "ate", "rpe")
    rate = report["metric"] == "success_rate"
    if report["runs"] < 2:
        flags.append("single_run")
    if (accuracy or rate) and report["interval"] is None:
        flags.append("no_interval")
    c = report["consistency"]
    if accuracy and c is None:
        flags.append("accuracy_only")
    if c is not None:
        if c["band_for"] != c["averaged_over"]:
            flags.append("wrong_band")
        if c["statistic"] == "nis":
            flags.append("nis_only")
    if rate and report["interval"] is not None:
        k, n = report["successes"], report["runs"]
        z = stats.norm.ppf(0.975)
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        if report["interval"][0] > centre - half + 0.005:
            flags.append("interval_too_narrow")
    if report["tuned_for"] == "rmse":
        flags.append("tuned_on_rmse")
    return sorted(flags)


# ==================================================================================================
# ch10-mission-margin
# ==================================================================================================
def mission_pass_probability(drift_fraction, length, sd, radius):
    """Chance a mission ends within ``radius`` of the goal when the terminal error is
    Gaussian with mean ``drift_fraction * length`` and standard deviation ``sd``. drift_fraction is a
    fraction (0.01 = 1 %); length, sd, radius in metres. Returns a float.

    >>> round(mission_pass_probability(0.01, 200, 0.5, 3), 4)
    0.9772
    """
    return float(stats.norm.cdf((radius - drift_fraction * length) / sd))


def breakeven_drift(length, sd, radius, target=0.95):
    """Drift fraction at which the pass probability equals ``target`` exactly (a fraction;
    x100 for percent).

    >>> round(breakeven_drift(200, 0.5, 3), 6)
    0.010888
    """
    return float((radius - stats.norm.ppf(target) * sd) / length)


def drift_headroom(drift_fraction, length, sd, radius, target=0.95):
    """How much the drift may grow, relative to today's ``drift_fraction``, before the spec
    fails (0.089 = 8.9 % more drift). Returns a float.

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
                       campaign_variance_ratios, rmse_band, paired_difference_variance, paired_comparison],
    "ch06-trajectories": [umeyama_2d, ate, ate_for_question, rpe, rpe_over_distance, drift_rate],
    "ch07-trials": [wilson, spl, binomial_range, trials_per_arm],
    "ch08-lab": [fusion_step_1d, campaign_detects, lab_regime, lab_evidence],
    "ch09-drills": [diagnose_average_nees, interview_drill, bounds_sheet, wilson_overlap, red_flags],
    "ch10-mission-margin": [mission_pass_probability, breakeven_drift, drift_headroom],
}

REFERENCE = {fn.__name__: fn for fns in FUNCTIONS.values() for fn in fns}
