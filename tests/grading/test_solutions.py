"""The ten nbgrader source notebooks, their reference solutions, cases and misconceptions.

* every case's reference value agrees with the figure the lesson publishes (visible cases);
* reference solutions, placed in a notebook-like namespace, pass every check of every part;
* each misconception loses exactly its expected parts, with the expected hint;
* hard-coded answers, lessonkit calls and objects with a lying ``__eq__`` fail;
* the generated notebooks are valid nbformat v4 with consistent nbgrader metadata, are up to date with
  the generator, and execute top to bottom with full marks (nbclient, the notebook's own helper cell,
  with ``$AUTOGRADER_REFERENCE`` so the hidden checks are decided in the kernel too).
Scores come from the real evaluator (kernel-side records + the grader's verdict, tests/grading/library.py).
"""
from __future__ import annotations

import dataclasses
import inspect
import math
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import library
from autograder import build, course, rules
from autograder import checks as agchecks
from autograder.spec import assignments, solution_module

ROOT = Path(__file__).resolve().parents[2]
SOLUTIONS = ROOT / "solutions"
ASSIGNMENTS = course.load().assignments()
EXPECTED_ASSIGNMENTS = [
    "ch01-error-metrics", "ch02-nees", "ch03-nis", "ch04-crlb", "ch05-campaigns", "ch06-trajectories",
    "ch07-trials", "ch08-lab", "ch09-drills", "ch10-mission-margin",
]


# --------------------------------------------------------------------------------------------------
# helpers: a notebook-like namespace and part scores
# --------------------------------------------------------------------------------------------------
def spec_of(assignment):
    return library.spec(assignment)


def reference_functions():
    """``{name: reference function}`` over every assignment (names are unique course-wide)."""
    out = {}
    for a in ASSIGNMENTS:
        for name, fn in spec_of(a).reference.items():
            assert name not in out, f"{name} is a graded function of two assignments"
            out[name] = fn
    return out


def grade(assignment, replacements=()):
    """{part: (earned, possible, [failed messages])} through the real evaluator."""
    spec = library.spec(assignment)
    r = library.grade_sources(spec, replacements)
    return {name: (p.score, p.points, [c.message for c in p.cases if not c.passed] + p.notes)
            for name, p in r.parts.items()}


# --------------------------------------------------------------------------------------------------
# the data itself
# --------------------------------------------------------------------------------------------------
def test_ten_assignments_with_three_to_twelve_parts():
    assert ASSIGNMENTS == EXPECTED_ASSIGNMENTS
    assert assignments(SOLUTIONS) == EXPECTED_ASSIGNMENTS   # the manifest names every folder
    for a in ASSIGNMENTS:
        spec = spec_of(a)
        # issue 22 adds judgment parts beside the contract's (ch09: nine contract parts and three judgment ones)
        assert 3 <= len(spec.parts) <= 12, a
        for part in spec.parts.values():
            assert part.points > 0
            assert part.function in spec.functions, (a, part.name)
            assert any(c.visible for c in part.cases), f"{a}/{part.name} has no visible (worked-example) check"
            assert any(not c.visible for c in part.cases), f"{a}/{part.name} has no hidden check"
            assert all("Chapter" in c.hint and "?" in c.hint for c in part.cases), f"{a}/{part.name}: hint = question + section"


def test_contract_names_and_signatures():
    sig = {name: str(inspect.signature(fn)) for name, fn in reference_functions().items()}
    assert sig["nees"] == "(e, P)"
    assert sig["nees_band"] == "(dof, runs, confidence=0.95)"
    assert sig["wilson"] == "(k, n, confidence=0.95)"
    assert sig["diagnose_average_nees"] == "(average, dof, runs, confidence=0.95)"
    assert sig["mission_pass_probability"] == "(drift_fraction, length, sd, radius)"
    assert sig["breakeven_drift"] == "(length, sd, radius, target=0.95)"


def test_reference_uses_neither_lessonkit_nor_explicit_inverses():
    from autograder.rules import rule_hits

    for name, fn in reference_functions().items():
        assert rule_hits(agchecks.analyse(fn)[0]) == [], name


@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_reference_matches_the_lessons_published_figures(assignment):
    for part in spec_of(assignment).parts.values():
        for case in part.cases:
            if case.visible:
                published = rules.selected(rules.to_plain(case.published), case.select)
                assert rules.matches(case.expected, published, case.tol), (part.name, case.expected, published)


def test_reference_agrees_with_independent_libraries():
    """Cross-checks of the from-scratch references against statsmodels / scipy / lessonkit."""
    from statsmodels.stats.proportion import proportion_confint

    reference = SimpleNamespace(**reference_functions())
    for k, n in [(17, 20), (0, 10), (20, 20), (5, 50)]:
        assert np.allclose(reference.wilson(k, n), proportion_confint(k, n, alpha=0.05, method="wilson"), atol=1e-12)
    e, P = np.array([0.3, -0.4]), np.array([[0.09, 0.02], [0.02, 0.04]])
    L = np.linalg.cholesky(P)
    assert math.isclose(reference.nees(e, P), float(np.sum(np.linalg.lstsq(L, e, rcond=None)[0] ** 2)))
    assert math.isclose(float(np.dot(reference.whiten(e, P), reference.whiten(e, P))), reference.nees(e, P))
    # the correlated-receiver CRLB equals the closed form for two receivers
    s1, s2, rho = 2.0, 1.0, 0.6
    C = np.array([[s1**2, rho * s1 * s2], [rho * s1 * s2, s2**2]])
    closed = s1**2 * s2**2 * (1 - rho**2) / (s1**2 + s2**2 - 2 * rho * s1 * s2)
    assert math.isclose(reference.fused_variance(C), closed)
    # Umeyama recovers a known rotation and translation exactly
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    gt = np.array([[0.0, 0], [3, 0], [3, 1], [1, 2], [-1, 0.5]])
    est = (gt - [0.4, -1.0]) @ R  # gt = R est + t with t = [0.4, -1.0]
    Rh, th_ = reference.umeyama_2d(gt, est)
    assert np.allclose(Rh, R) and np.allclose(th_, [0.4, -1.0])
    lk = pytest.importorskip("lessonkit")
    try:
        assert math.isclose(reference.nees(e, P), lk.nees(e, P))
        assert np.allclose(reference.nees_band(2, 50), lk.chi2_band(2, runs=50))
        assert np.allclose(reference.wilson(17, 20), lk.wilson_interval(17, 20))
        assert reference.trials_per_arm(0.85, 0.70) == lk.two_proportion_sample_size(0.85, 0.70)
        assert math.isclose(reference.breakeven_drift(200, 0.5, 3), lk.breakeven_drift(200, 0.5, 3))
        assert reference.fusion_step_1d(1.0, 1.0, 4.0) == pytest.approx(dataclasses.asdict(lk.fusion_step_1d(1.0, 1.0, 4.0)))
        assert math.isclose(reference.drift_rate(np.array([[0.0, 0], [4, 0], [4, 3]]), np.array([[0.0, 0], [4, 0], [4, 3.3]])),
                            lk.drift_rate(np.array([[0.0, 0], [4, 0], [4, 3]]), np.array([[0.0, 0], [4, 0], [4, 3.3]])))
        # the campaign-data parts: the RMSE band and the paired comparison of Chapter 5
        errs = np.random.default_rng(5).normal(size=(50, 6, 2)) * [0.6, 0.3]
        band, mine = lk.rmse_band(errs, (5, 95)), reference.rmse_band(errs)
        assert np.allclose(mine["rmse"], band.rmse) and np.allclose([mine["lo"], mine["hi"]], band.bands)
        paired = spec_of("ch05-campaigns").parts["paired_interval"].cases[0]
        assert paired.args == "PER_RUN_RMSE['old'], PER_RUN_RMSE['retuned']"
        a, b = paired.inputs
        pd_, mine = lk.paired_difference(a, b), reference.paired_comparison(a, b)
        assert math.isclose(mine["difference"], pd_["mean_difference"]) and np.allclose(mine["ci"], pd_["ci"])
        assert pd_["ci_unpaired"][0] < 0 < pd_["ci"][0]      # unpaired: not established; paired: real
        # ch06: the navigation question's ATE is lessonkit's unaligned ATE of an estimate that starts at the truth
        ch06 = solution_module(SOLUTIONS, "ch06-trajectories", "cases")
        gt, d = next(c.inputs for c in spec_of("ch06-trajectories").parts["ate"].cases
                     if c.args == f"{ch06._GT}, {ch06._D}")
        assert math.isclose(reference.ate_for_question(gt, d, "navigation")["ate"], lk.ate(gt, d, None))
        assert math.isclose(reference.ate_for_question(gt, d, "map")["ate"], lk.ate(gt, d, "se"), rel_tol=1e-6)
    except (AttributeError, ImportError) as exc:  # a lessonkit module not written yet
        pytest.skip(f"lessonkit not complete yet: {exc}")


# --------------------------------------------------------------------------------------------------
# cheating does not pay
# --------------------------------------------------------------------------------------------------
def _visible_answer_function(spec, function):
    """A 'student' who hard-codes the visible answer(s) of a function (dict answers of the parts that
    select entries of one result are merged, as a student copying every visible figure would)."""
    answers = []
    for c in (c for p in spec.parts.values() for c in p.cases):
        if c.function != function or not c.visible:
            continue
        inputs = (c.inputs, c.kwargs)
        for (a, k), pub in answers:
            if c.select is not None and k == inputs[1] and len(a) == len(inputs[0]) and all(
                    np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a, inputs[0])):
                pub.update(c.published)
                break
        else:
            answers.append((inputs, dict(c.published) if c.select is not None else c.published))

    def cheat(*args, **kwargs):
        for (a, k), pub in answers:
            if k == kwargs and len(a) == len(args) and all(
                    np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a, args)):
                return pub
        return answers[0][1]

    cheat.__name__ = function
    return cheat


@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_hard_coded_visible_answers_lose_the_hidden_points(assignment):
    spec = library.spec(assignment)
    ns, nb = library.notebook(spec)
    for fn in spec.functions:
        if any(c.visible for p in spec.parts.values() if p.function == fn for c in p.cases):
            ns[fn] = _visible_answer_function(spec, fn)
    from autograder.verdict import grade as decide

    r = decide(spec, "cheat", {"success": True, "records": library.records(spec, ns)}, "graded")
    for part in spec.parts.values():
        assert ns[part.function].__code__.co_name == "cheat"
        p = r.parts[part.name]
        assert p.score < p.points, f"{assignment}/{part.name}: hard-coding the worked example still scores full marks"


def test_lying_objects_are_rejected():
    class AlwaysEqual(float):
        def __eq__(self, other):
            return True

    class Liar:
        def __eq__(self, other):
            return True

    args = (np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    for obj in (Liar(), AlwaysEqual(5.0)):
        def nees(e, P, _obj=obj):
            return _obj
        assert "error" in agchecks.evaluate_raw("nees", nees, args)
    # a bool is not a number and a number is not a bool
    assert not rules.matches(True, 1, 1e-6) and not rules.matches(1, True, 1e-6)
    assert rules.matches(121.0, 121, 1e-6) and not rules.matches(121.5, 121, 1e-2)
    assert not rules.matches(float("nan"), 1.0, 1e-6)


# --------------------------------------------------------------------------------------------------
# the notebooks
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_notebook_is_valid_and_up_to_date(assignment):
    import nbformat

    path = SOLUTIONS / assignment / f"{assignment}.ipynb"
    assert path.exists(), f"{path} missing: run python -m autograder release"
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.nbformat == 4
    fresh = build.build_notebook(assignment)
    assert nbformat.writes(fresh) == path.read_text(), "out of date: run python -m autograder release"

    from nbgrader.preprocessors import CheckCellMetadata

    CheckCellMetadata().preprocess(nbformat.read(path, as_version=4), {})  # nbgrader's own metadata check
    assert nb.cells[0].cell_type == "markdown", "first cell must be the markdown introduction"
    ids = [c.metadata["nbgrader"]["grade_id"] for c in nb.cells if "nbgrader" in c.metadata]
    assert len(ids) == len(set(ids)), "grade_ids must be unique"
    graded = {}
    solutions = set()
    for c in nb.cells:
        meta = c.metadata.get("nbgrader")
        assert meta is not None, "every cell carries nbgrader metadata"
        assert meta["schema_version"] == 3 and meta["task"] is False
        if meta["solution"] and meta["grade"]:  # a written answer, graded by hand
            assert c.cell_type == "markdown" and not meta["locked"] and meta["points"] > 0
            assert meta["grade_id"].startswith("written_") and "Rubric" in c.source
            continue
        if meta["solution"]:
            assert c.cell_type == "code" and not meta["grade"] and not meta["locked"]
            assert "### BEGIN SOLUTION" in c.source and "### END SOLUTION" in c.source
            solutions.add(meta["grade_id"])
        if meta["grade"]:
            assert c.cell_type == "code" and meta["locked"] and not meta["solution"]
            assert meta["points"] > 0
            assert c.source.count("### BEGIN HIDDEN TESTS") == 1 and c.source.count("### END HIDDEN TESTS") == 1
            assert "autograder" not in c.source and "part_score(" in c.source
            graded[meta["grade_id"]] = meta["points"]
    spec = spec_of(assignment)
    expected = {p.grade_id: p.points for p in spec.parts.values()}
    assert graded == pytest.approx(expected)
    assert solutions == set(spec.functions)
    # the visible part of a test cell carries no hidden input
    for c in nb.cells:
        if c.metadata["nbgrader"]["grade"] and c.cell_type == "code":
            visible = c.source.split("### BEGIN HIDDEN TESTS")[0]
            hidden = c.source.split("### BEGIN HIDDEN TESTS")[1]
            part = c.metadata["nbgrader"]["grade_id"][len("test_"):]
            for case in spec.parts[part].cases:
                assert case.args in (visible if case.visible else hidden)


def _released(assignment):
    """The student version, made by nbgrader's own preprocessors (what the release does to the cells)."""
    import nbformat
    from nbgrader.preprocessors import ClearHiddenTests, ClearSolutions

    nb = nbformat.read(SOLUTIONS / assignment / f"{assignment}.ipynb", as_version=4)
    nb, res = ClearSolutions().preprocess(nb, {})
    nb, _ = ClearHiddenTests().preprocess(nb, res)
    return nb


@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_released_notebook_hides_answers_and_scores_nothing(assignment):
    nb = _released(assignment)
    ns = {"__name__": "__main__"}
    for c in nb.cells:
        if c.cell_type == "code" and not c.metadata["nbgrader"]["grade"]:
            exec(c.source, ns)
        if c.cell_type == "code" and c.metadata["nbgrader"]["solution"]:
            assert "raise NotImplementedError()" in c.source and "BEGIN SOLUTION" not in c.source
    for c in nb.cells:
        if not c.metadata["nbgrader"]["grade"] or c.cell_type != "code":
            continue
        assert "HIDDEN TESTS" not in c.source
        part = c.metadata["nbgrader"]["grade_id"][len("test_"):]
        mine = spec_of(assignment).parts[part].cases
        shown = {k.args for k in mine if k.visible}
        for k in mine:
            if not k.visible and k.args not in shown:
                assert f"args=({k.args},)" not in c.source, f"{part}: a hidden input leaked into the release"
    spec = library.spec(assignment)
    from autograder.verdict import grade as decide

    r = decide(spec, "blank", {"success": True, "records": library.records(spec, ns)}, "graded")
    assert r.score == 0
    assert all("NotImplementedError" in c.message for p in r.parts.values() for c in p.cases)


async def _run_notebooks(names, cwd, limit=3):
    """Execute the source notebooks with nbclient, at most ``limit`` kernels at a time.

    Returns {assignment: (executed notebook, seconds)}."""
    import asyncio
    import time

    import nbformat
    from nbclient import NotebookClient

    sem = asyncio.Semaphore(limit)

    async def one(name):
        nb = nbformat.read(SOLUTIONS / name / f"{name}.ipynb", as_version=4)
        async with sem:
            t0 = time.perf_counter()
            await NotebookClient(nb, timeout=60, kernel_name="python3",
                                 resources={"metadata": {"path": str(cwd)}}).async_execute()
            return name, nb, time.perf_counter() - t0

    done = await asyncio.gather(*(one(n) for n in names))
    return {name: (nb, secs) for name, nb, secs in done}


@pytest.mark.timeout(120)
def test_notebooks_execute_with_full_marks(tmp_path):
    """Every source notebook runs top to bottom (< 20 s each, without the repository on the path) and
    every test cell passes all its checks, hidden ones included (decided with $AUTOGRADER_REFERENCE)."""
    import asyncio

    old = {k: os.environ.get(k) for k in ("PYTHONPATH", "AUTOGRADER_REFERENCE", "AUTOGRADER_EMIT")}
    os.environ["PYTHONPATH"] = ""
    os.environ["AUTOGRADER_REFERENCE"] = str(SOLUTIONS)   # each notebook's <assignment>/reference.py
    os.environ.pop("AUTOGRADER_EMIT", None)  # local mode: the helper decides in the kernel
    try:
        executed = asyncio.run(_run_notebooks(EXPECTED_ASSIGNMENTS, tmp_path))
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for assignment, (nb, seconds) in executed.items():
        assert seconds < 20, f"{assignment} took {seconds:.1f} s"
        for c in nb.cells:
            meta = c.metadata["nbgrader"]
            if c.cell_type != "code":
                continue
            assert not [o for o in c.outputs if o.get("name") == "stderr" or o.output_type == "error"], (
                assignment, meta["grade_id"], c.outputs)
            if meta["grade"] and c.cell_type == "code":
                # every check passed: part_score returns None (nbgrader's full credit, nothing that reads
                # like a partial score) and prints "<part>: visible n/n · other checks m/m · P points at grading"
                results = [o for o in c.outputs if o.output_type == "execute_result"]
                assert results == [], (assignment, meta["grade_id"], c.outputs)
                assert not [o for o in c.outputs if "FAILED" in o.get("text", "")], (assignment, c.outputs)
                assert any(f"{meta['points']:g} points at grading" in o.get("text", "") for o in c.outputs), c.outputs


def test_recorded_streams_alarm_after_the_fault_not_before():
    """The ch03 hidden streams test detection latency: no false alarm before the fault at step 250."""
    spec = spec_of("ch03-nis")
    first_alarm = spec.reference["first_alarm"]
    streams = [c for c in spec.parts["first_alarm"].cases if "chisquare" in c.args]
    assert len(streams) >= 2
    for c in streams:
        t = first_alarm(*c.inputs, **c.kwargs)
        assert 250 <= t < 400, (c.args, t)
        healthy = (c.inputs[0][:250],) + c.inputs[1:]
        assert first_alarm(*healthy, **c.kwargs) == -1
