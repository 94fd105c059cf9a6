"""The checks of ch06-trajectories: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

#: the logs' simulator, part of the data cell (students may run it with settings of their own)
LOG_SOURCE = '''
def drive(seed, legs=40, spacing=0.5, turn=0.08, heading=0.0, drift=0.0, jitter=0.0, scale=1.0):
    """One odometry run: the truth drives `legs` legs of `spacing` m, turning by `turn` rad per leg (left
    for ten legs, then right, and so on); the estimate integrates its odometry with a constant heading
    error `heading` (rad), a heading error that grows by `drift` rad per leg, a scale factor `scale`, and
    has `jitter` m of independent noise on every pose after the first (errors that do not accumulate).
    Both start at the origin. Returns (gt, est), two (legs + 1, 2) arrays in metres."""
    rng = np.random.default_rng(seed)
    k = np.arange(legs)
    course = np.cumsum(turn * np.where((k // 10) % 2 == 0, 1.0, -1.0))
    gt = np.vstack([[0.0, 0.0], np.cumsum(spacing * np.c_[np.cos(course), np.sin(course)], axis=0)])
    believed = course + heading + drift * (k + 1)
    est = np.vstack([[0.0, 0.0], np.cumsum(scale * spacing * np.c_[np.cos(believed), np.sin(believed)], axis=0)])
    est[1:] += jitter * rng.normal(size=(legs, 2))
    return gt, est


def pair(seed, a, b, **path):
    """Two estimators' estimates of the same run: (gt, est_a, est_b); `a` and `b` are their error settings."""
    gt, est_a = drive(seed, **path, **a)
    _, est_b = drive(seed + 1, **path, **b)
    return gt, est_a, est_b
'''

#: the data cell: the simulator and two logs, each of one run and two estimators of it
DATA = ("# Two logs, each of one run and two estimators of it, A and B: LOGS[name] = (gt, est_a, est_b).\n"
        + LOG_SOURCE
        + "\nLOGS = {\n"
        + "    'P1': pair(1, dict(heading=0.05), dict(jitter=0.08)),\n"
        + "    'P2': pair(2, dict(heading=0.03, jitter=0.02), dict(jitter=0.1), legs=30, spacing=1.0),\n"
        + "}\n")

PARTS = [
    Part('umeyama_2d', 'umeyama_2d', tol=1e-05,
         question='What can the best orthogonal fit be that no rigid motion is, and does your R rule it out?',
         where=chapter(6, 'Alignment')),
    Part('ate', 'ate', tol=0.0001,
         question='Which transform does each `align` choice apply, and which average of the per-pose errors '
                  'is the ATE?',
         where=chapter(6, 'ATE')),
    Part('ate_for_question', 'ate_for_question', tol=0.0001,
         question='Which question does each alignment answer, and does a robot navigating on this estimate '
                  'still suffer the constant heading error that full alignment forgives?',
         where=chapter(6, 'What full alignment does')),
    Part('rpe', 'rpe', tol=1e-05,
         question='Does your RPE compare motions or positions, and over how many frames?',
         where=chapter(6, 'RPE')),
    Part('rpe_over_distance', 'rpe_over_distance', tol=1e-05,
         question='Does delta count metres or frames, and how far apart are the poses of this log?',
         where=chapter(6, 'RPE')),
    Part('drift_rate', 'drift_rate', tol=1e-06,
         question='On a path that turns, what distance has the robot travelled?',
         where=chapter(6, 'Drift rate')),
    Part('trajectory_task', 'compare_for_task', tol=0.0001, kind='judgment',
         question='Which error does the task suffer: the one that accumulates, the one one rigid motion '
                  'explains, or one step at a time, and over what length?',
         where=chapter(6, 'Protocol choices that change the results')),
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
         0.5, visible=True, published=[[[0.0, -1.0], [1.0, 0.0]], [1.0, 2.0]]),
    Case("umeyama_2d", f"{_SHAPE}, {_SHAPE} * np.array([-1.0, 1.0])", 0.5, visible=True,
         published=[[[-0.998205, 0.059892], [-0.059892, -0.998205]], [-0.03977, 1.326873]],
         question="The estimate is a mirror image of the truth: can a rigid motion produce a mirror image?"),
    Case("umeyama_2d", f"{_SHAPE} @ np.array([[0.0, 1.0], [-1.0, 0.0]]), {_SHAPE} * np.array([1.0, -1.0]) + [2.0, 0.5]", 0.25),
    Case("umeyama_2d", f"{_SHAPE}, {_SHAPE} @ np.array([[0.8, 0.6], [-0.6, 0.8]]) + [0.5, -0.25] + 0.01 * np.cos(np.arange(10.0).reshape(5, 2))",
         0.25),
    Case("ate", f"{_GT}, {_Z}", 0.25, kwargs={"align": "first"}, visible=True, published=0.17889),
    Case("ate", f"{_GT}, {_D}", 0.25, kwargs={"align": "first"}, visible=True, published=0.24495),
    Case("ate", f"{_GT}, {_D}", 0.25, visible=True, published=0.0070535,
         question="Under full alignment, which of D's errors can one rigid motion explain away, and did "
                  "your ATE let it?"),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.25, kwargs={"align": "first"}),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST}", 0.25),
    Case("ate", f"{_LOOP_GT}, {_LOOP_EST} + [1.0, -0.5]", 0.25, kwargs={"align": None}),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.2, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.24494897}),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])', 0.2, kwargs={'question': 'map'}, visible=True, published={'align': 'se', 'ate': 0.007053478}, question="What does a map inherit from a trajectory, its shape or where the shape sits, and which alignment asks only that?"),
    Case("ate_for_question", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])', 0.2, kwargs={'question': 'navigation'}, visible=True, published={'align': 'first', 'ate': 0.17888544}, question="What does a controller that drives on Z's estimate suffer, and which alignment leaves all of it in the number?"),
    Case("ate_for_question", 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.2, kwargs={'question': 'map'}),
    Case("ate_for_question", 'np.array([[0.0, 0], [4, 0], [4, 3], [0, 3], [0, 0.5]]), np.array([[0.0, 0], [4.1, 0], [4.2, 3.1], [0.1, 3.2], [0.3, 0.9]])', 0.2, kwargs={'question': 'navigation'}),
    Case("rpe", f"{_GT}, {_Z}", 0.25, visible=True, published=0.36056),
    Case("rpe", f"{_GT}, {_D}", 0.25, visible=True, published=0.1),
    Case("rpe", f"{_GT}, {_D}", 0.25, kwargs={"delta": 2}, visible=True, published=0.2,
         question="Does your RPE change when delta does?"),
    Case("rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.25),
    Case("rpe", f"{_LOOP_GT}, {_LOOP_EST}", 0.25, kwargs={"delta": 2}),
    Case("rpe_over_distance", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]]), 2.0', 0.25, visible=True, published={'delta': 2, 'rpe': 0.2}),
    Case("rpe_over_distance", _HALF + ', 2.0', 0.25, visible=True, published={'delta': 4, 'rpe': 0.08}, question='How far apart are the poses of this log?'),
    Case("rpe_over_distance", 'np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]), np.array([[0.0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]]), 1.0', 0.25),
    Case("rpe_over_distance", _HALF + ', 1.5', 0.25),
    Case("drift_rate", f"{_GT}, {_D}", 0.25, visible=True, published=10.0),
    Case("drift_rate", f"{_LOOP_GT}, {_LOOP_EST}", 0.25, visible=True, published=3.7037037,
         question="This path ends next to its start: how far did the robot drive?"),
    Case("drift_rate", f"{_SHAPE}, {_SHAPE} + 0.05 * np.arange(10.0).reshape(5, 2)", 0.5),
    # two estimators of one run, and a task: the number the task calls for decides which serves it better
    Case("trajectory_task", "*LOGS['P1'], 'map'", 1.0, visible=True,
         published={"metric": "ate", "a": 0.0, "b": 0.11097, "better": "a"}),
    Case("trajectory_task", "*LOGS['P1'], 'leg'", 1.0, kwargs={"distance": 5.0}, visible=True,
         published={"metric": "rpe", "a": 0.24586, "b": 0.17251, "better": "b"}),
    Case("trajectory_task", "*LOGS['P2'], 'motion'", 1.0, visible=True,
         published={"metric": "rpe", "a": 0.05252, "b": 0.21498, "better": "a"}),
    # other runs and estimators, from the same simulator
    Case("trajectory_task", "*pair(11, {'drift': 0.003}, {'jitter': 0.05}, legs=50, spacing=0.4), 'navigation'", 0.5),
    Case("trajectory_task", "*pair(13, {'heading': -0.04, 'jitter': 0.01}, {'jitter': 0.07}, legs=36, spacing=0.25, turn=0.1), 'navigation'", 0.5),
    Case("trajectory_task", "*pair(15, {'jitter': 0.06}, {'scale': 1.02}), 'motion'", 0.5),
    Case("trajectory_task", "*pair(17, {'jitter': 0.04}, {'heading': 0.02}, legs=60, spacing=0.2, turn=0.05), 'map'", 0.5),
    Case("trajectory_task", "*pair(11, {'drift': 0.003}, {'jitter': 0.05}, legs=50, spacing=0.4), 'leg'", 0.5,
         kwargs={"distance": 4.0}),
    Case("trajectory_task", "*pair(17, {'jitter': 0.04}, {'heading': 0.02}, legs=60, spacing=0.2, turn=0.05), 'leg'", 0.5,
         kwargs={"distance": 5.0}),
]
