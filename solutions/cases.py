"""Every graded check of the ten assignments, as data (see solutions/REFERENCE.md for the contract).

``CASES[assignment]`` is a list of dicts, one per check, in notebook order::

    part       part name; the part id is f"{assignment}/{part}" and the test cell's grade_id is
               f"test_{part}"
    function   contract name of the student's function (also the key in reference.REFERENCE)
    args       Python source of the positional arguments (evaluated with only ``np`` = numpy in scope),
               e.g. "np.array([0.3, -0.4]), np.diag([0.09, 0.04])"
    kwargs     dict of plain-literal keyword arguments
    points     points of this check; a part's points are the sum over its checks
    tol        numbers match when math.isclose(value, expected, rel_tol=tol, abs_tol=tol)
    visible    True: shown to students (the lesson's worked example); False: hidden test
    published  for visible checks, the figure the lesson prints (the notebook's visible ``expected=``);
               reference value and published figure agree within ``tol`` (tested)
    select     None, a dict key, or a list of keys: compare only those entries of a dict result
    hint       what a failure most likely means and which section to reread

``FORBIDDEN`` lists, per function, names the function's code must not use (checked on the code
objects, see REFERENCE.md); ``"*"`` applies to every graded function.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

LESSONKIT_HINT = ("Implement this with numpy/scipy yourself: graded functions may not call lessonkit "
                  "(the exercise is to build what the library does)")

FORBIDDEN = {
    "*": {"names": ["lessonkit"], "hint": LESSONKIT_HINT},
    "nees": {"names": ["inv", "pinv"],
             "hint": "Use np.linalg.solve(P, e), not an explicit inverse (np.linalg.inv): it is cheaper and "
                     "numerically stabler - see Chapter 2, 'The statistic'"},
    "nis": {"names": ["inv", "pinv"],
            "hint": "Use np.linalg.solve(S, nu), not an explicit inverse (np.linalg.inv) - see Chapter 3, "
                    "'The innovation test'"},
    "wilson": {"names": ["proportion_confint", "binomtest"],
               "hint": "Build the Wilson interval from its formula (centre and half-width); statsmodels/scipy "
                       "are for checking it, not for the answer - see Chapter 7, 'The Wilson interval'"},
}

_H = {
    # ch01
    "rmse_per_axis": "RMSE per axis squares the errors, averages over time (axis 0) and then takes the root - "
                     "average over time, not over axes - see Chapter 1, 'RMSE, one axis at a time'",
    "rmse_combined": "Combined RMSE is sqrt(mean over time of the squared error norm) = the Pythagorean sum of the "
                     "per-axis RMSEs, not their mean and not the terminal error - see Chapter 1, 'The terminal-error trap, by hand'",
    "terminal_error": "Terminal error is the norm of the error at the last step only (not the worst step, not "
                      "the RMSE) - see Chapter 1, 'The terminal-error trap, by hand'",
    "aggregate_runs": "Report median, mean, max and the failure count over ALL runs (a failure is a value strictly "
                      "above the threshold); dropping the failed run or averaging medians hides the tail - see "
                      "Chapter 1, 'Across runs: mean, median, max and failures'",
    "angle_error": "Heading differences must be wrapped into [-pi, pi) before use: a raw difference of 359 deg vs "
                   "1 deg is 2 deg, not 358 deg (work in radians) - see Chapter 1, 'RMSE, one axis at a time'",
    # ch02
    "nees": "NEES is e^T P^-1 e with the full P (off-diagonal terms matter), computed with np.linalg.solve; "
            "dividing by the diagonal only ignores the correlation - see Chapter 2, 'The statistic'",
    "whiten": "Whiten with the lower Cholesky factor L of P (P = L L^T) and solve L u = e; dividing by "
              "sqrt(diag(P)) ignores the correlation - see Chapter 2, 'Why it is chi-square: whitening'",
    "nees_band": "The average of N runs of chi2(n) is chi2(N n) / N: use N*dof degrees of freedom AND divide "
                 "the quantiles by the number of runs - see Chapter 2, 'Bands: one sample, and an average of many'",
    "nees_verdict": "Compare the campaign average with the N-run band (not the single-run band): above -> "
                    "overconfident, below -> underconfident, inside -> consistent - see Chapter 2, 'The verdicts'",
    # ch03
    "nis": "NIS is nu^T S^-1 nu computed with np.linalg.solve(S, nu) using the full innovation covariance S - "
           "see Chapter 3, 'Move the test from the state to the measurement'",
    "nis_band": "NIS uses the measurement dimension m = H.shape[0], not the state dimension n = H.shape[1]; "
                "and the window average of K steps has band chi2.ppf(q, K m) / K - see Chapter 3, 'Move the test from the state to the "
                "measurement'",
    "gate_accepts": "The gate compares the squared Mahalanobis distance (the NIS itself, not its square root) "
                    "with chi2.ppf(probability, m), m the measurement dimension - see Chapter 3, 'The "
                    "validation gate'",
    "first_alarm": "Average the last `window` NIS values (full windows only), compare with chi2.ppf(q, window m) "
                   "/ window, and return the index of the step that ends the first window outside the band "
                   "(-1 if none) - see Chapter 3, 'The windowed monitor and the validation gate'",
    # ch04
    "crlb_gaussian_mean": "Fisher information adds over samples, I = n / sigma^2, and the CRLB is 1/I = "
                          "sigma^2 / n (a variance, not a standard deviation) - see Chapter 4, 'The bound and efficiency'",
    "efficiency": "Efficiency is CRLB / variance of the estimator (at most 1), not the inverse ratio - see "
                  "Chapter 4, 'The bound and efficiency'",
    "fused_independent": "For independent receivers information adds: I = sum 1/sigma_i^2 and the bound is 1/I "
                         "(a variance) - see Chapter 4, 'Two receivers are not twice as good'",
    "fused_correlated": "Information adds only for independent noise: with correlated receivers use the full "
                        "covariance, I = 1^T C^-1 1 (solve, not inverse), so duplication adds little - see "
                        "Chapter 4, 'Two receivers are not twice as good'",
    # ch05
    "standard_error": "The standard error of a mean over M runs is s / sqrt(M) - see Chapter 5, 'How many runs'",
    "mse_rmse_ci": "CI on the MSE is mse +/- z s / sqrt(M) with z = norm.ppf(0.975) at 95 %; the RMSE CI is the "
                   "square root of the MSE CI's ends (not sqrt of the half-width) - see Chapter 5, 'Worked "
                   "campaign'",
    "runs_for_ci_shrink": "CI width scales as 1/sqrt(M): shrinking it by a factor f needs f^2 times the runs, "
                          "not f times - see Chapter 5, 'How many runs'",
    "variance_ratio": "Ratio = empirical variance / predicted variance, and the sigma factor is its square root "
                      "- see Chapter 5, 'Empirical versus predicted covariance'",
    "paired_difference_variance": "Unpaired: var_a + var_b; paired: subtract 2 rho sqrt(var_a var_b) (the factor "
                                  "2 and the covariance, not the correlation alone) - see Chapter 5, 'Pair the "
                                  "runs'",
    # ch06
    "ate": "ATE is the RMSE of the per-pose position error norms after alignment - see Chapter 6, 'ATE'",
    "rpe": "RPE compares motion increments (est[t+delta]-est[t] minus gt[t+delta]-gt[t]), not absolute "
           "positions; respect delta - see Chapter 6, 'RPE'",
    "drift_rate": "Drift rate = terminal error / distance travelled along the path (sum of step lengths, not the "
                  "start-to-end distance), in percent - see Chapter 6, 'Drift rate'",
    "umeyama_2d": "Centre both sets, SVD the cross-covariance gt^T est, and fix the determinant so R is a "
                  "rotation, never a reflection; t = mu_gt - R mu_est - see Chapter 6, 'Alignment'",
    # ch07
    "wilson": "Use the Wilson score interval (shrunken centre, half-width with z^2/(4 n^2)); the Wald interval "
              "p +/- z sqrt(p(1-p)/n) collapses at 0/n and n/n - see Chapter 7, 'The Wilson interval'",
    "spl": "SPL averages success * shortest / max(shortest, actual) over ALL episodes (failures count 0), not "
           "over successes only - see Chapter 7, 'SPL'",
    "binomial_range": "The spread of success counts is binom.ppf(a/2, n, p) to binom.ppf(1 - a/2, n, p) - see "
                      "Chapter 7, 'How much 20 trials wobble'",
    "trials_per_arm": "Two-sided test: z_{1-alpha/2} with the pooled variance 2 pbar (1-pbar) under H0 plus "
                      "z_{power} with p1(1-p1) + p2(1-p2), squared over (p1-p2)^2, rounded up - see Chapter 7, "
                      "'How many trials'",
    # ch08
    "mismatched_step": "The actual error variance uses the true R: (1-K)^2 prior + K^2 r_true, while the gain and "
                       "the reported variance use the assumed R - see Chapter 8, 'Experiment 1 in one "
                       "dimension'",
    "honest_step": "With r_assumed = r_true the reported and actual variances agree and the ratio is 1 - see "
                   "Chapter 8, 'Experiment 1 in one dimension'",
    "campaign_detects": "Compare the expected NEES ratio with the runs-averaged 1-DOF band chi2.ppf(q, N) / N; one "
                        "run rarely detects, fifty usually do - see Chapter 8, 'Single step versus campaign'",
    "lab_regime": "Low NEES with an unchanged RMSE is compensating (Q and R scaled together), low NEES with a worse "
                  "RMSE is underconfident; above the band is overconfident - see Chapter 8, 'Experiment 4: "
                  "compensating errors'",
    # ch09
    "drill_verdict": "Locate the average against the N-run band chi2.ppf(q, N n)/N (divided by runs): below is "
                     "underconfident, above overconfident - see Chapter 9, 'The 60-second drill'",
    "drill_band": "The band for an N-run average uses N*dof degrees of freedom and is divided by N - see "
                  "Chapter 9, 'The 60-second drill'",
    "drill_factors": "Variance factor = dof / average (how much P is inflated; not average / dof); the gate "
                     "width factor is its square root - see Chapter 9, 'The 60-second drill'",
    "bounds_sheet": "One band per run count N: chi2.ppf([a/2, 1-a/2], N dof) / N, in the order given - see "
                    "Chapter 9, 'The bounds sheet'",
    "wilson_overlap": "Compare Wilson intervals (not Wald, not point estimates): overlapping intervals mean the "
                      "claim is not supported - see Chapter 9, 'Is this improvement real?'",
    # ch10
    "mission_pass_probability": "P(pass) = Phi((radius - drift_fraction * length) / sd), one-sided, with drift as "
                                "a fraction (0.01 = 1 %) - see Chapter 10, 'The mission margin'",
    "breakeven_drift": "Solve Phi((radius - d L)/sd) = target: d = (radius - norm.ppf(target) sd) / L, one-sided "
                       "z (1.645 at 95 %), as a fraction not a percent - see Chapter 10, 'Stress the margin'",
    "drift_headroom": "Headroom = breakeven drift / current drift - 1 (relative growth allowed) - see Chapter 10, "
                      "'Stress the margin'",
}


def _c(part, function, args, points, *, kwargs=None, tol=1e-6, visible=False, published=None, select=None,
       hint=None):
    return {"part": part, "function": function, "args": args, "kwargs": dict(kwargs or {}), "points": points,
            "tol": tol, "visible": visible, "published": published, "select": select,
            "hint": hint or _H[part]}


_FIVE = "np.array([[0.0, 0.0]] * 5), -np.array([[0.3, 0.1], [-0.4, 0.2], [0.5, -0.3], [0.2, 0.4], [-0.1, 0.0]])"
_TEN = "np.array([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]), 1.0"
_GT = "np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]])"
_Z = "np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])"
_D = "np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])"
_LOOP_GT = "np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]])"
_LOOP_EST = "np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])"
_SHAPE = "np.array([[0.0, 0], [3, 0], [3, 1], [1, 2], [-1, 0.5]])"
# recorded NIS streams (m = 2) whose innovation variance jumps 2.5x at step 250; no false alarm before it
_STREAM = "np.random.default_rng(2027).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 100"
_STREAM_SHORT = "np.random.default_rng(2033).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 20"

CASES = {
    "ch01-error-metrics": [
        _c("rmse_per_axis", "rmse_per_axis", _FIVE, 1.0, tol=1e-5, visible=True, published=[0.33166, 0.24495]),
        _c("rmse_per_axis", "rmse_per_axis", "np.array([[1.0, 2, 3], [4, 5, 6]]), np.array([[1.5, 2, 1], [4, 3, 6]])",
           0.5),
        _c("rmse_per_axis", "rmse_per_axis", "np.zeros((4, 1)), np.array([[1.0], [-1.0], [2.0], [0.0]])", 0.5),
        _c("rmse_combined", "rmse_combined", _FIVE, 1.0, tol=1e-5, visible=True, published=0.41231),
        _c("rmse_combined", "rmse_combined", "np.array([[0.0, 0], [0, 0], [0, 0]]), np.array([[3.0, 4], [0, 1], [1, 0]])",
           0.5),
        _c("rmse_combined", "rmse_combined", "np.array([[1.0, 1, 1], [2, 2, 2]]), np.array([[1.0, 0, 1], [0, 2, 5]])",
           0.5),
        _c("terminal_error", "terminal_error", _FIVE, 1.0, tol=1e-9, visible=True, published=0.1),
        _c("terminal_error", "terminal_error", "np.array([[0.0, 0], [5, 5], [1, 1]]), np.array([[0.0, 0], [0, 0], [4, 5]])",
           1.0),
        _c("aggregate_runs", "aggregate_runs", _TEN, 1.0, tol=1e-6, visible=True,
           published={"median": 0.315, "mean": 0.692, "max": 4.10, "failures": 1}),
        _c("aggregate_runs", "aggregate_runs", "np.array([0.5, 2.5, 0.4, 3.0, 0.6, 0.45]), 2.0", 1.0),
        _c("aggregate_runs", "aggregate_runs", "np.array([0.2, 0.25, 0.3]), 0.25", 0.5),
        _c("angle_error", "angle_error", "np.deg2rad(1.0), np.deg2rad(359.0)", 1.0, tol=1e-9, visible=True,
           published=0.03490658503988659),
        _c("angle_error", "angle_error", "np.array([3.0, -3.0, 0.5]), np.array([-3.0, 3.0, 0.25])", 1.0),
        _c("angle_error", "angle_error", "10.0, 0.0", 0.5),
    ],
    "ch02-nees": [
        _c("nees", "nees", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, tol=1e-9, visible=True, published=5.0),
        _c("nees", "nees", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 1.0, tol=1e-9,
           visible=True, published=7.125),
        _c("nees", "nees", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
           1.0),
        _c("nees", "nees", "np.array([0.2, 0.2]), np.array([[0.04, -0.03], [-0.03, 0.04]])", 1.0),
        _c("whiten", "whiten", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, tol=1e-9, visible=True,
           published=[1.0, -2.0]),
        _c("whiten", "whiten", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 1.0),
        _c("whiten", "whiten", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
           1.0),
        _c("nees_band", "nees_band", "2, 1", 0.5, tol=1e-4, visible=True, published=[0.0506, 7.3778]),
        _c("nees_band", "nees_band", "2, 50", 0.5, tol=1e-4, visible=True, published=[1.4844, 2.5912]),
        _c("nees_band", "nees_band", "4, 20", 0.5),
        _c("nees_band", "nees_band", "1, 50", 0.5, kwargs={"confidence": 0.9}),
        _c("nees_band", "nees_band", "6, 1", 0.5, kwargs={"confidence": 0.99}),
        _c("nees_verdict", "nees_verdict", "7.1, 2, 50", 0.5, visible=True, published="overconfident"),
        _c("nees_verdict", "nees_verdict", "2.1, 2, 50", 0.5),
        _c("nees_verdict", "nees_verdict", "0.4, 2, 100", 0.5),
        _c("nees_verdict", "nees_verdict", "1.45, 1, 50", 0.5),
        _c("nees_verdict", "nees_verdict", "3.5, 2, 1", 0.5),
    ],
    "ch03-nis": [
        _c("nis", "nis", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 1.0, tol=1e-4, visible=True,
           published=1.0514),
        _c("nis", "nis", "np.array([2.0]), np.array([[0.25]])", 0.5),
        _c("nis", "nis", "np.array([0.5, -1.0, 0.3]), np.array([[1.0, 0.2, 0.0], [0.2, 2.0, 0.4], [0.0, 0.4, 0.8]])",
           0.5),
        _c("nis_band", "nis_band", "np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])", 1.0, kwargs={"window": 100},
           tol=1e-3, visible=True, published=[1.627, 2.411]),
        _c("nis_band", "nis_band", "np.array([[1.0, 0]])", 0.5),
        _c("nis_band", "nis_band", "np.eye(3, 6)", 0.5, kwargs={"window": 20, "confidence": 0.99}),
        _c("gate_accepts", "gate_accepts", "np.array([2.0]), np.array([[0.25]])", 0.5, visible=True, published=False),
        _c("gate_accepts", "gate_accepts", "np.array([2.0]), np.array([[4.0]])", 0.5, visible=True, published=True),
        _c("gate_accepts", "gate_accepts", "np.array([4.0, 0.0]), np.eye(2)", 0.5),
        _c("gate_accepts", "gate_accepts", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 0.5),
        _c("gate_accepts", "gate_accepts", "np.array([2.5, 0.0, 0.0]), np.eye(3)", 0.5, kwargs={"probability": 0.9}),
        _c("first_alarm", "first_alarm", "np.r_[np.full(10, 2.0), np.full(10, 6.0)], 2, 5", 1.0, visible=True,
           published=12),
        _c("first_alarm", "first_alarm", _STREAM, 1.0),
        _c("first_alarm", "first_alarm", _STREAM_SHORT, 0.5),
        _c("first_alarm", "first_alarm", "np.full(30, 2.0), 2, 10", 0.5),
        _c("first_alarm", "first_alarm", "np.r_[np.full(20, 1.0), np.full(20, 0.1)], 1, 8", 0.5),
    ],
    "ch04-crlb": [
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "25, 2.0", 1.0, tol=1e-9, visible=True, published=0.16),
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "4, 0.5", 0.5),
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "1, 3.0", 0.5),
        _c("efficiency", "efficiency", "0.16, 0.4", 0.5, tol=1e-9, visible=True, published=0.4),
        _c("efficiency", "efficiency", "0.16, 0.16", 0.5, tol=1e-9, visible=True, published=1.0),
        _c("efficiency", "efficiency", "0.0625, 0.1", 0.5),
        _c("efficiency", "efficiency", "0.25, 1.0", 0.5),
        _c("fused_independent", "fused_variance", "np.diag([4.0, 4.0])", 1.0, tol=1e-9, visible=True, published=2.0),
        _c("fused_independent", "fused_variance", "np.diag([4.0, 1.0])", 0.5),
        _c("fused_independent", "fused_variance", "np.diag([1.0, 2.0, 4.0])", 0.5),
        _c("fused_correlated", "fused_variance", "4.0 * np.array([[1.0, 0.8], [0.8, 1.0]])", 1.0, tol=1e-9,
           visible=True, published=3.6),
        _c("fused_correlated", "fused_variance", "np.array([[4.0, 1.2], [1.2, 1.0]])", 0.5),
        _c("fused_correlated", "fused_variance", "np.array([[1.0, 0.5, 0.2], [0.5, 1.0, 0.5], [0.2, 0.5, 1.0]])", 0.5),
    ],
    "ch05-campaigns": [
        _c("standard_error", "standard_error", "0.10, 50", 1.0, tol=1e-5, visible=True, published=0.01414),
        _c("standard_error", "standard_error", "0.3, 200", 0.5),
        _c("standard_error", "standard_error", "1.2, 12", 0.5),
        _c("mse_rmse_ci", "mse_rmse_ci", "0.25, 0.10, 50", 1.0, tol=1e-4, visible=True,
           published=[[0.2223, 0.2777], [0.4715, 0.5270]]),
        _c("mse_rmse_ci", "mse_rmse_ci", "1.0, 0.5, 100", 0.5),
        _c("mse_rmse_ci", "mse_rmse_ci", "0.04, 0.02, 30", 0.5, kwargs={"confidence": 0.9}),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "50, 2", 0.5, visible=True, published=200),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "50, 4", 0.5, visible=True, published=800),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "30, 3", 0.5),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "10, 1.5", 0.5),
        _c("variance_ratio", "variance_ratio", "0.36, 0.09", 1.0, tol=1e-9, visible=True, published=[4.0, 2.0]),
        _c("variance_ratio", "variance_ratio", "0.05, 0.2", 0.5),
        _c("variance_ratio", "variance_ratio", "0.09, 0.09", 0.5),
        _c("paired_difference_variance", "paired_difference_variance", "0.01, 0.01, 0.9", 1.0, tol=1e-9,
           visible=True, published=[0.02, 0.002]),
        _c("paired_difference_variance", "paired_difference_variance", "0.04, 0.01, 0.5", 0.5),
        _c("paired_difference_variance", "paired_difference_variance", "0.02, 0.03, 0.0", 0.5),
    ],
    "ch06-trajectories": [
        _c("ate", "ate", f"{_GT}, {_Z}", 0.5, tol=1e-5, visible=True, published=0.17889),
        _c("ate", "ate", f"{_GT}, {_D}", 0.5, tol=1e-5, visible=True, published=0.24495),
        _c("ate", "ate", f"{_LOOP_GT}, {_LOOP_EST}", 1.0),
        _c("rpe", "rpe", f"{_GT}, {_Z}", 0.5, tol=1e-5, visible=True, published=0.36056),
        _c("rpe", "rpe", f"{_GT}, {_D}", 0.5, tol=1e-9, visible=True, published=0.1),
        _c("rpe", "rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5),
        _c("rpe", "rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, kwargs={"delta": 2}),
        _c("drift_rate", "drift_rate", f"{_GT}, {_D}", 1.0, tol=1e-9, visible=True, published=10.0),
        _c("drift_rate", "drift_rate", f"{_LOOP_GT}, {_LOOP_EST}", 1.0),
        _c("umeyama_2d", "umeyama_2d", f"{_SHAPE}, ({_SHAPE} - [1.0, 2.0]) @ np.array([[0.0, -1.0], [1.0, 0.0]])",
           1.0, tol=1e-9, visible=True, published=[[[0.0, -1.0], [1.0, 0.0]], [1.0, 2.0]]),
        _c("umeyama_2d", "umeyama_2d", f"{_SHAPE}, {_SHAPE} * np.array([-1.0, 1.0])", 1.0),
        _c("umeyama_2d", "umeyama_2d",
           f"{_SHAPE}, {_SHAPE} @ np.array([[0.8, 0.6], [-0.6, 0.8]]) + [0.5, -0.25] + 0.01 * np.cos(np.arange(10.0).reshape(5, 2))",
           1.0),
    ],
    "ch07-trials": [
        _c("wilson", "wilson", "17, 20", 1.0, tol=1e-4, visible=True, published=[0.6396, 0.9476]),
        _c("wilson", "wilson", "20, 20", 0.5),
        _c("wilson", "wilson", "0, 10", 0.5),
        _c("wilson", "wilson", "5, 50", 0.5, kwargs={"confidence": 0.9}),
        _c("spl", "spl", "[(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]", 1.0, tol=1e-4, visible=True,
           published=0.4167),
        _c("spl", "spl", "[(1, 10, 9.5), (0, 4, 4), (1, 6, 12)]", 0.5),
        _c("spl", "spl", "[(0, 3, 3), (0, 5, 7)]", 0.5),
        _c("binomial_range", "binomial_range", "0.75, 20", 1.0, visible=True, published=[11, 18]),
        _c("binomial_range", "binomial_range", "0.5, 50", 0.5),
        _c("binomial_range", "binomial_range", "0.9, 30", 0.5, kwargs={"confidence": 0.8}),
        _c("trials_per_arm", "trials_per_arm", "0.85, 0.70", 1.0, visible=True, published=121),
        _c("trials_per_arm", "trials_per_arm", "0.6, 0.5", 0.5),
        _c("trials_per_arm", "trials_per_arm", "0.95, 0.8", 0.5, kwargs={"alpha": 0.01, "power": 0.9}),
    ],
    "ch08-lab": [
        _c("mismatched_step", "fusion_step_1d", "1.0, 1.0, 4.0", 1.0, tol=1e-9, visible=True,
           published={"K": 0.5, "reported": 0.5, "actual": 1.25, "ratio": 2.5}),
        _c("mismatched_step", "fusion_step_1d", "2.0, 0.5, 3.0", 0.5),
        _c("mismatched_step", "fusion_step_1d", "1.0, 9.0, 1.0", 0.5),
        _c("honest_step", "fusion_step_1d", "1.0, 4.0, 4.0", 0.5, tol=1e-9, visible=True,
           published={"K": 0.2, "reported": 0.8, "actual": 0.8, "ratio": 1.0}),
        _c("honest_step", "fusion_step_1d", "3.0, 0.5, 0.5", 0.5),
        _c("campaign_detects", "campaign_detects", "1.0, 1.0, 4.0, 1", 0.5, visible=True, published=False),
        _c("campaign_detects", "campaign_detects", "1.0, 1.0, 4.0, 50", 0.5, visible=True, published=True),
        _c("campaign_detects", "campaign_detects", "1.0, 4.0, 4.0, 50", 0.5),
        _c("campaign_detects", "campaign_detects", "1.0, 1.0, 1.5, 20", 0.5),
        _c("campaign_detects", "campaign_detects", "1.0, 1.0, 1.5, 400", 0.5),
        _c("lab_regime", "lab_regime", "2.5, 1, 50", 0.5, kwargs={"rmse": 0.56, "honest_rmse": 0.45}, visible=True,
           published="overconfident"),
        _c("lab_regime", "lab_regime", "0.3, 1, 50", 0.5, kwargs={"rmse": 0.50, "honest_rmse": 0.50}, visible=True,
           published="compensating"),
        _c("lab_regime", "lab_regime", "0.4, 1, 50", 0.5, kwargs={"rmse": 0.62, "honest_rmse": 0.50}),
        _c("lab_regime", "lab_regime", "2.1, 2, 100", 0.5, kwargs={"rmse": 0.40, "honest_rmse": 0.40}),
        _c("lab_regime", "lab_regime", "1.2, 2, 100", 0.5, kwargs={"rmse": 0.41, "honest_rmse": 0.40}),
    ],
    "ch09-drills": [
        _c("drill_verdict", "diagnose_average_nees", "0.4, 2, 100", 0.5, visible=True, select="verdict",
           published={"verdict": "underconfident"}),
        _c("drill_verdict", "diagnose_average_nees", "2.0, 2, 100", 0.5, select="verdict"),
        _c("drill_verdict", "diagnose_average_nees", "4.1, 3, 25", 0.5, select="verdict"),
        _c("drill_band", "diagnose_average_nees", "0.4, 2, 100", 0.5, tol=1e-3, visible=True, select="band",
           published={"band": [1.627, 2.411]}),
        _c("drill_band", "diagnose_average_nees", "4.1, 3, 25", 0.5, select="band"),
        _c("drill_band", "diagnose_average_nees", "1.0, 1, 10", 0.5, select="band", kwargs={"confidence": 0.99}),
        _c("drill_factors", "diagnose_average_nees", "0.4, 2, 100", 1.0, tol=1e-3, visible=True,
           select=["variance_factor", "gate_width_factor"],
           published={"variance_factor": 5.0, "gate_width_factor": 2.236}),
        _c("drill_factors", "diagnose_average_nees", "8.0, 2, 50", 0.5, select=["variance_factor", "gate_width_factor"]),
        _c("bounds_sheet", "bounds_sheet", "2, (1, 50, 100)", 1.0, tol=1e-3, visible=True,
           published=[[0.051, 7.378], [1.484, 2.591], [1.627, 2.411]]),
        _c("bounds_sheet", "bounds_sheet", "6", 0.5),
        _c("bounds_sheet", "bounds_sheet", "1, (5, 500)", 0.5, kwargs={"confidence": 0.9}),
        _c("wilson_overlap", "wilson_overlap", "17, 20, 14, 20", 0.5, visible=True, published=True),
        _c("wilson_overlap", "wilson_overlap", "85, 100, 60, 100", 0.5),
        _c("wilson_overlap", "wilson_overlap", "18, 20, 10, 20", 0.5),
        _c("wilson_overlap", "wilson_overlap", "20, 20, 15, 20", 0.5),
    ],
    "ch10-mission-margin": [
        _c("mission_pass_probability", "mission_pass_probability", "0.01, 200, 0.5, 3", 0.5, tol=1e-4, visible=True,
           published=0.9772),
        _c("mission_pass_probability", "mission_pass_probability", "0.0125, 200, 0.5, 3", 0.5, tol=1e-4,
           visible=True, published=0.8413),
        _c("mission_pass_probability", "mission_pass_probability", "0.004, 500, 0.8, 3", 0.5),
        _c("mission_pass_probability", "mission_pass_probability", "0.02, 100, 1.0, 1.5", 0.5),
        _c("breakeven_drift", "breakeven_drift", "200, 0.5, 3", 1.0, tol=1e-6, visible=True, published=0.010888),
        _c("breakeven_drift", "breakeven_drift", "1000, 2.0, 12", 0.5),
        _c("breakeven_drift", "breakeven_drift", "200, 0.5, 3", 0.5, kwargs={"target": 0.99}),
        _c("drift_headroom", "drift_headroom", "0.01, 200, 0.5, 3", 1.0, tol=1e-4, visible=True, published=0.0888),
        _c("drift_headroom", "drift_headroom", "0.005, 1000, 2.0, 12", 0.5),
        _c("drift_headroom", "drift_headroom", "0.008, 200, 0.5, 3", 0.5, kwargs={"target": 0.9}),
    ],
}

ASSIGNMENTS = list(CASES)


def parts(assignment):
    """Ordered ``[(part, function, points)]`` of an assignment (points summed over its checks)."""
    out = {}
    for c in CASES[assignment]:
        p = out.setdefault(c["part"], [c["function"], 0.0])
        if p[0] != c["function"]:
            raise ValueError(f"{assignment}/{c['part']}: a part tests exactly one function")
        p[1] += c["points"]
    return [(name, fn, pts) for name, (fn, pts) in out.items()]


def materialize(case):
    """``(args, kwargs)`` of a case as Python objects (args evaluated with only numpy in scope)."""
    args = eval(f"({case['args']},)", {"__builtins__": {}, "np": np})  # trusted course data
    return args, dict(case["kwargs"])


# --------------------------------------------------------------------------------------------------
# Comparison rules (what "value matches expected" means; REFERENCE.md states the same)
# --------------------------------------------------------------------------------------------------
class NotPlainData(TypeError):
    """The value is not built from real numbers, bools, strings, sequences and dicts."""


def normalize(value, _depth=0):
    """Convert a result into plain data: bool, int, float, str, list (from list/tuple/ndarray), dict.

    Anything else (custom objects, complex numbers, sets, None) raises NotPlainData, so an object whose
    ``__eq__`` always says True cannot pass.
    """
    if _depth > 6:
        raise NotPlainData("nested too deeply")
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (numbers.Integral, np.integer)):
        return int(value)
    if isinstance(value, (numbers.Real, np.floating)) and not isinstance(value, (complex, np.complexfloating)):
        return float(value)
    if type(value) is str:
        return str(value)
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise NotPlainData(f"array of dtype {value.dtype}")
        return normalize(value.tolist(), _depth + 1)
    if isinstance(value, (list, tuple)):
        return [normalize(v, _depth + 1) for v in value]
    if isinstance(value, dict):
        return {str(k): normalize(v, _depth + 1) for k, v in value.items()}
    raise NotPlainData(f"{type(value).__name__} is not a number, bool, string, sequence or dict")


def matches(value, expected, tol):
    """True when plain-data ``value`` matches plain-data ``expected`` (both from :func:`normalize`).

    bool: equal bools (a number is not a bool); str: equal strings; number: math.isclose with
    rel_tol = abs_tol = tol (an int expected also needs an integer-valued value); list: same length,
    elementwise; dict: every key of ``expected`` present in ``value`` and matching (extra keys ignored).
    """
    if isinstance(expected, bool):
        return isinstance(value, bool) and value == expected
    if isinstance(expected, str):
        return isinstance(value, str) and value == expected
    if isinstance(expected, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if not math.isfinite(value):
            return False
        if isinstance(expected, int) and value != int(value):
            return False
        return math.isclose(value, expected, rel_tol=tol, abs_tol=tol)
    if isinstance(expected, list):
        return (isinstance(value, list) and len(value) == len(expected)
                and all(matches(v, e, tol) for v, e in zip(value, expected)))
    if isinstance(expected, dict):
        return isinstance(value, dict) and all(k in value and matches(value[k], e, tol) for k, e in expected.items())
    raise NotPlainData(f"unsupported expected value {expected!r}")


def selected(value, select):
    """Apply a case's ``select`` to a (plain-data) result: None -> all; key -> {key: v}; keys -> sub-dict."""
    if select is None:
        return value
    keys = [select] if isinstance(select, str) else list(select)
    if not isinstance(value, dict):
        raise NotPlainData("expected a dict result")
    return {k: value[k] for k in keys if k in value}
