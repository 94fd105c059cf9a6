"""Honest mistakes of ch02-nees: plausible wrong attempts, as real functions (one per mistake).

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


@wrong("explicit inverse", loses=["nees"],
       hint="The result is right, but how does the chapter say to compute it: which operation does it rule out?")
def nees(e, P):
    e = np.asarray(e, float)
    return float(e @ np.linalg.inv(P) @ e)


@wrong("diagonal of P only", loses=["nees"],
       hint="What does the claimed correlation between the components say about an error whose components have opposite signs?")
def nees(e, P):
    e = np.asarray(e, float)
    return float(np.sum(e**2 / np.diag(P)))


@wrong("whitening by standard deviations", loses=["whiten"],
       hint="Does your whitened error have identity covariance when P has off-diagonal terms?")
def whiten(e, P):
    return [float(x) for x in np.asarray(e, float) / np.sqrt(np.diag(P))]


@wrong("band not divided by runs", loses=["nees_band"],
       hint="Is your band the band of the sum of the runs' NEES, or of their average?")
def nees_band(dof, runs, confidence=0.95):
    a = 1 - confidence
    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)
    return float(lo), float(hi)


@wrong("single-run band for a campaign average", loses=["nees_verdict"],
       hint="How much does an average over N runs scatter compared with one run?")
def nees_verdict(average, dof, runs, confidence=0.95):
    lo, hi = nees_band(dof, 1, confidence)
    return 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'


@wrong("every NEES value of the campaign pooled as an independent sample", loses=["campaign_verdict"],
       hint="Is the NEES of one step independent of the NEES of the step before it in the same run?")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    verdict = nees_verdict(float(x.mean()), dof, x.size, confidence)
    return {"verdict": verdict, "factor": float(x.mean() / dof)}


@wrong("campaign average judged against the band of a single run", loses=["campaign_verdict"],
       hint="An average over many runs scatters less than one run: which band describes it?")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    verdict = nees_verdict(float(x.mean()), dof, 1, confidence)
    return {"verdict": verdict, "factor": float(x.mean() / dof)}


@wrong("factor on the standard deviation instead of the covariance", loses=["campaign_factor"],
       hint="Is the factor asked for one on P, a covariance, or on a standard deviation?")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    per_step = x.mean(axis=0)
    lo, hi = nees_band(dof, x.shape[0], confidence)
    verdict = ("overconfident" if np.mean(per_step > hi) > 0.5 else
               "underconfident" if np.mean(per_step < lo) > 0.5 else "consistent")
    return {"verdict": verdict, "factor": float(np.sqrt(x.mean() / dof))}


@wrong("factor upside down", loses=["campaign_factor"],
       hint="When the errors are larger than P claims, must P grow or shrink to be honest?")
def campaign_diagnosis(nees_runs, dof, confidence=0.95):
    x = np.asarray(nees_runs, float)
    per_step = x.mean(axis=0)
    lo, hi = nees_band(dof, x.shape[0], confidence)
    verdict = ("overconfident" if np.mean(per_step > hi) > 0.5 else
               "underconfident" if np.mean(per_step < lo) > 0.5 else "consistent")
    return {"verdict": verdict, "factor": float(dof / x.mean())}
