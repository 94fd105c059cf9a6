"""The checks of ch10-mission-margin: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('mission_pass_probability', 'mission_pass_probability', tol=0.0001,
         question='Is the drift a fraction (0.01 = 1 %), and is the pass probability one-sided?',
         where=chapter(10, 'The mission margin')),
    Part('breakeven_drift', 'breakeven_drift', tol=0.0001,
         question="A spec 'within the radius' is one-sided: which z belongs to 95 % one-sided?",
         where=chapter(10, 'Stress the margin')),
    Part('drift_headroom', 'drift_headroom', tol=0.001,
         question="Headroom is the growth of today's drift that the spec can absorb: is yours relative to "
                  "today's drift, and is it zero when today's drift is exactly the breakeven?",
         where=chapter(10, 'Stress the margin')),
    Part('margin_estimates', 'mission_margin', tol=0.0001, kind='judgment',
         question='What does the campaign tell you about the drift, a fraction of the distance, and about the '
                  'spread of the errors around their mean?',
         where=chapter(10, 'The mission margin')),
    Part('margin_decision', 'mission_margin', tol=0.0003, kind='judgment',
         question='Does the spec hold at the drift and spread this campaign shows, and how much more drift '
                  'could it take, relative to today?',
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
    Case("drift_headroom", "0.008, 200, 0.5, 3", 0.5, visible=True, published=0.361,
         question="At a drift of 0.8 % the headroom is no longer the difference from the breakeven in percent: "
                  "relative to what is the growth measured?"),
    Case("drift_headroom", "0.005, 1000, 2.0, 12", 0.5),
    Case("drift_headroom", "0.008, 200, 0.5, 3", 0.5, kwargs={"target": 0.9}),
]


def _campaign(seed, mean, sd, runs=60):
    """A mystery campaign's terminal errors (m, to the millimetre), numpy only."""
    return np.round(np.random.default_rng(seed).normal(mean, sd, runs), 3)


#: the campaigns the notebook shows (the robot's drift and spread are for the student to estimate)
DATA = (
    "# Two 60-run campaigns of the delivery robot on 200 m missions: each run's terminal error, the distance\n"
    "# (m) from the goal at the end. 'today' is the current build, 'candidate' the build proposed for release.\n"
    "TERMINAL_ERRORS = {\n"
    f"    'today': np.array({_campaign(101, 2.0, 0.5).tolist()}),\n"
    f"    'candidate': np.array({_campaign(102, 1.9, 0.75).tolist()}),\n"
    "}\n"
)

#: hidden mystery campaigns: other robots, lengths and radii, drawn in the check's own arguments
_HIDDEN = ["np.round(np.random.default_rng(201).normal(1.2, 0.4, 60), 3), 150, 2.5",
           "np.round(np.random.default_rng(202).normal(6.0, 1.5, 40), 3), 500, 8",
           "np.round(np.random.default_rng(203).normal(2.0, 0.6, 60), 3), 100, 3",
           "np.round(np.random.default_rng(204).normal(0.9, 0.25, 80), 3), 300, 1.5"]

CASES += [
    Case("margin_estimates", "TERMINAL_ERRORS['today'], 200, 3", 0.5, visible=True,
         select=["drift", "sd", "pass_probability"],
         published={"drift": 0.010199, "sd": 0.54521, "pass_probability": 0.9609}),
    Case("margin_estimates", "TERMINAL_ERRORS['candidate'], 200, 3", 0.5, visible=True,
         select=["drift", "sd", "pass_probability"],
         published={"drift": 0.0093744, "sd": 0.87469, "pass_probability": 0.9008}),
    *[Case("margin_estimates", a, 0.5, select=["drift", "sd", "pass_probability"]) for a in _HIDDEN],
    Case("margin_decision", "TERMINAL_ERRORS['today'], 200, 3", 0.5, visible=True,
         select=["verdict", "headroom"], published={"verdict": "pass", "headroom": 0.03111}),
    Case("margin_decision", "TERMINAL_ERRORS['candidate'], 200, 3", 0.5, visible=True,
         select=["verdict", "headroom"], published={"verdict": "fail", "headroom": -0.16727},
         question="The candidate drifts less than today's build: does less drift alone decide the spec?"),
    *[Case("margin_decision", a, 0.5, select=["verdict", "headroom"]) for a in _HIDDEN],
]
