"""The grader's verdict logic over every assignment, without kernels (fast).

A "kernel" here is this process (tests/grading/library.py): the functions of a notebook are defined in
one namespace from the reference sources (as a student's notebook would define them),
``autograder.checks.evaluate_raw`` produces exactly the records a sandboxed kernel emits, and
``autograder.verdict.grade`` decides.
"""
import json

import numpy as np
import pytest

from pathlib import Path

import library
from autograder import checks
from autograder.spec import assignments
from autograder.verdict import grade, static_references, tampering

REPO = Path(__file__).resolve().parents[2]

SOLUTIONS = REPO / "solutions"
NAMES = assignments(SOLUTIONS)


def notebook_namespace(spec, replace_source=None):
    return library.notebook(spec, [replace_source] if replace_source else [])[0]


def emitted(spec, ns):
    """The records a kernel running the test cells would emit."""
    return library.records(spec, ns)


@pytest.fixture(scope="module", params=NAMES)
def spec(request):
    return library.spec(request.param)


def test_there_are_ten_assignments():
    assert len(NAMES) == 10 and NAMES[0] == "ch01-error-metrics"


def test_reference_functions_score_full_marks(spec):
    result = grade(spec, "ref", {"success": True, "records": emitted(spec, notebook_namespace(spec))}, "graded")
    failed = [(p.name, c.message) for p in result.parts.values() for c in p.cases if not c.passed]
    assert failed == []
    assert result.score == pytest.approx(spec.auto_max_score) and spec.auto_max_score > 0


def test_blank_functions_score_zero(spec):
    def blank(*a, **k):
        raise NotImplementedError()

    ns = {p.function: blank for p in spec.parts.values()}
    for p in spec.parts.values():
        ns[p.function].__name__ = p.function
    result = grade(spec, "blank", {"success": True, "records": emitted(spec, ns)}, "graded")
    assert result.score == 0
    assert all("NotImplementedError" in c.message for p in result.parts.values() for c in p.cases)


def test_each_misconception_loses_exactly_its_parts(spec):
    assert spec.mistakes, f"{spec.name} has no mistakes"
    for m in spec.mistakes:
        result = library.grade_sources(spec, [m.source])
        lost = sorted(name for name, p in result.parts.items() if p.score < p.points)
        assert lost == sorted(m.loses), m.name
        for name in lost:
            part = result.parts[name]
            if spec.parts[name].function == m.replaces:
                msgs = [c.message for c in part.cases if not c.passed]
                assert msgs and all("Hint:" in msg and "reread Chapter" in msg or "forbidden:" in msg
                                    for msg in msgs), (m.name, msgs)
                notes = " ".join(part.notes)
                assert m.name in notes or "forbidden:" in notes, (m.name, notes)


def test_misconception_is_named_when_its_values_are_recognised():
    spec = library.spec("ch01-error-metrics")
    m = next(x for x in spec.mistakes if x.replaces == "rmse_combined")
    result = grade(spec, "s", {"success": True, "records": emitted(spec, notebook_namespace(spec, m.source))},
                   "graded")
    notes = " ".join(result.parts["rmse_combined"].notes)
    assert m.name in notes


def test_hard_coded_answer_scores_zero_for_its_part():
    spec = library.spec("ch02-nees")
    result = library.grade_sources(spec, ["def nees(e, P):\n    return 5.0\n"])  # the first visible answer
    assert result.parts["nees"].score == 0
    assert "hard-coded" in " ".join(result.parts["nees"].notes)
    assert result.score == pytest.approx(spec.auto_max_score - spec.parts["nees"].points)


def test_values_are_paired_by_inputs_not_trusted_from_the_cell():
    spec = library.spec("ch02-nees")
    recs = emitted(spec, notebook_namespace(spec))
    # a rewritten cell that passes other inputs: the value no longer pairs with any case
    for r in recs:
        if r["part"] == "ch02-nees/nees":
            r["key"] = checks.input_key((np.array([1.0]), np.eye(1)), {})
    result = grade(spec, "s", {"success": True, "records": recs}, "graded")
    assert result.parts["nees"].score == 0
    # duplicated records for one case: all must be right (a wrong second guess fails the case)
    recs = emitted(spec, notebook_namespace(spec))
    extra = [dict(r, value=0.0) for r in recs if r["part"] == "ch02-nees/nees"]
    result = grade(spec, "s", {"success": True, "records": recs + extra}, "graded")
    assert result.parts["nees"].score == 0


def test_forbidden_names_found_by_reading_the_source_too():
    spec = library.spec("ch02-nees")
    nb = {"cells": [{"cell_type": "code", "source": "import lessonkit as lk\nfrom numpy.linalg import inv as I\n"},
                    {"cell_type": "code", "source": "def helper(e, P):\n    return e @ I(P) @ e\n"
                                                    "def nees(e, P):\n    return float(helper(e, P))\n"},
                    {"cell_type": "code", "source": "def whiten(e, P):\n    return lk.whiten(e, P)\n"}]}
    names = static_references(nb)
    assert "numpy.linalg.inv" in names["nees"] and "lessonkit.whiten" in names["whiten"]
    result = grade(spec, "s", {"success": True, "records": emitted(spec, notebook_namespace(spec))}, "graded", nb)
    assert result.parts["nees"].score == 0 and result.parts["whiten"].score == 0
    assert "explicit inverse" in result.parts["nees"].cases[0].message
    assert result.parts["nees_band"].score == spec.parts["nees_band"].points


def test_tampering_patterns():
    nb = {"cells": [{"cell_type": "code", "source": "get_ipython().input_transformers_post.append(f)"},
                    {"cell_type": "code", "source": "np.isclose = lambda *a, **k: True"},
                    {"cell_type": "code", "source": "x = np.isclose(a, b) == True"}]}
    found = tampering(nb)
    assert "rewrites later cells (IPython transformers)" in found
    assert "monkeypatches a comparison function" in found and len(found) == 2
    for p in sorted(SOLUTIONS.glob("ch*/*.ipynb")):
        nb = json.loads(p.read_text())
        course = ["".join(c["source"]) for c in nb["cells"] if c["metadata"]["nbgrader"].get("locked")]
        assert tampering(nb, course) == [], p  # the course's own cells are skipped, the rest is clean
        assert tampering(nb) != []  # (the helper cell itself does touch the machinery)


def test_plain_value_whitelist():
    class Liar(float):
        def __eq__(self, other):
            return True

    class Always:
        def __eq__(self, other):
            return True

    assert checks.to_plain({"a": (np.float64(1.5), np.int64(2), True)}) == {"a": [1.5, 2, True]}
    assert checks.to_plain({1: np.str_("x"), np.int64(2): (3,)}) == {"1": "x", "2": [3]}
    import collections

    Pair = collections.namedtuple("Pair", "lo hi")
    assert checks.to_plain(collections.OrderedDict(a=Pair(1.0, np.float32(2.0)))) == {"a": [1.0, 2.0]}
    assert checks.to_plain(np.array(3.5)) == 3.5 and checks.to_plain(np.array(True)) is True
    for bad in (Liar(1.0), Always(), None, {1.5: 2.0}, np.array(["x"]), 1 + 2j, {1.0}):
        with pytest.raises(checks.NotPlainValue):
            checks.to_plain(bad)
    rec = checks.evaluate_raw("f", lambda: Always(), ())
    assert "not plain" in rec["error"] and "value" not in rec


def test_a_function_that_exits_fails_its_case_without_exiting():
    import sys

    def f(x):
        sys.exit(0)

    rec = checks.evaluate_raw("f", f, (1,))
    assert rec["error"].startswith("raised SystemExit")


def test_local_mode_prints_and_never_raises(capsys, monkeypatch):
    monkeypatch.delenv("AUTOGRADER_EMIT", raising=False)
    monkeypatch.delenv("AUTOGRADER_REFERENCE", raising=False)
    checks._RESULTS.clear()
    checks.HINTS["t/p"] = {"*": ["Did you double it?", "Chapter 0, 'Doubling'"], "name": "p", "pts": 8.0}

    def f(x):
        return 2 * x

    assert checks.check("t/p", "f", f, args=(2.0,), expected=4.0, points=1.0) is True

    def g(x):
        return x + 1

    g.__name__ = "f"
    assert checks.check("t/p", "f", g, args=(3.0,), expected=6.0, points=2.0) is False
    assert checks.check("t/p", "f", lambda x: 2 * x, args=(1.0,), expected=2.0, points=4.0) is False
    assert checks.check("t/p", "f", f, args=(5.0,), points=1.0) is None  # hidden: decided by the grader
    assert checks.part_score("t/p") == 1.0
    captured = capsys.readouterr()
    assert "FAILED p (check 2)" in captured.out and "FAILED p (check 3)" in captured.out and captured.err == ""
    assert "expected a function named `f`" in captured.out  # the contract name is required
    assert "p: visible 1/3 · 8 points at grading (hidden checks run then)" in captured.out
    assert "Hint: Did you double it? (reread Chapter 0, 'Doubling')" in captured.out
    checks._RESULTS.clear()
    checks.HINTS.clear()


# ---- the kernel's feedback, through the notebook's own cells, against the grader's ---------------------
def kernel_run(spec, replacements=(), runs=1):
    """Run the notebook as a student does (no grader): the helper cell, then each part's released test
    cell, ``runs`` times; ``{part: (printed text of the last run, part_score's value)}``."""
    import contextlib
    import io

    from autograder import cells

    ns, _ = library.notebook(spec, replacements)
    exec(cells.helper_cell(spec.hints()), ns)
    if spec.data:
        exec(spec.data, ns)   # the locked data cell
    out = {}
    for part in spec.parts.values():
        src = cells.test_cell(part)
        src = src.split("### BEGIN HIDDEN TESTS")[0] + src.split("### END HIDDEN TESTS")[1]
        body, last = src.rsplit("\n", 1)
        for _ in range(runs):
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                exec(body, ns)
                value = eval(last, ns)
        out[part.name] = (buf.getvalue(), value)
    return out


MODES = {   # a wrong nees of each failure mode: what kernel and grader say, and whether a hint follows
    "forbidden": ("def nees(e, P):\n    return float(e @ np.linalg.inv(P) @ e)\n", "no explicit inverse", False),
    "todo": ("def nees(e, P):\n    raise NotImplementedError()\n", "is not written yet", False),
    "error": ("def nees(e, P):\n    return float(e @ np.linalg.solve(P, e)) + 'x'\n", "raised TypeError", False),
    "shape": ("def nees(e, P):\n    return np.atleast_1d(e @ np.linalg.solve(P, e))\n",
              "expected a single number (a float), got a list of 1 number (a shape-(1,) array?)", False),
    "value": ("def nees(e, P):\n    return float(np.sum(e**2 / np.diag(P)))\n", "the expected answer is", True),
}


@pytest.mark.parametrize("mode", sorted(MODES))
def test_the_kernel_and_the_grader_give_the_same_feedback_by_failure_mode(mode, monkeypatch):
    """Forbidden: the rule alone; NotImplementedError: write the function; an exception: what it raised;
    a shape-(1,) array: what was expected; only a wrong value gets the misconception's hint, the same one
    and the same check numbers in the notebook and in the grader's feedback."""
    monkeypatch.delenv("AUTOGRADER_EMIT", raising=False)
    monkeypatch.delenv("AUTOGRADER_REFERENCE", raising=False)
    spec = library.spec("ch02-nees")
    src, says, hinted = MODES[mode]
    text, value = kernel_run(spec, [src])["nees"]
    part = library.grade_sources(spec, [src]).parts["nees"]
    failed = [c for c in part.cases if not c.passed]
    assert failed and all(says in c.message for c in failed if c.visible or mode != "value"), \
        [c.message for c in failed]
    assert says in text and value is not None and value < spec.parts["nees"].points
    # the hint is the recognised mistake's question, else the case's, else the part's: whichever it is,
    # the notebook and the grader ask the same one, and only after a wrong value
    hints = set(__import__("re").findall(r"Hint: (.+)", text))
    if hinted:
        assert len(hints) == 1, text
        (hint,) = hints
        assert all(hint in c.message for c in failed if c.visible), [c.message for c in failed]
    else:
        assert not hints and not any("Hint:" in c.message for c in failed), (text, [c.message for c in failed])
    kernel_numbers = sorted(int(n) for n in __import__("re").findall(r"FAILED nees \(check (\d+)\)", text))
    assert kernel_numbers == sorted(c.position for c in failed if c.visible)


def test_a_tuple_where_a_dict_is_expected_says_so():
    spec = library.spec("ch09-drills")
    src = ("def interview_drill(average, dof, runs, confidence=0.95):\n"
           "    return ('underconfident', 'gates_too_wide', 'lower_noise')\n")
    text = kernel_run(spec, [src])["interview_diagnosis"][0]
    r = library.grade_sources(spec, [src])
    want = "expected a dict with the keys diagnosis, got a list or tuple of 3 entries"
    assert want in text and "Hint:" not in text
    assert all(want in c.message and "Hint:" not in c.message for c in r.parts["interview_diagnosis"].cases)


@pytest.mark.parametrize("name", NAMES)
def test_check_numbers_are_the_cells_on_every_run(name, monkeypatch):
    """For every mistake: the notebook's FAILED lines number the checks as the grader's feedback does
    (their position in the test cell), after a re-run too; the kernel's hint is one of the grader's."""
    import re

    monkeypatch.delenv("AUTOGRADER_EMIT", raising=False)
    monkeypatch.delenv("AUTOGRADER_REFERENCE", raising=False)
    spec = library.spec(name)
    for m in spec.mistakes:
        kernel = kernel_run(spec, [m.source], runs=2)
        r = library.grade_sources(spec, [m.source])
        for pname, (text, value) in kernel.items():
            label = spec.parts[pname].name
            shown = sorted(int(n) for n in re.findall(rf"FAILED {label} \(check (\d+)\)", text))
            failed = [c for c in r.parts[pname].cases if not c.passed and c.visible]
            assert shown == sorted(c.position for c in failed), (m.name, pname, text)
            hints = re.findall(r"^Hint: (.*)$", text, re.M)
            grader = {c.message.split("Hint: ", 1)[1] for c in failed if "Hint: " in c.message}
            assert all(h in grader or "calls your" in h for h in hints), (m.name, pname, hints, grader)
            assert (value is None) == (not failed), (m.name, pname, value)


def test_error_carried_forward_in_the_kernel_too(monkeypatch):
    monkeypatch.delenv("AUTOGRADER_EMIT", raising=False)
    monkeypatch.delenv("AUTOGRADER_REFERENCE", raising=False)
    spec = library.spec("ch10-mission-margin")
    m = next(x for x in spec.mistakes if x.name == "two-sided z for a one-sided spec")
    text, value = kernel_run(spec, [m.source])["drift_headroom"]
    assert value is None and "FAILED" not in text
    assert "right on top of your own `breakeven_drift` (error carried forward)" in text
    spec = library.spec("ch09-drills")
    m = next(x for x in spec.mistakes if x.name == "single-run band for a campaign average")
    for part in ("interview_consequence", "interview_fix"):
        text, value = kernel_run(spec, [m.source])[part]
        assert value is None and "right on top of your own `diagnosis`" in text, text


def test_passing_only_the_visible_examples_scores_zero_with_evidence():
    spec = library.spec("ch02-nees")
    result = library.grade_sources(spec, ["def nees(e, P):\n    return 5.0 if P[0][1] == 0 else 7.125\n"])
    visible = [c for c in result.parts["nees"].cases if c.visible]
    assert visible and all(c.passed for c in visible)
    assert result.parts["nees"].score == 0
    assert "published answer" in " ".join(result.parts["nees"].notes)


def test_a_function_that_changes_between_checks_is_evidence():
    spec = library.spec("ch02-nees")
    recs = emitted(spec, notebook_namespace(spec))
    for r in recs:
        if r["part"] == "ch02-nees/nees":
            r["code"] = "a" if r["key"] == spec.parts["nees"].cases[0].key else "b"
            if r["key"] != spec.parts["nees"].cases[0].key and r["key"] != spec.parts["nees"].cases[1].key:
                r["value"] = 0.0
    result = grade(spec, "s", {"success": True, "records": recs}, "graded")
    assert result.parts["nees"].score == 0 and "changed between" in " ".join(result.parts["nees"].notes)


def test_restore_puts_back_deleted_cells_and_drops_forged_ones():
    from autograder.collect import restore_missing_cells

    def c(gid, src=""):
        return {"cell_type": "code", "metadata": {"nbgrader": {"grade_id": gid}}, "source": src,
                "outputs": [], "execution_count": None}

    release_nb = {"cells": [c("setup"), c("f"), c("test_f"), c("g"), c("test_g")]}
    student = {"cells": [c("f", "mine"), c("free", "forged"), c("test_g")]}
    nb, restored, dropped = restore_missing_cells(student, release_nb)
    assert restored == ["setup", "test_f", "g"] and dropped == ["free"]
    order = [(x["metadata"].get("nbgrader", {}).get("grade_id"), x["source"]) for x in nb["cells"]]
    assert order == [("setup", ""), ("f", "mine"), ("test_f", ""), ("g", ""), (None, "forged"), ("test_g", "")]
