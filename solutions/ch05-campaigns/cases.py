"""The checks of ch05-campaigns: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter, exact_array, rounded_array

PARTS = [
    Part('standard_error', 'standard_error', tol=0.0001,
         question='How does the uncertainty of a mean over M runs shrink with M?',
         where=chapter(5, 'How many runs')),
    Part('mse_rmse_ci', 'mse_rmse_ci', tol=0.0001,
         question="The RMSE is the square root of the MSE: what happens to an interval's ends (not its "
                  'half-width) under a monotone map?',
         where=chapter(5, 'How many runs')),
    Part('runs_for_ci_shrink', 'runs_for_ci_shrink', tol=1e-06,
         question="An interval's width goes as 1/sqrt(M): how many times the runs does a twice-narrower "
                  'interval need?',
         where=chapter(5, 'How many runs')),
    Part('variance_ratio', 'variance_ratio', tol=1e-09,
         question='Which variance goes on top, and how does a variance ratio become a factor on sigma?',
         where=chapter(5, 'Empirical versus predicted covariance')),
    Part('campaign_variance_ratios', 'campaign_variance_ratios', tol=1e-09,
         question="Is each ratio a ratio of variances (squared errors over P's diagonal), averaged over "
                  'runs and steps, one per axis?',
         where=chapter(5, 'Empirical versus predicted covariance')),
    Part('rmse_band', 'rmse_band', tol=1e-06,
         question='At each step, is the sample the error *norm* of each run (all components together), and '
                  'are the percentiles taken across runs (axis 0), not across time?',
         where=chapter(5, 'The two headline plots')),
    Part('paired_difference_variance', 'paired_difference_variance', tol=1e-09,
         question='Var(A - B) = Var A + Var B - 2 Cov(A, B): what is Cov(A, B) in terms of rho and the two '
                  'variances?',
         where=chapter(5, 'Pair the runs')),
    Part('paired_interval', 'paired_comparison', tol=0.0001,
         question='The data are the per-seed differences a_i - b_i: is your interval built from *their* '
                  'spread, divided by the square root of the runs?',
         where=chapter(5, 'Pair the runs')),
    Part('paired_verdict', 'paired_comparison', tol=1e-06,
         question='Does the interval of the paired difference exclude zero, or did treating the two columns '
                  'as independent campaigns add their variances and throw the pairing away?',
         where=chapter(5, 'Pair the runs')),
]

# a 50-run, 20-step campaign on 2 axes: x errors with sigma 0.6 m, y with 0.3 m; the filter claims 0.3 m
_CAMPAIGN = ("np.random.default_rng(5).normal(size=(50, 20, 2)) * [0.6, 0.3], "
             "np.tile(0.09 * np.eye(2), (20, 1, 1))")
# a predicted covariance that shrinks over time, 3 axes
_CAMPAIGN_B = ("np.random.default_rng(8).normal(size=(30, 10, 3)) * [0.2, 0.5, 1.0], "
               "np.diag([0.05, 0.2, 1.5]) * (1 + 1 / np.arange(1.0, 11.0))[:, None, None]")
# correlated claimed covariance: only the diagonal enters the per-axis ratio
_CAMPAIGN_C = ("np.random.default_rng(13).normal(size=(40, 5, 2)) * [1.0, 2.0], "
               "np.tile(np.array([[1.0, 0.5], [0.5, 2.0]]), (5, 1, 1))")


def _paired_arrays(seed, mean_a, mean_b, shared, own, runs):
    """Per-run RMSEs (m) of two filters on the same seeds: shared luck (lognormal) times each filter's level."""
    z = np.random.default_rng(seed).normal(size=(3, runs))
    xa, xb = np.exp(shared * z[0] + own * z[1]), np.exp(shared * z[0] + own * z[2])
    return np.round(mean_a * xa / xa.mean(), 3), np.round(mean_b * xb / xb.mean(), 3)


def _paired(*args):
    """The source of a pair of per-run RMSE arrays (:func:`_paired_arrays`), as check arguments."""
    a, b = _paired_arrays(*args)
    return f"{rounded_array(a)}, {rounded_array(b)}"


# more pairs of per-run RMSEs for the hidden checks (the visible ones are in DATA below)
_B_WORSE = _paired(47, 0.48, 0.51, 0.2, 0.05, 30)
_SMALL = _paired(48, 0.58, 0.576, 0.3, 0.05, 20)
_WEAK = _paired(49, 0.55, 0.45, 0.05, 0.1, 50)   # little shared luck: pairing buys little
_ERR = "np.random.default_rng(5).normal(size=(50, 6, 2)) * [0.6, 0.3]"


_OLD, _RETUNED = _paired_arrays(45, 0.50, 0.45, 0.3, 0.03, 50)
_TIE_A, _TIE_B = _paired_arrays(46, 0.53, 0.532, 0.3, 0.03, 50)


#: the data this assignment hands over, as the source of a locked cell that defines it (the notebook
#: shows it; the checks' arguments are evaluated with these names in scope, so both see the same values)
DATA = (
    "# Per-run RMSE (m) of two pairs of filters, each pair on the same seeds (run i of both met the same noise).\n"
    "PER_RUN_RMSE = {\n"
    "    # the old tuning (mean 0.50 m) and the retune (mean 0.45 m): was the improvement real?\n"
    f"    'old': {exact_array(_OLD)},\n    'retuned': {exact_array(_RETUNED)},\n"
    "    # two filters whose means differ by a few millimetres\n"
    f"    'filter_a': {exact_array(_TIE_A)},\n    'filter_b': {exact_array(_TIE_B)},\n"
    "}\n"
)

CASES = [
    Case("standard_error", "0.10, 50", 1.0, visible=True, published=0.01414),
    Case("standard_error", "0.3, 200", 0.5),
    Case("standard_error", "1.2, 12", 0.5),
    Case("mse_rmse_ci", "0.25, 0.10, 50", 1.0, visible=True,
         published=[[0.2223, 0.2777], [0.4715, 0.5270]]),
    Case("mse_rmse_ci", "1.0, 0.5, 100", 0.5),
    Case("mse_rmse_ci", "0.04, 0.02, 30", 0.5, kwargs={"confidence": 0.9}),
    Case("runs_for_ci_shrink", "50, 2", 0.5, visible=True, published=200),
    Case("runs_for_ci_shrink", "50, 4", 0.5, visible=True, published=800),
    Case("runs_for_ci_shrink", "30, 3", 0.5),
    Case("runs_for_ci_shrink", "10, 1.5", 0.5),
    Case("variance_ratio", "0.36, 0.09", 1.0, visible=True, published=[4.0, 2.0]),
    Case("variance_ratio", "0.05, 0.2", 0.5),
    Case("variance_ratio", "0.09, 0.09", 0.5),
    Case("campaign_variance_ratios", _CAMPAIGN, 1.0, visible=True,
         published=[3.934937058489701, 0.9418025843596944]),
    Case("campaign_variance_ratios", _CAMPAIGN_B, 0.5),
    Case("campaign_variance_ratios", _CAMPAIGN_C, 0.5),
    Case("rmse_band", _ERR, 1.0, visible=True, published={'rmse': [0.71265773, 0.60906833, 0.63847961, 0.67062067, 0.58935974, 0.68081626], 'lo': [0.17399934, 0.13151651, 0.18030091, 0.12111896, 0.13200177, 0.10781197], 'hi': [1.1750161, 1.1632009, 1.0577475, 1.1920259, 0.93368826, 1.2289356]}),
    Case("rmse_band", 'np.random.default_rng(8).normal(size=(30, 10, 3)) * [0.2, 0.5, 1.0]', 0.5),
    Case("rmse_band", 'np.random.default_rng(9).standard_t(3, size=(40, 4, 2))', 0.5, kwargs={'percentiles': [10, 90]}),
    Case("paired_difference_variance", "0.01, 0.01, 0.9", 1.0, visible=True, published=[0.02, 0.002]),
    Case("paired_difference_variance", "0.04, 0.01, 0.5", 0.5),
    Case("paired_difference_variance", "0.02, 0.03, 0.0", 0.5),
    Case("paired_interval", "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 1.0, visible=True, published={'difference': 0.04988, 'ci': [0.041959631, 0.057800369]}, select=['difference', 'ci']),
    Case("paired_interval", _B_WORSE, 0.5, select=['difference', 'ci']),
    Case("paired_interval", _SMALL, 0.5, kwargs={'confidence': 0.9}, select=['difference', 'ci']),
    Case("paired_verdict", "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 0.5, visible=True, published={'verdict': 'a_larger'}, select='verdict', question='Unpaired, the two 50-run intervals overlap; paired, does the interval of the mean difference still contain 0?'),
    Case("paired_verdict", "PER_RUN_RMSE['filter_a'], PER_RUN_RMSE['filter_b']", 0.5, visible=True, published={'verdict': 'not_established'}, select='verdict'),
    Case("paired_verdict", _B_WORSE, 0.5, select='verdict'),
    Case("paired_verdict", _SMALL, 0.5, select='verdict'),
    Case("paired_verdict", _WEAK, 0.5, select='verdict'),
]
