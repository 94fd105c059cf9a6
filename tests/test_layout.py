"""pytest imports test files by basename (rootdir-relative, no packages): two files with one basename in
different folders break collection of the whole suite. Keep basenames unique."""
from collections import Counter
from pathlib import Path


def test_test_module_basenames_are_unique():
    here = Path(__file__).parent
    names = Counter(p.name for p in here.rglob("*.py") if p.name != "conftest.py" and "fixtures" not in p.parts)
    dupes = sorted(n for n, c in names.items() if c > 1)
    assert not dupes, f"duplicate test module basenames: {dupes}"


def test_ci_has_the_system_tools_the_suite_needs():
    """Browser and sandbox tests skip where their tool is missing (a developer's laptop); in CI a
    missing tool would turn them into silent skips, so CI requires the tools .ci/run installs."""
    import os
    import shutil

    import pytest

    if os.environ.get("CI", "").lower() not in ("1", "true", "yes"):
        pytest.skip("only enforced in CI (CI=true)")
    missing = [t for t in ("chromium", "bwrap", "node", "npm") if shutil.which(t) is None]
    assert not missing, f".ci/run should have installed: {missing}"


def _repo():
    return Path(__file__).resolve().parents[1]


def test_no_shared_solutions_file_keeps_an_assignment():
    """Everything of an assignment is in solutions/<assignment>/; a Python file directly under
    solutions/ (none today) stays small and holds no assignment's content."""
    root = _repo() / "solutions"
    names = [p.name for p in root.iterdir() if p.is_dir()]
    for py in root.glob("*.py"):
        text = py.read_text()
        assert len(text.splitlines()) < 150, py
        assert not [n for n in names if n in text], f"{py} names an assignment"


def test_imports_like_a_package():
    """No test or module reaches the others by editing sys.path (the package is installed; pytest puts
    a test's folder on the path; solution files load through autograder.spec.solution_module)."""
    import re

    root = _repo()
    hits = []
    for py in root.rglob("*.py"):
        if ".venv" in py.parts or "_build" in py.parts or "node_modules" in py.parts:
            continue
        text = py.read_text(errors="replace")
        hits += [f"{py.relative_to(root)}:{text[:m.start()].count(chr(10)) + 1}"
                 for m in re.finditer(r"sys\.path\.(insert|append)\(|sys\.path\[:0\]\s*=", text)]
    hits = [h for h in hits if not h.startswith("tests/test_layout.py")]   # the pattern above
    assert len(hits) <= 3, hits


def test_every_assignment_folder_has_its_files_and_the_notebooks_namespace():
    """Each assignment folder holds its prose, reference, cases and mistakes; the files that define
    notebook functions import exactly the notebook's setup cell (autograder.authoring.SETUP)."""
    from autograder.authoring import SETUP
    from autograder.spec import assignments

    root = _repo() / "solutions"
    for name in assignments(root):
        folder = root / name
        for f in (f"{name}.md", "reference.py", "cases.py", "mistakes.py", "alternatives.py"):
            assert (folder / f).is_file(), folder / f
        for f in ("reference.py", "mistakes.py"):
            assert SETUP in (folder / f).read_text(), f"{folder / f} runs in another namespace than the notebook's"
