"""The checks of ch07-trials: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('wilson', 'wilson', tol=0.0001,
         question='What does your interval say at 20/20? The Wald interval claims certainty there; which '
                  'centre and half-width does Wilson use instead?',
         where=chapter(7, 'The Wilson interval')),
    Part('spl', 'spl', tol=0.0001,
         question='Do failed episodes count in the average (as zeros), or did you average over successes '
                  'only?',
         where=chapter(7, 'SPL')),
    Part('binomial_range', 'binomial_range', tol=1e-06,
         question='The range is of success *counts* from the binomial distribution: which quantiles bound '
                  'the central 95 %?',
         where=chapter(7, 'How much 20 trials wobble')),
    Part('trials_per_arm', 'trials_per_arm', tol=1e-06,
         question='Is the test two-sided (z at 1 - alpha/2), with the pooled variance under the null '
                  'hypothesis?',
         where=chapter(7, 'How many trials')),
]

CASES = [
    Case("wilson", "17, 20", 1.0, visible=True, published=[0.6396, 0.9476]),
    Case("wilson", "20, 20", 0.5, visible=True, published=[0.8389, 1.0],
         question="At 20/20 the Wald interval collapses to [1, 1], certainty from 20 trials: does yours?"),
    Case("wilson", "0, 10", 0.5),
    Case("wilson", "5, 50", 0.5, kwargs={"confidence": 0.9}),
    Case("spl", "[(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]", 1.0, visible=True,
         published=0.4167),
    Case("spl", "[(1, 10, 9.5), (0, 4, 4), (1, 6, 12)]", 0.5),
    Case("spl", "[(0, 3, 3), (0, 5, 7)]", 0.5),
    Case("binomial_range", "0.75, 20", 1.0, visible=True, published=[11, 18]),
    Case("binomial_range", "0.5, 50", 0.5),
    Case("binomial_range", "0.9, 30", 0.5, kwargs={"confidence": 0.8}),
    Case("trials_per_arm", "0.85, 0.70", 1.0, visible=True, published=121),
    Case("trials_per_arm", "0.6, 0.5", 0.5),
    Case("trials_per_arm", "0.95, 0.8", 0.5, kwargs={"alpha": 0.01, "power": 0.9}),
]
