"""Legitimate solutions of ch06-trajectories: correct implementations that differ from ``reference.py``.

Another formula, a rounded constant the lesson uses (z = 1.96), an allowed library, another return
type (numpy scalars and arrays, tuples, namedtuples, ``numpy.str_``, int-keyed dicts). Each
``@legit(note)`` function is named after the contract function it implements; the tests grade every
one through the real evaluator and require full marks with the tolerance's margin.
"""
from __future__ import annotations

import collections
import math
import statistics

import numpy as np
import scipy
import scipy.linalg
import scipy.optimize
import scipy.spatial
from scipy import stats

from autograder.authoring import legit


@legit("closed-form angle, numpy results")
def umeyama_2d(gt, est):
    g = gt - gt.mean(0)
    e = est - est.mean(0)
    th = np.arctan2(np.sum(e[:, 0] * g[:, 1] - e[:, 1] * g[:, 0]), np.sum(e * g))
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return R, gt.mean(0) - R @ est.mean(0)


@legit("SVD with the reflection fixed on V")
def umeyama_2d(gt, est):
    mg, me = np.mean(gt, axis=0), np.mean(est, axis=0)
    U, _, Vt = np.linalg.svd((gt - mg).T @ (est - me))
    if np.linalg.det(U @ Vt) < 0:
        Vt[-1] *= -1
    R = U @ Vt
    return (R.tolist(), list(mg - R @ me))


@legit("align by the transform, numpy scalar")
def ate(gt, est, align="se"):
    gt, est = np.asarray(gt, float), np.asarray(est, float)
    if align == "se":
        R, t = umeyama_2d(gt, est)
        est = (np.asarray(R) @ est.T).T + t
    elif align == "first":
        est = est - est[0] + gt[0]
    return np.sqrt(np.mean(np.sum((est - gt) ** 2, axis=1)))


@legit("per-pose norms, then their RMS")
def ate(gt, est, align="se"):
    shift = np.zeros(2)
    R = np.eye(2)
    if align == "first":
        shift = np.asarray(gt[0], float) - np.asarray(est[0], float)
    elif align == "se":
        R, shift = (np.asarray(x) for x in umeyama_2d(gt, est))
    errors = [np.linalg.norm(R @ np.asarray(e) + shift - np.asarray(g)) for g, e in zip(gt, est)]
    return math.sqrt(sum(x * x for x in errors) / len(errors))


@legit("increments by slicing, numpy scalar")
def rpe(gt, est, delta=1):
    de = est[delta:] - est[:-delta]
    dg = gt[delta:] - gt[:-delta]
    return np.sqrt(np.mean(np.linalg.norm(de - dg, axis=1) ** 2))


@legit("loop over frame pairs")
def rpe(gt, est, delta=1):
    sq = []
    for i in range(len(gt) - delta):
        d = (np.asarray(est[i + delta]) - est[i]) - (np.asarray(gt[i + delta]) - gt[i])
        sq.append(float(d @ d))
    return math.sqrt(sum(sq) / len(sq))


@legit("fraction times 100, numpy scalar")
def drift_rate(gt, est):
    travelled = np.linalg.norm(np.diff(gt, axis=0), axis=1).sum()
    return np.linalg.norm(est[-1] - gt[-1]) / travelled * 100


@legit("hypot and a loop")
def drift_rate(gt, est):
    length = sum(math.hypot(*(np.asarray(b) - a)) for a, b in zip(gt[:-1], gt[1:]))
    return 100.0 * math.hypot(*(np.asarray(est[-1]) - gt[-1])) / length


@legit("if/else on the question, numpy scalar")
def ate_for_question(gt, est, question):
    if question == "navigation":
        align = "first"
    elif question == "map":
        align = "se"
    else:
        raise ValueError(f"question: expected 'navigation' or 'map', got {question!r}")
    return {"align": align, "ate": np.float64(ate(gt, est, align))}


@legit("self-contained: anchoring and Umeyama written out")
def ate_for_question(gt, est, question):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if question == "navigation":
        moved = e - e[0] + g[0]
        align = "first"
    else:
        R, t = umeyama_2d(g, e)
        moved = e @ np.asarray(R).T + t
        align = "se"
    return {"ate": math.sqrt(np.mean(np.sum((moved - g) ** 2, axis=1))), "align": align}


@legit("spacing from the first and last step count, numpy integer")
def rpe_over_distance(gt, est, distance):
    g = np.asarray(gt, float)
    length = np.linalg.norm(g[1:] - g[:-1], axis=1).sum()
    delta = np.maximum(1, np.rint(distance * (len(g) - 1) / length)).astype(np.int64)
    return {"delta": delta, "rpe": rpe(gt, est, int(delta))}


@legit("a loop, self-contained")
def rpe_over_distance(gt, est, distance):
    steps = [math.dist(gt[i], gt[i + 1]) for i in range(len(gt) - 1)]
    delta = max(1, round(distance / (sum(steps) / len(steps))))
    sq = []
    for i in range(len(gt) - delta):
        de = np.subtract(est[i + delta], est[i])
        dg = np.subtract(gt[i + delta], gt[i])
        sq.append(float(np.sum((de - dg) ** 2)))
    return {"delta": delta, "rpe": math.sqrt(sum(sq) / len(sq))}


@legit("self-contained: anchoring, the closed-form SE(2) fit and the increments written out, numpy.str_")
def compare_for_task(gt, est_a, est_b, task, distance=None):
    g = np.asarray(gt, float)

    def ate_of(e, full):
        e = np.asarray(e, float)
        if full:
            gc, ec = g - g.mean(0), e - e.mean(0)
            th = np.arctan2(np.sum(ec[:, 0] * gc[:, 1] - ec[:, 1] * gc[:, 0]), np.sum(ec * gc))
            R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
            e = ec @ R.T + g.mean(0)
        else:
            e = e - e[0] + g[0]
        return np.sqrt(np.mean(np.sum((e - g) ** 2, axis=1)))

    def rpe_of(e, k):
        e = np.asarray(e, float)
        d = (e[k:] - e[:-k]) - (g[k:] - g[:-k])
        return np.sqrt(np.mean(np.sum(d**2, axis=1)))

    if task in ("navigation", "map"):
        metric, va, vb = "ate", ate_of(est_a, task == "map"), ate_of(est_b, task == "map")
    else:
        spacing = np.mean(np.linalg.norm(np.diff(g, axis=0), axis=1))
        k = 1 if task == "motion" else max(1, int(round(distance / spacing)))
        metric, va, vb = "rpe", rpe_of(est_a, k), rpe_of(est_b, k)
    return {"metric": np.str_(metric), "a": va, "b": vb, "better": np.str_("a" if va < vb else "b")}


@legit("a table of (metric, how) per task, no alignment for navigation (both start at the truth's start)")
def compare_for_task(gt, est_a, est_b, task, distance=None):
    how = {"navigation": ("ate", None), "map": ("ate", "se"), "motion": ("rpe", 1), "leg": ("rpe", "leg")}
    metric, setting = how[task]
    values = []
    for est in (est_a, est_b):
        if metric == "ate":
            values.append(ate(gt, est, align=setting))
        elif setting == "leg":
            values.append(rpe_over_distance(gt, est, distance)["rpe"])
        else:
            values.append(rpe(gt, est, delta=setting))
    return dict(metric=metric, a=values[0], b=values[1], better="ab"[int(values[1] < values[0])])
