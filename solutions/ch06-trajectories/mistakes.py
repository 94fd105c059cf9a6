"""Honest mistakes of ch06-trajectories: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts])``: ``name`` says the mistake; ``loses`` lists exactly the parts that lose
points, including later parts whose function calls the replaced one (as in a notebook). The
function's name is the contract function it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("no determinant fix in Umeyama", loses=["umeyama_2d"])
def umeyama_2d(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    mg, me = g.mean(0), e.mean(0)
    U, _, Vt = np.linalg.svd((g - mg).T @ (e - me) / len(g))
    R = U @ Vt
    return R.tolist(), (mg - R @ me).tolist()


@wrong("alignment ignored: the estimate is taken as already aligned",
       loses=["ate"])
def ate(gt, est, align="se"):
    d = np.asarray(est, float) - np.asarray(gt, float)
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("ATE as the mean of the error norms", loses=["ate"])
def ate(gt, est, align="se"):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if align == "first":
        e = e + (g[0] - e[0])
    elif align == "se":
        R, t = umeyama_2d(g, e)
        e = e @ np.asarray(R).T + np.asarray(t)
    return float(np.mean(np.linalg.norm(e - g, axis=1)))


@wrong("RPE on absolute positions", loses=["rpe"])
def rpe(gt, est, delta=1):
    d = np.asarray(est, float)[delta:] - np.asarray(gt, float)[delta:]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@wrong("RPE ignores delta", loses=["rpe"])
def rpe(gt, est, delta=1):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    diff = np.diff(e, axis=0) - np.diff(g, axis=0)
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))


@wrong("drift over start-to-end distance", loses=["drift_rate"])
def drift_rate(gt, est):
    g, e = np.asarray(gt, float), np.asarray(est, float)
    return float(100 * np.linalg.norm(e[-1] - g[-1]) / np.linalg.norm(g[-1] - g[0]))


@wrong("full alignment whatever the question", loses=["ate_for_question"])
def ate_for_question(gt, est, question):
    return {"align": "se", "ate": ate(gt, est, align="se")}


@wrong("anchored at the first pose whatever the question", loses=["ate_for_question"])
def ate_for_question(gt, est, question):
    return {"align": "first", "ate": ate(gt, est, align="first")}


@wrong("metres used as frames for delta", loses=["rpe_over_distance"])
def rpe_over_distance(gt, est, distance):
    delta = max(1, int(round(distance)))
    return {"delta": delta, "rpe": rpe(gt, est, delta=delta)}


@wrong("per-frame RPE whatever the distance", loses=["rpe_over_distance"])
def rpe_over_distance(gt, est, distance):
    return {"delta": 1, "rpe": rpe(gt, est, delta=1)}
