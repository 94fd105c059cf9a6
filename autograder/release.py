"""Release: nbgrader ``generate_assignment`` over the solutions, into a temporary course.

``python -m autograder release`` copies each ``solutions/<name>/<name>.ipynb`` into a temporary
course's ``source/``, runs nbgrader's GenerateAssignment through its Python API (solutions and hidden
tests stripped, checksums recorded) and copies ``release/<name>/<name>.ipynb`` to
``exercises/<name>/<name>.ipynb``. :func:`normalise` gives the JSON form that the up-to-date test
compares.
"""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from autograder import config as agconfig
from autograder.spec import assignments

REPO = Path(__file__).resolve().parents[1]


class ReleaseError(RuntimeError):
    pass


def build_course(course: Path, solutions_dir: Path, names, db_url: str | None = None):
    """Create an nbgrader course at ``course`` holding ``names`` and run generate_assignment on each.

    The gradebook is ``course/gradebook.db`` unless ``db_url`` names another one. Returns ``course``.
    """
    from nbgrader.apps import NbGraderAPI
    from traitlets.config import Config

    agconfig.ensure_tools_on_path()
    agconfig.quick_gradebook_version()
    course = Path(course)
    for name in names:
        src = Path(solutions_dir) / name / f"{name}.ipynb"
        dest = course / "source" / name
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copy(src, dest / f"{name}.ipynb")
    c = Config()
    c.CourseDirectory.root = str(course)
    c.CourseDirectory.db_url = db_url or f"sqlite:///{course / 'gradebook.db'}"
    agconfig.apply(c)
    api = NbGraderAPI(config=c)
    for name in names:
        res = api.generate_assignment(name, force=True, create=True)
        if not res.get("success"):
            raise ReleaseError(f"generate_assignment {name} failed:\n{res.get('log')}\n{res.get('error')}")
    return course


def normalise(nb: dict) -> str:
    """Canonical JSON of a notebook: sorted keys, no outputs/execution counts, no volatile metadata."""
    nb = json.loads(json.dumps(nb))
    for cell in nb.get("cells", []):
        if cell.get("cell_type") == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
        src = cell.get("source", "")
        cell["source"] = "".join(src) if isinstance(src, list) else src
    return json.dumps(nb, sort_keys=True, indent=1)


def generate(solutions_dir=None, names=None) -> dict:
    """``{name: release notebook dict}`` generated from ``solutions_dir`` (default: the repo's)."""
    solutions_dir = Path(solutions_dir or REPO / "solutions")
    names = list(names or assignments(solutions_dir))
    out = {}
    with tempfile.TemporaryDirectory(prefix="autograder-release-") as tmp:
        course = build_course(Path(tmp) / "course", solutions_dir, names)
        for name in names:
            out[name] = json.loads((course / "release" / name / f"{name}.ipynb").read_text())
    return out


def release(solutions_dir=None, exercises_dir=None, names=None) -> list[Path]:
    """Regenerate ``exercises_dir/<name>/<name>.ipynb`` for every assignment; returns the paths."""
    exercises_dir = Path(exercises_dir or REPO / "exercises")
    written = []
    for name, nb in generate(solutions_dir, names).items():
        dest = exercises_dir / name / f"{name}.ipynb"
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n")
        written.append(dest)
    return written


def stale(solutions_dir=None, exercises_dir=None, names=None) -> list[str]:
    """Names whose committed ``exercises/<name>/<name>.ipynb`` differs from a fresh release (or is missing)."""
    exercises_dir = Path(exercises_dir or REPO / "exercises")
    out = []
    for name, nb in generate(solutions_dir, names).items():
        path = exercises_dir / name / f"{name}.ipynb"
        if not path.is_file() or normalise(json.loads(path.read_text())) != normalise(nb):
            out.append(name)
    return out


def bundle(dest, exercises_dir=None, book_html=None) -> list[Path]:
    """Write the student bundle to ``dest``: the released notebooks (they carry their checks, so
    nothing else is needed to run them), the built book when given, and a README. Never
    ``solutions/``, the hidden cases or the grader. Returns the files written."""
    exercises_dir = Path(exercises_dir or REPO / "exercises")
    dest = Path(dest)
    if dest.exists() and any(dest.iterdir()):
        raise ReleaseError(f"bundle: {dest} exists and is not empty")
    written = []
    for nb in sorted(exercises_dir.glob("*/*.ipynb")):
        text = nb.read_text()
        if "BEGIN SOLUTION" in text or "BEGIN HIDDEN TESTS" in text or "Model answer and rubric" in text:
            raise ReleaseError(f"bundle: {nb} still holds solutions or hidden tests; run the release first")
        out = dest / "exercises" / nb.parent.name / nb.name
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        written.append(out)
    if book_html is not None and Path(book_html).is_dir():
        shutil.copytree(book_html, dest / "book")
        written.append(dest / "book")
    readme = dest / "README.md"
    readme.write_text(
        "# Evaluating State Estimators: exercises\n\n"
        "Open any notebook under `exercises/` in Jupyter (JupyterLab, VS Code, Colab, a hub). They need\n"
        "only numpy and scipy. Run the cells from the top: the *course checks* cell defines the checks,\n"
        "each test cell runs the lesson's worked examples and prints `visible k/n`; your\n"
        "instructor's grader adds hidden checks on other inputs. Submit the notebook under its name.\n"
        + ("\nThe book is in `book/index.html`.\n" if (dest / "book").exists() else ""))
    written.append(readme)
    return written
