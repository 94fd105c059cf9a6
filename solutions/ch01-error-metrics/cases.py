"""The checks of ch01-error-metrics: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('rmse_per_axis', 'rmse_per_axis', tol=1e-05,
         question='Does your function give one number per axis, averaging the squared errors over time '
                  '(axis 0) before the square root?',
         where=chapter(1, 'RMSE, one axis at a time')),
    Part('rmse_combined', 'rmse_combined', tol=1e-05,
         question='How do squared per-axis errors combine into the squared error norm - and is that a mean '
                  'of the per-axis RMSEs, or the error at the last step?',
         where=chapter(1, 'The terminal-error trap, by hand')),
    Part('terminal_error', 'terminal_error', tol=1e-09,
         question='Which step does the terminal error look at, and what does it ignore?',
         where=chapter(1, 'The terminal-error trap, by hand')),
    Part('aggregate_runs', 'aggregate_runs', tol=1e-06,
         question='Is the failed run still in your median, mean and max? Which runs count as failures '
                  '(strictly above the threshold)?',
         where=chapter(1, 'Across runs: mean, median, max and failures')),
    Part('angle_error', 'angle_error', tol=1e-09,
         question='How far apart are 1 degree and 359 degrees really? What does wrapping into [-pi, pi) do '
                  'to a raw difference?',
         where=chapter(1, 'RMSE, one axis at a time')),
]

_FIVE = "np.array([[0.0, 0.0]] * 5), -np.array([[0.3, 0.1], [-0.4, 0.2], [0.5, -0.3], [0.2, 0.4], [-0.1, 0.0]])"
_TEN = "np.array([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]), 1.0"

CASES = [
    Case("rmse_per_axis", _FIVE, 1.0, visible=True, published=[0.33166, 0.24495]),
    Case("rmse_per_axis", "np.array([[1.0, 2, 3], [4, 5, 6]]), np.array([[1.5, 2, 1], [4, 3, 6]])",
         0.5),
    Case("rmse_per_axis", "np.zeros((4, 1)), np.array([[1.0], [-1.0], [2.0], [0.0]])", 0.5),
    Case("rmse_combined", _FIVE, 1.0, visible=True, published=0.41231),
    Case("rmse_combined", "np.array([[0.0, 0], [0, 0], [0, 0]]), np.array([[3.0, 4], [0, 1], [1, 0]])",
         0.5),
    Case("rmse_combined", "np.array([[1.0, 1, 1], [2, 2, 2]]), np.array([[1.0, 0, 1], [0, 2, 5]])",
         0.5),
    Case("terminal_error", _FIVE, 1.0, visible=True, published=0.1),
    Case("terminal_error", "np.array([[0.0, 0], [5, 5], [1, 1]]), np.array([[0.0, 0], [0, 0], [4, 5]])",
         1.0),
    Case("aggregate_runs", _TEN, 1.0, visible=True,
         published={"median": 0.315, "mean": 0.692, "max": 4.10, "failures": 1}),
    Case("aggregate_runs", "np.array([0.5, 2.5, 0.4, 3.0, 0.6, 0.45]), 2.0", 1.0),
    Case("aggregate_runs", "np.array([0.2, 0.25, 0.3]), 0.25", 0.5),
    Case("angle_error", "np.deg2rad(1.0), np.deg2rad(359.0)", 1.0, visible=True,
         published=0.03490658503988659),
    Case("angle_error", "np.array([3.0, -3.0, 0.5]), np.array([-3.0, 3.0, 0.25])", 1.0),
    Case("angle_error", "10.0, 0.0", 0.5),
]
