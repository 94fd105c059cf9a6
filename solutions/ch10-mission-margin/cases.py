"""The checks of ch10-mission-margin: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('mission_pass_probability', 'mission_pass_probability', tol=0.0001,
         question='Is the drift a fraction (0.01 = 1 %), and is the pass probability one-sided?',
         where=chapter(10, 'The mission margin')),
    Part('breakeven_drift', 'breakeven_drift', tol=0.0001,
         question="A spec 'within the radius' is one-sided: which z belongs to 95 % one-sided?",
         where=chapter(10, 'Stress the margin')),
    Part('drift_headroom', 'drift_headroom', tol=0.001,
         question="Headroom is relative growth: breakeven over today's drift, minus what?",
         where=chapter(10, 'Stress the margin')),
]

CASES = [
    Case("mission_pass_probability", "0.01, 200, 0.5, 3", 0.5, visible=True,
         published=0.9772),
    Case("mission_pass_probability", "0.0125, 200, 0.5, 3", 0.5, visible=True, published=0.8413),
    Case("mission_pass_probability", "0.004, 500, 0.8, 3", 0.5),
    Case("mission_pass_probability", "0.02, 100, 1.0, 1.5", 0.5),
    Case("breakeven_drift", "200, 0.5, 3", 1.0, visible=True, published=0.010888),
    Case("breakeven_drift", "1000, 2.0, 12", 0.5),
    Case("breakeven_drift", "200, 0.5, 3", 0.5, kwargs={"target": 0.99}),
    Case("drift_headroom", "0.01, 200, 0.5, 3", 1.0, visible=True, published=0.0888),
    Case("drift_headroom", "0.005, 1000, 2.0, 12", 0.5),
    Case("drift_headroom", "0.008, 200, 0.5, 3", 0.5, kwargs={"target": 0.9}),
]
