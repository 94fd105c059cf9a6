"""The checks of ch02-nees: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('nees', 'nees', tol=1e-09,
         question="With the correlated P the answer changes: does your NEES use P's off-diagonal terms?",
         where=chapter(2, 'The statistic')),
    Part('whiten', 'whiten', tol=1e-06,
         question='Whitened errors must have identity covariance: does dividing by the standard deviations '
                  'achieve that when P has off-diagonal terms? Which factor of P does?',
         where=chapter(2, 'Why it is chi-square: whitening')),
    Part('nees_band', 'nees_band', tol=0.001,
         question='The average of N runs of chi-square(n): how many degrees of freedom does the sum have, '
                  "and what do you do to the sum's quantiles to get the average's?",
         where=chapter(2, 'Bands: one sample, and an average of many')),
    Part('nees_verdict', 'nees_verdict', tol=1e-06,
         question='Which band does a 50-run average belong in: the single-run band or the N-run band?',
         where=chapter(2, 'The verdicts')),
]

CASES = [
    Case("nees", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True, published=5.0),
    Case("nees", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 1.0, visible=True, published=7.125),
    Case("nees", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
         1.0),
    Case("nees", "np.array([0.2, 0.2]), np.array([[0.04, -0.03], [-0.03, 0.04]])", 1.0),
    Case("whiten", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True,
         published=[1.0, -2.0]),
    Case("whiten", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 0.5, visible=True,
         published=[1.0, -2.474874],
         question="With the correlated P the second component changes: does your whitening use the Cholesky "
                  "factor of the full P, or only its diagonal?"),
    Case("whiten", "np.array([-0.2, 0.1]), np.array([[0.5, 0.3], [0.3, 0.4]])", 0.5),
    Case("whiten", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
         1.0),
    Case("nees_band", "2, 1", 0.5, visible=True, published=[0.0506, 7.3778]),
    Case("nees_band", "2, 50", 0.5, visible=True, published=[1.4844, 2.5912]),
    Case("nees_band", "4, 20", 0.5),
    Case("nees_band", "1, 50", 0.5, kwargs={"confidence": 0.9}),
    Case("nees_band", "6, 1", 0.5, kwargs={"confidence": 0.99}),
    Case("nees_verdict", "7.1, 2, 50", 0.5, visible=True, published="overconfident"),
    Case("nees_verdict", "1.2, 2, 50", 0.5, visible=True, published="underconfident",
         question="1.2 is inside the single-run band but below the 50-run band [1.484, 2.591]: which one "
                  "does your verdict use?"),
    Case("nees_verdict", "2.1, 2, 50", 0.5),
    Case("nees_verdict", "0.4, 2, 100", 0.5),
    Case("nees_verdict", "1.45, 1, 50", 0.5),
    Case("nees_verdict", "3.5, 2, 1", 0.5),
]
