"""The checks of ch06-trajectories: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('umeyama_2d', 'umeyama_2d', tol=1e-05,
         question='Is your R a rotation (det +1) even when the best orthogonal fit would be a mirror?',
         where=chapter(6, 'Alignment')),
    Part('ate', 'ate', tol=0.0001,
         question='Which transform does each `align` choice apply before the RMSE - and is it the RMS of '
                  'the error norms, not their mean?',
         where=chapter(6, 'ATE')),
    Part('ate_for_question', 'ate_for_question', tol=0.0001,
         question='Which question does each alignment answer, and does a robot navigating on this estimate '
                  'still suffer the constant heading error that full alignment forgives?',
         where=chapter(6, 'What full alignment does')),
    Part('rpe', 'rpe', tol=1e-05,
         question='RPE compares motion over `delta` frames: do you difference the positions first, and do '
                  'you honour delta?',
         where=chapter(6, 'RPE')),
    Part('rpe_over_distance', 'rpe_over_distance', tol=1e-05,
         question='delta counts frames, not metres: how many frames apart are two poses that are `distance` '
                  'metres apart along the truth?',
         where=chapter(6, 'RPE')),
    Part('drift_rate', 'drift_rate', tol=1e-06,
         question='On a path that turns, what is the distance travelled: the straight line from start to '
                  'end, or the sum of the steps?',
         where=chapter(6, 'Drift rate')),
]

_GT = "np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]])"
_Z = "np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])"
_D = "np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])"
_HALF = ("np.c_[np.arange(0.0, 5.5, 0.5), np.zeros(11)], "
         "np.c_[np.arange(0.0, 5.5, 0.5), 0.02 * np.arange(11.0) + 0.01 * (-1.0) ** np.arange(11)]")
_LOOP_GT = "np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]])"
_LOOP_EST = "np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])"
_SHAPE = "np.array([[0.0, 0], [3, 0], [3, 1], [1, 2], [-1, 0.5]])"

CASES = [
    Case("umeyama_2d", f"{_SHAPE}, ({_SHAPE} - [1.0, 2.0]) @ np.array([[0.0, -1.0], [1.0, 0.0]])",
         1.0, visible=True, published=[[[0.0, -1.0], [1.0, 0.0]], [1.0, 2.0]]),
    Case("umeyama_2d", f"{_SHAPE}, {_SHAPE} * np.array([-1.0, 1.0])", 1.0, visible=True,
         published=[[[-0.998205, 0.059892], [-0.059892, -0.998205]], [-0.03977, 1.326873]],
         question="The estimate is a mirror image of the truth: is your R still a rotation (det +1)?"),
    Case("umeyama_2d", f"{_SHAPE} @ np.array([[0.0, 1.0], [-1.0, 0.0]]), {_SHAPE} * np.array([1.0, -1.0]) + [2.0, 0.5]", 0.5),
    Case("umeyama_2d", f"{_SHAPE}, {_SHAPE} @ np.array([[0.8, 0.6], [-0.6, 0.8]]) + [0.5, -0.25] + 0.01 * np.cos(np.arange(10.0).reshape(5, 2))",
         1.0),
    Case("ate", f"{_GT}, {_Z}", 0.5, kwargs={"align": "first"}, visible=True, published=0.17889),
    Case("ate", f"{_GT}, {_D}", 0.5, kwargs={"align": "first"}, visible=True, published=0.24495),
    Case("ate", f"{_GT}, {_D}", 0.5, visible=True, published=0.0070535,
         question="With the default align='se' the best rotation lines D up with the truth: does your ATE "
                  "apply umeyama_2d's R and t before the RMSE?"),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, kwargs={"align": "first"}),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST} + [1.0, -0.5]", 0.5, kwargs={"align": None}),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.5, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.24494897}),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.5, kwargs={'question': 'map'}, visible=True, published={'align': 'se', 'ate': 0.007053478}, question="For the map question the shape is what counts: does your ATE use the least-squares alignment, which undoes D's heading error?"),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])', 0.5, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.17888544}, question='Z navigates on its own estimate too: anchored at the first pose, and nothing else?'),
    Case("ate_for_question", 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.5, kwargs={'question': 'map'}),
    Case("ate_for_question", 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.5, kwargs={'question': 'navigation'}),
    Case("rpe", f"{_GT}, {_Z}", 0.5, visible=True, published=0.36056),
    Case("rpe", f"{_GT}, {_D}", 0.5, visible=True, published=0.1),
    Case("rpe", f"{_GT}, {_D}", 0.5, kwargs={"delta": 2}, visible=True, published=0.2,
         question="Over delta = 2 frames each of D's increments is off by 0.2 m: does your RPE use delta?"),
    Case("rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5),
    Case("rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, kwargs={"delta": 2}),
    Case("rpe_over_distance", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]]), 2.0', 0.5, visible=True, published={'delta': 2, 'rpe': 0.2}),
    Case("rpe_over_distance", _HALF + ', 2.0', 0.5, visible=True, published={'delta': 4, 'rpe': 0.08}, question='These poses are 0.5 m apart: how many frames cover 2 m?'),
    Case("rpe_over_distance", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]]), 1.0', 0.5),
    Case("rpe_over_distance", _HALF + ', 1.5', 0.5),
    Case("drift_rate", f"{_GT}, {_D}", 0.5, visible=True, published=10.0),
    Case("drift_rate", f"{_LOOP_GT}, {_LOOP_EST}", 0.5, visible=True, published=3.7037037,
         question="This path turns three times and ends next to its start: is the distance travelled the "
                  "straight line from start to end, or the 13.5 m along the path?"),
    Case("drift_rate", f"{_SHAPE}, {_SHAPE} + 0.05 * np.arange(10.0).reshape(5, 2)", 1.0),
]
