"""Issue 22 for ch08, ch09 and ch10: judgment carries the grade, written answers agree with the book.

* per assignment, the parts where the student decides from data the notebook does not interpret
  (``kind="judgment"``) carry at least a third of the autograded points, and the written answers at
  least 10 % of all points; the before/after table below is the spec's (it cannot go stale);
* every judgment part's hidden checks run on inputs no visible check shows (other mystery data);
* every number a rubric quotes is recomputed here, from the reference and the assignment's data or
  the chapter's inputs;
* ch09 no longer states the sqrt(5) = 2.24 gate factor as a fact; the answer-giving hints are gone;
  the near misses of item 5 are mistakes with their own recognition tolerance, and the mistakes of item
  4 ask their own question.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from autograder.spec import data_namespace, load_spec

REPO = Path(__file__).resolve().parents[2]
NAMES = ["ch08-lab", "ch09-drills", "ch10-mission-margin"]

#: points per assignment before issue 22 (every part a formula part, the written answers) and after:
#: (judgment, formula, written)
BEFORE = {"ch08-lab": (0.0, 16.5, 0.0), "ch09-drills": (0.0, 25.0, 1.5), "ch10-mission-margin": (0.0, 6.0, 1.0)}
AFTER = {"ch08-lab": (9.0, 12.5, 2.5), "ch09-drills": (12.5, 17.25, 3.5), "ch10-mission-margin": (6.0, 6.5, 2.0)}


@pytest.fixture(scope="module", params=NAMES)
def spec(request):
    return load_spec(REPO / "solutions", request.param)


def _points(spec):
    judgment = sum(p.points for p in spec.parts.values() if p.kind == "judgment")
    formula = sum(p.points for p in spec.parts.values() if p.kind == "formula")
    return judgment, formula, sum(spec.manual.values())


def test_judgment_carries_a_third_and_written_a_tenth(spec):
    judgment, formula, written = _points(spec)
    assert judgment + formula == pytest.approx(spec.auto_max_score)
    assert judgment >= spec.auto_max_score / 3, (spec.name, judgment, spec.auto_max_score)
    assert written >= 0.1 * spec.max_score, (spec.name, written, spec.max_score)
    assert (judgment, formula, written) == pytest.approx(AFTER[spec.name])
    assert BEFORE[spec.name][0] == 0  # before: no part was a judgment part


def test_judgment_parts_hide_other_data(spec):
    for part in spec.parts.values():
        if part.kind != "judgment":
            continue
        visible = [c for c in part.cases if c.visible]
        hidden = [c for c in part.cases if not c.visible]
        assert visible and hidden, part.name
        shown = {c.key for c in visible}
        assert not [c for c in hidden if c.key in shown], part.name
        # the visible ones read the assignment's data cell (or a claim written in the check), the hidden
        # ones never: their mystery data are built in their own arguments
        names = set(data_namespace(spec.data))
        assert not [c for c in hidden if any(re.search(rf"\b{n}\b", c.args) for n in names)], part.name
        # two different hidden answers at least: a constant cannot pass them
        assert len({repr(c.expected) for c in hidden}) >= 2, part.name


def _rubric(spec, name):
    text = (spec.folder / f"{spec.name}.md").read_text()
    m = re.search(rf"<!-- written: {name} points=[\d.]+ -->(.*?)<!-- rubric -->(.*?)(?=<!-- |\Z)", text, re.S)
    assert m, name
    return " ".join(m.group(2).split())


def _quoted(rubric, pairs):
    """Every (quoted text, recomputed value, format) appears in the rubric and is the value, formatted."""
    for quoted, value, fmt in pairs:
        assert quoted in rubric, quoted
        assert format(value, fmt) in quoted, (quoted, value)


def test_ch09_rubrics_quote_the_numbers_they_compute():
    spec = load_spec(REPO / "solutions", "ch09-drills")
    ref, data = spec.reference, data_namespace(spec.data)
    lo, hi = ref["diagnose_average_nees"](0.4, 2, 100)["band"]
    d = ref["diagnose_average_nees"](0.4, 2, 100)
    r = _rubric(spec, "interview_answer")
    _quoted(r, [(f"[{lo:.2f}", lo, ".2f"), (f"{hi:.2f}]", hi, ".2f"), ("= 5 times", d["variance_factor"], ".0f"),
                ("sqrt(5) = 2.2 times", d["gate_width_factor"], ".1f")])
    assert "only if Q, R and P0 are inflated together" in r and "read it from NIS" in r

    camp = data["CAMPAIGNS"]
    B, C = (ref["campaign_interview"](camp[k]["nees_runs"], camp[k]["nis_runs"], 2, 1) for k in "BC")
    nees = {k: float(np.mean(camp[k]["nees_runs"])) for k in "BC"}
    nis = {k: float(np.mean(camp[k]["nis_runs"])) for k in "BC"}
    lo30, hi30 = stats.chi2.ppf([0.025, 0.975], 60) / 30
    r = _rubric(spec, "campaign_reading")
    _quoted(r, [(f"[{lo30:.2f}", lo30, ".2f"), (f"{hi30:.2f}]", hi30, ".2f"),
                (f"B at {nees['B']:.2f}", nees["B"], ".2f"), (f"C at {nees['C']:.2f}", nees["C"], ".2f"),
                (f"about {2 / nees['B']:.1f} times", 2 / nees["B"], ".1f"),
                (f"C's about {2 / nees['C']:.1f} times", 2 / nees["C"], ".1f"),
                (f"about {math.sqrt(2 / nees['B']):.1f} and {math.sqrt(2 / nees['C']):.1f} times too wide",
                 math.sqrt(2 / nees["C"]), ".1f"),
                (f"both average NIS about {nis['B']:.1f}", nis["C"], ".1f"),
                (f"both gates are about {B['gate_factor']:.1f}", C["gate_factor"], ".1f")])
    assert round(nis["B"], 1) == round(nis["C"], 1) and round(B["gate_factor"], 1) == round(C["gate_factor"], 1)
    assert B["diagnosis"] == C["diagnosis"] == "underconfident"


def test_ch08_rubric_quotes_the_numbers_it_computes():
    spec = load_spec(REPO / "solutions", "ch08-lab")
    ref, data = spec.reference, data_namespace(spec.data)
    ev = {k: ref["lab_evidence"](*(data["MYSTERY"][k][key] for key in ("nees_runs", "sq_err_runs",
                                                                       "honest_sq_err_runs")), 4)
          for k in ("M1", "M4")}
    lo, hi = ev["M1"]["band"]
    r = _rubric(spec, "mystery_report")
    a1, a4 = ev["M1"]["average_nees"], ev["M4"]["average_nees"]
    _quoted(r, [(f"about {a1:.0f}, far above", a1, ".0f"), (f"[{lo:.2f}", lo, ".2f"), (f"{hi:.2f}]", hi, ".2f"),
                (f"M4 averages about {a4:.1f}", a4, ".1f"),
                (f"ratio {ev['M1']['rmse'] / ev['M1']['honest_rmse']:.2f}", ev["M4"]["rmse"] / ev["M4"]["honest_rmse"], ".2f"),
                (f"about {a1 / 4:.0f} times too small", a1 / 4, ".0f"), (f"about {4 / a4:.0f} times too large", 4 / a4, ".0f"),
                (f"(about {a1 / 4:.0f} and {4 / a4:.0f})", 4 / a4, ".0f")])
    assert [ref["lab_mystery"](*(data["MYSTERY"][k][key] for key in ("nees_runs", "sq_err_runs",
                                                                    "honest_sq_err_runs")), 4)["knob"]
            for k in ("M1", "M4")] == ["scale", "scale"]
    # the dials behind them (lab_data.json, which the notebook does not show) are those factors
    import json
    dials = json.loads((spec.folder / "lab_data.json").read_text())
    assert dials["m_both_down"]["dials"]["q_f"] == dials["m_both_down"]["dials"]["r_f"] == pytest.approx(1 / round(a1 / 4))
    assert dials["m_both_up"]["dials"]["q_f"] == dials["m_both_up"]["dials"]["r_f"] == pytest.approx(round(4 / a4))


def test_ch10_rubrics_quote_the_numbers_they_compute():
    spec = load_spec(REPO / "solutions", "ch10-mission-margin")
    ref, data = spec.reference, data_namespace(spec.data)
    r = _rubric(spec, "release_finding")
    p = ref["mission_pass_probability"](0.01, 200, 0.5, 3)
    b = ref["breakeven_drift"](200, 0.5, 3)
    h = ref["drift_headroom"](0.01, 200, 0.5, 3)
    _quoted(r, [(f"{100 * p:.1f} %", 100 * p, ".1f"), (f"{100 * b:.2f} %", 100 * b, ".2f"),
                (f"about {100 * h:.0f} %", 100 * h, ".0f")])
    today, cand = (ref["mission_margin"](data["TERMINAL_ERRORS"][k], 200, 3) for k in ("today", "candidate"))
    r = _rubric(spec, "candidate_review")
    _quoted(r, [(f"({100 * cand['drift']:.2f} %", 100 * cand["drift"], ".2f"),
                (f"against {100 * today['drift']:.2f} %)", 100 * today["drift"], ".2f"),
                (f"({cand['sd']:.2f} m", cand["sd"], ".2f"), (f"against {today['sd']:.2f} m)", today["sd"], ".2f"),
                (f"is {cand['pass_probability']:.3f}", cand["pass_probability"], ".3f"),
                (f"with {today['pass_probability']:.3f}", today["pass_probability"], ".3f"),
                (f"about {100 * cand['headroom']:.0f} %", 100 * cand["headroom"], ".0f"),
                (f"about {100 * today['headroom']:.0f} %", 100 * today["headroom"], ".0f")])
    assert cand["drift"] < today["drift"] and cand["verdict"] == "fail" and today["verdict"] == "pass"


def test_ch09_does_not_state_the_gate_factor_as_fact():
    """Chapter 9, 'What the gate really sees': sqrt(n / NEES) is the gate's factor only when S scales
    with P. The prose, the docstrings and the rubrics say so wherever they name it."""
    folder = REPO / "solutions" / "ch09-drills"
    md, ref = (folder / "ch09-drills.md").read_text(), (folder / "reference.py").read_text()
    for text in (md, ref):
        assert "2.24" not in text and "times wider than needed" not in text
    for sentence in re.split(r"(?<=[.;])\s", " ".join(md.split())):
        if "sqrt(5)" in sentence or "`gate_width_factor`:" in sentence:
            assert re.search(r"\b(if|only if|special case)\b", sentence), sentence
    assert "*if*" in ref.split("def diagnose_average_nees", 1)[1].split('"""')[1]
    released = (REPO / "exercises" / "ch09-drills" / "ch09-drills.ipynb").read_text()
    assert "special case" in released and "2.24 times" not in released


ANSWER_GIVING = ["then divided by what", "divided by M", "x dof degrees of freedom", "divided by its N",
                 "minus what", "dof/average or by average/dof"]


def test_hints_ask_without_giving_the_operation(spec):
    asked = [p.question for p in spec.parts.values()] + [c.question for p in spec.parts.values()
                                                           for c in p.cases if c.question]
    asked += [m.hint for m in spec.mistakes if m.hint]
    for q in asked:
        assert not [w for w in ANSWER_GIVING if w in q], q


NEAR_MISSES = {"ch09-drills": ["single-run band for the drill's average", "gate factor without the square root"],
               "ch10-mission-margin": ["headroom in percentage points", "margin headroom in percentage points"],
               "ch08-lab": ["single-step band in the regime"]}


def test_near_misses_are_mistakes_with_their_own_tolerance_and_hint(spec):
    by_name = {m.name: m for m in spec.mistakes}
    for name in NEAR_MISSES[spec.name]:
        m = by_name[name]
        assert m.hint and m.hint.endswith("?"), name
        assert m.tol is None or m.tol >= max(spec.parts[p].tol for p in m.loses), name
    # the hint of each follows its failure mode, not the part's generic question
    for m in spec.mistakes:
        for p in m.loses:
            assert m.hint != spec.parts[p].question, m.name


def test_item_4_mistakes_get_a_hint_about_their_own_error():
    ch09 = {m.name: m for m in load_spec(REPO / "solutions", "ch09-drills").mistakes}
    sqrt_hint = ch09["gate factor without the square root"].hint
    assert "standard deviation" in sqrt_hint and "variance direction" not in sqrt_hint
    assert sqrt_hint != ch09["variance factor upside down"].hint
    ch08 = {m.name: m for m in load_spec(REPO / "solutions", "ch08-lab").mistakes}
    band_hint = ch08["single-step band in the regime"].hint
    assert "RMSE" not in band_hint and "runs" in band_hint


def test_every_written_answer_has_its_rubric_in_the_source_and_none_in_the_release(spec):
    import json

    src = json.loads((spec.folder / f"{spec.name}.ipynb").read_text())
    rel = json.loads((REPO / "exercises" / spec.name / f"{spec.name}.ipynb").read_text())
    cells = {nb_name: {c["metadata"]["nbgrader"]["grade_id"]: c for c in nb["cells"]
                       if c["metadata"].get("nbgrader", {}).get("grade_id", "").startswith("written_")}
             for nb_name, nb in (("src", src), ("rel", rel))}
    assert set(cells["src"]) == set(cells["rel"]) == set(spec.manual) and spec.manual
    for gid, cell in cells["src"].items():
        meta = cell["metadata"]["nbgrader"]
        assert meta["grade"] and meta["solution"] and meta["points"] == spec.manual[gid] > 0
        assert "Rubric" in "".join(cell["source"])
        assert "".join(cells["rel"][gid]["source"]).strip() == "YOUR ANSWER HERE"
    assert "Rubric" not in json.dumps(rel) and "Model answer" not in json.dumps(rel)


def test_a_lookup_of_the_visible_answers_cannot_pass_the_judgment_parts(spec):
    """The student who tabulates the visible checks' answers (keyed by their inputs) and returns them,
    or the first one for anything else, loses every hidden check whose answer differs."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import library as L
    from autograder import rules

    judged = [p for p in spec.parts.values() if p.kind == "judgment"]
    for fn in sorted({p.function for p in judged}):
        table, first = {}, {}
        for part in (p for p in spec.parts.values() if p.function == fn):
            for c in part.cases:
                if c.visible:
                    answer = c.expected if isinstance(c.expected, dict) else {"_": c.expected}
                    table.setdefault(repr(c.inputs[0]), {}).update(answer)
        first = next(iter(table.values()))
        src = (f"def {fn}(*args, **kwargs):\n"
               f"    table = {table!r}\n"
               f"    out = table.get(repr(args[0]), {first!r})\n"
               "    return out['_'] if '_' in out else out\n")
        r = L.grade_sources(spec, [src], student="lookup")
        for part in (p for p in judged if p.function == fn):
            pr = r.parts[part.name]
            assert pr.score < part.points, (fn, part.name)
            default = rules.selected(first.get("_", first), None)
            for c, got in zip(part.cases, pr.cases):
                if not c.visible and rules.selected(default, c.select) != c.expected:
                    assert not got.passed, (part.name, c.index)
