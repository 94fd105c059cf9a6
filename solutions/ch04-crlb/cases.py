"""The checks of ch04-crlb: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('crlb_gaussian_mean', 'crlb_gaussian_mean', tol=1e-09,
         question='Does the bound describe a variance or a standard deviation, and how does information grow '
                  'with the number of samples?',
         where=chapter(4, 'The bound and efficiency')),
    Part('efficiency', 'efficiency', tol=1e-09,
         question='An efficient estimator scores 1 and a wasteful one less: which way round does your ratio '
                  'go?',
         where=chapter(4, 'The bound and efficiency')),
    Part('fused_independent', 'fused_variance', tol=1e-09,
         question='When receivers are independent, which quantity adds up across them?',
         where=chapter(4, 'Two receivers are not twice as good')),
    Part('fused_correlated', 'fused_variance', tol=1e-09,
         question="Does information still add when the receivers' errors are correlated, and does your "
                  'formula read the whole covariance?',
         where=chapter(4, 'Two receivers are not twice as good')),
    Part('estimator_efficiency', 'judge_estimator', tol=0.02,
         question='What fraction of the available information does an estimator extract, and is that '
                  'fraction measured on variances or on standard deviations?',
         where=chapter(4, 'The bound and efficiency')),
    Part('estimator_verdict', 'judge_estimator', tol=1e-06, kind="judgment",
         question='A variance measured on K trials is itself uncertain: how far from the bound can an '
                  'efficient estimator land by chance, and which side of the bound can no unbiased one be?',
         where=chapter(4, 'Monte Carlo confirmation')),
]

# Monte Carlo trials of mystery estimators (each row one simulated data set), built here, never shown
_TRIMMED = "np.mean(np.sort(np.random.default_rng(12).normal(3.0, 2.0, (40000, 25)), axis=1)[:, 2:-2], axis=1), 25, 2.0"
_MEAN = "np.mean(np.random.default_rng(11).normal(3.0, 2.0, (2000, 25)), axis=1), 25, 2.0"
_MISLOGGED = "np.mean(np.random.default_rng(13).normal(3.0, 2.0, (2000, 40)), axis=1), 25, 2.0"   # 40 samples, logged as 25
_H_MEDIAN = "np.median(np.random.default_rng(21).normal(-1.0, 0.5, (1000, 15)), axis=1), 15, 0.5"
_H_FEW = "np.mean(np.random.default_rng(22).normal(10.0, 1.5, (300, 10)), axis=1), 10, 1.5"
_H_HALF = "np.mean(np.random.default_rng(23).normal(0.0, 1.0, (1500, 20))[:, :10], axis=1), 20, 1.0"
_H_SHRINK = "0.7 * np.mean(np.random.default_rng(24).normal(5.0, 2.0, (2000, 25)), axis=1) + 0.3 * 5.0, 25, 2.0"
_H_MANY = "np.mean(np.random.default_rng(25).normal(1.0, 3.0, (20000, 50)), axis=1), 50, 3.0"
_H_WEIGHTED = "np.random.default_rng(26).normal(2.0, 1.0, (3000, 25)) @ (np.arange(1.0, 26.0) / 325.0), 25, 1.0"
_H_MEAN12 = "np.mean(np.random.default_rng(27).normal(4.0, 0.8, (5000, 12)), axis=1), 12, 0.8"

CASES = [
    Case("crlb_gaussian_mean", "25, 2.0", 0.5, visible=True, published=0.16),
    Case("crlb_gaussian_mean", "4, 0.5", 0.5),
    Case("crlb_gaussian_mean", "1, 3.0", 0.5),
    Case("efficiency", "0.16, 0.4", 0.5, visible=True, published=0.4),
    Case("efficiency", "0.16, 0.16", 0.5, visible=True, published=1.0),
    Case("efficiency", "0.0625, 0.1", 0.25),
    Case("efficiency", "0.25, 1.0", 0.25),
    Case("fused_independent", "np.diag([4.0, 4.0])", 0.5, visible=True, published=2.0),
    Case("fused_independent", "np.diag([4.0, 1.0])", 0.5),
    Case("fused_independent", "np.diag([1.0, 2.0, 4.0])", 0.5),
    Case("fused_correlated", "4.0 * np.array([[1.0, 0.8], [0.8, 1.0]])", 0.5, visible=True, published=3.6),
    Case("fused_correlated", "np.array([[4.0, 1.2], [1.2, 1.0]])", 0.5),
    Case("fused_correlated", "np.array([[1.0, 0.5, 0.2], [0.5, 1.0, 0.5], [0.2, 0.5, 1.0]])", 0.5),
    Case("estimator_efficiency", _MISLOGGED, 0.5, visible=True, published={"efficiency": 1.5898},
         select="efficiency"),
    Case("estimator_efficiency", _TRIMMED, 0.5, visible=True, published={"efficiency": 0.9618},
         select="efficiency"),
    Case("estimator_efficiency", _H_MEDIAN, 0.25, select="efficiency"),
    Case("estimator_efficiency", _H_FEW, 0.25, select="efficiency"),
    Case("estimator_verdict", _MEAN, 0.5, visible=True, published={"verdict": "efficient"}, select="verdict"),
    Case("estimator_verdict", _TRIMMED, 0.5, visible=True, published={"verdict": "inefficient"}, select="verdict"),
    Case("estimator_verdict", _MISLOGGED, 0.5, visible=True, published={"verdict": "beats_bound"},
         select="verdict"),
    *[Case("estimator_verdict", h, 0.5, select="verdict")
      for h in (_H_MEDIAN, _H_FEW, _H_HALF, _H_SHRINK, _H_MANY, _H_WEIGHTED, _H_MEAN12)],
]
