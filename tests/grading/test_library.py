"""Fair grading, proven on two libraries through the REAL evaluator (kernel-side records, grader verdict).

* every legitimate solution (solutions/<assignment>/alternatives.py) earns full marks, and the parts'
  tolerances leave a margin over their spread;
* every honest mistake (solutions/<assignment>/mistakes.py) loses exactly its parts, keeps the points of the
  checks it passes, fails a visible check of each part it loses, gets a hint, and is never called a
  copy; every part has such a mistake exposed by a visible check;
* error carried forward: a mistake loses points only in the part(s) where it is made; a later part
  computed correctly on top of it earns full points with a note saying so, from the kernel's record
  of the student's own upstream values and, for an older record, from the named upstream mistake;
* near misses: a variant of a known mistake is recognised within the mistake's own tolerance;
* forbidden names are found by what is referenced, never by variable names, the same in the kernel and
  in the grader's reading of the source;
* every cited book section exists.
"""
import json
import math
import re
from pathlib import Path

import pytest

import library as L
from autograder import checks, course, rules
from autograder.spec import solution_module
from autograder.verdict import static_references

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
NAMES = course.load().assignments()
COPY_WORDS = ("hard-coded", "copied", "published answer", "only the visible")


@pytest.fixture(scope="module", params=NAMES)
def spec(request):
    return L.spec(request.param)


def test_at_least_two_legitimate_solutions_per_function():
    for a in NAMES:
        spec = L.spec(a)
        have = [x.replaces for x in spec.alternatives]
        for fn in {p.function for p in spec.parts.values()}:
            assert have.count(fn) >= 2, (a, fn)


def test_reference_scores_full_marks(spec):
    r = L.grade_sources(spec)
    assert [(p.name, c.message) for p in r.parts.values() for c in p.cases if not c.passed] == []
    assert r.score == pytest.approx(spec.auto_max_score)


def test_every_legitimate_solution_scores_full_marks(spec):
    for alt in spec.alternatives:
        r = L.grade_sources(spec, [alt.source])
        failed = [(p.name, c.message) for p in r.parts.values() for c in p.cases if not c.passed]
        assert failed == [] and r.score == pytest.approx(spec.auto_max_score), (alt.name, failed)


def _distance(v, e):
    """Largest relative deviation between two plain values (inf when the structure differs)."""
    if isinstance(e, bool) or isinstance(e, str):
        return 0.0 if v == e and type(v) is type(e) else math.inf
    if isinstance(e, (int, float)):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return math.inf
        return abs(v - e) / max(1.0, abs(e))
    if isinstance(e, list):
        if not isinstance(v, list) or len(v) != len(e):
            return math.inf
        return max([_distance(a, b) for a, b in zip(v, e)] or [0.0])
    if isinstance(e, dict):
        if not isinstance(v, dict):
            return math.inf
        return max([_distance(v.get(k), x) if k in v else math.inf for k, x in e.items()] or [0.0])
    return math.inf


def test_tolerances_leave_a_margin_over_the_legitimate_spread(spec):
    """Each part's tol is at least 3x the largest deviation of a legitimate method from the reference."""
    for alt in spec.alternatives:
        ns, _ = L.notebook(spec, [alt.source])
        for part in spec.parts.values():
            if part.function != alt.replaces:
                continue
            for c in part.cases:
                v = rules.selected(rules.to_plain(ns[part.function](*c.inputs, **c.kwargs)), c.select)
                d = _distance(v, c.expected)
                assert d * 3 <= c.tol or d == 0, (alt.name, part.name, c.index, d, c.tol)


def test_mistakes_are_registered_functions():
    for a in NAMES:
        spec = L.spec(a)
        assert spec.mistakes, a
        for m in spec.mistakes:
            assert m.source.startswith(f"def {m.replaces}("), m.name
            assert set(m.loses) <= set(spec.parts), m.name


def test_each_honest_mistake_loses_exactly_its_parts_and_keeps_the_rest(spec):
    for m in spec.mistakes:
        r = L.grade_sources(spec, [m.source], student=m.name)
        lost = sorted(n for n, p in r.parts.items() if p.score < p.points)
        assert lost == sorted(m.loses), (m.name, lost)
        text = " ".join(L.messages(r))
        assert not any(w in text for w in COPY_WORDS), (m.name, text)
        for name, p in r.parts.items():
            earned = sum(c.points for c in p.cases if c.passed)
            assert p.score == pytest.approx(earned), (m.name, name)  # partial credit, no penalty
            if name in lost:
                assert all("Hint:" in c.message or "forbidden:" in c.message for c in p.cases if not c.passed)
        assert any(not c.passed and c.visible for n in lost for c in r.parts[n].cases), \
            (m.name, "no visible check shows this mistake")
        for name in lost:
            if spec.parts[name].function == m.replaces:
                notes = " ".join(r.parts[name].notes)
                assert m.name in notes or "forbidden:" in notes, (m.name, notes)
        # one mistake is named as one mistake: a later part that loses with it is put down to it, never to
        # a look-alike of its own (ch08's campaign_detects after a wrong fusion_step_1d used to be)
        named = {p.misconception for p in r.parts.values() if p.misconception}
        assert named <= {m.name}, (m.name, named)


def _moved(spec, m, part):
    """The cases of ``part`` whose value on top of mistake ``m`` differs from the reference's."""
    values = spec.mistake_values(m, part)
    return [c for c in part.cases if values[c.index] is None or not rules.matches(values[c.index], c.expected, c.tol)]


@pytest.mark.parametrize("upstream", [True, False], ids=["recorded-calls", "named-mistake"])
def test_each_mistake_loses_points_only_where_it_is_made_and_is_carried_forward(spec, upstream):
    """A mistake's ``loses`` are parts of the function it replaces; every later part computed correctly
    on top of it (the reference's function calling the mistaken one) earns full points, and the checks
    that differ from the reference's answer say "right on top of your own `f` (error carried forward)".
    ``upstream``: the kernel records the calls to the student's own upstream functions (the helper
    cell does), or not (an older record: the upstream mistake must then be recognised by name)."""
    carried = 0
    for m in spec.mistakes:
        own = {p.name for p in spec.parts.values() if p.function == m.replaces}
        assert set(m.loses) <= own, (m.name, "loses a part where it is not made", sorted(set(m.loses) - own))
        r = L.grade_sources(spec, [m.source], student=m.name, upstream=upstream)
        assert sorted(n for n, p in r.parts.items() if p.score < p.points) == sorted(m.loses), m.name
        for part in spec.parts.values():
            moved = _moved(spec, m, part)
            if part.name in m.loses or not moved:
                continue
            p = r.parts[part.name]
            assert p.score == pytest.approx(p.points), (m.name, part.name, L.messages(r))
            passed_by = {c.index: c.carried for c in p.cases}
            assert all(passed_by[c.index] for c in moved), (m.name, part.name, passed_by)
            own_entry = f"`{part.follows}`" if part.function == m.replaces else f"`{m.replaces}`"
            assert f"right on top of your own {own_entry}" in " ".join(p.notes), (m.name, p.notes)
            assert "(error carried forward)" in " ".join(p.notes) and p.misconception is None
            carried += 1
    assert carried or spec.name not in ("ch02-nees", "ch06-trajectories", "ch08-lab", "ch09-drills",
                                        "ch10-mission-margin"), f"{spec.name}: no error carried forward tested"


ECF_EXAMPLES = [  # issue 22's three examples: (assignment, the mistake, the later part, what it is on top of)
    ("ch10-mission-margin", "two-sided z for a one-sided spec", "drift_headroom", "`breakeven_drift`"),
    ("ch08-lab", "actual variance computed with the assumed R", "campaign_detects", "`fusion_step_1d`"),
    ("ch08-lab", "reported variance K times the prior", "campaign_detects", "`fusion_step_1d`"),
    ("ch09-drills", "single-run band for a campaign average", "interview_consequence", "`diagnosis`"),
    ("ch09-drills", "single-run band for a campaign average", "interview_fix", "`diagnosis`"),
    ("ch09-drills", "band not divided by runs", "interview_fix", "`diagnose_average_nees`"),
]


@pytest.mark.parametrize("assignment,mistake,part,on_top", ECF_EXAMPLES)
def test_error_carried_forward_in_the_issues_examples(assignment, mistake, part, on_top):
    spec = L.spec(assignment)
    m = next(x for x in spec.mistakes if x.name == mistake)
    assert _moved(spec, m, spec.parts[part]), "the example must change the later part's answers"
    for upstream in (True, False):
        p = L.grade_sources(spec, [m.source], upstream=upstream).parts[part]
        notes = " ".join(p.notes)
        assert p.score == p.points and f"right on top of your own {on_top}" in notes and "(error carried forward)" in notes


UNKNOWN_UPSTREAM = {  # wrong upstream functions that are NOT in the library (no named mistake to match)
    "ch10-mission-margin": ("def breakeven_drift(length, sd, radius, target=0.95):\n"
                            "    return float((radius - 1.7 * sd) / length)\n", "drift_headroom"),
    "ch09-drills": ("def diagnose_average_nees(average, dof, runs, confidence=0.95):\n"
                    "    lo, hi = 0.5 * dof, 1.5 * dof\n"
                    "    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'\n"
                    "    return {'verdict': v, 'band': (lo, hi), 'variance_factor': dof / average,\n"
                    "            'gate_width_factor': math.sqrt(dof / average)}\n", "interview_diagnosis"),
}


@pytest.mark.parametrize("assignment", sorted(UNKNOWN_UPSTREAM))
def test_an_unrecognised_upstream_mistake_is_carried_forward_from_the_recorded_calls(assignment):
    """The kernel records the student's own upstream values, so a later part right on top of an upstream
    mistake nobody listed earns its points too; without that record (an older kernel) it cannot."""
    spec = L.spec(assignment)
    src, part = UNKNOWN_UPSTREAM[assignment]
    r = L.grade_sources(spec, [src])
    upstream = next(p for p in spec.parts.values() if p.function == L._defined(src))
    assert r.parts[upstream.name].score < r.parts[upstream.name].points
    assert r.parts[upstream.name].misconception is None          # not a known mistake
    p = r.parts[part]
    assert p.score == p.points and "(error carried forward)" in " ".join(p.notes), L.messages(r)
    assert L.grade_sources(spec, [src], upstream=False).parts[part].score < p.points


def test_a_later_part_wrong_on_top_of_the_upstream_mistake_too_is_not_carried_forward():
    """Both wrong (the two-sided z upstream and the ratio without the minus one downstream): the later
    part is not right on top of anything and loses its points, with its own misconception's hint."""
    spec = L.spec("ch10-mission-margin")
    by = {m.name: m for m in spec.mistakes}
    r = L.grade_sources(spec, [by["two-sided z for a one-sided spec"].source,
                               by["headroom as a ratio, without the minus one"].source])
    p = r.parts["drift_headroom"]
    assert p.score < p.points and not any(c.carried for c in p.cases)
    assert p.misconception == "headroom as a ratio, without the minus one"


# ---- near misses ----------------------------------------------------------------------------------------
NEAR_MISS = ("def campaign_variance_ratios(errors, P):\n"
             "    e = np.asarray(errors, float)\n"
             "    M = e.shape[0]\n"
             "    var = np.sum((e - e.mean(axis=0))**2, axis=0) / (M - 1)\n"
             "    return list(np.sqrt(np.mean(var, axis=0) / np.mean(np.diagonal(P, axis1=1, axis2=2), axis=0)))\n")


def test_a_near_miss_is_recognised_within_the_mistakes_own_tolerance(tmp_path):
    """ch05's ratio of standard deviations, computed the book's way (mean removed, 1/(M-1)), differs a
    little from the library's variant (1/M, no mean removed): recognised when the mistake's ``tol``
    covers its variants' spread, not at the part's 1e-9, and counted in misconceptions.csv."""
    import dataclasses

    from autograder import report

    base = L.spec("ch05-campaigns")
    name = "ratio of standard deviations, not of variances"
    m = next(x for x in base.mistakes if x.name == name)
    part = base.parts["campaign_variance_ratios"]
    ns, _ = L.notebook(base, [NEAR_MISS])
    spread = max(_distance(rules.to_plain(ns[part.function](*c.inputs, **c.kwargs)), base.mistake_values(m, part)[c.index])
                 for c in part.cases)
    assert 0 < spread < 0.05, spread
    for tol, named in ((3 * spread, True), (spread / 10, False)):
        spec = dataclasses.replace(base, cache={}, mistakes=tuple(dataclasses.replace(x, tol=tol) if x is m else x
                                                                  for x in base.mistakes))
        r = L.grade_sources(spec, [NEAR_MISS], student="near")
        assert (r.parts[part.name].misconception == name) is named, (tol, r.parts[part.name].notes)
        assert r.parts[part.name].score < part.points
        path = report.write_misconceptions_csv(tmp_path / f"m{named}.csv", spec, [r])
        row = next(iter(__import__("csv").DictReader(path.open())))
        assert row[name] == ("1" if named else "0")


def test_a_recognised_mistakes_hint_is_the_question_asked():
    """A mistake's ``hint`` replaces the part's question on a wrong value it explains (not on others)."""
    import dataclasses

    base = L.spec("ch02-nees")
    m = next(x for x in base.mistakes if x.name == "diagonal of P only")
    ask = "Which entries of P does your NEES read?"
    spec = dataclasses.replace(base, cache={}, mistakes=tuple(dataclasses.replace(x, hint=ask) if x is m else x
                                                              for x in base.mistakes))
    r = L.grade_sources(spec, [m.source])
    failed = [c.message for c in r.parts["nees"].cases if not c.passed]
    assert failed and all(f"Hint: {ask} (reread Chapter 2, 'The statistic')" in msg for msg in failed)
    other = next(x for x in base.mistakes if x.name == "whitening by standard deviations")
    assert ask not in " ".join(L.messages(L.grade_sources(spec, [other.source])))


def test_every_part_has_a_headline_mistake_exposed_by_a_visible_check():
    for a in NAMES:
        spec = L.spec(a)
        exposed = set()
        for m in spec.mistakes:
            r = L.grade_sources(spec, [m.source])
            for name, p in r.parts.items():
                if any(c.visible and not c.passed for c in p.cases):
                    exposed.add(name)
        assert exposed == set(spec.parts), (a, sorted(set(spec.parts) - exposed))


def test_copying_the_published_answers_is_called_so():
    spec = L.spec("ch02-nees")
    r = L.grade_sources(spec, ["def nees(e, P):\n    return 5.0 if P[0][1] == 0 else 7.125\n"])
    assert r.parts["nees"].score == 0 and "hard-coded" in " ".join(r.parts["nees"].notes)
    r = L.grade_sources(spec, ["def nees(e, P):\n    return 5.0\n"])
    assert r.parts["nees"].score == 0
    lookup = ("def nees_verdict(average, dof, runs, confidence=0.95):\n"
              "    if average == 7.1:\n        return 'overconfident'\n"
              "    if average == 1.2:\n        return 'underconfident'\n"
              "    return 'no idea'\n")
    r = L.grade_sources(spec, [lookup])
    assert r.parts["nees_verdict"].score == 0 and "lesson's input" in " ".join(r.parts["nees_verdict"].notes)


def test_a_wrong_constant_answer_keeps_the_checks_it_passes():
    """An honest but wrong verdict function that always says the same word is not called a copy."""
    spec = L.spec("ch02-nees")
    r = L.grade_sources(spec, ["def nees_verdict(average, dof, runs, confidence=0.95):\n"
                               "    return 'overconfident'\n"])
    p = r.parts["nees_verdict"]
    assert 0 < p.score < p.points and not any(w in " ".join(p.notes) for w in COPY_WORDS)


FORBIDDEN_SOURCES = {
    "np.linalg.inv": "def nees(e, P):\n    return float(e @ np.linalg.inv(P) @ e)\n",
    "scipy.linalg.inv": "import scipy.linalg\ndef nees(e, P):\n    return float(e @ scipy.linalg.inv(P) @ e)\n",
    "pinv alias": "from numpy.linalg import pinv as I\ndef nees(e, P):\n    return float(e @ I(P) @ e)\n",
    "inverse in a helper": "def helper(P):\n    return np.linalg.inv(P)\ndef nees(e, P):\n    return float(e @ helper(P) @ e)\n",
    "inverse bound to a name": "def nees(e, P):\n    f = np.linalg.inv\n    return float(e @ f(P) @ e)\n",
    "lessonkit": "def nees(e, P):\n    import lessonkit\n    return float(lessonkit.nees(e, P))\n",
    "lessonkit alias": "import lessonkit.consistency as lc\ndef nees(e, P):\n    return float(lc.nees(e, P))\n",
}
ALLOWED_SOURCES = {
    "a variable named inv": "def nees(e, P):\n    inv = np.linalg.solve(P, e)\n    return float(e @ inv)\n",
    "an argument named pinv": "def nees(e, P, pinv=None):\n    return float(e @ np.linalg.solve(P, e))\n",
    "a docstring that mentions lessonkit": 'def nees(e, P):\n    """Like lessonkit.nees, by hand."""\n'
                                           '    return float(e @ np.linalg.solve(P, e))\n',
    "a helper named inv that solves": "def inv(P, e):\n    return np.linalg.solve(P, e)\n"
                                      "def nees(e, P):\n    return float(e @ inv(P, e))\n",
}


@pytest.mark.parametrize("label", list(FORBIDDEN_SOURCES) + list(ALLOWED_SOURCES))
def test_forbidden_references_not_variable_names_same_in_kernel_and_grader(label):
    src = FORBIDDEN_SOURCES.get(label) or ALLOWED_SOURCES[label]
    bad = label in FORBIDDEN_SOURCES
    ns = {"np": L.np, "__name__": "__main__"}
    if "lessonkit" in src and bad:
        pytest.importorskip("lessonkit")
    L.define(ns, src)
    kernel = checks.analyse(ns["nees"])[0]
    static = static_references({"cells": [{"cell_type": "code", "source": "import numpy as np"},
                                          {"cell_type": "code", "source": src}]})["nees"]
    assert bool(rules.rule_hits(kernel)) == bad, (label, kernel)
    assert bool(rules.rule_hits(static)) == bad, (label, static)
    spec = L.spec("ch02-nees")
    if "def helper" not in src and "def inv" not in src:
        r = L.grade_sources(spec, [src.split("def nees")[0] + "def nees" + src.split("def nees", 1)[1]]
                            if not src.startswith(("import", "from")) else [src])
        assert (r.parts["nees"].score == 0) == bad, (label, r.parts["nees"].notes)


def test_the_rules_are_the_same_in_every_assignment():
    for a in NAMES:
        spec = L.spec(a)
        # one rulebook: spec.forbidden does not depend on the function, so it is asserted once per assignment
        assert spec.forbidden(["numpy.linalg.inv"]) and spec.forbidden(["statsmodels.stats.proportion.proportion_confint"])
        assert spec.forbidden(["lessonkit.nees"])


# ---- hints ------------------------------------------------------------------------------------------
def _book_headings():
    out = {}
    for path in sorted((REPO / "book").glob("[0-9][0-9]-*.md")):
        n = int(path.name[:2])
        text = path.read_text()
        # a drill's heading is numbered ("Q7. Is this improvement real?"); hints cite its title
        out[n] = {re.sub(r"^Q\d+\.\s+", "", m.group(1).strip()) for m in re.finditer(r"^#{2,4} (.+)$", text, re.M)}
    return out


def _citations():
    found = []
    for a in NAMES:
        found += [p.where for p in L.spec(a).parts.values()]
        for md in (REPO / "solutions" / a).glob("*.md"):
            found += re.findall(r"Chapter \d+,\s+'[^']+'", " ".join(md.read_text().split()))
    return sorted(set(found))


def test_every_cited_section_exists_in_the_book():
    heads = _book_headings()
    for where in _citations():
        m = re.fullmatch(r"Chapter (\d+),\s+'([^']+)'", where)
        assert m, where
        n, title = int(m.group(1)), m.group(2)
        assert title in heads.get(n, set()), f"{where}: no such section in book/{n:02d}-*.md"


def test_hints_are_questions_kept_out_of_the_test_cells():
    for a in NAMES:
        nb = json.loads((REPO / "exercises" / a / f"{a}.ipynb").read_text())
        text = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"
                         and c["metadata"].get("nbgrader", {}).get("grade"))
        for part in L.spec(a).parts.values():
            assert part.question not in text and part.question.rstrip().endswith("?"), part.name
            assert not [c.question for c in part.cases if c.question and c.question in text], part.name


def test_the_lab_data_are_the_labs_campaigns():
    """solutions/ch08-lab/lab_data.json (the ch08-lab checks' data) is what lessonkit's campaigns of the
    lab's presets give (solutions/ch08-lab/make_lab_data.py)."""
    make = solution_module(REPO / "solutions", "ch08-lab", "make_lab_data")
    have = json.loads((REPO / "solutions" / "ch08-lab" / "lab_data.json").read_text())
    assert have == json.loads(json.dumps(make.generate()))
    # the lesson's regimes, as Chapter 8's table names them
    assert [have[k]["verdict"] for k in ("honest", "e1", "e2", "e3", "e4")] == \
        ["consistent", "overconfident", "underconfident", "overconfident", "underconfident"]
