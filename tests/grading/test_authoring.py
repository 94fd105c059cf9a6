"""The records an author writes (Part, Case, Mistake, Alternative), the decorators, the notebook's
namespace and the one way a solution file is imported (fast, no kernels)."""
import dataclasses
import shutil
import sys
from pathlib import Path

import pytest

from autograder import authoring
from autograder.authoring import SETUP, Alternative, Case, Mistake, Part, chapter, run_cells
from autograder.spec import SOLUTIONS, load_spec, module_name, solution_module

REPO = Path(__file__).resolve().parents[2]


def test_records_validate_what_an_author_writes():
    Part("nees", "nees", tol=1e-9, question="Does it use P's off-diagonal terms?", where=chapter(2, "The statistic"))
    bad_parts = [dict(tol=0.0), dict(tol=float("nan")), dict(question="Use P."), dict(where=""), dict(name="a b")]
    for bad in bad_parts:
        kw = dict(name="nees", function="nees", tol=1e-9, question="Why?", where="there") | bad
        with pytest.raises(ValueError, match="Part"):
            Part(**kw)
    Case("nees", "np.eye(2)", 1.0, visible=True, published=5.0)
    with pytest.raises(ValueError, match="published figure"):
        Case("nees", "np.eye(2)", 1.0, visible=True)
    with pytest.raises(ValueError, match="publishes nothing"):
        Case("nees", "np.eye(2)", 1.0, published=5.0)
    with pytest.raises(ValueError, match="points"):
        Case("nees", "np.eye(2)", 0)
    with pytest.raises(ValueError, match="args must be Python source"):
        Case("nees", (1, 2), 1.0)
    with pytest.raises(ValueError, match="question"):
        Case("nees", "1", 1.0, question="no question mark")
    with pytest.raises(ValueError, match="loses"):
        Mistake("m", "f", "def f():\n    return 1\n", loses="f")
    with pytest.raises(ValueError, match="define g"):
        Mistake("m", "g", "def f():\n    return 1\n", loses=("f",))
    with pytest.raises(SyntaxError):
        Alternative("a", "f", "def f(:\n")
    with pytest.raises(ValueError, match="chapter"):
        chapter("6", "ATE")
    with pytest.raises(dataclasses.FrozenInstanceError):
        Part("p", "f", 1e-6, "Why?", "there").tol = 1.0


def test_decorators_register_the_functions_source_in_their_module():
    src = ("from autograder.authoring import legit, wrong\n\n\n"
           "@wrong('off by one', loses=['f'])\ndef f(x):\n    return x + 1\n\n\n"
           "@legit('twice as a sum')\ndef f(x):  # noqa: F811\n    return x + x\n")
    ns = run_cells([src])   # a module whose source inspect can read
    (m,), (a,) = ns["MISTAKES"], ns["ALTERNATIVES"]
    assert (m.name, m.replaces, m.loses) == ("off by one", "f", ("f",)) and m.source.startswith("def f(x):")
    assert "@" not in m.source and a.name == "f: twice as a sum" and "x + x" in a.source


def test_the_notebooks_namespace_is_the_setup_cell_then_the_cells():
    ns = run_cells(["def f(x):\n    return float(np.sqrt(x))\n", "def g(x):\n    return f(x) + 1\n"])
    assert ns["g"](4.0) == 3.0 and {"np", "stats", "math"} <= set(ns)
    run_cells(["def f(x):\n    return 0.0\n"], ns)     # a later cell redefines f: g calls the new one
    assert ns["g"](4.0) == 1.0
    import inspect

    assert inspect.getsource(ns["f"]) == "def f(x):\n    return 0.0\n"
    assert SETUP.splitlines()[0] == "import math"


def test_a_solution_file_has_one_module_name_and_reloads_when_it_changes(tmp_path):
    assert module_name(SOLUTIONS, "ch06-trajectories", "reference") == "solutions.ch06_trajectories.reference"
    mod = solution_module(SOLUTIONS, "ch06-trajectories", "reference")
    assert sys.modules["solutions.ch06_trajectories.reference"] is mod
    assert solution_module(SOLUTIONS, "ch06-trajectories", "reference") is mod
    assert load_spec(SOLUTIONS, "ch06-trajectories").reference["ate"] is mod.ate   # the grader's, the same module
    copy = tmp_path / "solutions"
    shutil.copytree(SOLUTIONS / "ch02-nees", copy / "ch02-nees")
    other = solution_module(copy, "ch02-nees", "cases")
    assert other.__name__ != "solutions.ch02_nees.cases" and other.__name__.endswith(".ch02_nees.cases")
    path = copy / "ch02-nees" / "cases.py"
    path.write_text(path.read_text().replace("tol=1e-09", "tol=2e-09", 1))
    import os

    os.utime(path, ns=(path.stat().st_mtime_ns + 10**9,) * 2)
    assert solution_module(copy, "ch02-nees", "cases") is not other
    assert load_spec(copy, "ch02-nees").parts["nees"].tol == 2e-9
    with pytest.raises(ValueError, match="has no mistakes.py|no assignment"):
        solution_module(copy, "ch99-none", "mistakes")
    with pytest.raises(ValueError, match="module name"):
        solution_module(copy, "ch02-nees", "../x")


def test_the_loader_refuses_inconsistent_folders(tmp_path):
    root = tmp_path / "solutions"
    shutil.copytree(SOLUTIONS / "ch02-nees", root / "ch02-nees")
    cases = root / "ch02-nees" / "cases.py"
    text = cases.read_text()
    cases.write_text(text + "\nCASES.append(Case('no_such_part', '1', 1.0))\n")
    with pytest.raises(ValueError, match="no_such_part"):
        load_spec(root, "ch02-nees")
    cases.write_text(text)
    mistakes = root / "ch02-nees" / "mistakes.py"
    mistakes.write_text(mistakes.read_text().replace('loses=["nees"]', 'loses=["nees", "nowhere"]', 1))
    with pytest.raises(ValueError, match="nowhere"):
        load_spec(root, "ch02-nees")
    with pytest.raises(ValueError, match="no assignment"):
        load_spec(root, "ch02-none")
    assert authoring.exact_array([0.1, 2]) == "np.array([0.1, 2.0])"
    assert authoring.rounded_array([0.123456, 2]) == "np.array([0.1235, 2])"
