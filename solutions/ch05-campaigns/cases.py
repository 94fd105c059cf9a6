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
         question='How does the uncertainty of a mean shrink as the runs grow?',
         where=chapter(5, 'How many runs')),
    Part('mse_rmse_ci', 'mse_rmse_ci', tol=0.0001,
         question='What does a monotone map do to a confidence interval, and to which of its numbers '
                  'does it apply?',
         where=chapter(5, 'How many runs')),
    Part('runs_for_ci_shrink', 'runs_for_ci_shrink', tol=1e-06,
         question="How does an interval's width scale with the number of runs?",
         where=chapter(5, 'How many runs')),
    Part('variance_ratio', 'variance_ratio', tol=1e-09,
         question='Which variance is the measured one, and how is a variance related to a standard deviation?',
         where=chapter(5, 'Empirical versus predicted covariance')),
    Part('campaign_variance_ratios', 'campaign_variance_ratios', tol=0.01,
         question="Which second moment does P's diagonal claim, and is yours the same kind of quantity, "
                  'pooled over the whole campaign axis by axis?',
         where=chapter(5, 'Empirical versus predicted covariance')),
    Part('mystery_filter', 'mystery_tuning', tol=1e-06, kind='judgment',
         question='Which check of the innovation stream tells a wrong Q from a wrong R when both give '
                  'innovations of the same size, and which setting does a filter forget as it runs?',
         where=chapter(3, 'Three checks on the innovation stream')),
    Part('rmse_band', 'rmse_band', tol=1e-06,
         question='At one step, what is one sample of the band, and across what does the band spread?',
         where=chapter(5, 'The two headline plots')),
    Part('paired_difference_variance', 'paired_difference_variance', tol=1e-09,
         question='How is a covariance built from a correlation and the two spreads, and with which sign '
                  'does it enter the variance of a difference?',
         where=chapter(5, 'Pair the runs')),
    Part('paired_interval', 'paired_comparison', tol=0.0001,
         question="In a paired comparison, whose spread sets the uncertainty, and how does a mean's "
                  'uncertainty shrink with the runs?',
         where=chapter(5, 'Pair the runs')),
    Part('paired_verdict', 'paired_comparison', tol=1e-06,
         question='What did pairing the seeds cancel, and did your comparison keep it cancelled?',
         where=chapter(5, 'Pair the runs')),
]

# a 50-run, 20-step campaign on 2 axes: x errors with sigma 0.6 m, y with 0.3 m; the filter claims 0.3 m
_CAMPAIGN = ("np.random.default_rng(5).normal(size=(50, 20, 2)) * [0.6, 0.3], "
             "np.tile(0.09 * np.eye(2), (20, 1, 1))")
# 3 axes, one under- and one overconfident (steady state: P is the same at every step, so every way of
# combining the steps agrees, and the two readings of the empirical variance differ by sampling noise)
_CAMPAIGN_B = ("np.random.default_rng(8).normal(size=(200, 10, 3)) * [0.2, 0.5, 1.0], "
               "np.tile(np.diag([0.05, 0.2, 1.5]), (10, 1, 1))")
# correlated claimed covariance: only the diagonal enters the per-axis ratio
_CAMPAIGN_C = ("np.random.default_rng(13).normal(size=(150, 8, 2)) * [1.0, 2.0], "
               "np.tile(np.array([[1.0, 0.5], [0.5, 2.0]]), (8, 1, 1))")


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


#: the mystery filters' simulator, part of the data cell: students may run it with settings of their own
MYSTERY_SOURCE = '''
def mystery_campaign(seed, q=1.0, r=1.0, p0=1.0, runs=50, steps=40):
    """A campaign of a 1-D constant-velocity target (state: position, velocity; its position is
    measured once a second, noise variance 1 m^2) and of a Kalman filter whose process noise Q,
    measurement noise R and initial covariance P0 are q, r and p0 times the world's. Every run draws
    its initial error from the world's P0. Returns (errors (runs, steps, 2), P (steps, 2, 2),
    innovations (runs, steps, 1), S (steps, 1, 1)): what a campaign logs."""
    F = np.array([[1.0, 1.0], [0.0, 1.0]])
    H = np.array([[1.0, 0.0]])
    Q = 0.1 * np.array([[1 / 3, 1 / 2], [1 / 2, 1.0]])
    R = np.array([[1.0]])
    P0 = np.diag([4.0, 1.0])
    rng = np.random.default_rng(seed)
    x = np.array([0.0, 1.0]) + rng.normal(size=(runs, 2)) @ np.linalg.cholesky(P0).T
    xh = np.tile([0.0, 1.0], (runs, 1))
    P = p0 * P0
    errors, covs, innovations, covs_s = [], [], [], []
    for k in range(steps):
        if k:
            x = x @ F.T + rng.normal(size=(runs, 2)) @ np.linalg.cholesky(Q).T
            xh = xh @ F.T
            P = F @ P @ F.T + q * Q
        z = x @ H.T + rng.normal(size=(runs, 1)) * np.sqrt(R[0, 0])
        S = H @ P @ H.T + r * R
        K = P @ H.T / S[0, 0]
        nu = z - xh @ H.T
        xh = xh + nu @ K.T
        P = P - K @ S @ K.T
        errors.append(x - xh); covs.append(P); innovations.append(nu); covs_s.append(S)
    return np.stack(errors, 1), np.array(covs), np.stack(innovations, 1), np.array(covs_s)
'''

#: the visible mystery filters (the hidden checks run the simulator with other seeds and settings)
MYSTERY_SETTINGS = {"A": dict(seed=21, q=0.1), "B": dict(seed=22, p0=0.04), "C": dict(seed=23, r=4.0)}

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
    "\n# Three mystery filters: in each, exactly one of Q, R, P0 is mis-set. The simulator is yours to run.\n"
    + MYSTERY_SOURCE.lstrip("\n")
    + "\nMYSTERY = {\n"
    + "".join(f"    {k!r}: mystery_campaign({', '.join(f'{a}={v!r}' for a, v in kw.items())}),\n"
              for k, kw in MYSTERY_SETTINGS.items())
    + "}\n"
)

CASES = [
    Case("standard_error", "0.10, 50", 0.5, visible=True, published=0.01414),
    Case("standard_error", "0.3, 200", 0.25),
    Case("standard_error", "1.2, 12", 0.25),
    Case("mse_rmse_ci", "0.25, 0.10, 50", 0.5, visible=True,
         published=[[0.2223, 0.2777], [0.4715, 0.5270]]),
    Case("mse_rmse_ci", "1.0, 0.5, 100", 0.25),
    Case("mse_rmse_ci", "0.04, 0.02, 30", 0.25, kwargs={"confidence": 0.9}),
    Case("runs_for_ci_shrink", "50, 2", 0.25, visible=True, published=200),
    Case("runs_for_ci_shrink", "50, 4", 0.25, visible=True, published=800),
    Case("runs_for_ci_shrink", "30, 3", 0.25),
    Case("runs_for_ci_shrink", "10, 1.5", 0.25),
    Case("variance_ratio", "0.36, 0.09", 0.5, visible=True, published=[4.0, 2.0]),
    Case("variance_ratio", "0.05, 0.2", 0.25),
    Case("variance_ratio", "0.09, 0.09", 0.25),
    Case("campaign_variance_ratios", _CAMPAIGN, 1.0, visible=True,
         published=[3.934937058489701, 0.9418025843596944]),
    Case("campaign_variance_ratios", _CAMPAIGN_B, 0.5),
    Case("campaign_variance_ratios", _CAMPAIGN_C, 0.5),
    Case("mystery_filter", "*MYSTERY['A']", 1.0, visible=True,
         published={"parameter": "Q", "direction": "too_small"}),
    Case("mystery_filter", "*MYSTERY['B']", 1.0, visible=True,
         published={"parameter": "P0", "direction": "too_small"}),
    Case("mystery_filter", "*MYSTERY['C']", 1.0, visible=True,
         published={"parameter": "R", "direction": "too_large"}),
    # other mystery filters, from the same simulator with other seeds, settings and campaign sizes
    Case("mystery_filter", "*mystery_campaign(31, q=10.0)", 0.5),
    Case("mystery_filter", "*mystery_campaign(32, r=0.25, runs=60)", 0.5),
    Case("mystery_filter", "*mystery_campaign(33, p0=25.0, steps=50)", 0.5),
    Case("mystery_filter", "*mystery_campaign(34, q=0.05, runs=40)", 0.5),
    Case("mystery_filter", "*mystery_campaign(35, r=6.0, steps=30)", 0.5),
    Case("mystery_filter", "*mystery_campaign(36, p0=0.02, runs=80)", 0.5),
    Case("rmse_band", _ERR, 0.5, visible=True, published={'rmse': [0.71265773, 0.60906833, 0.63847961, 0.67062067, 0.58935974, 0.68081626], 'lo': [0.17399934, 0.13151651, 0.18030091, 0.12111896, 0.13200177, 0.10781197], 'hi': [1.1750161, 1.1632009, 1.0577475, 1.1920259, 0.93368826, 1.2289356]}),
    Case("rmse_band", 'np.random.default_rng(8).normal(size=(30, 10, 3)) * [0.2, 0.5, 1.0]', 0.5),
    Case("rmse_band", 'np.random.default_rng(9).standard_t(3, size=(40, 4, 2))', 0.5, kwargs={'percentiles': [10, 90]}),
    Case("paired_difference_variance", "0.01, 0.01, 0.9", 0.5, visible=True, published=[0.02, 0.002]),
    Case("paired_difference_variance", "0.04, 0.01, 0.5", 0.25),
    Case("paired_difference_variance", "0.02, 0.03, 0.0", 0.25),
    Case("paired_interval", "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 0.5, visible=True, published={'difference': 0.04988, 'ci': [0.041959631, 0.057800369]}, select=['difference', 'ci']),
    Case("paired_interval", _B_WORSE, 0.5, select=['difference', 'ci']),
    Case("paired_interval", _SMALL, 0.5, kwargs={'confidence': 0.9}, select=['difference', 'ci']),
    Case("paired_verdict", "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']", 0.5, visible=True, published={'verdict': 'a_larger'}, select='verdict', question='These two filters met the same luck on every seed: did your comparison let that shared luck cancel?'),
    Case("paired_verdict", "PER_RUN_RMSE['filter_a'], PER_RUN_RMSE['filter_b']", 0.25, visible=True, published={'verdict': 'not_established'}, select='verdict'),
    Case("paired_verdict", _B_WORSE, 0.25, select='verdict'),
    Case("paired_verdict", _SMALL, 0.25, select='verdict'),
    Case("paired_verdict", _WEAK, 0.25, select='verdict'),
]
