"""The checks of ch01-error-metrics: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('rmse_per_axis', 'rmse_per_axis', tol=1e-05,
         question='Which axis of the array is time and which is the state component: what does an RMSE per '
                  'axis average over?',
         where=chapter(1, 'RMSE, one axis at a time')),
    Part('rmse_combined', 'rmse_combined', tol=1e-05,
         question='How do the squared per-axis errors combine into the squared error norm, and over what is '
                  'the combined RMSE averaged?',
         where=chapter(1, 'The terminal-error trap, by hand')),
    Part('terminal_error', 'terminal_error', tol=1e-09,
         question='Which step does the terminal error look at, and what does it ignore?',
         where=chapter(1, 'The terminal-error trap, by hand')),
    Part('aggregate_runs', 'aggregate_runs', tol=1e-06,
         question='Does your summary still describe every run, the failed one included, and which runs '
                  'count as failures?',
         where=chapter(1, 'Across runs: mean, median, max and failures')),
    Part('angle_error', 'angle_error', tol=1e-09,
         question='How far apart are 1 degree and 359 degrees really, going the short way round?',
         where=chapter(1, 'RMSE, one axis at a time')),
    Part('better_filter', 'better_filter', tol=1e-06, kind="judgment",
         question='Which summary of the runs answers this question, and which part of the logs (the '
                  'ordinary runs, the diverged ones, the time spent outside) does it weigh?',
         where=chapter(1, 'Across runs: mean, median, max and failures')),
]


def error_logs(seed, runs, steps, level, spike_share, diverged, spike=4.0, blowup=20.0):
    """The source of the position-error norms (runs, steps) of a mystery filter, in metres, rounded to
    1 cm: Rayleigh errors of scale ``level``, a share ``spike_share`` of the steps ``spike`` times
    larger, and the first ``diverged`` runs with an error that ramps up to ``blowup`` metres. A numpy
    expression, so that a hidden check's source stays short."""
    return (f"np.round({level} * np.sqrt(np.random.default_rng({seed}).chisquare(2, ({runs}, {steps})))"
            f" * np.where(np.random.default_rng({seed + 1000}).random(({runs}, {steps})) < {spike_share}, {spike}, 1.0)"
            f" + np.outer(np.arange({runs}) < {diverged}, np.linspace(0.0, {blowup}, {steps})), 2)")


def _array2d(x):
    return "np.array(" + repr(np.asarray(x).tolist()) + ")"


def _pair(a, b):
    """The source of two hidden error logs (the arguments errors_a, errors_b)."""
    return f"{error_logs(*a)}, {error_logs(*b)}"


def _logs(*args):
    return eval(error_logs(*args), {"np": np})


#: the visible pair: A is tight but two runs diverge, B never diverges but is looser and spikes
DATA = (
    "# Error logs of two filters on 20 missions of 60 steps each: LOGS[name][i, t] is the position-error\n"
    "# norm (m) of mission i at step t.\n"
    "LOGS = {\n"
    f"    'a': {_array2d(_logs(1, 20, 60, 0.3, 0.0, 2))},\n"
    f"    'b': {_array2d(_logs(2, 20, 60, 0.45, 0.1, 0))},\n"
    "}\n"
)
# hidden pairs: other filters, run counts and lengths, so that the answers differ between pairs
_H1 = _pair((3, 25, 50, 0.5, 0.0, 0), (4, 25, 50, 0.35, 0.15, 3))
_H2 = _pair((5, 30, 40, 0.4, 0.12, 0), (6, 30, 40, 0.25, 0.0, 2))
_H3 = _pair((7, 20, 50, 0.3, 0.02, 1), (8, 20, 50, 0.6, 0.0, 0))

_FIVE = "np.array([[0.0, 0.0]] * 5), -np.array([[0.3, 0.1], [-0.4, 0.2], [0.5, -0.3], [0.2, 0.4], [-0.1, 0.0]])"
_TEN = "np.array([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]), 1.0"

CASES = [
    Case("rmse_per_axis", _FIVE, 0.5, visible=True, published=[0.33166, 0.24495]),
    Case("rmse_per_axis", "np.array([[1.0, 2, 3], [4, 5, 6]]), np.array([[1.5, 2, 1], [4, 3, 6]])",
         0.5),
    Case("rmse_per_axis", "np.zeros((4, 1)), np.array([[1.0], [-1.0], [2.0], [0.0]])", 0.5),
    Case("rmse_combined", _FIVE, 0.5, visible=True, published=0.41231),
    Case("rmse_combined", "np.array([[0.0, 0], [0, 0], [0, 0]]), np.array([[3.0, 4], [0, 1], [1, 0]])",
         0.5),
    Case("rmse_combined", "np.array([[1.0, 1, 1], [2, 2, 2]]), np.array([[1.0, 0, 1], [0, 2, 5]])",
         0.5),
    Case("terminal_error", _FIVE, 0.5, visible=True, published=0.1),
    Case("terminal_error", "np.array([[0.0, 0], [5, 5], [1, 1]]), np.array([[0.0, 0], [0, 0], [4, 5]])",
         0.5),
    Case("aggregate_runs", _TEN, 1.0, visible=True,
         published={"median": 0.315, "mean": 0.692, "max": 4.10, "failures": 1}),
    Case("aggregate_runs", "np.array([0.5, 2.5, 0.4, 3.0, 0.6, 0.45]), 2.0", 0.5),
    Case("aggregate_runs", "np.array([0.2, 0.25, 0.3]), 0.25", 0.5),
    Case("angle_error", "np.deg2rad(1.0), np.deg2rad(359.0)", 0.5, visible=True,
         published=0.03490658503988659),
    Case("angle_error", "np.array([3.0, -3.0, 0.5]), np.array([-3.0, 3.0, 0.25])", 0.5),
    Case("angle_error", "10.0, 0.0", 0.5),
    Case("better_filter", "LOGS['a'], LOGS['b'], 'typical', 1.0", 0.5, visible=True, published="a"),
    Case("better_filter", "LOGS['a'], LOGS['b'], 'failures', 2.0", 0.5, visible=True, published="b"),
    Case("better_filter", "LOGS['a'], LOGS['b'], 'corridor', 1.0", 0.5, visible=True, published="a"),
    Case("better_filter", f"{_H1}, 'failures', 2.0", 0.5),
    Case("better_filter", f"{_H1}, 'corridor', 1.0", 0.5),
    Case("better_filter", f"{_H2}, 'typical', 1.0", 0.5),
    Case("better_filter", f"{_H2}, 'corridor', 1.0", 0.5),
    Case("better_filter", f"{_H3}, 'typical', 1.0", 0.5),
    Case("better_filter", f"{_H3}, 'failures', 2.0", 0.5),
]
