"""The checks of ch09-drills: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter, exact_array, rounded_array

#: what follows from each diagnosis (the reference's interview_drill; the loader checks they agree): the
#: consequence and the fix are graded on top of the student's own diagnosis (error carried forward)
CONSEQUENCE_OF = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
FIX_OF = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}

PARTS = [
    Part('drill_verdict', 'diagnose_average_nees', tol=1e-06,
         question='Which band does a 100-run average belong in, and which side of it is underconfident?',
         where=chapter(9, 'The 60-second drill')),
    Part('drill_band', 'diagnose_average_nees', tol=0.001,
         question='Is your band the band of one run, of the sum of the N runs, or of their average?',
         where=chapter(9, 'The 60-second drill')),
    Part('drill_factors', 'diagnose_average_nees', tol=0.001,
         question='Below the band the filter claims more variance than its errors have: which way round '
                  'is the ratio of claimed to actual variance?',
         where=chapter(9, 'The 60-second drill')),
    Part('interview_diagnosis', 'interview_drill', tol=1e-06,
         question='Is the average judged against the band of an N-run average, and which side of it is '
                  'underconfident?',
         where=chapter(9, 'The 60-second drill')),
    Part('interview_consequence', 'interview_drill', tol=1e-06,
         question='A covariance that is too large makes S too large: are the gates then too narrow or too '
                  'wide, and what gets through?',
         where=chapter(9, 'The 60-second drill'), follows="diagnosis", follows_map=CONSEQUENCE_OF),
    Part('interview_fix', 'interview_drill', tol=1e-06,
         question='If the filter claims more noise than it has, which way does the assumed noise have to '
                  'move, and what do you do when the average is inside the band?',
         where=chapter(9, 'The 60-second drill'), follows="diagnosis", follows_map=FIX_OF),
    Part('campaign_diagnosis', 'campaign_interview', tol=1e-06, kind='judgment',
         question='Which band does an average over the campaign belong in, and which way does the noise '
                  'the filter assumes have to move?',
         where=chapter(9, 'The 60-second drill')),
    Part('campaign_gate', 'campaign_interview', tol=0.001, kind='judgment',
         question='What is a validation gate sized from, and which of the campaign statistics sees that '
                  'quantity directly?',
         where=chapter(9, 'What the gate really sees')),
    Part('bounds_sheet', 'bounds_sheet', tol=0.001,
         question='One band per run count: is each the band of an average over that many runs, or of one '
                  'run or of their sum?',
         where=chapter(9, 'The bounds sheet')),
    Part('wilson_overlap', 'wilson_overlap', tol=1e-06,
         question='Are you comparing Wilson intervals? What does a Wald interval say at 20/20?',
         where=chapter(9, 'Is this improvement real?')),
    Part('red_flags', 'red_flags', tol=1e-06,
         question='Go through the report key by key: how many runs, is there an interval, is there '
                  'consistency evidence, was the band built for the samples averaged, and is a success-rate '
                  "interval at least as wide as Wilson's?",
         where=chapter(9, 'Red flags')),
    Part('audit_claim', 'audit_claim', tol=1e-06, kind='judgment',
         question='Check each number the report quotes against what you compute yourself: is its band the '
                  "band of its average, does its verdict follow, and is its interval as wide as an honest one?",
         where=chapter(9, 'Red flags')),
]


def _mystery_campaign(seed, q_scale=1.0, r_scale=1.0, p0_scale=1.0, runs=30, steps=200, start=50):
    """A mystery filter's campaign on Chapter 9's 1-D constant-velocity tracker (dt 1 s, q 0.1 m^2/s^3,
    position measured with r 1 m^2, P0 diag(4, 1)); the filter assumes Q, R and P0 scaled by the given
    factors. Per run, averaged over the steps from ``start`` on: NEES (2 states) and NIS (1-D), rounded to 4
    significant digits (numpy only: the grader rebuilds them without lessonkit)."""
    rng = np.random.default_rng(seed)
    F = np.array([[1.0, 1.0], [0.0, 1.0]])
    Q = 0.1 * np.array([[1.0 / 3.0, 0.5], [0.5, 1.0]])
    P0 = np.diag([4.0, 1.0])
    LQ = np.linalg.cholesky(Q)
    x = rng.standard_normal((runs, 2)) @ np.linalg.cholesky(P0).T
    xh = np.zeros((runs, 2))
    P = p0_scale * P0
    nees, nis = np.zeros((runs, steps)), np.zeros((runs, steps))
    for k in range(steps):
        x = x @ F.T + rng.standard_normal((runs, 2)) @ LQ.T
        z = x[:, 0] + rng.standard_normal(runs)
        xh = xh @ F.T
        P = F @ P @ F.T + q_scale * Q
        S = P[0, 0] + r_scale * 1.0
        nu = z - xh[:, 0]
        nis[:, k] = nu**2 / S
        K = P[:, 0] / S
        xh = xh + nu[:, None] * K[None, :]
        P = P - np.outer(K, P[0, :])
        e = x - xh
        nees[:, k] = np.einsum("ri,ri->r", e, np.linalg.solve(P, e.T).T)
    g = np.vectorize(lambda v: float(f"{v:.4g}"))
    return g(nees[:, start:].mean(axis=1)), g(nis[:, start:].mean(axis=1))


#: the mystery filters the notebook shows (which knob was turned is not said there: honest; Q, R and P0 all
#: five times too large; R alone ten times too large; all five times too small)
_SHOWN = {"A": (1,), "B": (2, 5.0, 5.0, 5.0), "C": (3, 1.0, 10.0), "D": (4, 0.2, 0.2, 0.2)}
#: other mystery filters, for the hidden checks only: other seeds, other knobs
_HIDDEN = [(5, 0.1, 1.0), (6, 20.0, 1.0), (7, 1.0, 0.3), (8, 1.0, 4.0), (10,), (11, 3.0, 3.0, 3.0)]
_CAMPAIGNS = {name: _mystery_campaign(*args) for name, args in _SHOWN.items()}

DATA = (
    "# Four mystery filters, each run as a 30-run campaign of 200 steps on the same kind of tracker (2 states,\n"
    "# position measured, 1-D measurements), the first 50 steps skipped. Per filter, one value per run:\n"
    "# 'nees_runs' the run's NEES averaged over its steps, 'nis_runs' its NIS averaged over the same steps.\n"
    "CAMPAIGNS = {\n"
    + "".join(f"    {name!r}: {{'nees_runs': {exact_array(ne)},\n          'nis_runs': {exact_array(ni)}}},\n"
              for name, (ne, ni) in _CAMPAIGNS.items())
    + "}\n"
)


def _shown(name):
    return f"CAMPAIGNS[{name!r}]['nees_runs'], CAMPAIGNS[{name!r}]['nis_runs'], 2, 1"


def _hidden(args):
    ne, ni = _mystery_campaign(*args)
    return f"{rounded_array(ne)}, {rounded_array(ni)}, 2, 1"


def _claim(average_nees=None, dof=None, runs=None, band=None, verdict=None, successes=None, trials=None,
           success_interval=None):
    return repr({"average_nees": average_nees, "dof": dof, "runs": runs, "band": band, "verdict": verdict,
                 "successes": successes, "trials": trials, "success_interval": success_interval})


def _report(metric, value, interval, runs, successes=None, consistency=None, tuned_for=None):
    return repr({"metric": metric, "value": value, "interval": interval, "runs": runs, "successes": successes,
                 "consistency": consistency, "tuned_for": tuned_for})


def _nees(average, dof, averaged_over, band_for, statistic="nees"):
    return {"statistic": statistic, "average": average, "dof": dof, "averaged_over": averaged_over,
            "band_for": band_for}


CASES = [
    Case("drill_verdict", "0.4, 2, 100", 0.5, visible=True, select="verdict",
         published={"verdict": "underconfident"}),
    Case("drill_verdict", "2.0, 2, 100", 0.5, visible=True, select="verdict",
         published={"verdict": "consistent"},
         question="An average of 2.0 for a 2-state filter is exactly what an honest one gives: is your band "
                  "for the average (divided by the runs) or for the sum?"),
    Case("drill_verdict", "2.9, 2, 40", 0.5, select="verdict"),
    Case("drill_verdict", "4.1, 3, 25", 0.5, select="verdict"),
    Case("drill_band", "0.4, 2, 100", 0.5, visible=True, select="band",
         published={"band": [1.627, 2.411]}),
    Case("drill_band", "4.1, 3, 25", 0.5, select="band"),
    Case("drill_band", "1.0, 1, 10", 0.5, select="band", kwargs={"confidence": 0.99}),
    Case("drill_factors", "0.4, 2, 100", 1.0, visible=True,
         select=["variance_factor", "gate_width_factor"],
         published={"variance_factor": 5.0, "gate_width_factor": 2.236}),
    Case("drill_factors", "8.0, 2, 50", 0.5, select=["variance_factor", "gate_width_factor"]),
    Case("interview_diagnosis", '0.4, 2, 100', 0.25, visible=True, published={'diagnosis': 'underconfident'}, select='diagnosis'),
    Case("interview_diagnosis", '7.1, 2, 50', 0.25, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis'),
    Case("interview_diagnosis", '2.9, 2, 40', 0.25, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_diagnosis", '2.0, 2, 100', 0.25, visible=True, published={'diagnosis': 'consistent'}, select='diagnosis'),
    Case("interview_diagnosis", '4.1, 3, 25', 0.25, select='diagnosis'),
    Case("interview_diagnosis", '0.8, 1, 20', 0.25, select='diagnosis'),
    Case("interview_diagnosis", '5.3, 4, 200', 0.25, select='diagnosis'),
    Case("interview_consequence", '0.4, 2, 100', 0.25, visible=True, published={'consequence': 'gates_too_wide'}, select='consequence'),
    Case("interview_consequence", '7.1, 2, 50', 0.25, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence'),
    Case("interview_consequence", '2.9, 2, 40', 0.25, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_consequence", '2.0, 2, 100', 0.25, visible=True, published={'consequence': 'none'}, select='consequence'),
    Case("interview_consequence", '4.1, 3, 25', 0.25, select='consequence'),
    Case("interview_consequence", '0.8, 1, 20', 0.25, select='consequence'),
    Case("interview_consequence", '5.3, 4, 200', 0.25, select='consequence'),
    Case("interview_fix", '0.4, 2, 100', 0.25, visible=True, published={'fix': 'lower_noise'}, select='fix'),
    Case("interview_fix", '7.1, 2, 50', 0.25, visible=True, published={'fix': 'raise_noise'}, select='fix'),
    Case("interview_fix", '2.9, 2, 40', 0.25, visible=True, published={'fix': 'raise_noise'}, select='fix', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_fix", '2.0, 2, 100', 0.25, visible=True, published={'fix': 'keep'}, select='fix'),
    Case("interview_fix", '4.1, 3, 25', 0.25, select='fix'),
    Case("interview_fix", '0.8, 1, 20', 0.25, select='fix'),
    Case("interview_fix", '5.3, 4, 200', 0.25, select='fix'),
    Case("campaign_diagnosis", _shown("A"), 0.5, visible=True, select=["diagnosis", "fix"],
         published={"diagnosis": "consistent", "fix": "keep"}),
    Case("campaign_diagnosis", _shown("B"), 0.5, visible=True, select=["diagnosis", "fix"],
         published={"diagnosis": "underconfident", "fix": "lower_noise"},
         question="Filter B's average is inside the band of a single run: is a single run's band the band of "
                  "a 30-run average?"),
    Case("campaign_diagnosis", _shown("C"), 0.5, visible=True, select=["diagnosis", "fix"],
         published={"diagnosis": "underconfident", "fix": "lower_noise"}),
    Case("campaign_diagnosis", _shown("D"), 0.5, visible=True, select=["diagnosis", "fix"],
         published={"diagnosis": "overconfident", "fix": "raise_noise"}),
    Case("campaign_diagnosis", _hidden((5, 0.1, 1.0)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_diagnosis", _hidden((6, 20.0, 1.0)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_diagnosis", _hidden((7, 1.0, 0.3)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_diagnosis", _hidden((8, 1.0, 4.0)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_diagnosis", _hidden((10,)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_diagnosis", _hidden((11, 3.0, 3.0, 3.0)), 0.5, select=["diagnosis", "fix"]),
    Case("campaign_gate", _shown("B"), 0.5, visible=True, select="gate_factor",
         published={"gate_factor": 2.215}),
    Case("campaign_gate", _shown("C"), 0.5, visible=True, select="gate_factor",
         published={"gate_factor": 2.204},
         question="Filter C's NEES and NIS tell different stories about its covariance: which of the two does "
                  "the gate see?"),
    Case("campaign_gate", _shown("D"), 0.5, visible=True, select="gate_factor",
         published={"gate_factor": 0.4435}),
    Case("campaign_gate", _hidden((5, 0.1, 1.0)), 0.5, select="gate_factor"),
    Case("campaign_gate", _hidden((8, 1.0, 4.0)), 0.5, select="gate_factor"),
    Case("campaign_gate", _hidden((10,)), 0.5, select="gate_factor"),
    Case("campaign_gate", _hidden((11, 3.0, 3.0, 3.0)), 0.5, select="gate_factor"),
    Case("bounds_sheet", "2, (1, 50, 100)", 1.0, visible=True,
         published={"1": [0.051, 7.378], "50": [1.484, 2.591], "100": [1.627, 2.411]}),
    Case("bounds_sheet", "6", 0.5),
    Case("bounds_sheet", "1, (5, 500)", 0.5, kwargs={"confidence": 0.9}),
    Case("wilson_overlap", "17, 20, 14, 20", 0.5, visible=True, published=True),
    Case("wilson_overlap", "85, 100, 60, 100", 0.5),
    Case("wilson_overlap", "18, 20, 10, 20", 0.5),
    Case("wilson_overlap", "20, 20, 15, 20", 0.5, visible=True, published=True,
         question="20/20 against 15/20: a Wald interval at 20/20 is [1, 1] and misses 15/20's; do the Wilson "
                  "intervals overlap?"),
    Case("wilson_overlap", "19, 20, 10, 20", 0.5, visible=True, published=False),
    Case("red_flags", _report('rmse', 0.45, None, 1), 0.25, visible=True, published=['accuracy_only', 'no_interval', 'single_run']),
    Case("red_flags", _report('nees', 2.3, None, 1, consistency=_nees(2.3, 2, 400, 1)), 0.25, visible=True, published=['single_run', 'wrong_band'], question='This NEES is an average over 400 steps judged against the band of one sample: which flag is that?'),
    Case("red_flags", _report('success_rate', 0.9, None, 10, successes=9), 0.25, visible=True, published=['no_interval']),
    Case("red_flags", _report('success_rate', 0.85, [0.694, 1.0], 20, successes=17), 0.25, visible=True, published=['interval_too_narrow'], question='That interval is the Wald one, clipped at 1: how low does the Wilson interval of 17/20 reach?'),
    Case("red_flags", _report('rmse', 0.47, [0.45, 0.49], 50, consistency=_nees(3.9, 4, 50, 50)), 0.25, visible=True, published=[], question='A sound report: 50 runs, an interval and a NEES average judged against its 50-run band. Does it deserve any flag?'),
    Case("red_flags", _report('rpe', 0.05, None, 12, consistency=_nees(4.4, 4, 100, 50)), 0.25, visible=True, published=['no_interval', 'wrong_band'],
         question='A 100-run average judged against the 50-run band: is that the band of this average?'),
    Case("red_flags", _report('ate', 0.12, [0.1, 0.14], 30, consistency=_nees(2.1, 2, 30, 30, 'nis'), tuned_for='rmse'), 0.25),
    Case("red_flags", _report('success_rate', 1.0, [1.0, 1.0], 20, successes=20), 0.25),
    Case("red_flags", _report('success_rate', 0.85, [0.64, 0.948], 20, successes=17), 0.25),
    Case("red_flags", _report('nis', 2.05, None, 40, consistency=_nees(2.05, 2, 40, 40, 'nis')), 0.25),
    Case("audit_claim", _claim(0.4, 2, 100, [0.051, 7.378], "consistent"), 0.5, visible=True,
         published=["verdict_unsupported", "wrong_band"]),
    Case("audit_claim", _claim(successes=17, trials=20, success_interval=[0.694, 1.0]), 0.5, visible=True,
         published=["interval_too_narrow"]),
    Case("audit_claim", _claim(2.1, 2, 100, [1.63, 2.41], "consistent", 14, 20, [0.481, 0.855]), 0.5,
         visible=True, published=[]),
    Case("audit_claim", _claim(4.6, 3, 20, [0.216, 9.348], "consistent"), 0.5),
    Case("audit_claim", _claim(2.9, 2, 40, [1.484, 2.591], "overconfident"), 0.5),
    Case("audit_claim", _claim(1.0, 1, 10, [0.325, 2.048], "consistent", 9, 10, [0.596, 0.982]), 0.5),
    Case("audit_claim", _claim(successes=20, trials=20, success_interval=[1.0, 1.0]), 0.5),
    Case("audit_claim", _claim(0.8, 1, 50, [0.647, 1.428], "underconfident", 45, 50, [0.80, 0.97]), 0.5),
]
