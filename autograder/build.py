"""Write the nbgrader source notebooks ``solutions/<assignment>/<assignment>.ipynb``.

``python -m autograder release`` runs this first; on its own::

    .venv/bin/python -m autograder.build               # (re)write every assignment's source notebook
    .venv/bin/python -m autograder.build ch02-nees

Inputs, all in the assignment's folder: the prose in ``<assignment>.md`` (its introduction, then one
section per part after a ``<!-- part: NAME -->`` marker, and written answers after
``<!-- written: NAME points=P -->``), the reference implementation in ``reference.py`` (each function
becomes a solution cell: signature and docstring stay, the body is wrapped in ``### BEGIN SOLUTION`` /
``### END SOLUTION``) and the checks in ``cases.py`` (and its ``DATA``, as a locked cell). The setup
cell is :data:`autograder.authoring.SETUP`; the locked helper cell and the test cells come from
:mod:`autograder.cells` (the one rulebook, copied in so that a downloaded notebook runs anywhere).
Output is deterministic, so a test can compare the committed notebooks with a fresh build.
"""
from __future__ import annotations

import ast
import inspect
import re
import sys
import textwrap
from pathlib import Path

import nbformat

from autograder import cells as agcells
from autograder.authoring import SETUP
from autograder.spec import SOLUTIONS, assignments, load_spec

RULES = (
    "**How this works.** Fill in each function between the lines the notebook marks; keep its name and "
    "arguments. Use numpy and scipy; graded functions may not use `lessonkit` (the point is to build "
    "what it does), an explicit inverse (`np.linalg.inv`, `scipy.linalg.inv`, `pinv`: solve the system "
    "instead) or a library's ready-made Wilson interval. Run the *course checks* cell first (it needs "
    "only numpy, so this notebook works in any Jupyter). Each test cell runs the lesson's worked "
    "examples and prints `visible k/n` and the part's points; the grader adds hidden checks on other "
    "inputs, so the function has to be right in general. A failed check says how it failed; after a "
    "wrong value you get a question and the book section to reread. A part that is right on top of your "
    "own earlier answer keeps its points (error carried forward). Return numbers, tuples, lists, dicts "
    "or strings as each docstring says (numpy scalars and arrays are fine)."
)

_MARK = re.compile(r"^<!-- (part|written): ([A-Za-z0-9_]+)(?: points=([0-9.]+))? -->[ \t]*$", re.M)
_RUBRIC = "<!-- rubric -->"


def prose(folder, expected):
    """``(introduction, {part: markdown}, {part: [written answers after it]})`` from the ``.md`` file;
    its parts must be ``expected`` (the part names of ``cases.py``, same order).

    A written (manually graded) answer is ``<!-- written: NAME points=P -->``, its question, then
    ``<!-- rubric -->`` and the model answer with the marking rubric (the release removes it).
    """
    path = Path(folder) / f"{Path(folder).name}.md"
    pieces = _MARK.split(path.read_text())
    intro, texts, written, last = pieces[0].strip(), {}, {}, None
    for kind, name, points, body in zip(pieces[1::4], pieces[2::4], pieces[3::4], pieces[4::4]):
        if kind == "part":
            if name in texts:
                raise ValueError(f"{path}: part {name!r} twice")
            texts[name], last = body.strip(), name
            continue
        if last is None or _RUBRIC not in body or not points:
            raise ValueError(f"{path}: written answer {name!r} needs a part before it, points= and a rubric")
        question, rubric = body.split(_RUBRIC, 1)
        written.setdefault(last, []).append({"name": name, "points": float(points),
                                             "question": question.strip(), "rubric": rubric.strip()})
    if list(texts) != list(expected):
        raise ValueError(f"{path}: parts {list(texts)} but the cases have {list(expected)} (same order)")
    return intro, texts, written


# --------------------------------------------------------------------------------------------------
def _meta(grade_id, *, grade=False, solution=False, locked=True, points=None):
    meta = {"grade": grade, "grade_id": grade_id, "locked": locked, "schema_version": 3, "solution": solution,
            "task": False}
    if points is not None:
        meta["points"] = points
    return {"nbgrader": meta}


def solution_source(fn):
    """The function's source with its body (after the docstring) between the solution markers."""
    src = textwrap.dedent(inspect.getsource(fn))
    node = ast.parse(src).body[0]
    body = node.body
    has_doc = isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant)
    first = body[1] if has_doc else body[0]
    lines = src.rstrip("\n").split("\n")
    start = first.lineno - 1
    indent = " " * first.col_offset
    out = lines[:start] + [f"{indent}### BEGIN SOLUTION"] + lines[start:] + [f"{indent}### END SOLUTION"]
    return "\n".join(out)


def build_notebook(assignment, solutions_dir=None):
    """The source notebook of ``assignment`` (an ``nbformat`` node), from its folder."""
    spec = load_spec(solutions_dir, assignment, need_notebook=False)
    nb = nbformat.v4.new_notebook()
    nb.metadata = {
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    }
    intro, texts, written = prose(spec.folder, spec.parts)
    cells = [nbformat.v4.new_markdown_cell(intro + "\n\n" + RULES, metadata=_meta("intro"))]
    cells.append(nbformat.v4.new_code_cell(SETUP, metadata=_meta("setup")))
    helper = nbformat.v4.new_code_cell(agcells.helper_cell(spec.hints()), metadata=_meta(agcells.HELPER_ID))
    helper.metadata["jupyter"] = {"source_hidden": True}
    cells.append(helper)
    if spec.data:  # the data this assignment hands over (locked: the checks use it)
        cells.append(nbformat.v4.new_code_cell(
            "# The data of this assignment (locked; the checks below use these names). Look at it before you\n"
            "# start: plot it, average it, compare it.\n" + spec.data, metadata=_meta("data")))
    defined = set()
    for k, part in enumerate(spec.parts.values(), 1):
        text = texts[part.name]
        if text.startswith("## "):
            text = f"## Part {k} - " + text[3:]
        cells.append(nbformat.v4.new_markdown_cell(text, metadata=_meta(f"explain_{part.name}")))
        if part.function not in defined:
            defined.add(part.function)
            cells.append(nbformat.v4.new_code_cell(solution_source(spec.reference[part.function]),
                                                   metadata=_meta(part.function, solution=True, locked=False)))
        cells.append(nbformat.v4.new_code_cell(agcells.test_cell(part), metadata=_meta(
            part.grade_id, grade=True, locked=True, points=part.points)))
        for w in written.get(part.name, []):
            cells.append(nbformat.v4.new_markdown_cell(
                f"### Written answer ({w['points']:g} points, graded by your instructor)\n\n{w['question']}",
                metadata=_meta(f"ask_{w['name']}")))
            cells.append(nbformat.v4.new_markdown_cell(
                "**Model answer and rubric** (instructors only: the release replaces this cell with an empty "
                "answer).\n\n" + w["rubric"],
                metadata=_meta(f"written_{w['name']}", grade=True, solution=True, locked=False,
                               points=w["points"])))
    missing = [f for f in spec.functions if f not in defined]
    if missing:
        raise ValueError(f"{assignment}: functions without a part: {missing}")
    # stable cell ids (nbformat 4.5) so rebuilding gives identical files
    for i, cell in enumerate(cells):
        cell["id"] = f"{assignment}-{i:02d}"
    nb.cells = cells
    return nb


def write(assignment, solutions_dir=None) -> Path:
    """Write (or rewrite) ``<solutions_dir>/<assignment>/<assignment>.ipynb``; returns its path."""
    path = Path(solutions_dir or SOLUTIONS) / assignment / f"{assignment}.ipynb"
    nb = build_notebook(assignment, solutions_dir)
    nbformat.validate(nb)
    text = nbformat.writes(nb)
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path


def stale(solutions_dir=None, names=None) -> list:
    """Assignments whose committed source notebook differs from a fresh build (or is missing)."""
    root = Path(solutions_dir or SOLUTIONS)
    out = []
    for name in names or assignments(root):
        path = root / name / f"{name}.ipynb"
        if not path.is_file() or path.read_text() != nbformat.writes(build_notebook(name, root)):
            out.append(name)
    return out


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or assignments()
    for name in names:
        print(write(name))


if __name__ == "__main__":
    main()
