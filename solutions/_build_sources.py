"""Write the ten nbgrader source notebooks ``solutions/<assignment>/<assignment>.ipynb``.

Run from the repository root::

    .venv/bin/python solutions/_build_sources.py          # (re)write all ten
    .venv/bin/python solutions/_build_sources.py ch02-nees

Inputs: the prose below (one introduction per assignment, one explanation per part), the reference
implementations in ``reference.py`` (each becomes a solution cell: signature and docstring stay, the
body is wrapped in ``### BEGIN SOLUTION`` / ``### END SOLUTION``) and the checks in ``cases.py``
(visible checks above ``### BEGIN HIDDEN TESTS``, hidden ones inside). Output is deterministic, so a
test can compare the committed notebooks with a fresh build. See REFERENCE.md for the contract.
"""
from __future__ import annotations

import ast
import inspect
import sys
import textwrap
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import cases  # noqa: E402
import reference  # noqa: E402

SETUP = "import math\n\nimport numpy as np\nfrom scipy import stats"

RULES = (
    "**How this works.** Fill in each function between the lines the notebook marks; keep its name and "
    "arguments. Use numpy and scipy: graded functions may not call `lessonkit` (the point is to build "
    "what it does), and quadratic forms go through `np.linalg.solve`, never an explicit inverse. Each "
    "test cell first checks the lesson's worked example (you can run it), and holds further checks on "
    "other inputs that only the grader runs, so the function has to be right in general, not just on the "
    "example. Return plain numbers, tuples, lists, dicts or strings as each docstring says."
)

INTRO = {
    "ch01-error-metrics": (
        "# Assignment 1 - Error metrics that do not mislead\n\n"
        "A single RMSE hides which axis went wrong, when it went wrong and whether one run blew up. In "
        "this assignment you write the small functions behind an honest error report: per-axis and "
        "combined RMSE, the terminal error (and why it flatters), a summary across runs that keeps the "
        "failed run visible, and heading errors that respect angle wrapping.\n\n"
        "Book: Chapter 1, *Error metrics*."
    ),
    "ch02-nees": (
        "# Assignment 2 - NEES: testing the covariance against the truth\n\n"
        "A filter reports a covariance `P`; NEES asks whether the actual error is plausible under that "
        "claim. You compute NEES with a linear solve, whiten an error with the Cholesky factor, build the "
        "chi-square band for a campaign average, and turn an average into a verdict.\n\n"
        "Book: Chapter 2, *NEES*."
    ),
    "ch03-nis": (
        "# Assignment 3 - NIS: the consistency test you can deploy\n\n"
        "Innovations arrive for free with every measurement, so NIS needs no ground truth. You compute "
        "NIS, get its degrees of freedom right (the measurement's, not the state's), write the validation "
        "gate, and find when a windowed monitor first raises its alarm on a recorded stream.\n\n"
        "Book: Chapter 3, *NIS*."
    ),
    "ch04-crlb": (
        "# Assignment 4 - The Cramer-Rao bound\n\n"
        "How good could any unbiased estimator be with this data? You compute the bound for the mean of "
        "Gaussian samples, the efficiency of an estimator against it, and the bound for two receivers - "
        "first independent, then sharing part of their error.\n\n"
        "Book: Chapter 4, *The Cramer-Rao lower bound*."
    ),
    "ch05-campaigns": (
        "# Assignment 5 - Monte Carlo campaigns\n\n"
        "One run is an anecdote. You quantify how precise a campaign's numbers are (standard error, MSE "
        "and RMSE confidence intervals), how many runs a tighter interval costs, which axis a filter "
        "mis-tunes (empirical over predicted variance), and how much pairing the seeds buys.\n\n"
        "Book: Chapter 5, *Monte Carlo campaigns*."
    ),
    "ch06-trajectories": (
        "# Assignment 6 - Trajectory metrics: ATE, RPE, drift\n\n"
        "A jittery estimate and a drifting one can swap places depending on which metric you rank by. You "
        "implement ATE and RPE on the lesson's two five-pose estimates, the drift rate as a percentage of "
        "distance, and the rigid 2-D Umeyama alignment that ATE presumes.\n\n"
        "Book: Chapter 6, *ATE and RPE*."
    ),
    "ch07-trials": (
        "# Assignment 7 - Honest statistics for small robot trials\n\n"
        "\"85 % success\" from 20 trials is a wide interval, not a number. You build the Wilson interval, "
        "SPL for navigation episodes, the spread of success counts a robot produces by chance, and the "
        "number of trials needed to tell 85 % from 70 %.\n\n"
        "Book: Chapter 7, *Trial statistics*."
    ),
    "ch08-lab": (
        "# Assignment 8 - The lab in one dimension\n\n"
        "The lab breaks a tracker by mismatching its assumed noise against the true noise. Here you do the "
        "same with one scalar Kalman update you can check by hand, decide when a campaign would catch the "
        "mismatch, and name the regime a set of lab readouts shows.\n\n"
        "Book: Chapter 8, *The lab*."
    ),
    "ch09-drills": (
        "# Assignment 9 - Interview drills\n\n"
        "The drills ask for a diagnosis in a minute. You turn the 60-second NEES drill into a function "
        "(verdict, band, how inflated `P` is, how much too wide the gates are), generate the bounds sheet "
        "every candidate should be able to write, and check a small-sample success claim.\n\n"
        "Book: Chapter 9, *Interview drills*."
    ),
    "ch10-mission-margin": (
        "# Assignment 10 - How much margin does the mission have?\n\n"
        "A delivery robot drifts a fraction of the distance it travels; the spec asks that 95 % of "
        "missions end within a radius of the goal. You compute the pass probability, the drift at which "
        "the spec holds exactly, and how much drift growth the current system can absorb.\n\n"
        "Book: Chapter 10, *Where the toolkit travels* (the synthesis drill)."
    ),
}

PARTS = {
    ("ch01-error-metrics", "rmse_per_axis"): (
        "## Part 1 - RMSE per axis\n\n"
        "The error at step t is `truth[t] - est[t]`, one entry per state component. Per-axis RMSE squares "
        "each component, averages **over time** and takes the root, giving one number per axis. In the "
        "lesson's five-step run the x and y errors are `[0.3, -0.4, 0.5, 0.2, -0.1]` and "
        "`[0.1, 0.2, -0.3, 0.4, 0.0]` m, so RMSE_x = sqrt(0.55/5) = 0.332 m and RMSE_y = sqrt(0.30/5) = "
        "0.245 m. (Chapter 1, 'RMSE, one axis at a time'.)"
    ),
    ("ch01-error-metrics", "rmse_combined"): (
        "## Part 2 - Combined RMSE\n\n"
        "For position, average the squared *norm* of the error vector over time and take the root. Because "
        "the squares add, the combined RMSE is the Pythagorean sum of the per-axis values: "
        "0.11 + 0.06 = 0.17, so 0.412 m for the worked run. It is neither the mean of the per-axis RMSEs "
        "nor the error at the end. (Chapter 1, 'The terminal-error trap, by hand'.)"
    ),
    ("ch01-error-metrics", "terminal_error"): (
        "## Part 3 - Terminal error, and why it flatters\n\n"
        "Terminal error is the norm of the last error only. For the worked run it is 0.1 m, while the RMSE "
        "is 0.412 m (4.1 times larger) and the worst step (t = 2) is 0.583 m: a report that quotes only the "
        "end hides the excursion. (Chapter 1, 'The terminal-error trap, by hand'.)"
    ),
    ("ch01-error-metrics", "aggregate_runs"): (
        "## Part 4 - Aggregating across runs with a failure\n\n"
        "Ten missions have per-run RMSEs `[0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]` m; "
        "the last one diverged. The mean (0.692 m) is dragged up by it, the median (0.315 m) ignores it. "
        "Return median, mean, max and the number of failures (runs strictly above `fail_threshold`), all "
        "over every run - the honest report is the four together. (Chapter 1, 'Across runs: mean, median, max and failures'.)"
    ),
    ("ch01-error-metrics", "angle_error"): (
        "## Part 5 - Heading errors wrap\n\n"
        "A heading of 1 deg against an estimate of 359 deg is 2 deg off, not 358 deg. Subtract, then wrap "
        "into `[-pi, pi)` with `((d + pi) mod 2 pi) - pi`; work in radians and accept scalars or arrays. "
        "(Chapter 1, 'RMSE, one axis at a time'.)"
    ),
    ("ch02-nees", "nees"): (
        "## Part 1 - NEES with a linear solve\n\n"
        "NEES = `e^T P^-1 e`. Compute `P^-1 e` with `np.linalg.solve(P, e)`: never form the inverse. The "
        "lesson's error `e = [0.3, -0.4]` gives 5.0 against `P = diag(0.09, 0.04)` and 7.125 against the "
        "correlated `P = [[0.09, 0.02], [0.02, 0.04]]`: the claimed positive correlation makes an error with "
        "opposite signs less plausible. (Chapter 2, 'The statistic'.)"
    ),
    ("ch02-nees", "whiten"): (
        "## Part 2 - Whitening\n\n"
        "With the Cholesky factor `P = L L^T`, the vector `u = L^-1 e` has identity covariance when the "
        "filter is honest, and `u @ u` is the NEES: a sum of n squared standard normals, hence chi-square "
        "with n degrees of freedom. Solve the triangular system `L u = e` (e.g. "
        "`scipy.linalg.solve_triangular(L, e, lower=True)`). For the diagonal worked case u = [1, -2]. "
        "(Chapter 2, 'Why it is chi-square: whitening'.)"
    ),
    ("ch02-nees", "nees_band"): (
        "## Part 3 - The band for a campaign average\n\n"
        "One NEES sample of a 2-state filter lies in [0.051, 7.38] 95 % of the time. The sum of N "
        "independent chi-square(n) values is chi-square(N n), so the average of N runs has band "
        "`chi2.ppf([a/2, 1 - a/2], N n) / N` with `a = 1 - confidence`; for 50 runs that is [1.484, 2.591]. "
        "(Chapter 2, 'Bands: one sample, and an average of many'.)"
    ),
    ("ch02-nees", "nees_verdict"): (
        "## Part 4 - The verdict for a campaign average\n\n"
        "Above the N-run band the errors are larger than `P` admits: overconfident. Below it, `P` is "
        "inflated: underconfident. Inside (edges included): consistent. An average NEES of 7.1 over 50 runs "
        "is far above 2.591 even though each single sample could have looked fine. (Chapter 2, 'The verdicts'.)"
    ),
    ("ch03-nis", "nis"): (
        "## Part 1 - NIS\n\n"
        "The innovation `nu = z - H x_pred` has predicted covariance `S = H P H^T + R`, and NIS = "
        "`nu^T S^-1 nu`, again through a solve. The lesson's step has `nu = [1.2, -0.8]` and "
        "`S = [[4, 1], [1, 2]]`, NIS = 7.36/7 = 1.0514, comfortably ordinary. (Chapter 3, 'The innovation "
        "test'.)"
    ),
    ("ch03-nis", "nis_band"): (
        "## Part 2 - Degrees of freedom and the window band\n\n"
        "NIS is chi-square with m degrees of freedom, m the **measurement** dimension - the number of rows "
        "of `H`, not the state dimension. A 4-state constant-velocity tracker with 2-D position fixes has "
        "NEES DOF 4 but NIS DOF 2. Averaging a window of K steps gives the band "
        "`chi2.ppf([a/2, 1-a/2], K m) / K`: [1.627, 2.411] for K = 100, m = 2. (Chapter 3, 'Move the test from the state to the "
        "measurement'.)"
    ),
    ("ch03-nis", "gate_accepts"): (
        "## Part 3 - The validation gate\n\n"
        "Accept a measurement when its NIS is at most `chi2.ppf(probability, m)` (9.21 for m = 2 at 99 %). "
        "The lesson's death spiral: the true innovation spread is S = 4 but the filter believes S = 0.25. "
        "An ordinary innovation of 2 gives NIS 1 under the truth but 16 for the filter, above its gate of "
        "6.63, so the filter throws the good measurement away. Compare the *squared* distance (filterpy's "
        "`kf.mahalanobis` is the square root). (Chapter 3, 'The windowed monitor and the validation gate'.)"
    ),
    ("ch03-nis", "first_alarm"): (
        "## Part 4 - A windowed monitor on a recorded stream\n\n"
        "A deployed monitor averages the last `window` NIS values and alarms when the average leaves the "
        "window band. Return the index of the first step whose (full) window average is outside the band, "
        "or -1. Check by hand: for ten values of 2.0 followed by ten of 6.0, m = 2 and window 5, the band is "
        "[0.649, 4.097]; the windows ending at steps 10, 11, 12 average 2.8, 3.6, 4.4, so the alarm is at "
        "step 12. A hidden check runs a simulated 400-step stream whose innovation variance jumps by 2.5x at "
        "step 250. (Chapter 3, 'The windowed monitor and the validation gate'.)"
    ),
    ("ch04-crlb", "crlb_gaussian_mean"): (
        "## Part 1 - The bound for a Gaussian mean\n\n"
        "Each sample of `z_i = a + noise`, noise N(0, sigma^2), carries Fisher information 1/sigma^2, and "
        "information adds over independent samples: I = n/sigma^2. No unbiased estimator has variance "
        "below 1/I. For n = 25 samples with sigma = 2 V: I = 6.25, CRLB = 0.16 V^2 (a standard deviation of "
        "0.4 V). (Chapter 4, 'The bound and efficiency'.)"
    ),
    ("ch04-crlb", "efficiency"): (
        "## Part 2 - Efficiency\n\n"
        "Efficiency = CRLB / (the estimator's variance). The sample mean of all 25 samples has variance "
        "4/25 = 0.16: efficiency 1. Averaging only the first 10 gives variance 0.4: efficiency 0.4, the "
        "information of 10 samples. (Chapter 4, 'The bound and efficiency'.)"
    ),
    ("ch04-crlb", "fused_independent"): (
        "## Part 3 - Two independent receivers\n\n"
        "k receivers measure the same quantity with joint noise covariance C. The bound is "
        "`1 / (1^T C^-1 1)` (use a solve). For two independent receivers with sigma = 2 each (C = diag(4, 4)) "
        "information adds to 0.5 and the variance floor halves to 2.0 - but the standard deviation only "
        "drops from 2 to 1.414, a 29 % gain, not 50 %. (Chapter 4, 'Two receivers are not twice as good'.)"
    ),
    ("ch04-crlb", "fused_correlated"): (
        "## Part 4 - Two correlated receivers\n\n"
        "Receivers that share multipath and atmosphere have correlated noise. With correlation 0.8 the "
        "same formula gives a floor of 3.6 instead of 2.0: the second receiver adds about 11 % information, "
        "not 100 %. Your `fused_variance` from Part 3 should already handle this - information adds only for "
        "independent errors. (Chapter 4, 'Two receivers are not twice as good'.)"
    ),
    ("ch05-campaigns", "standard_error"): (
        "## Part 1 - Standard error of a campaign mean\n\n"
        "A 50-run campaign has per-run terminal squared errors with mean 0.25 m^2 and across-run standard "
        "deviation s = 0.10 m^2. The standard error of the MSE is s / sqrt(M) = 0.01414 m^2. (Chapter 5, "
        "'How many runs'.)"
    ),
    ("ch05-campaigns", "mse_rmse_ci"): (
        "## Part 2 - MSE and RMSE confidence intervals\n\n"
        "The 95 % interval on the MSE is mse +/- z SE with z = norm.ppf(0.975): [0.2223, 0.2777] m^2. The "
        "square root is monotone, so the RMSE interval is the root of the ends: [0.4715, 0.5270] m. \"0.50 "
        "m\" really means 0.47-0.53 m. Return `((mse_lo, mse_hi), (rmse_lo, rmse_hi))`. (Chapter 5, "
        "'Worked campaign'.)"
    ),
    ("ch05-campaigns", "runs_for_ci_shrink"): (
        "## Part 3 - Runs to shrink the interval\n\n"
        "The width scales as 1/sqrt(M): halving it takes 4 times the runs (200 for the 50-run campaign), "
        "quartering it 16 times (800). Return the smallest integer number of runs. (Chapter 5, 'How many "
        "runs'.)"
    ),
    ("ch05-campaigns", "variance_ratio"): (
        "## Part 4 - Which axis is mis-tuned?\n\n"
        "At t = 30 s the empirical x-error variance across runs is 0.36 m^2 while the filter predicts 0.09 "
        "m^2. The ratio 4 means the true sigma is twice the claimed one on that axis: overconfident by a "
        "factor 2 in standard deviation. Return `(ratio, sqrt(ratio))`. (Chapter 5, 'Empirical versus "
        "predicted covariance'.)"
    ),
    ("ch05-campaigns", "paired_difference_variance"): (
        "## Part 5 - Pair the seeds\n\n"
        "Var(A - B) = Var A + Var B - 2 Cov(A, B). Independent campaigns have no covariance; with shared "
        "seeds both filters meet the same hard and easy runs, so the covariance is large and positive. With "
        "variances 0.01 and correlation 0.9 the difference variance drops from 0.02 to 0.002 - about ten "
        "times fewer runs for the same precision. Return `(unpaired, paired)`. (Chapter 5, 'Pair the runs'.)"
    ),
    ("ch06-trajectories", "ate"): (
        "## Part 1 - ATE\n\n"
        "Ground truth runs along the x-axis: (0,0), (1,0), ..., (4,0). Estimate Z zigzags (y = 0, 0.2, "
        "-0.2, 0.2, -0.2), estimate D drifts (y = 0, 0.1, 0.2, 0.3, 0.4); both are already aligned. ATE is "
        "the RMSE of the position differences: 0.179 m for Z, 0.245 m for D. (Chapter 6, 'ATE'.)"
    ),
    ("ch06-trajectories", "rpe"): (
        "## Part 2 - RPE\n\n"
        "RPE compares motion: the estimated increment over `delta` frames minus the true increment, then "
        "the RMSE of those differences. Z's steps are wrong by 0.2-0.4 m each: RPE 0.361 m. D's steps are "
        "all off by the same 0.1 m: RPE 0.1 m. Ranked by ATE, Z wins; ranked by RPE, D wins - report both. "
        "(Chapter 6, 'RPE'.)"
    ),
    ("ch06-trajectories", "drift_rate"): (
        "## Part 3 - Drift rate\n\n"
        "Drift rate = terminal error / distance travelled, in percent, with the distance measured along "
        "the ground-truth path (the sum of its step lengths). D ends 0.4 m off after 4 m: 10 %. (Chapter 6, "
        "'Drift rate'.)"
    ),
    ("ch06-trajectories", "umeyama_2d"): (
        "## Part 4 - Rigid 2-D alignment (Umeyama)\n\n"
        "Find the rotation R and translation t that best map the estimate onto the truth, "
        "`gt_i ~ R est_i + t`. Centre both point sets, form the 2x2 cross-covariance of truth against "
        "estimate, take its SVD `U D V^T`, and use `R = U diag(1, s) V^T` with `s = sign(det U det V)` so R "
        "is a rotation and never a mirror; then `t = mean(gt) - R mean(est)`. Return `(R, t)`. The visible "
        "check takes a five-point shape, shifts it by (-1, -2) and rotates it by -90 deg; you should recover "
        "the 90 deg rotation `[[0, -1], [1, 0]]` and t = (1, 2). (Chapter 6, 'Alignment'.)"
    ),
    ("ch07-trials", "wilson"): (
        "## Part 1 - The Wilson interval\n\n"
        "With p = k/n and z = norm.ppf(1 - (1-confidence)/2), the Wilson interval has centre "
        "`(p + z^2/(2n)) / (1 + z^2/n)` and half-width `z sqrt(p(1-p)/n + z^2/(4n^2)) / (1 + z^2/n)`. For "
        "17/20 the centre moves from 0.85 to 0.7936 and the interval is [0.6396, 0.9476]: thirty points "
        "wide, longer downwards. Unlike the Wald interval it never claims certainty at 20/20 and never "
        "leaves [0, 1]. Build it from the formula (statsmodels is for checking you). (Chapter 7, 'The "
        "Wilson interval'.)"
    ),
    ("ch07-trials", "spl"): (
        "## Part 2 - SPL\n\n"
        "Each episode contributes success x shortest / max(shortest, actual); the average runs over all "
        "episodes. For (10, 12), (8, 8), a failure, (5, 20) and a failure the terms are 0.833, 1, 0, 0.25, 0: "
        "SPL 0.4167 while the success rate is 60 %. (Chapter 7, 'SPL'.)"
    ),
    ("ch07-trials", "binomial_range"): (
        "## Part 3 - How much 20 trials wobble\n\n"
        "A robot whose true success rate is 75 % produces, in 95 % of 20-trial experiments, between 11 and "
        "18 successes (55 % to 90 %). Return the central range of counts from the binomial quantiles. "
        "(Chapter 7, 'How much 20 trials wobble'.)"
    ),
    ("ch07-trials", "trials_per_arm"): (
        "## Part 4 - How many trials to tell 85 % from 70 %?\n\n"
        "For a two-sided two-proportion z-test at level alpha with power 1 - beta, use the pooled variance "
        "under the null and the separate variances under the alternative: "
        "`n = (z_{1-alpha/2} sqrt(2 pbar(1-pbar)) + z_{power} sqrt(p1(1-p1) + p2(1-p2)))^2 / (p1 - p2)^2`, "
        "rounded up. 85 % versus 70 % needs about 121 trials per robot - six times the usual 20. (Chapter 7, "
        "'How many trials'.)"
    ),
    ("ch08-lab", "mismatched_step"): (
        "## Part 1 - The mismatched update\n\n"
        "Prior variance 1.0; the filter assumes measurement variance 1.0 but the sensor really has 4.0. The "
        "gain uses the assumed value, K = 0.5, and so does the reported variance, (1 - K) x prior = 0.5. The "
        "actual error variance uses the true one: (1-K)^2 x 1 + K^2 x 4 = 1.25. The expected NEES is "
        "1.25/0.5 = 2.5 instead of 1. Return a dict with `K`, `reported`, `actual`, `ratio`. (Chapter 8, "
        "'Experiment 1 in one dimension'.)"
    ),
    ("ch08-lab", "honest_step"): (
        "## Part 2 - The honest update\n\n"
        "With the right assumption (4.0) the gain is 0.2 and reported = actual = 0.8: more uncertainty "
        "reported, yet *less* actual error than the overconfident 1.25. Lying about the noise made the "
        "estimate worse, not just its label. The same function from Part 1 is checked on honest inputs. "
        "(Chapter 8, 'Experiment 1 in one dimension'.)"
    ),
    ("ch08-lab", "campaign_detects"): (
        "## Part 3 - Single step versus campaign\n\n"
        "The 1-DOF band for one step is [0.00098, 5.02], so a NEES of 2.5 goes unnoticed; over 50 runs the "
        "average has band [0.647, 1.428] and 2.5 is far outside. Return whether the expected ratio of the "
        "mismatched step falls outside the band for `runs` runs. (Chapter 8, 'Single step versus "
        "campaign'.)"
    ),
    ("ch08-lab", "lab_regime"): (
        "## Part 4 - Name the regime\n\n"
        "The lab's badge reads HONEST, OVERCONFIDENT, UNDERCONFIDENT or COMPENSATING. Inside the NEES band: "
        "honest. Above: overconfident. Below, two stories: scaling Q and R up *together* leaves the gain and "
        "the RMSE unchanged while P grows (compensating), whereas an inflated R alone also makes the filter "
        "lag, so its RMSE is worse than the honest filter's (underconfident). Use a relative RMSE "
        "tolerance to tell them apart and return the lowercase name. (Chapter 8, 'Experiment 4: "
        "compensating errors'.)"
    ),
    ("ch09-drills", "drill_verdict"): (
        "## Part 1 - The 60-second drill: locate and diagnose\n\n"
        "\"Our 2-state tracker's average NEES over 100 runs is 0.4.\" The 100-run band is [1.627, 2.411], so "
        "0.4 is far below it: underconfident, P inflated. Write `diagnose_average_nees` returning a dict "
        "with `verdict`, `band`, `variance_factor` and `gate_width_factor`; this part grades the verdict. "
        "(Chapter 9, 'The 60-second drill'.)"
    ),
    ("ch09-drills", "drill_band"): (
        "## Part 2 - The band in the drill\n\n"
        "The same function's `band`: `chi2.ppf([a/2, 1-a/2], N n) / N` for N runs of an n-state filter. "
        "(Chapter 9, 'The 60-second drill'.)"
    ),
    ("ch09-drills", "drill_factors"): (
        "## Part 3 - How inflated, how much too wide\n\n"
        "An honest 2-state filter averages NEES 2; an average of 0.4 says P is about 2/0.4 = 5 times the "
        "actual error variance (`variance_factor = dof / average`), and validation gates are sqrt(5) = 2.24 "
        "times wider than needed (`gate_width_factor`). (Chapter 9, 'The 60-second drill'.)"
    ),
    ("ch09-drills", "bounds_sheet"): (
        "## Part 4 - The bounds sheet\n\n"
        "For a DOF and a list of run counts, return the list of (lo, hi) bands in the same order. For "
        "2 DOF: [0.051, 7.378] for one run, [1.484, 2.591] for 50, [1.627, 2.411] for 100. (Chapter 9, "
        "'The bounds sheet'.)"
    ),
    ("ch09-drills", "wilson_overlap"): (
        "## Part 5 - Is this improvement real?\n\n"
        "\"Our method succeeds 17/20, the baseline 14/20.\" The Wilson intervals are about [64 %, 95 %] and "
        "[48 %, 85 %]: they overlap over most of their range, so the 15-point headline is not supported. "
        "Return whether the two Wilson intervals overlap (write the interval again here; this notebook "
        "stands alone). (Chapter 9, 'Is this improvement real?'.)"
    ),
    ("ch10-mission-margin", "mission_pass_probability"): (
        "## Part 1 - Pass probability\n\n"
        "The VIO drifts 1 % of distance; missions are 200 m, so the terminal error is Gaussian with mean 2 m "
        "and (from a 60-run campaign) standard deviation 0.5 m. The spec: 95 % of missions within 3 m. "
        "P(error < 3) = Phi((3 - 2)/0.5) = Phi(2) = 0.9772 - it passes. At 1.25 % drift the mean is 2.5 m "
        "and the probability falls to 0.8413. Drift is a fraction (0.01 = 1 %). (Chapter 10, 'The mission "
        "margin'.)"
    ),
    ("ch10-mission-margin", "breakeven_drift"): (
        "## Part 2 - Breakeven drift\n\n"
        "Solve Phi((radius - d L)/sd) = target for d: `d = (radius - norm.ppf(target) sd) / L`. The spec is "
        "one-sided, so z = 1.645 at 95 %, and the breakeven is 0.010888 (1.09 % of distance). (Chapter 10, "
        "'Stress the margin'.)"
    ),
    ("ch10-mission-margin", "drift_headroom"): (
        "## Part 3 - Headroom\n\n"
        "How much may today's drift grow before the spec fails? `breakeven / current - 1`: about 0.089, i.e. "
        "a 9 % drift regression breaks the spec. That fragility, not the pass, is the finding to report and "
        "the number a regression gate should watch. (Chapter 10, 'Stress the margin'.)"
    ),
}


# --------------------------------------------------------------------------------------------------
def _meta(grade_id, *, grade=False, solution=False, locked=True, points=None):
    meta = {"grade": grade, "grade_id": grade_id, "locked": locked, "schema_version": 3, "solution": solution,
            "task": False}
    if points is not None:
        meta["points"] = points
    return {"nbgrader": meta}


def solution_source(fn):
    """The function's source with its body (after the docstring) between the solution markers."""
    src = textwrap.dedent(inspect.getsource(fn))
    node = ast.parse(src).body[0]
    body = node.body
    has_doc = isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant)
    first = body[1] if has_doc else body[0]
    lines = src.rstrip("\n").split("\n")
    start = first.lineno - 1
    indent = " " * first.col_offset
    out = lines[:start] + [f"{indent}### BEGIN SOLUTION"] + lines[start:] + [f"{indent}### END SOLUTION"]
    return "\n".join(out)


def check_call(assignment, case):
    """One ``check(...)`` line of a test cell (the hint is the cell's ``hint`` variable)."""
    head = f'check("{assignment}/{case["part"]}", "{case["function"]}", {case["function"]}, args=({case["args"]},)'
    kw = []
    if case["kwargs"]:
        kw.append(f"kwargs={case['kwargs']!r}")
    if case["visible"]:
        kw.append(f"expected={case['published']!r}")
    kw.append(f"tol={case['tol']!r}")
    kw.append(f"points={case['points']!r}")
    if case["select"] is not None:
        kw.append(f"select={case['select']!r}")
    kw.append("hint=hint")
    return head + ",\n      " + ", ".join(kw) + ")"


def test_source(assignment, part, points):
    mine = [c for c in cases.CASES[assignment] if c["part"] == part]
    hints = {c["hint"] for c in mine}
    if len(hints) != 1:
        raise ValueError(f"{assignment}/{part}: one hint per part")
    n_visible = sum(c["visible"] for c in mine)
    lines = [
        f"# Part '{part}' ({points:g} points): {n_visible} visible check(s) from the lesson's worked example;",
        "# the grader adds hidden checks on other inputs. A failing check prints the hint.",
        "from autograder.checks import check, part_score",
        "import numpy as np",
        "",
        f"hint = {hints.pop()!r}",
    ]
    lines += [check_call(assignment, c) for c in mine if c["visible"]]
    lines.append("### BEGIN HIDDEN TESTS")
    lines += [check_call(assignment, c) for c in mine if not c["visible"]]
    lines.append("### END HIDDEN TESTS")
    lines.append(f'part_score("{assignment}/{part}")')
    return "\n".join(lines)


def build_notebook(assignment):
    nb = nbformat.v4.new_notebook()
    nb.metadata = {
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    }
    cells = [nbformat.v4.new_markdown_cell(INTRO[assignment] + "\n\n" + RULES, metadata=_meta("intro"))]
    cells.append(nbformat.v4.new_code_cell(SETUP, metadata=_meta("setup")))
    defined = set()
    for part, function, points in cases.parts(assignment):
        cells.append(nbformat.v4.new_markdown_cell(PARTS[(assignment, part)], metadata=_meta(f"explain_{part}")))
        if function not in defined:
            defined.add(function)
            cells.append(nbformat.v4.new_code_cell(solution_source(reference.REFERENCE[function]),
                                                   metadata=_meta(function, solution=True, locked=False)))
        cells.append(nbformat.v4.new_code_cell(test_source(assignment, part, points),
                                               metadata=_meta(f"test_{part}", grade=True, locked=True,
                                                              points=points)))
    # helper functions of the assignment that no part tests directly would need their own cell
    missing = [f.__name__ for f in reference.FUNCTIONS[assignment] if f.__name__ not in defined]
    if missing:
        raise ValueError(f"{assignment}: functions without a part: {missing}")
    # stable cell ids (nbformat 4.5) so rebuilding gives identical files
    for i, cell in enumerate(cells):
        cell["id"] = f"{assignment}-{i:02d}"
    nb.cells = cells
    return nb


def write(assignment):
    path = HERE / assignment / f"{assignment}.ipynb"
    path.parent.mkdir(parents=True, exist_ok=True)
    nb = build_notebook(assignment)
    nbformat.validate(nb)
    path.write_text(nbformat.writes(nb))
    return path


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or cases.ASSIGNMENTS
    for name in names:
        print(write(name).relative_to(HERE.parent))


if __name__ == "__main__":
    main()
