"""The checks of ch08-lab: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import json
from pathlib import Path

from autograder.authoring import Case, Part, chapter, exact_array, rounded_array

PARTS = [
    Part('mismatched_step', 'fusion_step_1d', tol=1e-09,
         question='Which R does the gain use, and which R produces the actual error?',
         where=chapter(8, 'Experiment 1 in one dimension')),
    Part('honest_step', 'fusion_step_1d', tol=1e-09,
         question='With the right R, should the reported and actual variances differ?',
         where=chapter(8, 'Experiment 1 in one dimension')),
    Part('campaign_detects', 'campaign_detects', tol=1e-06,
         question='Which band does the expected NEES of an N-run average fall in: the single-step band or '
                  'the N-run band?',
         where=chapter(8, 'Single step versus campaign')),
    Part('lab_regime', 'lab_regime', tol=1e-06,
         question='Below the band, what does the RMSE say about the gain, and so about which story it is? And '
                  'what is the verdict inside the band?',
         where=chapter(8, 'Experiment 4: compensating errors')),
    Part('lab_evidence', 'lab_evidence', tol=1e-05,
         question='Is your band the band of an average over the campaign\'s runs, and is each RMSE taken '
                  'over all runs and steps at once?',
         where=chapter(8, 'The four experiments, as campaigns')),
    Part('lab_data_regime', 'lab_evidence', tol=1e-06,
         question='Which band does a 50-run average belong in, and below it, what does the RMSE say about the '
                  'gain?',
         where=chapter(8, 'The four experiments, as campaigns')),
    Part('mystery_regime', 'lab_mystery', tol=1e-06, kind='judgment',
         question='Which band does an average over the campaign belong in, and below it, what does the RMSE '
                  'say?',
         where=chapter(8, 'The four experiments, as campaigns')),
    Part('mystery_knob', 'lab_mystery', tol=1e-06, kind='judgment',
         question='Which changes to the assumed noise leave the gain, and so every estimate, as it was, and '
                  'which change it?',
         where=chapter(8, 'Experiment 4: compensating errors')),
]

#: the lab's campaigns: lab_data.json beside this file, written by make_lab_data.py (tested to be current)
_LAB = json.loads((Path(__file__).resolve().parent / "lab_data.json").read_text())


def _lab(name, runs=None):
    """The source of one configuration's arguments to lab_evidence (its first ``runs`` runs)."""
    d = _LAB[name]
    sl = slice(None, runs)
    return (f"{rounded_array(d['nees_runs'][sl])}, {rounded_array(d['sq_err_runs'][sl])}, "
            f"{rounded_array(d['honest_sq_err_runs'][sl])}, {d['dof']}")


#: the mystery configurations the notebook shows, under neutral names (lab_data.json has their dials)
_MYSTERY = {"M1": "m_both_down", "M2": "m_honest", "M3": "m_r_up", "M4": "m_both_up"}


def _lab_entry(name, note):
    d = _LAB[name]
    return (f"    # {note}\n    {name!r}: {{\n"
            + "".join(f"        {key!r}: {exact_array(d[key])},\n" for key in ("nees_runs", "sq_err_runs", "honest_sq_err_runs"))
            + "    },\n")


#: the data this assignment hands over, as the source of a locked cell that defines it (the notebook
#: shows it; the checks' arguments are evaluated with these names in scope, so both see the same values)
DATA = (
    "# The lab's presets run as campaigns (Chapter 8's table: lessonkit.run_campaign, 50 runs of 400 steps of\n"
    "# 0.1 s, seed 8, the first 5 s skipped). Per configuration, one value per run: 'nees_runs' the run's NEES\n"
    "# averaged over its steps (4 states), 'sq_err_runs' its mean squared position error per axis (m^2),\n"
    "# 'honest_sq_err_runs' the same for the honestly tuned filter on the same seeds.\n"
    "LAB = {\n"
    + _lab_entry("e1", "Experiment 1: R_true = 4, the filter assumes R_f = 0.4")
    + _lab_entry("honest", "honest tuning: R_f = R_true = 1, Q_f = Q_true = 1")
    + _lab_entry("e4", "Experiment 4: R_f and Q_f both 10 times the true 1")
    + _lab_entry("e2", "Experiment 2: R_f = 10, R_true = 1")
    + "}\n"
    "\n"
    "# Four mystery configurations of the same lab, run the same way on another seed: what was done to their\n"
    "# assumed noise is for you to find.\n"
    "MYSTERY = {\n"
    + "".join(_lab_entry(name, f"mystery filter {label}").replace(f"{name!r}:", f"{label!r}:")
              for label, name in _MYSTERY.items())
    + "}\n"
)

CASES = [
    Case("mismatched_step", "1.0, 1.0, 4.0", 1.0, visible=True,
         published={"K": 0.5, "reported": 0.5, "actual": 1.25, "ratio": 2.5}),
    Case("mismatched_step", "2.0, 0.5, 3.0", 0.5),
    Case("mismatched_step", "1.0, 9.0, 1.0", 0.5),
    Case("honest_step", "1.0, 4.0, 4.0", 0.5, visible=True,
         published={"K": 0.2, "reported": 0.8, "actual": 0.8, "ratio": 1.0}),
    Case("honest_step", "3.0, 0.5, 0.5", 0.5),
    Case("campaign_detects", "1.0, 1.0, 4.0, 1", 0.5, visible=True, published=False),
    Case("campaign_detects", "1.0, 1.0, 4.0, 50", 0.5, visible=True, published=True),
    Case("campaign_detects", "1.0, 4.0, 4.0, 50", 0.5),
    Case("campaign_detects", "1.0, 1.0, 1.5, 20", 0.5),
    Case("campaign_detects", "1.0, 1.0, 1.5, 400", 0.5),
    Case("lab_regime", "2.5, 1, 50", 0.25, kwargs={"rmse": 0.56, "honest_rmse": 0.45}, visible=True,
         published="overconfident"),
    Case("lab_regime", "0.3, 1, 50", 0.25, kwargs={"rmse": 0.50, "honest_rmse": 0.50}, visible=True,
         published="compensating"),
    Case("lab_regime", "1.05, 1, 50", 0.25, kwargs={"rmse": 0.45, "honest_rmse": 0.45}, visible=True,
         published="consistent"),
    Case("lab_regime", "0.4, 1, 50", 0.25, kwargs={"rmse": 0.62, "honest_rmse": 0.50}, visible=True,
         published="underconfident",
         question="Below the band with an RMSE clearly worse than the honest filter's: is that compensating "
                  "errors, or an inflated R?"),
    Case("lab_regime", "2.1, 2, 100", 0.25, kwargs={"rmse": 0.40, "honest_rmse": 0.40}),
    Case("lab_regime", "1.2, 2, 100", 0.25, kwargs={"rmse": 0.41, "honest_rmse": 0.40}),
    Case("lab_evidence", "LAB['e1']['nees_runs'], LAB['e1']['sq_err_runs'], LAB['e1']['honest_sq_err_runs'], 4", 1.0, visible=True, published={'average_nees': 22.3544, 'band': [3.2545597, 4.8211579], 'rmse': 0.9334613, 'honest_rmse': 0.79842345}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
    Case("lab_evidence", "LAB['honest']['nees_runs'], LAB['honest']['sq_err_runs'], LAB['honest']['honest_sq_err_runs'], 4", 0.5, visible=True, published={'average_nees': 3.9056, 'band': [3.2545597, 4.8211579], 'rmse': 0.46836738, 'honest_rmse': 0.46836738}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
    Case("lab_evidence", _lab('e2_21'), 0.5, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
    Case("lab_evidence", _lab('honest_21', 20), 0.5, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
    Case("lab_evidence", _lab('e4_21', 30), 0.5, kwargs={'confidence': 0.99}, select=['average_nees', 'band', 'rmse', 'honest_rmse']),
    Case("lab_data_regime", "LAB['e1']['nees_runs'], LAB['e1']['sq_err_runs'], LAB['e1']['honest_sq_err_runs'], 4", 0.25, visible=True, published={'regime': 'overconfident'}, select='regime'),
    Case("lab_data_regime", "LAB['honest']['nees_runs'], LAB['honest']['sq_err_runs'], LAB['honest']['honest_sq_err_runs'], 4", 0.25, visible=True, published={'regime': 'consistent'}, select='regime'),
    Case("lab_data_regime", "LAB['e4']['nees_runs'], LAB['e4']['sq_err_runs'], LAB['e4']['honest_sq_err_runs'], 4", 0.25, visible=True, published={'regime': 'compensating'}, select='regime', question="Experiment 4 scales Q and R up together: below the band, is its RMSE worse than the honest filter's?"),
    Case("lab_data_regime", "LAB['e2']['nees_runs'], LAB['e2']['sq_err_runs'], LAB['e2']['honest_sq_err_runs'], 4", 0.25, visible=True, published={'regime': 'underconfident'}, select='regime', question="Experiment 2's average is below the 50-run band but inside the single-step one: which band belongs to a 50-run average?"),
    Case("lab_data_regime", _lab('e3'), 0.25, select='regime'),
    Case("lab_data_regime", _lab('honest_21'), 0.25, select='regime'),
    Case("lab_data_regime", _lab('e4_21'), 0.25, select='regime'),
    Case("lab_data_regime", _lab('e1_21'), 0.25, select='regime'),
    Case("lab_data_regime", _lab('r_only'), 0.25, select='regime'),
    Case("lab_data_regime", _lab('both_half'), 0.25, select='regime'),
    *[Case("mystery_regime", f"MYSTERY[{k!r}]['nees_runs'], MYSTERY[{k!r}]['sq_err_runs'], "
           f"MYSTERY[{k!r}]['honest_sq_err_runs'], 4", 0.5, visible=True, select="regime",
           published={"regime": r}) for k, r in
      [("M1", "overconfident"), ("M2", "consistent"), ("M3", "underconfident"), ("M4", "compensating")]],
    *[Case("mystery_regime", _lab(name), 0.5, select="regime")
      for name in ("e3", "r_only", "both_half", "e4_21", "h_r_down")],
    *[Case("mystery_knob", f"MYSTERY[{k!r}]['nees_runs'], MYSTERY[{k!r}]['sq_err_runs'], "
           f"MYSTERY[{k!r}]['honest_sq_err_runs'], 4", 0.5, visible=True, select="knob",
           published={"knob": r}) for k, r in [("M1", "scale"), ("M2", "none"), ("M3", "balance"), ("M4", "scale")]],
    *[Case("mystery_knob", _lab(name), 0.5, select="knob")
      for name in ("e3", "r_only", "both_half", "honest_21", "h_r_down")],
]
