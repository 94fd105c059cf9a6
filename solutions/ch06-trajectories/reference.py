"""Reference implementation of ch06-trajectories's graded functions (numpy and scipy only, never lessonkit).

The grader runs these in its own process for every check's expected value; the builder copies each
one into the source notebook as its solution (the body between ``### BEGIN SOLUTION`` and
``### END SOLUTION`` is what the release removes), so the docstrings are written for students:
formula, shapes, units, a tiny example. ``FUNCTIONS`` lists them in notebook order; a function
calls only functions listed before it (that is what the student's notebook holds too).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats


def umeyama_2d(gt, est):
    """Rigid 2-D alignment: the rotation R (det +1, never a reflection) and translation t that
    minimise ``sum_t ||gt_t - (R @ est_t + t)||**2``.

    gt, est : (T, 2) metres. Returns ``(R, t)``: a 2x2 nested list (or array) and 2 floats.

    >>> gt = np.array([[0.0, 0], [2, 0], [2, 1]])
    >>> R, t = umeyama_2d(gt, gt - [1.0, 0.0])
    >>> np.allclose(R, np.eye(2)), np.round(t, 6).tolist()
    (True, [1.0, 0.0])
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    mu_g, mu_e = g.mean(axis=0), e.mean(axis=0)
    sigma = (g - mu_g).T @ (e - mu_e) / len(g)
    U, _, Vt = np.linalg.svd(sigma)
    S = np.diag([1.0, np.sign(np.linalg.det(U) * np.linalg.det(Vt))])
    R = U @ S @ Vt
    t = mu_g - R @ mu_e
    return R.tolist(), t.tolist()


def ate(gt, est, align="se"):
    """Absolute trajectory error: RMSE of the per-pose position errors after aligning the estimate.

    ``align`` says which transform is applied to ``est`` first:

    * ``"first"``: anchor the first pose (translate ``est`` so that ``est[0]`` lands on ``gt[0]``),
      the protocol for the lesson's Z and D, which both start at the truth's start;
    * ``"se"`` (the default, as ``lessonkit.ate``): the least-squares rotation and translation
      (:func:`umeyama_2d`), which forgives every error one rigid motion explains;
    * ``None``: no transform (the estimate is already in the truth's frame).

    Then ``sqrt( (1/T) sum_t ||aligned_t - gt_t||**2 )``; gt, est: (T, 2) in metres. Returns a float (m).

    >>> round(ate(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 0.2]]), align="first"), 6)
    0.141421
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    if align == "first":
        e = e + (g[0] - e[0])
    elif align == "se":
        R, t = umeyama_2d(g, e)
        e = e @ np.asarray(R).T + np.asarray(t)
    elif align is not None:
        raise ValueError(f"align: expected 'first', 'se' or None, got {align!r}")
    d = e - g
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def ate_for_question(gt, est, question):
    """The ATE that answers ``question``, with the alignment the question calls for.

    question : ``'navigation'``: how far is the robot from where it believes it is? (what a controller
    navigating on this estimate inherits; the run starts at a known pose, so anchor the first pose and
    apply nothing else) or ``'map'``: how good is the trajectory's shape? (what a map built from it
    inherits; the least-squares rigid alignment of :func:`umeyama_2d` forgives one global rotation and
    translation). gt, est : (T, 2) metres. Returns a dict: ``align`` (``'first'`` or ``'se'``, the
    :func:`ate` option used) and ``ate`` (metres).

    >>> out = ate_for_question(np.array([[0.0, 0], [1, 0]]), np.array([[0.0, 0], [1, 0.2]]), "navigation")
    >>> out["align"], round(out["ate"], 6)
    ('first', 0.141421)
    """
    choice = {"navigation": "first", "map": "se"}
    if question not in choice:
        raise ValueError(f"question: expected 'navigation' or 'map', got {question!r}")
    return {"align": choice[question], "ate": ate(gt, est, align=choice[question])}


def rpe(gt, est, delta=1):
    """Relative pose (translation) error over steps of ``delta`` frames, in metres; needs no
    alignment. gt, est : (T, d) metres. Returns a float.

    >>> rpe(np.array([[0.0, 0], [1, 0], [2, 0]]), np.array([[0.0, 0], [1, 0.1], [2, 0.2]]))
    0.1
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    diff = (e[delta:] - e[:-delta]) - (g[delta:] - g[:-delta])
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


def drift_rate(gt, est):
    """Terminal error as a percentage of the distance travelled along the ground truth.
    gt, est : (T, d) metres. Returns a float (percent).

    >>> drift_rate(np.array([[0.0, 0], [20, 0], [40, 0]]), np.array([[0.0, 0], [20, 0], [40, 0.4]]))
    1.0
    """
    g = np.asarray(gt, dtype=float)
    e = np.asarray(est, dtype=float)
    length = np.sum(np.linalg.norm(np.diff(g, axis=0), axis=1))
    return float(100.0 * np.linalg.norm(e[-1] - g[-1]) / length)


def rpe_over_distance(gt, est, distance):
    """RPE over a stated travel distance (e.g. the 2 m a controller drives between corrections).

    The poses are equally spaced along the ground truth: the spacing is the truth's path length over
    its T - 1 steps, and the frame step is ``delta = round(distance / spacing)`` (at least 1). gt, est :
    (T, d) metres; distance in metres. Returns a dict: ``delta`` (int, frames) and ``rpe`` (metres,
    :func:`rpe` at that delta).

    >>> gt = np.array([[0.0, 0], [0.5, 0], [1.0, 0], [1.5, 0]])
    >>> rpe_over_distance(gt, gt + [[0, 0], [0, 0.05], [0, 0.1], [0, 0.15]], 1.0)
    {'delta': 2, 'rpe': 0.1}
    """
    g = np.asarray(gt, dtype=float)
    spacing = np.sum(np.linalg.norm(np.diff(g, axis=0), axis=1)) / (len(g) - 1)
    delta = max(1, int(round(distance / spacing)))
    return {"delta": delta, "rpe": rpe(gt, est, delta=delta)}


def compare_for_task(gt, est_a, est_b, task, distance=None):
    """Which of two estimates of the same run serves a task better, by the number the task calls for?

    gt, est_a, est_b : (T, 2) metres, poses equally spaced along the truth, both estimates starting
    at the truth's first pose (wheel odometry: metric, scale observable). ``task``, the question asked:

    * ``'navigation'``: a controller drives on the estimate for the whole run, with no fix: how far,
      in RMS over the run, is the robot from where it believes it is?
    * ``'map'``: a map is built from the estimate: how good is the trajectory's shape?
    * ``'motion'``: a velocity controller uses the estimated motion between consecutive poses: how good
      is it?
    * ``'leg'``: a position fix arrives every ``distance`` metres: how much error does one leg between
      fixes add?

    Returns a dict: ``metric`` (``'ate'`` or ``'rpe'``), ``a`` and ``b`` (that number for each
    estimate, metres) and ``better`` (``'a'`` or ``'b'``, the smaller).
    """
    if task == "navigation":
        metric, a, b = "ate", ate(gt, est_a, align="first"), ate(gt, est_b, align="first")
    elif task == "map":
        metric, a, b = "ate", ate(gt, est_a, align="se"), ate(gt, est_b, align="se")
    elif task == "motion":
        metric, a, b = "rpe", rpe(gt, est_a, delta=1), rpe(gt, est_b, delta=1)
    elif task == "leg":
        if distance is None or not distance > 0:
            raise ValueError(f"distance: a leg needs a positive distance in metres, got {distance!r}")
        metric = "rpe"
        a, b = rpe_over_distance(gt, est_a, distance)["rpe"], rpe_over_distance(gt, est_b, distance)["rpe"]
    else:
        raise ValueError(f"task: expected 'navigation', 'map', 'motion' or 'leg', got {task!r}")
    return {"metric": metric, "a": float(a), "b": float(b), "better": "a" if a < b else "b"}


FUNCTIONS = [umeyama_2d, ate, ate_for_question, rpe, rpe_over_distance, drift_rate, compare_for_task]
