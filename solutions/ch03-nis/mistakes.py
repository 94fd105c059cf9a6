"""Honest mistakes of ch03-nis: plausible wrong attempts, as real functions (one per mistake).

``@wrong(name, loses=[parts], hint="...?")``: ``name`` says the mistake; ``loses`` lists exactly the
parts where it is made (a later part whose function calls the replaced one and is right on top of it
keeps its points: error carried forward); ``hint`` is the question asked when a student's values are
recognised as this mistake, aimed at its failure mode. The function's name is the contract function
it replaces, and its source is what a student would write
in that solution cell; it runs in the notebook's namespace (the setup imports below and the
assignment's earlier functions), and is never called from here.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from autograder.authoring import wrong


@wrong("state dimension as the NIS DOF", loses=["nis_band"],
       hint="NIS tests the measurement, not the state: whose dimension counts the squared normals it sums?")
def nis_band(H, window=1, confidence=0.95):
    n = np.asarray(H).shape[1]
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * n) / window
    return float(lo), float(hi)


@wrong("gate on the Mahalanobis distance (square root)", loses=["gate_accepts"],
       hint="Is the chi-square quantile a threshold on a distance or on a squared distance?")
def gate_accepts(nu, S, probability=0.99):
    nu = np.asarray(nu, float)
    d = np.sqrt(nu @ np.linalg.solve(S, nu))
    return bool(d <= stats.chi2.ppf(probability, len(nu)))


@wrong("gate with one degree of freedom whatever the measurement", loses=["gate_accepts"],
       hint="Does the gate of a 2-D measurement have the same threshold as that of a 1-D one?")
def gate_accepts(nu, S, probability=0.99):
    nu = np.asarray(nu, float)
    return bool(nu @ np.linalg.solve(S, nu) <= stats.chi2.ppf(probability, 1))


@wrong("explicit inverse", loses=["nis"],
       hint="The value is right: which operation does the chapter ask you to avoid, and what replaces it?")
def nis(nu, S):
    nu = np.asarray(nu, float)
    return float(nu @ np.linalg.inv(S) @ nu)


@wrong("diagonal of S only", loses=["nis"],
       hint="Does your NIS use what S says about how the two innovation components move together?")
def nis(nu, S):
    nu = np.asarray(nu, float)
    return float(np.sum(nu**2 / np.diag(S)))


@wrong("single-step band for the window average", loses=["first_alarm"],
       hint="Does an average of K NIS values scatter as much as one value?")
def first_alarm(nis_values, m, window, confidence=0.95):
    x = np.asarray(nis_values, float)
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], m)
    for t in range(window - 1, len(x)):
        w = x[t - window + 1:t + 1].mean()
        if w < lo or w > hi:
            return t
    return -1


@wrong("bias judged against the spread of one innovation, not of their mean", loses=["stream_fault"],
       hint="How precisely does the mean of N innovations estimate the true mean: as precisely as one "
            "innovation, or better?")
def diagnose_stream(innovations, S, window, confidence=0.99):
    nu = np.asarray(innovations, float)
    S = np.asarray(S, float)
    q = np.array([nis(v, S) for v in nu])
    alarm = first_alarm(q, S.shape[0], window, confidence)
    if alarm < 0:
        return {"alarm": -1, "fault": "none"}
    seg = nu[alarm - window + 1:]
    z = seg.mean(axis=0) / np.sqrt(np.diag(S))
    return {"alarm": alarm, "fault": "bias" if np.max(np.abs(z)) > 2.576 else "noise"}


@wrong("alarm reported at the first step of the window", loses=["stream_alarm"],
       hint="At which step does the monitor know the window's average: when the window starts, or when "
            "its last value arrives?")
def diagnose_stream(innovations, S, window, confidence=0.99):
    nu = np.asarray(innovations, float)
    S = np.asarray(S, float)
    q = np.array([nis(v, S) for v in nu])
    lo, hi = nis_band(S, window, confidence)
    for start in range(len(q) - window + 1):
        avg = q[start:start + window].mean()
        if avg < lo or avg > hi:
            seg = nu[start:]
            z = seg.mean(axis=0) / np.sqrt(np.diag(S) / len(seg))
            return {"alarm": start, "fault": "bias" if np.max(np.abs(z)) > 2.576 else "noise"}
    return {"alarm": -1, "fault": "none"}
