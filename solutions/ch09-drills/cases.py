"""The checks of ch09-drills: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

#: what follows from each diagnosis (the reference's interview_drill; the loader checks they agree): the
#: consequence and the fix are graded on top of the student's own diagnosis (error carried forward)
CONSEQUENCE_OF = {"overconfident": "gates_too_narrow", "underconfident": "gates_too_wide", "consistent": "none"}
FIX_OF = {"overconfident": "raise_noise", "underconfident": "lower_noise", "consistent": "keep"}

PARTS = [
    Part('drill_verdict', 'diagnose_average_nees', tol=1e-06,
         question='Which band does a 100-run average belong in, and which side of it is underconfident?',
         where=chapter(9, 'The 60-second drill')),
    Part('drill_band', 'diagnose_average_nees', tol=0.001,
         question='The band of an N-run average: N*dof degrees of freedom, then divided by what?',
         where=chapter(9, 'The 60-second drill')),
    Part('drill_factors', 'diagnose_average_nees', tol=0.001,
         question='An average of 0.4 for 2 DOF: is P too big by dof/average or by average/dof?',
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
    Part('bounds_sheet', 'bounds_sheet', tol=0.001,
         question='One band per run count, keyed by the run count: is each band divided by its N?',
         where=chapter(9, 'The bounds sheet')),
    Part('wilson_overlap', 'wilson_overlap', tol=1e-06,
         question='Are you comparing Wilson intervals? What does a Wald interval say at 20/20?',
         where=chapter(9, 'Is this improvement real?')),
    Part('red_flags', 'red_flags', tol=1e-06,
         question='Go through the report key by key: how many runs, is there an interval, is there '
                  'consistency evidence, was the band built for the samples averaged, and is a success-rate '
                  "interval at least as wide as Wilson's?",
         where=chapter(9, 'Red flags')),
]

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
    Case("interview_diagnosis", '0.4, 2, 100', 0.5, visible=True, published={'diagnosis': 'underconfident'}, select='diagnosis'),
    Case("interview_diagnosis", '7.1, 2, 50', 0.5, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis'),
    Case("interview_diagnosis", '2.9, 2, 40', 0.5, visible=True, published={'diagnosis': 'overconfident'}, select='diagnosis', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_diagnosis", '2.0, 2, 100', 0.5, visible=True, published={'diagnosis': 'consistent'}, select='diagnosis'),
    Case("interview_diagnosis", '4.1, 3, 25', 0.5, select='diagnosis'),
    Case("interview_diagnosis", '0.8, 1, 20', 0.5, select='diagnosis'),
    Case("interview_diagnosis", '5.3, 4, 200', 0.5, select='diagnosis'),
    Case("interview_consequence", '0.4, 2, 100', 0.5, visible=True, published={'consequence': 'gates_too_wide'}, select='consequence'),
    Case("interview_consequence", '7.1, 2, 50', 0.5, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence'),
    Case("interview_consequence", '2.9, 2, 40', 0.5, visible=True, published={'consequence': 'gates_too_narrow'}, select='consequence', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_consequence", '2.0, 2, 100', 0.5, visible=True, published={'consequence': 'none'}, select='consequence'),
    Case("interview_consequence", '4.1, 3, 25', 0.5, select='consequence'),
    Case("interview_consequence", '0.8, 1, 20', 0.5, select='consequence'),
    Case("interview_consequence", '5.3, 4, 200', 0.5, select='consequence'),
    Case("interview_fix", '0.4, 2, 100', 0.5, visible=True, published={'fix': 'lower_noise'}, select='fix'),
    Case("interview_fix", '7.1, 2, 50', 0.5, visible=True, published={'fix': 'raise_noise'}, select='fix'),
    Case("interview_fix", '2.9, 2, 40', 0.5, visible=True, published={'fix': 'raise_noise'}, select='fix', question='2.9 is inside the single-run band [0.05, 7.38]; is it inside the band of a 40-run average?'),
    Case("interview_fix", '2.0, 2, 100', 0.5, visible=True, published={'fix': 'keep'}, select='fix'),
    Case("interview_fix", '4.1, 3, 25', 0.5, select='fix'),
    Case("interview_fix", '0.8, 1, 20', 0.5, select='fix'),
    Case("interview_fix", '5.3, 4, 200', 0.5, select='fix'),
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
    Case("red_flags", _report('rmse', 0.45, None, 1), 0.5, visible=True, published=['accuracy_only', 'no_interval', 'single_run']),
    Case("red_flags", _report('nees', 2.3, None, 1, consistency=_nees(2.3, 2, 400, 1)), 0.5, visible=True, published=['single_run', 'wrong_band'], question='This NEES is an average over 400 steps judged against the band of one sample: which flag is that?'),
    Case("red_flags", _report('success_rate', 0.9, None, 10, successes=9), 0.5, visible=True, published=['no_interval']),
    Case("red_flags", _report('success_rate', 0.85, [0.694, 1.0], 20, successes=17), 0.5, visible=True, published=['interval_too_narrow'], question='That interval is the Wald one, clipped at 1: how low does the Wilson interval of 17/20 reach?'),
    Case("red_flags", _report('rmse', 0.47, [0.45, 0.49], 50, consistency=_nees(3.9, 4, 50, 50)), 0.5, visible=True, published=[], question='A sound report: 50 runs, an interval and a NEES average judged against its 50-run band. Does it deserve any flag?'),
    Case("red_flags", _report('rpe', 0.05, None, 12, consistency=_nees(4.4, 4, 100, 50)), 0.5, visible=True, published=['no_interval', 'wrong_band'],
         question='A 100-run average judged against the 50-run band: is that the band of this average?'),
    Case("red_flags", _report('ate', 0.12, [0.1, 0.14], 30, consistency=_nees(2.1, 2, 30, 30, 'nis'), tuned_for='rmse'), 0.5),
    Case("red_flags", _report('success_rate', 1.0, [1.0, 1.0], 20, successes=20), 0.5),
    Case("red_flags", _report('success_rate', 0.85, [0.64, 0.948], 20, successes=17), 0.5),
    Case("red_flags", _report('nis', 2.05, None, 40, consistency=_nees(2.05, 2, 40, 40, 'nis')), 0.5),
]
