"""Suite-wide settings and the test tiers.

Headless matplotlib; reproducible hypothesis runs on a shared, noisy machine; the one Chromium of
tests/browser.py; and every collected test put in a tier by what it uses (``make test-fast`` runs
``-m unit``, ``make test`` runs everything):

- ``browser``: a real Chromium (the ``browser`` fixture, the widget pages, JupyterLab);
- ``book``: the built site (the ``built_book`` fixture, which runs book/build.py);
- ``grading``: a grading batch, an executed notebook or nbgrader's course machinery (a ``*_graded`` batch
  fixture, ``grade_batch``, ``python -m autograder grade``, a Jupyter kernel through nbclient, nbgrader's
  generate_assignment through ``release``), found in the test's source and the sources of every fixture
  it uses;
- ``calibration``: statistical claims checked with many repetitions (marked in the test files);
- ``slow``: tests too slow for the fast tier: a Dask ``LocalCluster`` of worker processes, and SLOW below
  (by node id, measured);
- ``unit``: everything else: lessonkit, lessonkit check, the grader's rules and verdicts, the widgets'
  Python side, in this process.

The marks are kept honest at run time: a ``unit`` test that starts a sandbox (bwrap), a grading worker,
a Jupyter kernel or server, the book build or Playwright's browser driver fails with a message that
names the tier it belongs to.
"""
from __future__ import annotations

import ast
import functools
import inspect
import io
import os
import re
import subprocess
import textwrap
import tokenize
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import HealthCheck, settings

from book_build import start_book_build  # noqa: E402 - after the headless backend is set

# tests/browser.py: the one Chromium, static servers, widget pages; tests/lab_server.py: the one student lab
pytest_plugins = ["browser", "lab_server"]

# No per-example deadline: the machine is shared, and speed is measured by benchmarks/, not tests.
# derandomize keeps CI runs reproducible; the example budget keeps the suite fast.
settings.register_profile(
    "course",
    deadline=None,
    derandomize=True,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "course"))

TIERS = ("browser", "book", "grading", "calibration", "slow")

BROWSER_FIXTURES = {"browser", "browser_thread", "widget_page", "jupyterlab", "student_lab", "instructor_lab"}
BOOK_FIXTURES = {"built_book"}
# what in a test's (or one of its fixtures') source grades a batch or runs a notebook's kernel
GRADING_SOURCE = re.compile(
    r"\bgrade_batch\(|\"autograder\", \"grade\"|\bNotebookClient\b|\bnbclient\b|\bexecute_notebook\b"
    r"|\bKernelManager\b|\[\"unshare\""
    # nbgrader's course machinery (generate_assignment over the assignments): seconds per assignment
    r"|\bbuild_course\(|\brelease\.generate\(|\bNbGraderAPI\b"
    # the grader's worker processes
    r"|\bWorkerPool\(")
# a Dask cluster of worker processes (lessonkit's campaigns on a cluster): a few seconds to start, so slow
CLUSTER_SOURCE = re.compile(r"\bLocalCluster\(")
GRADING_FIXTURE_NAME = re.compile(r"_graded$")

# In-process tests that are the slowest of the unit tier (measured with --durations on the shared
# machine, 5 to 35 s each there): their claims are checked in `make test`, and `make test-fast` stays
# under a minute without them.
SLOW = {
    "tests/core/test_api.py::test_module_doctests[information]",
    "tests/core/test_harness.py::test_ukf_campaign_end_to_end_agrees_with_the_ekf_on_the_same_draws",
    "tests/core/test_harness.py::test_a_closed_scheduler_port_gives_a_clear_error",  # waits for a timeout
    "tests/book/test_ch05_numbers.py::test_from_scratch_harness_agrees_with_lessonkit",
    # these build the engineer's wheel with pip (a session fixture, ~4 s, charged to whichever runs first)
    "tests/check/test_packaging.py::test_requirements_base_numpy_scipy_and_a_lean_check_extra",
    "tests/check/test_packaging.py::test_the_grader_is_its_own_distribution_and_every_dependency_is_pinned",
    "tests/grading/test_solutions.py::test_released_notebook_hides_answers_and_scores_nothing",  # runs nbconvert
}
# ... and the unit-tier tests measured over 0.3 s each (tests/slow_tests.txt, written by
# tests/measure_tiers.py from a `make measure-tiers` run): fixtures that render PNGs, fuzz loops,
# process pools, the ten assignments' sweeps. Together they are most of the unit tier's time.
SLOW |= {line.strip() for line in (Path(__file__).with_name("slow_tests.txt")).read_text().splitlines()
         if line.strip() and not line.startswith("#")}


def code_of(src: str) -> str:
    """``src`` (a function's source) without its docstrings and comments: what it runs, so that a fixture
    whose docstring mentions nbclient is not taken for one that runs a notebook."""
    src = textwrap.dedent(src)
    lines = src.splitlines(keepends=True)
    try:
        tree = ast.parse(src)
    except SyntaxError:
        return src
    drop = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Module)) and body:
            first = body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
                drop.update(range(first.lineno - 1, first.end_lineno))
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type == tokenize.COMMENT:
            row, col = tok.start
            lines[row - 1] = lines[row - 1][:col] + "\n"
    return "".join(line for i, line in enumerate(lines) if i not in drop)


@functools.lru_cache(maxsize=None)
def _source_tiers(obj, depth=2) -> frozenset:
    """The tiers the code of ``obj`` (a test or fixture function; docstrings and comments left out) puts it
    in, with the code of the functions of its own module that it calls (``depth`` levels: a test's
    helpers)."""
    try:
        src = code_of(inspect.getsource(obj))
    except (OSError, TypeError):
        return frozenset()
    tiers = {t for t, rx in (("grading", GRADING_SOURCE), ("slow", CLUSTER_SOURCE)) if rx.search(src)}
    module = inspect.getmodule(obj)
    code = getattr(obj, "__code__", None)
    if depth and module is not None and code is not None:
        for name in code.co_names:
            helper = getattr(module, name, None)
            if inspect.isfunction(helper) and helper is not obj and helper.__module__ == module.__name__:
                tiers |= _source_tiers(helper, depth - 1)
    return frozenset(tiers)


def _fixture_functions(item):
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return
    for name in info.names_closure:
        for fixturedef in info.name2fixturedefs.get(name, ()):
            yield name, fixturedef.func


def tier_of(item) -> set[str]:
    """The tiers ``item`` belongs to (empty: unit)."""
    names = set(getattr(item, "fixturenames", ()))
    tiers = {m.name for m in item.iter_markers() if m.name in TIERS}
    if names & BROWSER_FIXTURES:
        tiers.add("browser")
    if names & BOOK_FIXTURES:
        tiers.add("book")
    tiers |= _source_tiers(getattr(item, "function", None))
    for name, func in _fixture_functions(item):
        if GRADING_FIXTURE_NAME.search(name):
            tiers.add("grading")
        tiers |= _source_tiers(func)
    if any(item.nodeid == s or item.nodeid.startswith(s + "[") for s in SLOW):
        tiers.add("slow")
    return tiers


# The grading modules whose tests share the session's classroom batches (tests/grading/conftest.py):
# under pytest-xdist they run on one worker, so each batch is graded once per run, not once per worker.
CLASSROOM_MODULES = {"test_classroom.py", "test_lms.py", "test_report.py", "test_cluster.py"}


# a module that starts a JupyterLab server for its tests (a minute on a loaded machine): one per run
LAB_SOURCE = re.compile(r"lab/start\.py|jupyter-lab|\bjupyterlab\b|ServerApp")


@functools.lru_cache(maxsize=None)
def _shares_a_server(path: Path) -> bool:
    """The module starts a Dask cluster or a JupyterLab server that its tests share."""
    src = path.read_text()
    return bool(CLUSTER_SOURCE.search(src) or LAB_SOURCE.search(src))


def xdist_group_of(item, tiers) -> str | None:
    """The pytest-xdist group of ``item`` under ``make test`` (``-n 2 --dist loadgroup``): a group's
    tests run on one worker, so a module- or session-scoped fixture behind them is built once.

    A test that names its own group keeps it (the page sweeps of tests/book group by page, so each
    page is loaded once); the tests of the run's one student JupyterLab are one group. A grading test,
    a browser test (one Chromium and one page fixture per module), or a test of a module that starts a
    Dask cluster or JupyterLab, is grouped with its module (the classroom modules, which share the
    session's graded batches, together); everything else (unit,
    book) is spread freely: the book build runs once in the background (tests/book_build.py)."""
    if item.get_closest_marker("xdist_group") is not None:
        return None
    if "student_lab" in getattr(item, "fixturenames", ()):
        return "student-lab"        # the run's one student JupyterLab (tests/lab_server.py)
    if not ({"grading", "browser"} & tiers) and not _shares_a_server(item.path):
        return None
    if item.path.name in CLASSROOM_MODULES:
        return "classroom"
    return f"{item.path.parent.name}/{item.path.name}"


# ---- the order of a run, and the book build in the background ------------------------------------------
# The grading groups (long, one worker each) are started first and the book tests last; the book build
# (book/build.py, minutes in a fresh clone) starts in the background as soon as the run's tests are
# known to include book tests, so both workers run other tests meanwhile; ``built_book`` waits for it.
_ORDER = {"grading": 0, "slow": 1, "calibration": 1, "unit": 2, "browser": 3, "book": 4}


def _rank(item) -> int:
    names = {m.name for m in item.iter_markers()}
    if "book" in names:
        return _ORDER["book"]
    return min((_ORDER[n] for n in names if n in _ORDER), default=_ORDER["unit"])


def _run_includes_the_book(config) -> bool:
    """The whole suite (no test paths, the default ``testpaths``) under a mark expression that admits the
    book tier: what ``make test`` runs, known before any worker has collected a test."""
    from _pytest.mark.expression import Expression

    if config.args_source is not pytest.Config.ArgsSource.TESTPATHS:
        return False
    expr = config.option.markexpr
    return not expr or Expression.compile(expr).evaluate(lambda name: name == "book")


def pytest_configure(config):
    """Under pytest-xdist, the controller starts the book build before its workers start: collecting the
    suite takes each worker some seconds, and the build (minutes in a fresh clone) is the run's longest
    single job. The run's id is fixed here so that the workers find the same build directory."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    if config.option.collectonly or not _run_includes_the_book(config):
        return
    if not config.option.testrunuid:
        import uuid

        config.option.testrunuid = uuid.uuid4().hex
    os.environ["PYTEST_XDIST_TESTRUNUID"] = config.option.testrunuid
    start_book_build()


def pytest_collection_finish(session):
    """After the -m/-k selection: start the book build when a selected test needs the built site."""
    if session.config.option.collectonly or not session.items:
        return
    if any(item.get_closest_marker("book") for item in session.items):
        start_book_build()


def pytest_collection_modifyitems(config, items):
    for item in items:
        tiers = tier_of(item)
        for t in sorted(tiers):
            item.add_marker(t)
        if not tiers:
            item.add_marker("unit")
        group = xdist_group_of(item, tiers)
        if group:
            item.add_marker(pytest.mark.xdist_group(group))
    items.sort(key=_rank)   # stable: within a rank, the collection order


# ---- the unit tier stays in this process -------------------------------------------------------------
def _refusal(args) -> str | None:
    argv = [str(a) for a in args] if isinstance(args, (list, tuple)) else str(args).split()
    text = " ".join(argv)
    base = [os.path.basename(a) for a in argv]
    if "bwrap" in base or "unshare" in base[:1]:
        return "a sandbox (bwrap / unshare): mark it grading"
    if "autograder.worker" in argv or re.search(r"-m autograder grade\b", text):
        return "a grading batch: mark it grading"
    if "ipykernel_launcher" in text or re.search(r"\bjupyter(-lab)?\b.*\blab\b", text):
        return "a Jupyter kernel or server: mark it grading (notebooks) or browser (JupyterLab)"
    if any(a.endswith(os.path.join("book", "build.py")) for a in argv):
        return "the book build: use the built_book fixture (tier book)"
    if "run-driver" in argv or "chromium" in base:
        return "a browser: use the browser fixture (tier browser)"
    return None


@pytest.fixture(autouse=True)
def _unit_stays_in_process(request, monkeypatch):
    if request.node.get_closest_marker("unit") is None:
        yield
        return
    real_init = subprocess.Popen.__init__

    def guarded(self, args, *a, **kw):
        why = _refusal(args)
        if why:
            raise RuntimeError(f"{request.node.nodeid} is in the unit tier but starts {why} (tests/conftest.py)")
        real_init(self, args, *a, **kw)

    monkeypatch.setattr(subprocess.Popen, "__init__", guarded)
    yield
