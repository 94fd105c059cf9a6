"""The checks of ch07-trials: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('wilson', 'wilson', tol=0.0001,
         question='Which standard deviation does the score test use, the one at the estimate or at the '
                  'candidate rate, and what does your interval say at 20/20?',
         where=chapter(7, 'The Wilson interval')),
    Part('spl', 'spl', tol=0.0001,
         question='Over which episodes does SPL average, and what does a failed one contribute?',
         where=chapter(7, 'SPL')),
    Part('binomial_range', 'binomial_range', tol=1e-06,
         question='Which distribution do the success counts of a fixed robot follow, and which of its '
                  'quantiles bound the central range?',
         where=chapter(7, 'How much 20 trials wobble')),
    Part('trials_per_arm', 'trials_per_arm', tol=1e-06,
         question='Is the test one-sided or two-sided, and which variance does it assume under the null '
                  'hypothesis?',
         where=chapter(7, 'How many trials')),
    Part('trial_comparison', 'trial_verdict', tol=0.15, kind='judgment',
         question='What can two intervals show about the difference between their rates, and what does a '
                  'sample size count?',
         where=chapter(7, 'How many trials')),
]

#: the data cell: two policies' trial outcomes, in the order they were run
DATA = '''# Trial outcomes of two policies, A and B, on one task (1 success, 0 failure), in the order they ran.
def trials(seed, successes, n):
    """n trial outcomes of which `successes` are successes (1) and the rest failures (0), in a seeded order."""
    out = np.zeros(n, dtype=int)
    out[:successes] = 1
    return np.random.default_rng(seed).permutation(out)


TRIALS = {
    "grasp": (trials(1, 48, 60), trials(2, 35, 60)),
    "door": (trials(3, 17, 20), trials(4, 13, 20)),
    "shelf": (trials(5, 12, 40), trials(6, 30, 40)),
}
'''

CASES = [
    Case("wilson", "17, 20", 0.5, visible=True, published=[0.6396, 0.9476]),
    Case("wilson", "20, 20", 0.5, visible=True, published=[0.8389, 1.0],
         question="Does your interval claim certainty from twenty trials?"),
    Case("wilson", "0, 10", 0.25),
    Case("wilson", "5, 50", 0.25, kwargs={"confidence": 0.9}),
    Case("spl", "[(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]", 0.5, visible=True,
         published=0.4167),
    Case("spl", "[(1, 10, 9.5), (0, 4, 4), (1, 6, 12)]", 0.25),
    Case("spl", "[(0, 3, 3), (0, 5, 7)]", 0.25),
    Case("binomial_range", "0.75, 20", 0.5, visible=True, published=[11, 18]),
    Case("binomial_range", "0.5, 50", 0.25),
    Case("binomial_range", "0.9, 30", 0.25, kwargs={"confidence": 0.8}),
    Case("trials_per_arm", "0.85, 0.70", 0.5, visible=True, published=121),
    Case("trials_per_arm", "0.6, 0.5", 0.25),
    Case("trials_per_arm", "0.95, 0.8", 0.25, kwargs={"alpha": 0.01, "power": 0.9}),
    # two policies' outcomes: is the difference established, and if not, how many more trials each?
    Case("trial_comparison", "*TRIALS['grasp']", 0.5, visible=True,
         published={"verdict": "a_better", "more_trials": 0}),
    Case("trial_comparison", "*TRIALS['door']", 0.5, visible=True,
         published={"verdict": "not_established", "more_trials": 53}),
    Case("trial_comparison", "*TRIALS['shelf']", 0.5, visible=True,
         published={"verdict": "b_better", "more_trials": 0}),
    # other policies' outcomes, from the same helper
    Case("trial_comparison", "trials(11, 70, 100), trials(12, 52, 100)", 0.5),
    Case("trial_comparison", "trials(13, 22, 45), trials(14, 36, 45)", 0.5),
    Case("trial_comparison", "trials(15, 33, 50), trials(16, 30, 50)", 0.5),
    Case("trial_comparison", "trials(17, 9, 30), trials(18, 16, 30)", 0.5),
    Case("trial_comparison", "trials(19, 14, 25), trials(20, 11, 25)", 0.5),
]
