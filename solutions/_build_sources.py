"""Write the ten nbgrader source notebooks ``solutions/<assignment>/<assignment>.ipynb``.

Run from the repository root::

    .venv/bin/python solutions/_build_sources.py          # (re)write all ten
    .venv/bin/python solutions/_build_sources.py ch02-nees

Inputs, all beside this file: the prose of each assignment in ``<assignment>/<assignment>.md`` (its
introduction, then one section per part after a ``<!-- part: NAME -->`` marker), the reference
implementations in ``reference.py`` (each becomes a solution cell: signature and docstring stay, the
body is wrapped in ``### BEGIN SOLUTION`` / ``### END SOLUTION``) and the checks and hints in
``cases.py`` (and the assignment's dataset, ``cases.DATA_SOURCE``, as a locked cell). The locked helper cell and the test cells come from :mod:`autograder.cells` (the one
rulebook, copied in so that a downloaded notebook runs anywhere). Output is deterministic, so a test
can compare the committed notebooks with a fresh build. See REFERENCE.md for the contract.
"""
from __future__ import annotations

import ast
import inspect
import re
import sys
import textwrap
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))
if str(HERE.parent) not in sys.path:
    sys.path.insert(0, str(HERE.parent))

import cases  # noqa: E402
import reference  # noqa: E402
from autograder import cells as agcells  # noqa: E402

SETUP = "import math\n\nimport numpy as np\nfrom scipy import stats"

RULES = (
    "**How this works.** Fill in each function between the lines the notebook marks; keep its name and "
    "arguments. Use numpy and scipy; graded functions may not use `lessonkit` (the point is to build "
    "what it does), an explicit inverse (`np.linalg.inv`, `scipy.linalg.inv`, `pinv`: solve the system "
    "instead) or a library's ready-made Wilson interval. Run the *course checks* cell first (it needs "
    "only numpy, so this notebook works in any Jupyter). Each test cell runs the lesson's worked "
    "examples and prints `visible checks k/n`; the grader adds hidden checks on other inputs, so the "
    "function has to be right in general. After a failed check you get a question and the book section "
    "to reread. Return numbers, tuples, lists, dicts or strings as each docstring says (numpy scalars "
    "and arrays are fine)."
)

_MARK = re.compile(r"^<!-- (part|written): ([A-Za-z0-9_]+)(?: points=([0-9.]+))? -->[ \t]*$", re.M)
_RUBRIC = "<!-- rubric -->"


def prose(assignment):
    """``(introduction, {part: markdown}, {part: [written answers after it]})`` from the ``.md`` file.

    A written (manually graded) answer is ``<!-- written: NAME points=P -->``, its question, then
    ``<!-- rubric -->`` and the model answer with the marking rubric (the release removes it).
    """
    path = HERE / assignment / f"{assignment}.md"
    text = path.read_text()
    pieces = _MARK.split(text)
    intro, parts, written, last = pieces[0].strip(), {}, {}, None
    for kind, name, points, body in zip(pieces[1::4], pieces[2::4], pieces[3::4], pieces[4::4]):
        if kind == "part":
            if name in parts:
                raise ValueError(f"{path}: part {name!r} twice")
            parts[name], last = body.strip(), name
            continue
        if last is None or _RUBRIC not in body or not points:
            raise ValueError(f"{path}: written answer {name!r} needs a part before it, points= and a rubric")
        question, rubric = body.split(_RUBRIC, 1)
        written.setdefault(last, []).append({"name": name, "points": float(points),
                                             "question": question.strip(), "rubric": rubric.strip()})
    expected = [p for p, _, _ in cases.parts(assignment)]
    if list(parts) != expected:
        raise ValueError(f"{path}: parts {list(parts)} but the cases have {expected} (same order)")
    return intro, parts, written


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


def build_notebook(assignment):
    nb = nbformat.v4.new_notebook()
    nb.metadata = {
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    }
    intro, texts, written = prose(assignment)
    cells = [nbformat.v4.new_markdown_cell(intro + "\n\n" + RULES, metadata=_meta("intro"))]
    cells.append(nbformat.v4.new_code_cell(SETUP, metadata=_meta("setup")))
    helper = nbformat.v4.new_code_cell(agcells.helper_cell(cases.hints(assignment)),
                                       metadata=_meta(agcells.HELPER_ID))
    helper.metadata["jupyter"] = {"source_hidden": True}
    cells.append(helper)
    if assignment in cases.DATA_SOURCE:  # the data this assignment hands over (locked: the checks use it)
        cells.append(nbformat.v4.new_code_cell(
            "# The data of this assignment (locked; the checks below use these names). Look at it before you\n"
            "# start: plot it, average it, compare it.\n" + cases.DATA_SOURCE[assignment], metadata=_meta("data")))
    defined = set()
    for k, (part, function, points) in enumerate(cases.parts(assignment), 1):
        text = texts[part]
        if text.startswith("## "):
            text = f"## Part {k} - " + text[3:]
        cells.append(nbformat.v4.new_markdown_cell(text, metadata=_meta(f"explain_{part}")))
        if function not in defined:
            defined.add(function)
            cells.append(nbformat.v4.new_code_cell(solution_source(reference.REFERENCE[function]),
                                                   metadata=_meta(function, solution=True, locked=False)))
        mine = [c for c in cases.CASES[assignment] if c["part"] == part]
        cells.append(nbformat.v4.new_code_cell(agcells.test_cell(assignment, part, points, mine),
                                               metadata=_meta(f"test_{part}", grade=True, locked=True,
                                                              points=points)))
        for w in written.get(part, []):
            cells.append(nbformat.v4.new_markdown_cell(
                f"### Written answer ({w['points']:g} points, graded by your instructor)\n\n{w['question']}",
                metadata=_meta(f"ask_{w['name']}")))
            cells.append(nbformat.v4.new_markdown_cell(
                "**Model answer and rubric** (instructors only: the release replaces this cell with an empty "
                "answer).\n\n" + w["rubric"],
                metadata=_meta(f"written_{w['name']}", grade=True, solution=True, locked=False,
                               points=w["points"])))
    missing = [f.__name__ for f in reference.FUNCTIONS[assignment] if f.__name__ not in defined]
    if missing:
        raise ValueError(f"{assignment}: functions without a part: {missing}")
    # stable cell ids (nbformat 4.5) so rebuilding gives identical files
    for i, cell in enumerate(cells):
        cell["id"] = f"{assignment}-{i:02d}"
    nb.cells = cells
    return nb


def write(assignment):
    path = HERE / assignment / f"{assignment}.ipynb"
    path.parent.mkdir(parents=True, exist_ok=True)
    nb = build_notebook(assignment)
    nbformat.validate(nb)
    path.write_text(nbformat.writes(nb))
    return path


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or cases.ASSIGNMENTS
    for name in names:
        print(write(name).relative_to(HERE.parent))


if __name__ == "__main__":
    main()
