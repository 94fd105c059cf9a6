"""Issue 22 for ch01-ch04: judgment carries a third of the autograded points, a written answer carries a
tenth of the total, the hidden judgment checks use mystery data of their own, and every number a
written question or its rubric quotes is what the reference (the chapter's computation) gives.

The numbers are recomputed here with the assignments' own ``reference.py`` on their own data
(``cases.DATA``) and compared with the text of the ``.md`` as written: a rubric whose numbers drift
from the computation, or a number that nothing here recomputes, fails.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from autograder.spec import data_namespace, load_spec, solution_module

REPO = Path(__file__).resolve().parents[2]
SOLUTIONS = REPO / "solutions"
OURS = ["ch01-error-metrics", "ch02-nees", "ch03-nis", "ch04-crlb"]


def _spec(name):
    return load_spec(SOLUTIONS, name)


# ---- the points -------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", OURS)
def test_judgment_is_a_third_of_the_autograded_points_and_written_a_tenth_of_all(name):
    spec = _spec(name)
    judgment = sum(p.points for p in spec.parts.values() if p.kind == "judgment")
    written = sum(spec.manual.values())
    assert judgment >= spec.auto_max_score / 3, (name, judgment, spec.auto_max_score)
    assert spec.manual and all(gid.startswith("written_") for gid in spec.manual), spec.manual
    assert written >= 0.1 * spec.max_score, (name, written, spec.max_score)


@pytest.mark.parametrize("name", OURS)
def test_hidden_judgment_checks_use_mystery_data_of_their_own(name):
    """A lookup on the visible examples cannot pass: the hidden checks of a judgment part never reuse a
    visible input or the data cell, and their answers are not all the same."""
    spec = _spec(name)
    data_names = set(data_namespace(spec.data))
    for part in spec.parts.values():
        if part.kind != "judgment":
            continue
        shown = {c.key for c in part.cases if c.visible}
        hidden = [c for c in part.cases if not c.visible]
        assert len(hidden) >= 3, part.name
        for c in hidden:
            assert c.key not in shown, (part.name, c.index)
            assert not any(re.search(rf"\b{re.escape(d)}\b", c.args) for d in data_names), (part.name, c.index)
        answers = {repr(c.expected) for c in hidden}
        assert len(answers) >= 2, (part.name, answers)
        # a function that always gives the visible checks' most common answer loses points
        visible_answers = [repr(c.expected) for c in part.cases if c.visible]
        common = max(set(visible_answers), key=visible_answers.count)
        assert any(repr(c.expected) != common for c in hidden), part.name


# ---- the written answers agree with the computation -------------------------------------------------
def _written(name, answer):
    """(question, rubric) text of the written answer ``answer`` in the assignment's .md."""
    text = (SOLUTIONS / name / f"{name}.md").read_text()
    m = re.search(rf"<!-- written: {answer} points=([0-9.]+) -->\n(.*?)(?=\n<!-- part:|\Z)", text, re.S)
    assert m, (name, answer)
    question, rubric = m.group(2).split("<!-- rubric -->")
    return " ".join(question.split()), " ".join(rubric.split()), float(m.group(1))


_NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?")


def _agrees(name, answer, computed, given):
    """Every number of the question and the rubric is either a computed one (``{text: value}``, the text
    being how the .md writes it) or a given one (an input the question states, a rubric's points)."""
    question, rubric, points = _written(name, answer)
    for text, value in computed.items():
        decimals = len(text.split(".")[1]) if "." in text else 0
        assert f"{value:.{decimals}f}" == text, (answer, text, value)
    allowed = set(computed) | {str(g) for g in given} | {f"{points:g}", "0.5", "1", "2", "0.25"}
    for where, body in (("question", question), ("rubric", rubric)):
        stray = [n for n in _NUMBER.findall(body) if n not in allowed]
        assert not stray, (answer, where, stray)
    for text in computed:
        assert text in question + " " + rubric, (answer, text)


def test_ch01_release_note_numbers():
    name = "ch01-error-metrics"
    ref = solution_module(SOLUTIONS, name, "reference")
    logs = data_namespace(solution_module(SOLUTIONS, name, "cases").DATA)["LOGS"]
    summary = {}
    for k, e in logs.items():
        per_run = np.array([ref.rmse_combined(np.zeros((e.shape[1], 1)), run[:, None]) for run in e])
        summary[k] = ref.aggregate_runs(per_run, 2.0)
        summary[k]["outside"] = 100 * float(np.mean(e > 1.0))
    a, b = summary["a"], summary["b"]
    assert (ref.better_filter(logs["a"], logs["b"], "typical", 1.0),
            ref.better_filter(logs["a"], logs["b"], "failures", 2.0),
            ref.better_filter(logs["a"], logs["b"], "corridor", 1.0)) == ("a", "b", "a")
    assert a["mean"] > b["mean"]  # the release note's mean ranks them the other way
    computed = {"1.58": a["mean"], "1.03": b["mean"], "11.92": a["max"], "0.43": a["median"],
                "1.06": b["median"], "10.2": a["outside"], "16.0": b["outside"], "1.35": b["max"]}
    assert (a["failures"], b["failures"]) == (2, 0)
    assert len(logs["a"]) == len(logs["b"]) == 20
    _agrees(name, "release_note", computed, given=[20, 2, 0, 1])


def test_ch02_retune_decision_numbers():
    name = "ch02-nees"
    ref = solution_module(SOLUTIONS, name, "reference")
    camp = data_namespace(solution_module(SOLUTIONS, name, "cases").DATA)["MYSTERY"]["b"]
    runs = camp.shape[0]
    lo, hi = ref.nees_band(2, runs)
    d = ref.campaign_diagnosis(camp, 2)
    assert d["verdict"] == "overconfident" and runs == 40
    assert np.all(camp.mean(axis=0) > hi)  # "above it at every step"
    computed = {"2.50": d["factor"], "1.429": lo, "2.666": hi, "4.997": float(camp.mean()),
                "1.58": math.sqrt(d["factor"])}
    _agrees(name, "retune_decision", computed, given=[40, 2, 0])


def test_ch03_window_choice_numbers():
    name = "ch03-nis"
    ref = solution_module(SOLUTIONS, name, "reference")
    cases = solution_module(SOLUTIONS, name, "cases")
    ns = data_namespace(cases.DATA)
    S, nu = ns["S_CLAIMED"], ns["STREAMS"]["q"]
    q = np.array([ref.nis(v, S) for v in nu])
    onset = 150  # the stream's fault onset, as cases.innovation_stream made it
    assert np.array_equal(nu, cases.innovation_stream(210, 300, onset, "bias", 1.2, cases._S2))
    long_, short = ref.first_alarm(q, 2, 50, 0.99), ref.first_alarm(q, 2, 10, 0.99)
    assert ref.first_alarm(q[:onset], 2, 50, 0.99) == ref.first_alarm(q[:onset], 2, 10, 0.99) == -1
    assert ref.diagnose_stream(nu, S, 50)["alarm"] == long_
    (lo10, hi10), (lo50, hi50) = ref.nis_band(S, 10, 0.99), ref.nis_band(S, 50, 0.99)
    computed = {"179": long_, "176": short, "3": long_ - short, "0.743": lo10, "4.000": hi10,
                "1.347": lo50, "2.803": hi50}
    _agrees(name, "window_choice", computed, given=[onset, 50, 10, 99])


def test_ch04_tuning_stop_numbers():
    name = "ch04-crlb"
    ref = solution_module(SOLUTIONS, name, "reference")
    floor = ref.crlb_gaussian_mean(25, 2.0)
    computed = {"0.16": floor, "0.4": math.sqrt(floor), "0.94": ref.efficiency(floor, 0.17),
                "3": 100 * (math.sqrt(0.17 / floor) - 1), "0.04": ref.crlb_gaussian_mean(25, 1.0)}
    assert ref.efficiency(floor, 0.4) == pytest.approx(0.4)  # "the efficiency is 0.4"
    assert ref.efficiency(floor, 0.4) * 25 == pytest.approx(10)  # "the information of only 10 of the 25"
    _agrees(name, "tuning_stop", computed, given=[25, 2, 10, 0.17, 0.4])
