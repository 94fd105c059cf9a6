"""Honest mistakes of ch06-trajectories: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts], hint=..., tol=...)``: ``name`` says the mistake; ``loses`` lists the parts
where it is made (error carried forward: a later part whose function calls the replaced one earns its
points when it is right on top of it); ``hint`` is the question asked when a student's
values are recognised as this mistake, ``tol`` the recognition tolerance from its variants' spread. The
function's name is the contract function it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("no determinant fix in Umeyama", loses=["umeyama_2d"],
       hint="Can the best orthogonal fit be a mirror image, and can a rigid motion?")
def umeyama_2d(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    mg, me = g.mean(0), e.mean(0)
    U, _, Vt = np.linalg.svd((g - mg).T @ (e - me) / len(g))
    R = U @ Vt
    return R.tolist(), (mg - R @ me).tolist()


@wrong("alignment ignored: the estimate is taken as already aligned",
       loses=["ate"],
       hint="Which transform does each align option ask for, and did your ATE apply it?")
def ate(gt, est, align="se"):
    d = np.asarray(est, float) - np.asarray(gt, float)
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("ATE as the mean of the error norms", loses=["ate"],
       hint="Which average of the per-pose errors is a root-mean-square?")
def ate(gt, est, align="se"):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if align == "first":
        e = e + (g[0] - e[0])
    elif align == "se":
        R, t = umeyama_2d(g, e)
        e = e @ np.asarray(R).T + np.asarray(t)
    return float(np.mean(np.linalg.norm(e - g, axis=1)))


@wrong("RPE on absolute positions", loses=["rpe"],
       hint="Does RPE compare where the poses are, or how the robot moved between them?")
def rpe(gt, est, delta=1):
    d = np.asarray(est, float)[delta:] - np.asarray(gt, float)[delta:]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("RPE ignores delta", loses=["rpe"],
       hint="Does your RPE change when delta does?")
def rpe(gt, est, delta=1):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    diff = np.diff(e, axis=0) - np.diff(g, axis=0)
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


@wrong("drift over start-to-end distance", loses=["drift_rate"],
       hint="On a path that turns, what distance has the robot travelled?")
def drift_rate(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    return float(100 * np.linalg.norm(e[-1] - g[-1]) / np.linalg.norm(g[-1] - g[0]))


@wrong("full alignment whatever the question", loses=["ate_for_question"],
       hint="Does a robot navigating on this estimate get to rotate its whole run afterwards?")
def ate_for_question(gt, est, question):
    return {"align": "se", "ate": ate(gt, est, align="se")}


@wrong("anchored at the first pose whatever the question", loses=["ate_for_question"],
       hint="What does a map inherit from a trajectory: where it sits, or its shape?")
def ate_for_question(gt, est, question):
    return {"align": "first", "ate": ate(gt, est, align="first")}


@wrong("metres used as frames for delta", loses=["rpe_over_distance"],
       hint="Does delta count metres or frames?")
def rpe_over_distance(gt, est, distance):
    delta = max(1, int(round(distance)))
    return {"delta": delta, "rpe": rpe(gt, est, delta=delta)}


@wrong("per-frame RPE whatever the distance", loses=["rpe_over_distance"],
       hint="Does the task's distance change which poses you compare?")
def rpe_over_distance(gt, est, distance):
    return {"delta": 1, "rpe": rpe(gt, est, delta=1)}


@wrong("full alignment whatever the task", loses=["trajectory_task"],
       hint="Does the task forgive an error that one rigid motion of the whole run explains, and does your "
            "number?")
def compare_for_task(gt, est_a, est_b, task, distance=None):
    a, b = ate(gt, est_a, align="se"), ate(gt, est_b, align="se")
    return {"metric": "ate", "a": a, "b": b, "better": "a" if a < b else "b"}


@wrong("one frame's motion for a leg between fixes", loses=["trajectory_task"],
       hint="Between two fixes, what does the robot suffer: one frame's motion error, or what accumulates "
            "over the leg?")
def compare_for_task(gt, est_a, est_b, task, distance=None):
    if task == "navigation":
        a, b = ate(gt, est_a, align="first"), ate(gt, est_b, align="first")
        return {"metric": "ate", "a": a, "b": b, "better": "a" if a < b else "b"}
    if task == "map":
        a, b = ate(gt, est_a, align="se"), ate(gt, est_b, align="se")
        return {"metric": "ate", "a": a, "b": b, "better": "a" if a < b else "b"}
    a, b = rpe(gt, est_a), rpe(gt, est_b)
    return {"metric": "rpe", "a": a, "b": b, "better": "a" if a < b else "b"}


@wrong("the map's shape judged anchored at the first pose", loses=["trajectory_task"],
       hint="A map inherits the trajectory's shape: does it care which way the whole shape points?")
def compare_for_task(gt, est_a, est_b, task, distance=None):
    if task in ("navigation", "map"):
        a, b = ate(gt, est_a, align="first"), ate(gt, est_b, align="first")
        return {"metric": "ate", "a": a, "b": b, "better": "a" if a < b else "b"}
    delta = 1 if task == "motion" else rpe_over_distance(gt, est_a, distance)["delta"]
    a, b = rpe(gt, est_a, delta=delta), rpe(gt, est_b, delta=delta)
    return {"metric": "rpe", "a": a, "b": b, "better": "a" if a < b else "b"}
