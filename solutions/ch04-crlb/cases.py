"""The checks of ch04-crlb: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('crlb_gaussian_mean', 'crlb_gaussian_mean', tol=1e-09,
         question='The CRLB bounds a variance: is your answer a variance or a standard deviation?',
         where=chapter(4, 'The bound and efficiency')),
    Part('efficiency', 'efficiency', tol=1e-09,
         question='An efficiency cannot exceed 1: which way round is the ratio?',
         where=chapter(4, 'The bound and efficiency')),
    Part('fused_independent', 'fused_variance', tol=1e-09,
         question='For independent receivers, what adds up: variances or information?',
         where=chapter(4, 'Two receivers are not twice as good')),
    Part('fused_correlated', 'fused_variance', tol=1e-09,
         question="Does information still add when the receivers' errors are correlated? What does the full "
                  'covariance say?',
         where=chapter(4, 'Two receivers are not twice as good')),
]

CASES = [
    Case("crlb_gaussian_mean", "25, 2.0", 1.0, visible=True, published=0.16),
    Case("crlb_gaussian_mean", "4, 0.5", 0.5),
    Case("crlb_gaussian_mean", "1, 3.0", 0.5),
    Case("efficiency", "0.16, 0.4", 0.5, visible=True, published=0.4),
    Case("efficiency", "0.16, 0.16", 0.5, visible=True, published=1.0),
    Case("efficiency", "0.0625, 0.1", 0.5),
    Case("efficiency", "0.25, 1.0", 0.5),
    Case("fused_independent", "np.diag([4.0, 4.0])", 1.0, visible=True, published=2.0),
    Case("fused_independent", "np.diag([4.0, 1.0])", 0.5),
    Case("fused_independent", "np.diag([1.0, 2.0, 4.0])", 0.5),
    Case("fused_correlated", "4.0 * np.array([[1.0, 0.8], [0.8, 1.0]])", 1.0, visible=True, published=3.6),
    Case("fused_correlated", "np.array([[4.0, 1.2], [1.2, 1.0]])", 0.5),
    Case("fused_correlated", "np.array([[1.0, 0.5, 0.2], [0.5, 1.0, 0.5], [0.2, 0.5, 1.0]])", 0.5),
]
