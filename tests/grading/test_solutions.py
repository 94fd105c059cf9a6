"""The ten nbgrader source notebooks, their reference solutions, cases and misconceptions.

* every case's reference value agrees with the figure the lesson publishes (visible cases);
* reference solutions, placed in a notebook-like namespace, pass every check of every part;
* each misconception loses exactly its expected parts, with the expected hint;
* hard-coded answers, lessonkit calls and objects with a lying ``__eq__`` fail;
* the generated notebooks are valid nbformat v4 with consistent nbgrader metadata, are up to date with
  the generator, and execute top to bottom with full marks (nbclient; the real ``autograder.checks``
  when it exists, else tests/grading/_fake_checks.py behind a stand-in ``autograder`` package).
"""
from __future__ import annotations

import importlib.util
import inspect
import json
import math
import os
import re
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
SOLUTIONS = ROOT / "solutions"
sys.path.insert(0, str(SOLUTIONS))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import _fake_checks as fake  # noqa: E402
import cases  # noqa: E402
import misconceptions  # noqa: E402
import reference  # noqa: E402

ASSIGNMENTS = list(cases.CASES)
EXPECTED_ASSIGNMENTS = [
    "ch01-error-metrics", "ch02-nees", "ch03-nis", "ch04-crlb", "ch05-campaigns", "ch06-trajectories",
    "ch07-trials", "ch08-lab", "ch09-drills", "ch10-mission-margin",
]


# --------------------------------------------------------------------------------------------------
# helpers: a notebook-like namespace and part scores
# --------------------------------------------------------------------------------------------------
def notebook_namespace(assignment, replace=None):
    """Define the assignment's reference functions in one fresh namespace (as the solution cells do);
    ``replace`` = (name, source) swaps one definition for another source, like a student would."""
    ns = {"np": np, "stats": stats, "math": math, "__name__": "__main__"}
    for fn in reference.FUNCTIONS[assignment]:
        src = textwrap.dedent(inspect.getsource(fn))
        if replace and fn.__name__ == replace[0]:
            src = replace[1]
        exec(compile(src, f"<{assignment}:{fn.__name__}>", "exec"), ns)
    return ns


def grade(assignment, ns):
    """{part: (earned, possible, [failed messages])} with every case of the assignment."""
    out = {}
    for case in cases.CASES[assignment]:
        args, kwargs = cases.materialize(case)
        r = fake.evaluate(f"{assignment}/{case['part']}", case["function"], ns.get(case["function"]), args, kwargs,
                          expected=case["published"] if case["visible"] else None, tol=case["tol"],
                          points=case["points"], select=case["select"], hint=case["hint"])
        earned, possible, failed = out.get(case["part"], (0.0, 0.0, []))
        out[case["part"]] = (earned + (case["points"] if r["passed"] else 0.0), possible + case["points"],
                             failed + ([r["message"]] if not r["passed"] else []))
    return out


# --------------------------------------------------------------------------------------------------
# the data itself
# --------------------------------------------------------------------------------------------------
def test_ten_assignments_with_three_to_six_parts():
    assert ASSIGNMENTS == EXPECTED_ASSIGNMENTS
    assert list(reference.FUNCTIONS) == EXPECTED_ASSIGNMENTS
    for a in ASSIGNMENTS:
        parts = cases.parts(a)
        assert 3 <= len(parts) <= 6, a
        for part, fn, pts in parts:
            assert pts > 0
            assert fn in {f.__name__ for f in reference.FUNCTIONS[a]}, (a, part, fn)
            mine = [c for c in cases.CASES[a] if c["part"] == part]
            assert any(c["visible"] for c in mine), f"{a}/{part} has no visible (worked-example) check"
            assert any(not c["visible"] for c in mine), f"{a}/{part} has no hidden check"
            assert all("Chapter" in c["hint"] for c in mine), f"{a}/{part}: hint must point at a section"


def test_contract_names_and_signatures():
    sig = {name: str(inspect.signature(fn)) for name, fn in reference.REFERENCE.items()}
    assert sig["nees"] == "(e, P)"
    assert sig["nees_band"] == "(dof, runs, confidence=0.95)"
    assert sig["wilson"] == "(k, n, confidence=0.95)"
    assert sig["diagnose_average_nees"] == "(average, dof, runs, confidence=0.95)"
    assert sig["mission_pass_probability"] == "(drift_fraction, length, sd, radius)"
    assert sig["breakeven_drift"] == "(length, sd, radius, target=0.95)"
    assert len(reference.REFERENCE) == sum(len(v) for v in reference.FUNCTIONS.values()), "duplicate names"


def test_reference_uses_neither_lessonkit_nor_explicit_inverses():
    for name, fn in reference.REFERENCE.items():
        names = fake.used_names(fn)
        assert "lessonkit" not in names and "inv" not in names and "pinv" not in names, name


@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_reference_matches_the_lessons_published_figures(assignment):
    for case in cases.CASES[assignment]:
        if not case["visible"]:
            continue
        args, kwargs = cases.materialize(case)
        value = cases.selected(cases.normalize(reference.REFERENCE[case["function"]](*args, **kwargs)),
                               case["select"])
        published = cases.selected(cases.normalize(case["published"]), case["select"])
        assert cases.matches(value, published, case["tol"]), (case["part"], value, published)


def test_reference_agrees_with_independent_libraries():
    """Cross-checks of the from-scratch references against statsmodels / scipy / lessonkit."""
    from statsmodels.stats.proportion import proportion_confint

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
        assert reference.fusion_step_1d(1.0, 1.0, 4.0) == pytest.approx(lk.fusion_step_1d(1.0, 1.0, 4.0))
        assert math.isclose(reference.drift_rate(np.array([[0.0, 0], [4, 0], [4, 3]]), np.array([[0.0, 0], [4, 0], [4, 3.3]])),
                            lk.drift_rate(np.array([[0.0, 0], [4, 0], [4, 3]]), np.array([[0.0, 0], [4, 0], [4, 3.3]])))
    except (AttributeError, ImportError) as exc:  # a lessonkit module not written yet
        pytest.skip(f"lessonkit not complete yet: {exc}")


# --------------------------------------------------------------------------------------------------
# reference solutions score full marks; misconceptions lose exactly their parts
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_reference_solutions_score_full_marks(assignment):
    result = grade(assignment, notebook_namespace(assignment))
    for part, (earned, possible, failed) in result.items():
        assert earned == possible and not failed, (part, failed)


MISCONCEPTION_IDS = [(a, i) for a in EXPECTED_ASSIGNMENTS for i in range(len(misconceptions.MISCONCEPTIONS.get(a, [])))]


def test_every_assignment_has_misconceptions():
    for a in EXPECTED_ASSIGNMENTS:
        assert misconceptions.MISCONCEPTIONS.get(a), a
        for m in misconceptions.MISCONCEPTIONS[a]:
            assert m["replaces"] in {f.__name__ for f in reference.FUNCTIONS[a]}
            assert m["hint_substring"], m["name"]
            assert set(m["expected_lost_parts"]) <= {p for p, _, _ in cases.parts(a)}


@pytest.mark.parametrize("assignment,index", MISCONCEPTION_IDS,
                         ids=[f"{a}-{misconceptions.MISCONCEPTIONS[a][i]['name']}" for a, i in MISCONCEPTION_IDS])
def test_misconception_loses_exactly_its_parts(assignment, index):
    m = misconceptions.MISCONCEPTIONS[assignment][index]
    result = grade(assignment, notebook_namespace(assignment, replace=(m["replaces"], m["source"])))
    lost = [p for p, (earned, possible, _) in result.items() if earned < possible]
    assert sorted(lost) == sorted(m["expected_lost_parts"]), (m["name"], lost)
    own_parts = {p for p, fn, _ in cases.parts(assignment) if fn == m["replaces"]}
    for part in lost:
        if part in own_parts:
            for msg in result[part][2]:
                assert m["hint_substring"] in msg, (m["name"], msg)
    # the visible checks alone already catch most misconceptions; the hidden ones must add nothing wrong
    assert all(result[p][0] == result[p][1] for p in result if p not in lost)


# --------------------------------------------------------------------------------------------------
# cheating does not pay
# --------------------------------------------------------------------------------------------------
def _visible_answer_function(assignment, function):
    """A 'student' who hard-codes the visible answer(s) of a function (dict answers of the parts that
    select entries of one result are merged, as a student copying every visible figure would)."""
    answers = []
    for c in cases.CASES[assignment]:
        if c["function"] != function or not c["visible"]:
            continue
        inputs = cases.materialize(c)
        for (a, k), pub in answers:
            if c["select"] is not None and k == inputs[1] and len(a) == len(inputs[0]) and all(
                    np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(a, inputs[0])):
                pub.update(c["published"])
                break
        else:
            answers.append((inputs, dict(c["published"]) if c["select"] is not None else c["published"]))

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
    ns = notebook_namespace(assignment)
    for fn in reference.FUNCTIONS[assignment]:
        if any(c["function"] == fn.__name__ and c["visible"] for c in cases.CASES[assignment]):
            ns[fn.__name__] = _visible_answer_function(assignment, fn.__name__)
    result = grade(assignment, ns)
    for part, fn, _ in cases.parts(assignment):
        assert ns[fn].__code__.co_name == "cheat"
        earned, possible, _ = result[part]
        assert earned < possible, f"{assignment}/{part}: hard-coding the worked example still scores full marks"


def test_lying_objects_lessonkit_and_inverses_are_rejected():
    class AlwaysEqual(float):
        def __eq__(self, other):
            return True

    class Liar:
        def __eq__(self, other):
            return True

        def __float__(self):
            return 5.0

    def nees(e, P):  # noqa: F811 - a 'student' returning an object that claims to equal anything
        return Liar()

    args = (np.array([0.3, -0.4]), np.diag([0.09, 0.04]))
    assert not fake.evaluate("ch02-nees/nees", "nees", nees, args)["passed"]

    def nees(e, P):  # noqa: F811 - a float subclass is judged by its value, not by its __eq__
        return AlwaysEqual(1.0)

    assert not fake.evaluate("ch02-nees/nees", "nees", nees, args)["passed"]

    ns = {"__name__": "__main__"}
    exec("import lessonkit as lk\ndef nees(e, P):\n    return lk.nees(e, P)\n", ns)
    r = fake.evaluate("ch02-nees/nees", "nees", ns["nees"], args)
    assert not r["passed"] and "lessonkit" in r["message"]
    ns = {"__name__": "__main__"}
    exec("from numpy.linalg import inv as I\nimport numpy as np\n"
         "def helper(P):\n    return I(P)\n"
         "def nees(e, P):\n    return float(e @ helper(P) @ e)\n", ns)
    r = fake.evaluate("ch02-nees/nees", "nees", ns["nees"], args)
    assert not r["passed"] and "solve" in r["message"]
    # a bool is not a number and a number is not a bool
    assert not cases.matches(True, 1, 1e-6) and not cases.matches(1, True, 1e-6)
    assert cases.matches(121.0, 121, 1e-6) and not cases.matches(121.5, 121, 1e-2)
    assert not cases.matches(float("nan"), 1.0, 1e-6)


# --------------------------------------------------------------------------------------------------
# the notebooks
# --------------------------------------------------------------------------------------------------
def _load_builder():
    spec = importlib.util.spec_from_file_location("_build_sources", SOLUTIONS / "_build_sources.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def builder():
    return _load_builder()


@pytest.mark.parametrize("assignment", EXPECTED_ASSIGNMENTS)
def test_notebook_is_valid_and_up_to_date(assignment, builder):
    import nbformat

    path = SOLUTIONS / assignment / f"{assignment}.ipynb"
    assert path.exists(), f"{path} missing: run python solutions/_build_sources.py"
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.nbformat == 4
    fresh = builder.build_notebook(assignment)
    assert nbformat.writes(fresh) == path.read_text(), "out of date: run python solutions/_build_sources.py"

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
        if meta["solution"]:
            assert c.cell_type == "code" and not meta["grade"] and not meta["locked"]
            assert "### BEGIN SOLUTION" in c.source and "### END SOLUTION" in c.source
            solutions.add(meta["grade_id"])
        if meta["grade"]:
            assert c.cell_type == "code" and meta["locked"] and not meta["solution"]
            assert meta["points"] > 0
            assert c.source.count("### BEGIN HIDDEN TESTS") == 1 and c.source.count("### END HIDDEN TESTS") == 1
            assert "from autograder.checks import check" in c.source
            graded[meta["grade_id"]] = meta["points"]
    expected = {f"test_{p}": pts for p, _, pts in cases.parts(assignment)}
    assert graded == pytest.approx(expected)
    assert solutions == {f.__name__ for f in reference.FUNCTIONS[assignment]}
    # the visible part of a test cell carries no hidden input
    for c in nb.cells:
        if c.metadata["nbgrader"]["grade"]:
            visible = c.source.split("### BEGIN HIDDEN TESTS")[0]
            hidden = c.source.split("### BEGIN HIDDEN TESTS")[1]
            part = c.metadata["nbgrader"]["grade_id"][len("test_"):]
            for case in cases.CASES[assignment]:
                if case["part"] == part:
                    where = visible if case["visible"] else hidden
                    assert case["args"] in where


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
        if not c.metadata["nbgrader"]["grade"]:
            continue
        assert "HIDDEN TESTS" not in c.source
        part = c.metadata["nbgrader"]["grade_id"][len("test_"):]
        mine = [k for k in cases.CASES[assignment] if k["part"] == part]
        shown = {k["args"] for k in mine if k["visible"]}
        for k in mine:
            if not k["visible"] and k["args"] not in shown:
                assert f"args=({k['args']},)" not in c.source, f"{part}: a hidden input leaked into the release"
    result = grade(assignment, ns)
    assert all(earned == 0 for earned, _, _ in result.values())
    assert all("NotImplementedError" in msg for _, _, failed in result.values() for msg in failed)


@pytest.fixture(scope="module")
def checks_path(tmp_path_factory):
    """A directory to put on the kernel's PYTHONPATH so ``from autograder.checks import check`` works."""
    if (ROOT / "autograder" / "checks.py").exists() and not os.environ.get("GRADING_USE_FAKE_CHECKS"):
        return None, "real"
    d = tmp_path_factory.mktemp("fakeautograder")
    (d / "autograder").mkdir()
    (d / "autograder" / "__init__.py").write_text("")
    (d / "autograder" / "checks.py").write_text(
        f"import sys\nsys.path.insert(0, {str(Path(__file__).resolve().parent)!r})\n"
        "from _fake_checks import check, part_score, evaluate  # noqa: F401\n")
    return d, "fake"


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
def test_notebooks_execute_with_full_marks(checks_path, tmp_path):
    """Every source notebook runs top to bottom (< 20 s each) and every test cell returns its points."""
    import asyncio

    extra, kind = checks_path
    env_path = os.pathsep.join([p for p in [str(extra) if extra else "", str(ROOT), os.environ.get("PYTHONPATH", "")] if p])
    old = {k: os.environ.get(k) for k in ("PYTHONPATH", "LESSON_CHECK_LOG", "AUTOGRADER_EMIT")}
    log = tmp_path / "checks.jsonl"
    os.environ["PYTHONPATH"] = env_path
    os.environ["LESSON_CHECK_LOG"] = str(log)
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
            if meta["grade"]:
                results = [o for o in c.outputs if o.output_type == "execute_result"]
                assert results, (assignment, meta["grade_id"], "test cell returned nothing")
                assert float(results[-1]["data"]["text/plain"]) == pytest.approx(meta["points"]), (
                    assignment, meta["grade_id"], c.outputs)
                assert not [o for o in c.outputs if "FAILED" in o.get("text", "")], (assignment, c.outputs)
    if kind == "fake":
        records = [json.loads(line) for line in log.read_text().splitlines()]
        assert len(records) == sum(len(v) for v in cases.CASES.values())
        assert all(r["passed"] for r in records)


# --------------------------------------------------------------------------------------------------
# other correct solutions also get full marks (the cases do not over-specify one implementation)
# --------------------------------------------------------------------------------------------------
ALTERNATIVES = {
    "ch01-error-metrics": {
        "rmse_per_axis": "def rmse_per_axis(truth, est):\n"
                         "    d = np.array(truth) - np.array(est)\n"
                         "    return np.sqrt((d * d).sum(axis=0) / len(d))\n",
        "aggregate_runs": "import statistics\n"
                          "def aggregate_runs(run_values, fail_threshold):\n"
                          "    v = list(run_values)\n"
                          "    return dict(median=statistics.median(v), mean=statistics.fmean(v), max=max(v),\n"
                          "                failures=sum(x > fail_threshold for x in v), note='extra keys are fine')\n",
        "angle_error": "def angle_error(truth, est):\n"
                       "    d = np.asarray(truth) - np.asarray(est)\n"
                       "    w = np.arctan2(np.sin(d), np.cos(d))\n"
                       "    return w\n",
    },
    "ch02-nees": {
        "nees": "def nees(e, P):\n"
                "    L = np.linalg.cholesky(P)\n"
                "    u = np.linalg.solve(L, e)\n"
                "    return u @ u\n",
        "nees_band": "def nees_band(dof, runs, confidence=0.95):\n"
                     "    d = stats.chi2(runs * dof)\n"
                     "    return np.array(d.interval(confidence)) / runs\n",
    },
    "ch03-nis": {
        "first_alarm": "def first_alarm(nis_values, m, window, confidence=0.95):\n"
                       "    lo, hi = stats.chi2.interval(confidence, window * m)\n"
                       "    for t in range(window - 1, len(nis_values)):\n"
                       "        s = sum(nis_values[t - window + 1:t + 1])\n"
                       "        if s < lo or s > hi:\n"
                       "            return t\n"
                       "    return -1\n",
        "gate_accepts": "def gate_accepts(nu, S, probability=0.99):\n"
                        "    q = nu @ np.linalg.solve(S, nu)\n"
                        "    return stats.chi2.cdf(q, len(nu)) <= probability\n",
    },
    "ch06-trajectories": {
        "umeyama_2d": "def umeyama_2d(gt, est):\n"
                      "    g = gt - gt.mean(0); e = est - est.mean(0)\n"
                      "    th = np.arctan2(np.sum(e[:, 0] * g[:, 1] - e[:, 1] * g[:, 0]), np.sum(e * g))\n"
                      "    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])\n"
                      "    return R, gt.mean(0) - R @ est.mean(0)\n",
    },
    "ch07-trials": {
        "wilson": "def wilson(k, n, confidence=0.95):\n"
                  "    z = stats.norm.isf((1 - confidence) / 2)\n"
                  "    p = k / n\n"
                  "    c = (k + z * z / 2) / (n + z * z)\n"
                  "    h = z * n ** 0.5 / (n + z * z) * (p * (1 - p) + z * z / (4 * n)) ** 0.5\n"
                  "    return [c - h, c + h]\n",
        "binomial_range": "def binomial_range(p, n, confidence=0.95):\n"
                          "    return tuple(stats.binom(n, p).interval(confidence))\n",
    },
}


@pytest.mark.parametrize("assignment", sorted(ALTERNATIVES))
def test_other_correct_implementations_score_full_marks(assignment):
    ns = notebook_namespace(assignment)
    for name, src in ALTERNATIVES[assignment].items():
        exec(src, ns)
    result = grade(assignment, ns)
    for part, (earned, possible, failed) in result.items():
        assert earned == possible, (part, failed)


def test_recorded_streams_alarm_after_the_fault_not_before():
    """The ch03 hidden streams test detection latency: no false alarm before the fault at step 250."""
    streams = [c for c in cases.CASES["ch03-nis"] if c["function"] == "first_alarm" and "chisquare" in c["args"]]
    assert len(streams) >= 2
    for c in streams:
        args, kwargs = cases.materialize(c)
        t = reference.first_alarm(*args, **kwargs)
        assert 250 <= t < 400, (c["args"], t)
        healthy = (args[0][:250],) + args[1:]
        assert reference.first_alarm(*healthy, **kwargs) == -1
