"""Every graded check of the ten assignments, as data (see solutions/REFERENCE.md for the contract).

``CASES[assignment]`` is a list of dicts, one per check, in notebook order::

    part       part name; the part id is f"{assignment}/{part}" and the test cell's grade_id is
               f"test_{part}"
    function   contract name of the student's function (also the key in reference.REFERENCE)
    args       Python source of the positional arguments (evaluated with ``np`` = numpy and the datasets of
               ``DATA_SOURCE`` in scope), e.g. "np.array([0.3, -0.4]), np.diag([0.09, 0.04])" or
               "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']"
    kwargs     dict of plain-literal keyword arguments
    points     points of this check; a part's points are the sum over its checks
    tol        numbers match when math.isclose(value, expected, rel_tol=tol, abs_tol=tol); one per part,
               set from the spread of the legitimate methods (solutions/alternatives.py, tested)
    visible    True: shown to students (the lesson's worked example first); False: hidden test
    published  for visible checks, the figure the notebook shows as ``expected=``; reference value and
               published figure agree within ``tol`` (tested)
    select     None, a dict key, or a list of keys: compare only those entries of a dict result
    question   optional: the question to ask when *this* check fails (else the part's, see HINTS)

``HINTS[part] = (question, where)``: what the student is asked after a failed check of the part, and
the book section to reread. The comparison and forbidden-name rules are the course's one rulebook,
:mod:`autograder.rules` (re-exported here for the tests and the grader).
"""
from __future__ import annotations

import numpy as np

from autograder.rules import FORBIDDEN, NotPlainValue, matches, selected, to_plain  # noqa: F401

NotPlainData = NotPlainValue
normalize = to_plain


def _ch(n, title):
    return f"Chapter {n}, '{title}'"


HINTS = {
    # ch01
    "rmse_per_axis": ("Does your function give one number per axis, averaging the squared errors over time "
                      "(axis 0) before the square root?", _ch(1, "RMSE, one axis at a time")),
    "rmse_combined": ("How do squared per-axis errors combine into the squared error norm - and is that a "
                      "mean of the per-axis RMSEs, or the error at the last step?",
                      _ch(1, "The terminal-error trap, by hand")),
    "terminal_error": ("Which step does the terminal error look at, and what does it ignore?",
                       _ch(1, "The terminal-error trap, by hand")),
    "aggregate_runs": ("Is the failed run still in your median, mean and max? Which runs count as failures "
                       "(strictly above the threshold)?", _ch(1, "Across runs: mean, median, max and failures")),
    "angle_error": ("How far apart are 1 degree and 359 degrees really? What does wrapping into "
                    "[-pi, pi) do to a raw difference?", _ch(1, "RMSE, one axis at a time")),
    # ch02
    "nees": ("With the correlated P the answer changes: does your NEES use P's off-diagonal terms?",
             _ch(2, "The statistic")),
    "whiten": ("Whitened errors must have identity covariance: does dividing by the standard deviations "
               "achieve that when P has off-diagonal terms? Which factor of P does?",
               _ch(2, "Why it is chi-square: whitening")),
    "nees_band": ("The average of N runs of chi-square(n): how many degrees of freedom does the sum have, "
                  "and what do you do to the sum's quantiles to get the average's?",
                  _ch(2, "Bands: one sample, and an average of many")),
    "nees_verdict": ("Which band does a 50-run average belong in: the single-run band or the N-run band?",
                     _ch(2, "The verdicts")),
    # ch03
    "nis": ("Does your NIS use the full innovation covariance S (its off-diagonal terms too)?",
            _ch(3, "Move the test from the state to the measurement")),
    "nis_band": ("How many degrees of freedom does NIS have: the rows of H or its columns?",
                 _ch(3, "Move the test from the state to the measurement")),
    "gate_accepts": ("Is the gate compared with the NIS itself or with its square root, and with how many "
                     "degrees of freedom?", _ch(3, "The windowed monitor and the validation gate")),
    "first_alarm": ("A window average of K steps has its own band: what are its degrees of freedom, and "
                    "do you divide by K?", _ch(3, "The windowed monitor and the validation gate")),
    # ch04
    "crlb_gaussian_mean": ("The CRLB bounds a variance: is your answer a variance or a standard deviation?",
                           _ch(4, "The bound and efficiency")),
    "efficiency": ("An efficiency cannot exceed 1: which way round is the ratio?", _ch(4, "The bound and efficiency")),
    "fused_independent": ("For independent receivers, what adds up: variances or information?",
                          _ch(4, "Two receivers are not twice as good")),
    "fused_correlated": ("Does information still add when the receivers' errors are correlated? What does the "
                         "full covariance say?", _ch(4, "Two receivers are not twice as good")),
    # ch05
    "standard_error": ("How does the uncertainty of a mean over M runs shrink with M?", _ch(5, "How many runs")),
    "mse_rmse_ci": ("The RMSE is the square root of the MSE: what happens to an interval's ends (not its "
                    "half-width) under a monotone map?", _ch(5, "How many runs")),
    "runs_for_ci_shrink": ("An interval's width goes as 1/sqrt(M): how many times the runs does a "
                           "twice-narrower interval need?", _ch(5, "How many runs")),
    "variance_ratio": ("Which variance goes on top, and how does a variance ratio become a factor on sigma?",
                       _ch(5, "Empirical versus predicted covariance")),
    "campaign_variance_ratios": ("Is each ratio a ratio of variances (squared errors over P's diagonal), "
                                 "averaged over runs and steps, one per axis?",
                                 _ch(5, "Empirical versus predicted covariance")),
    "rmse_band": ("At each step, is the sample the error *norm* of each run (all components together), and are "
                  "the percentiles taken across runs (axis 0), not across time?", _ch(5, "The two headline plots")),
    "paired_interval": ("The data are the per-seed differences a_i - b_i: is your interval built from *their* spread, "
                        "divided by the square root of the runs?", _ch(5, "Pair the runs")),
    "paired_verdict": ("Does the interval of the paired difference exclude zero, or did treating the two columns as "
                       "independent campaigns add their variances and throw the pairing away?", _ch(5, "Pair the runs")),
    "paired_difference_variance": ("Var(A - B) = Var A + Var B - 2 Cov(A, B): what is Cov(A, B) in terms of "
                                   "rho and the two variances?", _ch(5, "Pair the runs")),
    # ch06
    "umeyama_2d": ("Is your R a rotation (det +1) even when the best orthogonal fit would be a mirror?",
                   _ch(6, "Alignment")),
    "ate": ("Which transform does each `align` choice apply before the RMSE - and is it the RMS of the "
            "error norms, not their mean?", _ch(6, "ATE")),
    "ate_for_question": ("Which question does each alignment answer, and does a robot navigating on this estimate "
                         "still suffer the constant heading error that full alignment forgives?", _ch(6, "What full alignment does")),
    "rpe": ("RPE compares motion over `delta` frames: do you difference the positions first, and do you "
            "honour delta?", _ch(6, "RPE")),
    "rpe_over_distance": ("delta counts frames, not metres: how many frames apart are two poses that are "
                          "`distance` metres apart along the truth?", _ch(6, "RPE")),
    "drift_rate": ("On a path that turns, what is the distance travelled: the straight line from start to "
                   "end, or the sum of the steps?", _ch(6, "Drift rate")),
    # ch07
    "wilson": ("What does your interval say at 20/20? The Wald interval claims certainty there; which "
               "centre and half-width does Wilson use instead?", _ch(7, "The Wilson interval")),
    "spl": ("Do failed episodes count in the average (as zeros), or did you average over successes only?",
            _ch(7, "SPL")),
    "binomial_range": ("The range is of success *counts* from the binomial distribution: which quantiles "
                       "bound the central 95 %?", _ch(7, "How much 20 trials wobble")),
    "trials_per_arm": ("Is the test two-sided (z at 1 - alpha/2), with the pooled variance under the null "
                       "hypothesis?", _ch(7, "How many trials")),
    # ch08
    "mismatched_step": ("Which R does the gain use, and which R produces the actual error?",
                        _ch(8, "Experiment 1 in one dimension")),
    "honest_step": ("With the right R, should the reported and actual variances differ?",
                    _ch(8, "Experiment 1 in one dimension")),
    "campaign_detects": ("Which band does the expected NEES of an N-run average fall in: the single-step "
                         "band or the N-run band?", _ch(8, "Single step versus campaign")),
    "lab_regime": ("Below the band, does the RMSE tell compensating errors from an inflated R? And what is "
                   "the verdict inside the band?", _ch(8, "Experiment 4: compensating errors")),
    "lab_evidence": ("Is the band for the average of M runs (M x dof degrees of freedom, divided by M), and is each "
                     "RMSE the root of the mean squared error over all runs, not a mean of per-run roots?",
                     _ch(8, "The four experiments, as campaigns")),
    "lab_data_regime": ("Which band does a 50-run average belong in, and below it, does the RMSE match the honest "
                        "filter's (compensating) or not (underconfident)?", _ch(8, "The four experiments, as campaigns")),
    # ch09
    "drill_verdict": ("Which band does a 100-run average belong in, and which side of it is underconfident?",
                      _ch(9, "The 60-second drill")),
    "drill_band": ("The band of an N-run average: N*dof degrees of freedom, then divided by what?",
                   _ch(9, "The 60-second drill")),
    "drill_factors": ("An average of 0.4 for 2 DOF: is P too big by dof/average or by average/dof?",
                      _ch(9, "The 60-second drill")),
    "interview_diagnosis": ("Is the average judged against the band of an N-run average, and which side of it is "
                            "underconfident?", _ch(9, "The 60-second drill")),
    "interview_consequence": ("A covariance that is too large makes S too large: are the gates then too narrow or too "
                              "wide, and what gets through?", _ch(9, "The 60-second drill")),
    "interview_fix": ("If the filter claims more noise than it has, which way does the assumed noise have to move, and "
                      "what do you do when the average is inside the band?", _ch(9, "The 60-second drill")),
    "red_flags": ("Go through the report key by key: how many runs, is there an interval, is there consistency "
                  "evidence, was the band built for the samples averaged, and is a success-rate interval at least "
                  "as wide as Wilson's?", _ch(9, "Red flags")),
    "bounds_sheet": ("One band per run count, keyed by the run count: is each band divided by its N?",
                     _ch(9, "The bounds sheet")),
    "wilson_overlap": ("Are you comparing Wilson intervals? What does a Wald interval say at 20/20?",
                       _ch(9, "Is this improvement real?")),
    # ch10
    "mission_pass_probability": ("Is the drift a fraction (0.01 = 1 %), and is the pass probability one-sided?",
                                 _ch(10, "The mission margin")),
    "breakeven_drift": ("A spec 'within the radius' is one-sided: which z belongs to 95 % one-sided?",
                        _ch(10, "Stress the margin")),
    "drift_headroom": ("Headroom is relative growth: breakeven over today's drift, minus what?",
                       _ch(10, "Stress the margin")),
}

#: tolerance of each part, from the spread of the legitimate methods (tests/grading/test_library.py
#: checks every legitimate solution passes with a margin and every honest mistake fails)
TOL = {
    "rmse_per_axis": 1e-5, "rmse_combined": 1e-5, "terminal_error": 1e-9, "aggregate_runs": 1e-6,
    "angle_error": 1e-9,
    "nees": 1e-9, "whiten": 1e-6, "nees_band": 1e-3, "nees_verdict": 1e-6,
    "nis": 1e-4, "nis_band": 1e-3, "gate_accepts": 1e-6, "first_alarm": 1e-6,
    "crlb_gaussian_mean": 1e-9, "efficiency": 1e-9, "fused_independent": 1e-9, "fused_correlated": 1e-9,
    "standard_error": 1e-4, "mse_rmse_ci": 1e-4, "runs_for_ci_shrink": 1e-6, "variance_ratio": 1e-9,
    "paired_difference_variance": 1e-9, "campaign_variance_ratios": 1e-9, "rmse_band": 1e-6,
    "paired_interval": 1e-4, "paired_verdict": 1e-6, "ate_for_question": 1e-4, "rpe_over_distance": 1e-5,
    "lab_evidence": 1e-5, "lab_data_regime": 1e-6, "interview_diagnosis": 1e-6, "interview_consequence": 1e-6,
    "interview_fix": 1e-6, "red_flags": 1e-6,
    "umeyama_2d": 1e-5, "ate": 1e-4, "rpe": 1e-5, "drift_rate": 1e-6,
    "wilson": 1e-4, "spl": 1e-4, "binomial_range": 1e-6, "trials_per_arm": 1e-6,
    "mismatched_step": 1e-9, "honest_step": 1e-9, "campaign_detects": 1e-6, "lab_regime": 1e-6,
    "drill_verdict": 1e-6, "drill_band": 1e-3, "drill_factors": 1e-3, "bounds_sheet": 1e-3,
    "wilson_overlap": 1e-6,
    "mission_pass_probability": 1e-4, "breakeven_drift": 1e-4, "drift_headroom": 1e-3,
}


def _c(part, function, args, points, *, kwargs=None, visible=False, published=None, select=None, question=None):
    return {"part": part, "function": function, "args": args, "kwargs": dict(kwargs or {}), "points": points,
            "tol": TOL[part], "visible": visible, "published": published, "select": select,
            "question": question, "hint": f"{question or HINTS[part][0]} (reread {HINTS[part][1]})"}


# a 50-run, 20-step campaign on 2 axes: x errors with sigma 0.6 m, y with 0.3 m; the filter claims 0.3 m
_CAMPAIGN = ("np.random.default_rng(5).normal(size=(50, 20, 2)) * [0.6, 0.3], "
             "np.tile(0.09 * np.eye(2), (20, 1, 1))")
# a predicted covariance that shrinks over time, 3 axes
_CAMPAIGN_B = ("np.random.default_rng(8).normal(size=(30, 10, 3)) * [0.2, 0.5, 1.0], "
               "np.diag([0.05, 0.2, 1.5]) * (1 + 1 / np.arange(1.0, 11.0))[:, None, None]")
# correlated claimed covariance: only the diagonal enters the per-axis ratio
_CAMPAIGN_C = ("np.random.default_rng(13).normal(size=(40, 5, 2)) * [1.0, 2.0], "
               "np.tile(np.array([[1.0, 0.5], [0.5, 2.0]]), (5, 1, 1))")
_FIVE = "np.array([[0.0, 0.0]] * 5), -np.array([[0.3, 0.1], [-0.4, 0.2], [0.5, -0.3], [0.2, 0.4], [-0.1, 0.0]])"
_TEN = "np.array([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]), 1.0"
_GT = "np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]])"
_Z = "np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])"
_D = "np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])"
_HALF = ("np.c_[np.arange(0.0, 5.5, 0.5), np.zeros(11)], "
         "np.c_[np.arange(0.0, 5.5, 0.5), 0.02 * np.arange(11.0) + 0.01 * (-1.0) ** np.arange(11)]")
_LOOP_GT = "np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]])"
_LOOP_EST = "np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])"
_SHAPE = "np.array([[0.0, 0], [3, 0], [3, 1], [1, 2], [-1, 0.5]])"
# recorded NIS streams (m = 2) whose innovation variance jumps 2.5x at step 250; no false alarm before it
_STREAM = "np.random.default_rng(2027).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 100"
_STREAM_SHORT = "np.random.default_rng(2033).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 20"



def _lit(values, digits=4):
    """Python source of a 1-D numpy array literal (the data a check hands over, readable in the test cell)."""
    return "np.array([" + ", ".join(f"{float(v):.{digits}g}" for v in values) + "])"


def _paired(seed, mean_a, mean_b, shared, own, runs):
    """Per-run RMSEs (m) of two filters on the same seeds: shared luck (lognormal) times each filter's level."""
    z = np.random.default_rng(seed).normal(size=(3, runs))
    xa, xb = np.exp(shared * z[0] + own * z[1]), np.exp(shared * z[0] + own * z[2])
    return f"{_lit(np.round(mean_a * xa / xa.mean(), 3))}, {_lit(np.round(mean_b * xb / xb.mean(), 3))}"


# more pairs of per-run RMSEs for the hidden checks (the visible ones are in DATA_SOURCE below)
_B_WORSE = _paired(47, 0.48, 0.51, 0.2, 0.05, 30)
_SMALL = _paired(48, 0.58, 0.576, 0.3, 0.05, 20)
_WEAK = _paired(49, 0.55, 0.45, 0.05, 0.1, 50)   # little shared luck: pairing buys little
_ERR = "np.random.default_rng(5).normal(size=(50, 6, 2)) * [0.6, 0.3]"


def _lab(name, runs=None):
    """The ch08 lab's data for one configuration (solutions/lab_data.json, written by _lab_data.py)."""
    d = _LAB[name]
    sl = slice(None, runs)
    return (f"{_lit(d['nees_runs'][sl])}, {_lit(d['sq_err_runs'][sl])}, {_lit(d['honest_sq_err_runs'][sl])}, "
            f"{d['dof']}")


def _load_lab():
    import json
    from pathlib import Path

    return json.loads((Path(__file__).resolve().parent / "lab_data.json").read_text())


_LAB = _load_lab()
_EVIDENCE = ["average_nees", "band", "rmse", "honest_rmse"]


def _arr(values):
    """Exact source of a 1-D array of floats (repr round-trips every value)."""
    return "np.array([" + ", ".join(repr(float(v)) for v in values) + "])"


def _lab_entry(name, note):
    d = _LAB[name]
    return (f"    # {note}\n    {name!r}: {{\n"
            + "".join(f"        {key!r}: {_arr(d[key])},\n" for key in ("nees_runs", "sq_err_runs", "honest_sq_err_runs"))
            + "    },\n")


def _paired_arrays(seed, mean_a, mean_b, shared, own, runs):
    z = np.random.default_rng(seed).normal(size=(3, runs))
    xa, xb = np.exp(shared * z[0] + own * z[1]), np.exp(shared * z[0] + own * z[2])
    return np.round(mean_a * xa / xa.mean(), 3), np.round(mean_b * xb / xb.mean(), 3)


_OLD, _RETUNED = _paired_arrays(45, 0.50, 0.45, 0.3, 0.03, 50)
_TIE_A, _TIE_B = _paired_arrays(46, 0.53, 0.532, 0.3, 0.03, 50)

#: the data each assignment hands over, as the source of a locked cell that defines it (the notebook shows
#: it; ``materialize`` evaluates the cases' arguments with these names in scope, so both see the same values)
DATA_SOURCE = {
    "ch05-campaigns": (
        "# Per-run RMSE (m) of two pairs of filters, each pair on the same seeds (run i of both met the same noise).\n"
        "PER_RUN_RMSE = {\n"
        "    # the old tuning (mean 0.50 m) and the retune (mean 0.45 m): was the improvement real?\n"
        f"    'old': {_arr(_OLD)},\n    'retuned': {_arr(_RETUNED)},\n"
        "    # two filters whose means differ by a few millimetres\n"
        f"    'filter_a': {_arr(_TIE_A)},\n    'filter_b': {_arr(_TIE_B)},\n"
        "}\n"),
    "ch08-lab": (
        "# The lab's presets run as campaigns (Chapter 8's table: lessonkit.run_campaign, 50 runs of 400 steps of\n"
        "# 0.1 s, seed 8, the first 5 s skipped). Per configuration, one value per run: 'nees_runs' the run's NEES\n"
        "# averaged over its steps (4 states), 'sq_err_runs' its mean squared position error per axis (m^2),\n"
        "# 'honest_sq_err_runs' the same for the honestly tuned filter on the same seeds.\n"
        "LAB = {\n"
        + _lab_entry("e1", "Experiment 1: R_true = 4, the filter assumes R_f = 0.4")
        + _lab_entry("honest", "honest tuning: R_f = R_true = 1, Q_f = Q_true = 1")
        + _lab_entry("e4", "Experiment 4: R_f and Q_f both 10 times the true 1")
        + _lab_entry("e2", "Experiment 2: R_f = 10, R_true = 1")
        + "}\n"),
}


def _data_namespace():
    ns = {"np": np}
    for src in DATA_SOURCE.values():
        exec(src, ns)  # trusted course data
    ns.pop("np")
    ns.pop("__builtins__", None)
    return ns


_DATA = _data_namespace()


def _report(metric, value, interval, runs, successes=None, consistency=None, tuned_for=None):
    return repr({"metric": metric, "value": value, "interval": interval, "runs": runs, "successes": successes,
                 "consistency": consistency, "tuned_for": tuned_for})


def _nees(average, dof, averaged_over, band_for, statistic="nees"):
    return {"statistic": statistic, "average": average, "dof": dof, "averaged_over": averaged_over,
            "band_for": band_for}


CASES = {
    "ch01-error-metrics": [
        _c("rmse_per_axis", "rmse_per_axis", _FIVE, 1.0, visible=True, published=[0.33166, 0.24495]),
        _c("rmse_per_axis", "rmse_per_axis", "np.array([[1.0, 2, 3], [4, 5, 6]]), np.array([[1.5, 2, 1], [4, 3, 6]])",
           0.5),
        _c("rmse_per_axis", "rmse_per_axis", "np.zeros((4, 1)), np.array([[1.0], [-1.0], [2.0], [0.0]])", 0.5),
        _c("rmse_combined", "rmse_combined", _FIVE, 1.0, visible=True, published=0.41231),
        _c("rmse_combined", "rmse_combined", "np.array([[0.0, 0], [0, 0], [0, 0]]), np.array([[3.0, 4], [0, 1], [1, 0]])",
           0.5),
        _c("rmse_combined", "rmse_combined", "np.array([[1.0, 1, 1], [2, 2, 2]]), np.array([[1.0, 0, 1], [0, 2, 5]])",
           0.5),
        _c("terminal_error", "terminal_error", _FIVE, 1.0, visible=True, published=0.1),
        _c("terminal_error", "terminal_error", "np.array([[0.0, 0], [5, 5], [1, 1]]), np.array([[0.0, 0], [0, 0], [4, 5]])",
           1.0),
        _c("aggregate_runs", "aggregate_runs", _TEN, 1.0, visible=True,
           published={"median": 0.315, "mean": 0.692, "max": 4.10, "failures": 1}),
        _c("aggregate_runs", "aggregate_runs", "np.array([0.5, 2.5, 0.4, 3.0, 0.6, 0.45]), 2.0", 1.0),
        _c("aggregate_runs", "aggregate_runs", "np.array([0.2, 0.25, 0.3]), 0.25", 0.5),
        _c("angle_error", "angle_error", "np.deg2rad(1.0), np.deg2rad(359.0)", 1.0, visible=True,
           published=0.03490658503988659),
        _c("angle_error", "angle_error", "np.array([3.0, -3.0, 0.5]), np.array([-3.0, 3.0, 0.25])", 1.0),
        _c("angle_error", "angle_error", "10.0, 0.0", 0.5),
    ],
    "ch02-nees": [
        _c("nees", "nees", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True, published=5.0),
        _c("nees", "nees", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 1.0, visible=True, published=7.125),
        _c("nees", "nees", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
           1.0),
        _c("nees", "nees", "np.array([0.2, 0.2]), np.array([[0.04, -0.03], [-0.03, 0.04]])", 1.0),
        _c("whiten", "whiten", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True,
           published=[1.0, -2.0]),
        _c("whiten", "whiten", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 0.5, visible=True,
           published=[1.0, -2.474874],
           question="With the correlated P the second component changes: does your whitening use the Cholesky "
                    "factor of the full P, or only its diagonal?"),
        _c("whiten", "whiten", "np.array([-0.2, 0.1]), np.array([[0.5, 0.3], [0.3, 0.4]])", 0.5),
        _c("whiten", "whiten", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
           1.0),
        _c("nees_band", "nees_band", "2, 1", 0.5, visible=True, published=[0.0506, 7.3778]),
        _c("nees_band", "nees_band", "2, 50", 0.5, visible=True, published=[1.4844, 2.5912]),
        _c("nees_band", "nees_band", "4, 20", 0.5),
        _c("nees_band", "nees_band", "1, 50", 0.5, kwargs={"confidence": 0.9}),
        _c("nees_band", "nees_band", "6, 1", 0.5, kwargs={"confidence": 0.99}),
        _c("nees_verdict", "nees_verdict", "7.1, 2, 50", 0.5, visible=True, published="overconfident"),
        _c("nees_verdict", "nees_verdict", "1.2, 2, 50", 0.5, visible=True, published="underconfident",
           question="1.2 is inside the single-run band but below the 50-run band [1.484, 2.591]: which one "
                    "does your verdict use?"),
        _c("nees_verdict", "nees_verdict", "2.1, 2, 50", 0.5),
        _c("nees_verdict", "nees_verdict", "0.4, 2, 100", 0.5),
        _c("nees_verdict", "nees_verdict", "1.45, 1, 50", 0.5),
        _c("nees_verdict", "nees_verdict", "3.5, 2, 1", 0.5),
    ],
    "ch03-nis": [
        _c("nis", "nis", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 1.0, visible=True,
           published=1.0514),
        _c("nis", "nis", "np.array([2.0]), np.array([[0.25]])", 0.5),
        _c("nis", "nis", "np.array([0.5, -1.0, 0.3]), np.array([[1.0, 0.2, 0.0], [0.2, 2.0, 0.4], [0.0, 0.4, 0.8]])",
           0.5),
        _c("nis_band", "nis_band", "np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])", 1.0, kwargs={"window": 100},
           visible=True, published=[1.627, 2.411]),
        _c("nis_band", "nis_band", "np.array([[1.0, 0]])", 0.5),
        _c("nis_band", "nis_band", "np.eye(3, 6)", 0.5, kwargs={"window": 20, "confidence": 0.99}),
        _c("gate_accepts", "gate_accepts", "np.array([2.0]), np.array([[0.25]])", 0.5, visible=True, published=False),
        _c("gate_accepts", "gate_accepts", "np.array([2.0]), np.array([[4.0]])", 0.5, visible=True, published=True),
        _c("gate_accepts", "gate_accepts", "np.array([2.6, 0.0]), np.eye(2)", 0.5, visible=True, published=True,
           question="NIS 6.76 with a 2-D measurement: is your threshold chi2.ppf(0.99, 2) = 9.21, with m the "
                    "measurement dimension, or the 1-DOF 6.63?"),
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
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "25, 2.0", 1.0, visible=True, published=0.16),
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "4, 0.5", 0.5),
        _c("crlb_gaussian_mean", "crlb_gaussian_mean", "1, 3.0", 0.5),
        _c("efficiency", "efficiency", "0.16, 0.4", 0.5, visible=True, published=0.4),
        _c("efficiency", "efficiency", "0.16, 0.16", 0.5, visible=True, published=1.0),
        _c("efficiency", "efficiency", "0.0625, 0.1", 0.5),
        _c("efficiency", "efficiency", "0.25, 1.0", 0.5),
        _c("fused_independent", "fused_variance", "np.diag([4.0, 4.0])", 1.0, visible=True, published=2.0),
        _c("fused_independent", "fused_variance", "np.diag([4.0, 1.0])", 0.5),
        _c("fused_independent", "fused_variance", "np.diag([1.0, 2.0, 4.0])", 0.5),
        _c("fused_correlated", "fused_variance", "4.0 * np.array([[1.0, 0.8], [0.8, 1.0]])", 1.0, visible=True, published=3.6),
        _c("fused_correlated", "fused_variance", "np.array([[4.0, 1.2], [1.2, 1.0]])", 0.5),
        _c("fused_correlated", "fused_variance", "np.array([[1.0, 0.5, 0.2], [0.5, 1.0, 0.5], [0.2, 0.5, 1.0]])", 0.5),
    ],
    "ch05-campaigns": [
        _c("standard_error", "standard_error", "0.10, 50", 1.0, visible=True, published=0.01414),
        _c("standard_error", "standard_error", "0.3, 200", 0.5),
        _c("standard_error", "standard_error", "1.2, 12", 0.5),
        _c("mse_rmse_ci", "mse_rmse_ci", "0.25, 0.10, 50", 1.0, visible=True,
           published=[[0.2223, 0.2777], [0.4715, 0.5270]]),
        _c("mse_rmse_ci", "mse_rmse_ci", "1.0, 0.5, 100", 0.5),
        _c("mse_rmse_ci", "mse_rmse_ci", "0.04, 0.02, 30", 0.5, kwargs={"confidence": 0.9}),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "50, 2", 0.5, visible=True, published=200),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "50, 4", 0.5, visible=True, published=800),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "30, 3", 0.5),
        _c("runs_for_ci_shrink", "runs_for_ci_shrink", "10, 1.5", 0.5),
        _c("variance_ratio", "variance_ratio", "0.36, 0.09", 1.0, visible=True, published=[4.0, 2.0]),
        _c("variance_ratio", "variance_ratio", "0.05, 0.2", 0.5),
        _c("variance_ratio", "variance_ratio", "0.09, 0.09", 0.5),
        _c("campaign_variance_ratios", "campaign_variance_ratios", _CAMPAIGN, 1.0, visible=True,
           published=[3.934937058489701, 0.9418025843596944]),
        _c("campaign_variance_ratios", "campaign_variance_ratios", _CAMPAIGN_B, 0.5),
        _c("campaign_variance_ratios", "campaign_variance_ratios", _CAMPAIGN_C, 0.5),
        _c('rmse_band', 'rmse_band', _ERR, 1.0, visible=True, published={'rmse': [0.71265773, 0.60906833, 0.63847961, 0.67062067, 0.58935974, 0.68081626], 'lo': [0.17399934, 0.13151651, 0.18030091, 0.12111896, 0.13200177, 0.10781197], 'hi': [1.1750161, 1.1632009, 1.0577475, 1.1920259, 0.93368826, 1.2289356]}),
        _c('rmse_band', 'rmse_band', 'np.random.default_rng(8).normal(size=(30, 10, 3)) * [0.2, 0.5, 1.0]', 0.5),
        _c('rmse_band', 'rmse_band', 'np.random.default_rng(9).standard_t(3, size=(40, 4, 2))', 0.5, kwargs={'percentiles': [10, 90]}),
        _c("paired_difference_variance", "paired_difference_variance", "0.01, 0.01, 0.9", 1.0, visible=True, published=[0.02, 0.002]),
        _c("paired_difference_variance", "paired_difference_variance", "0.04, 0.01, 0.5", 0.5),
        _c("paired_difference_variance", "paired_difference_variance", "0.02, 0.03, 0.0", 0.5),
        _c('paired_interval', 'paired_comparison', "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 1.0, visible=True, published={'difference': 0.04988, 'ci': [0.041959631, 0.057800369]}, select=['difference', 'ci']),
        _c('paired_interval', 'paired_comparison', _B_WORSE, 0.5, select=['difference', 'ci']),
        _c('paired_interval', 'paired_comparison', _SMALL, 0.5, kwargs={'confidence': 0.9}, select=['difference', 'ci']),
        _c('paired_verdict', 'paired_comparison', "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 0.5, visible=True, published={'verdict': 'a_larger'}, select='verdict', question='Unpaired, the two 50-run intervals overlap; paired, does the interval of the mean difference still contain 0?'),
        _c('paired_verdict', 'paired_comparison', "PER_RUN_RMSE['filter_a'], PER_RUN_RMSE['filter_b']", 0.5, visible=True, published={'verdict': 'not_established'}, select='verdict'),
        _c('paired_verdict', 'paired_comparison', _B_WORSE, 0.5, select='verdict'),
        _c('paired_verdict', 'paired_comparison', _SMALL, 0.5, select='verdict'),
        _c('paired_verdict', 'paired_comparison', _WEAK, 0.5, select='verdict'),
    ],
    "ch06-trajectories": [
        _c("umeyama_2d", "umeyama_2d", f"{_SHAPE}, ({_SHAPE} - [1.0, 2.0]) @ np.array([[0.0, -1.0], [1.0, 0.0]])",
           1.0, visible=True, published=[[[0.0, -1.0], [1.0, 0.0]], [1.0, 2.0]]),
        _c("umeyama_2d", "umeyama_2d", f"{_SHAPE}, {_SHAPE} * np.array([-1.0, 1.0])", 1.0, visible=True,
           published=[[[-0.998205, 0.059892], [-0.059892, -0.998205]], [-0.03977, 1.326873]],
           question="The estimate is a mirror image of the truth: is your R still a rotation (det +1)?"),
        _c("umeyama_2d", "umeyama_2d", f"{_SHAPE} @ np.array([[0.0, 1.0], [-1.0, 0.0]]), {_SHAPE} * np.array([1.0, -1.0]) + [2.0, 0.5]", 0.5),
        _c("umeyama_2d", "umeyama_2d",
           f"{_SHAPE}, {_SHAPE} @ np.array([[0.8, 0.6], [-0.6, 0.8]]) + [0.5, -0.25] + 0.01 * np.cos(np.arange(10.0).reshape(5, 2))",
           1.0),
        _c("ate", "ate", f"{_GT}, {_Z}", 0.5, kwargs={"align": "first"}, visible=True, published=0.17889),
        _c("ate", "ate", f"{_GT}, {_D}", 0.5, kwargs={"align": "first"}, visible=True, published=0.24495),
        _c("ate", "ate", f"{_GT}, {_D}", 0.5, visible=True, published=0.0070535,
           question="With the default align='se' the best rotation lines D up with the truth: does your ATE "
                    "apply umeyama_2d's R and t before the RMSE?"),
        _c("ate", "ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, kwargs={"align": "first"}),
        _c("ate", "ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5),
        _c("ate", "ate", f"{_LOOP_GT}, {_LOOP_EST} + [1.0, -0.5]", 0.5, kwargs={"align": None}),
        _c('ate_for_question', 'ate_for_question', 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.5, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.24494897}),
        _c('ate_for_question', 'ate_for_question', 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.5, kwargs={'question': 'map'}, visible=True, published={'align': 'se', 'ate': 0.007053478}, question="For the map question the shape is what counts: does your ATE use the least-squares alignment, which undoes D's heading error?"),
        _c('ate_for_question', 'ate_for_question', 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])', 0.5, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.17888544}, question='Z navigates on its own estimate too: anchored at the first pose, and nothing else?'),
        _c('ate_for_question', 'ate_for_question', 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.5, kwargs={'question': 'map'}),
        _c('ate_for_question', 'ate_for_question', 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.5, kwargs={'question': 'navigation'}),
        _c("rpe", "rpe", f"{_GT}, {_Z}", 0.5, visible=True, published=0.36056),
        _c("rpe", "rpe", f"{_GT}, {_D}", 0.5, visible=True, published=0.1),
        _c("rpe", "rpe", f"{_GT}, {_D}", 0.5, kwargs={"delta": 2}, visible=True, published=0.2,
           question="Over delta = 2 frames each of D's increments is off by 0.2 m: does your RPE use delta?"),
        _c("rpe", "rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5),
        _c("rpe", "rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, kwargs={"delta": 2}),
        _c('rpe_over_distance', 'rpe_over_distance', 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]]), 2.0', 0.5, visible=True, published={'delta': 2, 'rpe': 0.2}),
        _c('rpe_over_distance', 'rpe_over_distance', _HALF + ', 2.0', 0.5, visible=True, published={'delta': 4, 'rpe': 0.08}, question='These poses are 0.5 m apart: how many frames cover 2 m?'),
        _c('rpe_over_distance', 'rpe_over_distance', 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]]), 1.0', 0.5),
        _c('rpe_over_distance', 'rpe_over_distance', _HALF + ', 1.5', 0.5),
        _c("drift_rate", "drift_rate", f"{_GT}, {_D}", 0.5, visible=True, published=10.0),
        _c("drift_rate", "drift_rate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, visible=True, published=3.7037037,
           question="This path turns three times and ends next to its start: is the distance travelled the "
                    "straight line from start to end, or the 13.5 m along the path?"),
        _c("drift_rate", "drift_rate", f"{_SHAPE}, {_SHAPE} + 0.05 * np.arange(10.0).reshape(5, 2)", 1.0),
    ],
    "ch07-trials": [
        _c("wilson", "wilson", "17, 20", 1.0, visible=True, published=[0.6396, 0.9476]),
        _c("wilson", "wilson", "20, 20", 0.5, visible=True, published=[0.8389, 1.0],
           question="At 20/20 the Wald interval collapses to [1, 1], certainty from 20 trials: does yours?"),
        _c("wilson", "wilson", "0, 10", 0.5),
        _c("wilson", "wilson", "5, 50", 0.5, kwargs={"confidence": 0.9}),
        _c("spl", "spl", "[(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]", 1.0, visible=True,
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
        _c("mismatched_step", "fusion_step_1d", "1.0, 1.0, 4.0", 1.0, visible=True,
           published={"K": 0.5, "reported": 0.5, "actual": 1.25, "ratio": 2.5}),
        _c("mismatched_step", "fusion_step_1d", "2.0, 0.5, 3.0", 0.5),
        _c("mismatched_step", "fusion_step_1d", "1.0, 9.0, 1.0", 0.5),
        _c("honest_step", "fusion_step_1d", "1.0, 4.0, 4.0", 0.5, visible=True,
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
        _c("lab_regime", "lab_regime", "1.05, 1, 50", 0.5, kwargs={"rmse": 0.45, "honest_rmse": 0.45}, visible=True,
           published="consistent"),
        _c("lab_regime", "lab_regime", "0.4, 1, 50", 0.5, kwargs={"rmse": 0.62, "honest_rmse": 0.50}, visible=True,
           published="underconfident",
           question="Below the band with an RMSE clearly worse than the honest filter's: is that compensating "
                    "errors, or an inflated R?"),
        _c("lab_regime", "lab_regime", "2.1, 2, 100", 0.5, kwargs={"rmse": 0.40, "honest_rmse": 0.40}),
        _c("lab_regime", "lab_regime", "1.2, 2, 100", 0.5, kwargs={"rmse": 0.41, "honest_rmse": 0.40}),
        _c('lab_evidence', 'lab_evidence', "LAB['e1']['nees_runs'], LAB['e1']['sq_err_runs'], LAB['e1']['honest_sq_err_runs'], 4", 1.0, visible=True, published={'average_nees': 22.3544, 'band': [3.2545597, 4.8211579], 'rmse': 0.9334613, 'honest_rmse': 0.79842345}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
        _c('lab_evidence', 'lab_evidence', "LAB['honest']['nees_runs'], LAB['honest']['sq_err_runs'], LAB['honest']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'average_nees': 3.9056, 'band': [3.2545597, 4.8211579], 'rmse': 0.46836738, 'honest_rmse': 0.46836738}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
        _c('lab_evidence', 'lab_evidence', _lab('e2_21'), 0.5, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
        _c('lab_evidence', 'lab_evidence', _lab('honest_21', 20), 0.5, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
        _c('lab_evidence', 'lab_evidence', _lab('e4_21', 30), 0.5, kwargs={'confidence': 0.99}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
        _c('lab_data_regime', 'lab_evidence', "LAB['e1']['nees_runs'], LAB['e1']['sq_err_runs'], LAB['e1']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'regime': 'overconfident'}, select='regime'),
        _c('lab_data_regime', 'lab_evidence', "LAB['honest']['nees_runs'], LAB['honest']['sq_err_runs'], LAB['honest']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'regime': 'consistent'}, select='regime'),
        _c('lab_data_regime', 'lab_evidence', "LAB['e4']['nees_runs'], LAB['e4']['sq_err_runs'], LAB['e4']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'regime': 'compensating'}, select='regime', question="Experiment 4 scales Q and R up together: below the band, is its RMSE worse than the honest filter's?"),
        _c('lab_data_regime', 'lab_evidence', "LAB['e2']['nees_runs'], LAB['e2']['sq_err_runs'], LAB['e2']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'regime': 'underconfident'}, select='regime', question="Experiment 2's average is below the 50-run band but inside the single-step one: which band belongs to a 50-run average?"),
        _c('lab_data_regime', 'lab_evidence', _lab('e3'), 0.5, select='regime'),
        _c('lab_data_regime', 'lab_evidence', _lab('honest_21'), 0.5, select='regime'),
        _c('lab_data_regime', 'lab_evidence', _lab('e4_21'), 0.5, select='regime'),
        _c('lab_data_regime', 'lab_evidence', _lab('e1_21'), 0.5, select='regime'),
        _c('lab_data_regime', 'lab_evidence', _lab('r_only'), 0.5, select='regime'),
        _c('lab_data_regime', 'lab_evidence', _lab('both_half'), 0.5, select='regime'),
    ],
    "ch09-drills": [
        _c("drill_verdict", "diagnose_average_nees", "0.4, 2, 100", 0.5, visible=True, select="verdict",
           published={"verdict": "underconfident"}),
        _c("drill_verdict", "diagnose_average_nees", "2.0, 2, 100", 0.5, visible=True, select="verdict",
           published={"verdict": "consistent"},
           question="An average of 2.0 for a 2-state filter is exactly what an honest one gives: is your band "
                    "for the average (divided by the runs) or for the sum?"),
        _c("drill_verdict", "diagnose_average_nees", "2.9, 2, 40", 0.5, select="verdict"),
        _c("drill_verdict", "diagnose_average_nees", "4.1, 3, 25", 0.5, select="verdict"),
        _c("drill_band", "diagnose_average_nees", "0.4, 2, 100", 0.5, visible=True, select="band",
           published={"band": [1.627, 2.411]}),
        _c("drill_band", "diagnose_average_nees", "4.1, 3, 25", 0.5, select="band"),
        _c("drill_band", "diagnose_average_nees", "1.0, 1, 10", 0.5, select="band", kwargs={"confidence": 0.99}),
        _c("drill_factors", "diagnose_average_nees", "0.4, 2, 100", 1.0, visible=True,
           select=["variance_factor", "gate_width_factor"],
           published={"variance_factor": 5.0, "gate_width_factor": 2.236}),
        _c("drill_factors", "diagnose_average_nees", "8.0, 2, 50", 0.5, select=["variance_factor", "gate_width_factor"]),
        _c('interview_diagnosis', 'interview_drill', '0.4, 2, 100', 0.5, visible=True, published={'diagnosis': 'underconfident'}, select='diagnosis'),
        _c('interview_diagnosis', 'interview_drill', '7.1, 2, 50', 0.5, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis'),
        _c('interview_diagnosis', 'interview_drill', '2.9, 2, 40', 0.5, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
        _c('interview_diagnosis', 'interview_drill', '2.0, 2, 100', 0.5, visible=True, published={'diagnosis': 'consistent'}, select='diagnosis'),
        _c('interview_diagnosis', 'interview_drill', '4.1, 3, 25', 0.5, select='diagnosis'),
        _c('interview_diagnosis', 'interview_drill', '0.8, 1, 20', 0.5, select='diagnosis'),
        _c('interview_diagnosis', 'interview_drill', '5.3, 4, 200', 0.5, select='diagnosis'),
        _c('interview_consequence', 'interview_drill', '0.4, 2, 100', 0.5, visible=True, published={'consequence': 'gates_too_wide'}, select='consequence'),
        _c('interview_consequence', 'interview_drill', '7.1, 2, 50', 0.5, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence'),
        _c('interview_consequence', 'interview_drill', '2.9, 2, 40', 0.5, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
        _c('interview_consequence', 'interview_drill', '2.0, 2, 100', 0.5, visible=True, published={'consequence': 'none'}, select='consequence'),
        _c('interview_consequence', 'interview_drill', '4.1, 3, 25', 0.5, select='consequence'),
        _c('interview_consequence', 'interview_drill', '0.8, 1, 20', 0.5, select='consequence'),
        _c('interview_consequence', 'interview_drill', '5.3, 4, 200', 0.5, select='consequence'),
        _c('interview_fix', 'interview_drill', '0.4, 2, 100', 0.5, visible=True, published={'fix': 'lower_noise'}, select='fix'),
        _c('interview_fix', 'interview_drill', '7.1, 2, 50', 0.5, visible=True, published={'fix': 'raise_noise'}, select='fix'),
        _c('interview_fix', 'interview_drill', '2.9, 2, 40', 0.5, visible=True, published={'fix': 'raise_noise'}, select='fix', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
        _c('interview_fix', 'interview_drill', '2.0, 2, 100', 0.5, visible=True, published={'fix': 'keep'}, select='fix'),
        _c('interview_fix', 'interview_drill', '4.1, 3, 25', 0.5, select='fix'),
        _c('interview_fix', 'interview_drill', '0.8, 1, 20', 0.5, select='fix'),
        _c('interview_fix', 'interview_drill', '5.3, 4, 200', 0.5, select='fix'),
        _c("bounds_sheet", "bounds_sheet", "2, (1, 50, 100)", 1.0, visible=True,
           published={"1": [0.051, 7.378], "50": [1.484, 2.591], "100": [1.627, 2.411]}),
        _c("bounds_sheet", "bounds_sheet", "6", 0.5),
        _c("bounds_sheet", "bounds_sheet", "1, (5, 500)", 0.5, kwargs={"confidence": 0.9}),
        _c("wilson_overlap", "wilson_overlap", "17, 20, 14, 20", 0.5, visible=True, published=True),
        _c("wilson_overlap", "wilson_overlap", "85, 100, 60, 100", 0.5),
        _c("wilson_overlap", "wilson_overlap", "18, 20, 10, 20", 0.5),
        _c("wilson_overlap", "wilson_overlap", "20, 20, 15, 20", 0.5, visible=True, published=True,
           question="20/20 against 15/20: a Wald interval at 20/20 is [1, 1] and misses 15/20's; do the Wilson "
                    "intervals overlap?"),
        _c("wilson_overlap", "wilson_overlap", "19, 20, 10, 20", 0.5, visible=True, published=False),
        _c('red_flags', 'red_flags', _report('rmse', 0.45, None, 1), 0.5, visible=True, published=['accuracy_only', 'no_interval', 'single_run']),
        _c('red_flags', 'red_flags', _report('nees', 2.3, None, 1, consistency=_nees(2.3, 2, 400, 1)), 0.5, visible=True, published=['single_run', 'wrong_band'], question='This NEES is an average over 400 steps judged against the band of one sample: which flag is that?'),
        _c('red_flags', 'red_flags', _report('success_rate', 0.9, None, 10, successes=9), 0.5, visible=True, published=['no_interval']),
        _c('red_flags', 'red_flags', _report('success_rate', 0.85, [0.694, 1.0], 20, successes=17), 0.5, visible=True, published=['interval_too_narrow'], question='That interval is the Wald one, clipped at 1: how low does the Wilson interval of 17/20 reach?'),
        _c('red_flags', 'red_flags', _report('rmse', 0.47, [0.45, 0.49], 50, consistency=_nees(3.9, 4, 50, 50)), 0.5, visible=True, published=[], question='A sound report: 50 runs, an interval and a NEES average judged against its 50-run band. Does it deserve any flag?'),
        _c('red_flags', 'red_flags', _report('rpe', 0.05, None, 12, consistency=_nees(4.4, 4, 100, 50)), 0.5, visible=True, published=['no_interval', 'wrong_band'],
           question='A 100-run average judged against the 50-run band: is that the band of this average?'),
        _c('red_flags', 'red_flags', _report('ate', 0.12, [0.1, 0.14], 30, consistency=_nees(2.1, 2, 30, 30, 'nis'), tuned_for='rmse'), 0.5),
        _c('red_flags', 'red_flags', _report('success_rate', 1.0, [1.0, 1.0], 20, successes=20), 0.5),
        _c('red_flags', 'red_flags', _report('success_rate', 0.85, [0.64, 0.948], 20, successes=17), 0.5),
        _c('red_flags', 'red_flags', _report('nis', 2.05, None, 40, consistency=_nees(2.05, 2, 40, 40, 'nis')), 0.5),
    ],
    "ch10-mission-margin": [
        _c("mission_pass_probability", "mission_pass_probability", "0.01, 200, 0.5, 3", 0.5, visible=True,
           published=0.9772),
        _c("mission_pass_probability", "mission_pass_probability", "0.0125, 200, 0.5, 3", 0.5, visible=True, published=0.8413),
        _c("mission_pass_probability", "mission_pass_probability", "0.004, 500, 0.8, 3", 0.5),
        _c("mission_pass_probability", "mission_pass_probability", "0.02, 100, 1.0, 1.5", 0.5),
        _c("breakeven_drift", "breakeven_drift", "200, 0.5, 3", 1.0, visible=True, published=0.010888),
        _c("breakeven_drift", "breakeven_drift", "1000, 2.0, 12", 0.5),
        _c("breakeven_drift", "breakeven_drift", "200, 0.5, 3", 0.5, kwargs={"target": 0.99}),
        _c("drift_headroom", "drift_headroom", "0.01, 200, 0.5, 3", 1.0, visible=True, published=0.0888),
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
    """``(args, kwargs)`` of a case as Python objects (args evaluated with numpy and the assignments'
    datasets, :data:`DATA_SOURCE`, in scope)."""
    args = eval(f"({case['args']},)", {"__builtins__": {}, "np": np, **_DATA})  # trusted course data
    return args, dict(case["kwargs"])


def hints(assignment):
    """``{part id: {"*": [question, where], input key: [question, where]}}`` for the helper cell."""
    from autograder.rules import input_key

    out = {}
    for c in CASES[assignment]:
        pid = f"{assignment}/{c['part']}"
        q, where = HINTS[c["part"]]
        table = out.setdefault(pid, {"*": [q, where]})
        if c.get("question"):
            table[input_key(*materialize(c))] = [c["question"], where]
    return out
