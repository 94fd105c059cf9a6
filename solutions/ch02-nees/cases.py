"""The checks of ch02-nees: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('nees', 'nees', tol=1e-09,
         question="With the correlated P the answer changes: does your NEES use P's off-diagonal terms?",
         where=chapter(2, 'The statistic')),
    Part('whiten', 'whiten', tol=1e-06,
         question='Whitened errors must have identity covariance: does yours, when P claims that the '
                  'components are correlated?',
         where=chapter(2, 'Why it is chi-square: whitening')),
    Part('nees_band', 'nees_band', tol=0.001,
         question='What distribution does the sum of N independent chi-square(n) values follow, and how '
                  "does the band of a sum become the band of an average?",
         where=chapter(2, 'Bands: one sample, and an average of many')),
    Part('nees_verdict', 'nees_verdict', tol=1e-06,
         question='How much does an average over many runs scatter, compared with one run: which band '
                  'describes it?',
         where=chapter(2, 'The verdicts')),
    Part('campaign_verdict', 'campaign_diagnosis', tol=1e-06, kind="judgment",
         question='Which NEES values of a campaign are independent of one another, and how much does an '
                  'average over them scatter?',
         where=chapter(2, 'The protocol: resolve it in time')),
    Part('campaign_factor', 'campaign_diagnosis', tol=0.05, kind="judgment",
         question='If the errors really scatter with covariance k P, what NEES does the filter see on '
                  'average?',
         where=chapter(2, 'Worked example: how correlation changes the verdict')),
]


def campaign_nees(seed, runs, steps, dof, scale, rho):
    """NEES (runs, steps) of a mystery filter: its errors are scale * P in covariance, and each step's
    error carries a share rho of the previous one (an AR(1) error, as a filter's errors are), rounded."""
    rng = np.random.default_rng(seed)
    e = np.empty((runs, steps, dof))
    e[:, 0] = rng.normal(size=(runs, dof))
    for t in range(1, steps):
        e[:, t] = rho * e[:, t - 1] + np.sqrt(1.0 - rho**2) * rng.normal(size=(runs, dof))
    return np.round(scale * np.sum(e**2, axis=2), 3)


def _array2d(x):
    return "np.array(" + repr(np.asarray(x).tolist()) + ")"


def _mystery(*args):
    """The source of a hidden mystery campaign's arguments to campaign_diagnosis."""
    return f"{_array2d(campaign_nees(*args))}, {args[3]}"


#: the visible mystery filters (2 states, 40 runs, 30 steps); the hidden checks use other ones
_VISIBLE = {"a": (2, 40, 30, 2, 1.0, 0.9), "b": (5, 40, 30, 2, 2.5, 0.9), "c": (6, 40, 30, 2, 0.4, 0.9)}
DATA = (
    "# Three mystery filters' campaigns: MYSTERY[name][i, t] is the NEES of run i (of 40 independent runs)\n"
    "# at step t (of 30) of a 2-state filter whose tuning you are not told.\n"
    "MYSTERY = {\n"
    + "".join(f"    {k!r}: {_array2d(campaign_nees(*v))},\n" for k, v in _VISIBLE.items())
    + "}\n"
)
# hidden mystery filters: other seeds, dimensions, run counts, correlations and tunings
_H_CONSISTENT = _mystery(3, 30, 20, 2, 1.0, 0.9)
_H_POOLED = _mystery(15, 30, 20, 3, 1.0, 0.5)      # pooling all values as independent calls it underconfident
_H_OVER4 = _mystery(11, 30, 20, 4, 3.0, 0.8)
_H_UNDER4 = _mystery(12, 30, 20, 4, 0.5, 0.8)
_H_OVER3 = _mystery(14, 25, 20, 3, 1.8, 0.85)

CASES = [
    Case("nees", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 1.0, visible=True, published=5.0),
    Case("nees", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 1.0, visible=True, published=7.125),
    Case("nees", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
         0.5),
    Case("nees", "np.array([0.2, 0.2]), np.array([[0.04, -0.03], [-0.03, 0.04]])", 0.5),
    Case("whiten", "np.array([0.3, -0.4]), np.diag([0.09, 0.04])", 0.5, visible=True,
         published=[1.0, -2.0]),
    Case("whiten", "np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])", 0.5, visible=True,
         published=[1.0, -2.474874],
         question="With the correlated P the second component changes: does your whitening account for the "
                  "correlation the full P claims?"),
    Case("whiten", "np.array([-0.2, 0.1]), np.array([[0.5, 0.3], [0.3, 0.4]])", 0.5),
    Case("whiten", "np.array([1.0, 0.5, -0.2]), np.array([[2.0, 0.3, 0.1], [0.3, 1.0, -0.2], [0.1, -0.2, 0.5]])",
         0.5),
    Case("nees_band", "2, 1", 0.5, visible=True, published=[0.0506, 7.3778]),
    Case("nees_band", "2, 50", 0.5, visible=True, published=[1.4844, 2.5912]),
    Case("nees_band", "4, 20", 0.5),
    Case("nees_band", "1, 50", 0.5, kwargs={"confidence": 0.9}),
    Case("nees_band", "6, 1", 0.5, kwargs={"confidence": 0.99}),
    Case("nees_verdict", "7.1, 2, 50", 0.25, visible=True, published="overconfident"),
    Case("nees_verdict", "1.2, 2, 50", 0.25, visible=True, published="underconfident",
         question="1.2 would be unremarkable for one run: is it unremarkable for the average of 50?"),
    Case("nees_verdict", "2.1, 2, 50", 0.25),
    Case("nees_verdict", "0.4, 2, 100", 0.25),
    Case("nees_verdict", "1.45, 1, 50", 0.25),
    Case("nees_verdict", "3.5, 2, 1", 0.25),
    Case("campaign_verdict", "MYSTERY['a'], 2", 0.5, visible=True, published={"verdict": "consistent"},
         select="verdict"),
    Case("campaign_verdict", "MYSTERY['b'], 2", 0.5, visible=True, published={"verdict": "overconfident"},
         select="verdict"),
    Case("campaign_verdict", "MYSTERY['c'], 2", 0.5, visible=True, published={"verdict": "underconfident"},
         select="verdict"),
    Case("campaign_verdict", _H_CONSISTENT, 0.5, select="verdict"),
    Case("campaign_verdict", _H_POOLED, 0.5, select="verdict"),
    Case("campaign_verdict", _H_OVER4, 0.5, select="verdict"),
    Case("campaign_verdict", _H_UNDER4, 0.5, select="verdict"),
    Case("campaign_verdict", _H_OVER3, 0.5, select="verdict"),
    Case("campaign_factor", "MYSTERY['a'], 2", 0.5, visible=True, published={"factor": 1.111}, select="factor"),
    Case("campaign_factor", "MYSTERY['b'], 2", 0.5, visible=True, published={"factor": 2.499}, select="factor"),
    Case("campaign_factor", "MYSTERY['c'], 2", 0.5, visible=True, published={"factor": 0.406}, select="factor"),
    Case("campaign_factor", _H_OVER4, 0.5, select="factor"),
    Case("campaign_factor", _H_UNDER4, 0.5, select="factor"),
    Case("campaign_factor", _H_OVER3, 0.5, select="factor"),
]
