"""The students' start page, ``exercises/START.ipynb``: the exercises in course order, each with its
chapter's page on the course website and its chapter as a live notebook, and how the checks, the hints
and nbgrader's Validate button work. Written from the course manifest (course.toml)::

    python -m autograder.start            # rewrite exercises/START.ipynb
    python -m autograder.start --check    # exit 1 when exercises/START.ipynb is out of date

A notebook of markdown cells rather than a .md file: in the student lab every .md opens as a Jupytext
notebook (the chapters), and a plain .md would ask for a kernel and be rewritten with a Jupytext header
on save; a notebook opens the same way in JupyterLab, VS Code or Colab. ``make lab`` opens JupyterLab on
it; ``python -m autograder bundle`` writes a copy whose links point into the bundle.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from autograder.course import REPO, load

START = REPO / "exercises" / "START.ipynb"
#: where the built book is read in a clone: `make book`, then `make serve` serves it here
LOCAL_SITE = "http://127.0.0.1:8000/"


def _title(chapter) -> str:
    """The chapter's title: the first ``# `` heading of book/<page>.md (the page name without it)."""
    path = REPO / "book" / f"{chapter.page}.md"
    if path.is_file():
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.startswith("# "):
                return line[2:].strip()
    return chapter.page


def render(site: str | None = LOCAL_SITE, chapters_live: str | None = "../book/", book_note: str | None = None,
           exercises: str = "") -> list[str]:
    """The start page's markdown, one string per cell (split at its ``## `` sections).

    ``site``: the URL or relative folder of the built book (a chapter is ``<site><page>.html``; None:
    the chapters' titles without a link); ``chapters_live``: the relative folder of the chapters'
    sources (``<page>.md``, opened as live notebooks; None: no such links); ``book_note``: how to read
    the book; ``exercises``: the exercises' folder relative to the page ("" when beside them)."""
    if site is not None and not site.endswith("/"):
        raise ValueError(f"site: expected a URL or folder ending in '/', got {site!r}")
    course = load()
    rows = []
    for chapter in course.chapters:
        for assignment in chapter.assignments:
            live = f" · [live notebook]({chapters_live}{chapter.page}.md)" if chapters_live and chapter.page else ""
            title = f"[{_title(chapter)}]({site}{chapter.page}.html)" if site is not None else _title(chapter)
            page = f"{title}{live}" if chapter.page else "(no page yet)"
            rows.append(f"| {len(rows) + 1} | [{assignment}]({exercises}{assignment}/{assignment}.ipynb) | {page} |")
    book_note = book_note or (
        f"The links go to the course website as `make serve` shows it on your machine ({site}, after "
        "`make book`); your instructor may give you its public address instead. The *live notebook* links "
        "open the chapter itself in JupyterLab: run its cells and its widgets are live.")
    text = "\n".join([
        "# Start here: the exercises of *Evaluating State Estimators*",
        "",
        "One exercise per chapter, in the order of the book. Read the chapter first (its worked examples",
        "are the exercise's visible checks), then open the exercise's notebook.",
        "",
        "| # | Exercise | Chapter |",
        "| --- | --- | --- |",
        *rows,
        "",
        book_note,
        "",
        "## How an exercise works",
        "",
        "1. **Run the notebook from the top** (Run > Run All Cells, or Shift+Enter cell by cell). The",
        "   collapsed *course checks* cell near the top defines the checks: run it before the test cells.",
        "2. **Write each function** where it says `YOUR CODE HERE` (delete the `raise NotImplementedError()`",
        "   line); keep its name and its arguments. numpy and scipy are allowed; the course library's own",
        "   version of the function you are writing is not (nor `np.linalg.inv` where the part asks for a",
        "   solve).",
        "3. **Run the part's test cell.** It prints how many of the part's *visible checks* pass (the",
        "   chapter's worked examples, with the values you can compare against) and the points the part",
        "   is worth at grading.",
        "4. **Read the hint.** When a check fails, the test cell asks a question about the mistake it",
        "   suspects and names the section of the book to reread: it does not give the answer.",
        "5. **Written answers** go in the cells marked for them, in your own words; they are marked by",
        "   hand with the rubric your instructor uses.",
        "",
        "## What \"hidden checks run at grading\" means",
        "",
        "Your notebook shows only the visible checks. When you submit, the grader reruns your functions on",
        "other inputs you have not seen (other sizes, other numbers, other data sets for the parts where you",
        "decide from data) and scores every part from those too. A function that works for the worked",
        "examples only, or that returns the visible answers without computing them, passes the visible",
        "checks and loses the hidden ones. Correct work by any legitimate method earns full marks.",
        "",
        "## Validate before you submit",
        "",
        "The notebook's toolbar has nbgrader's **Validate** button: it runs the whole saved notebook in a",
        "fresh kernel, from the top, and tells you which test cells do not pass yet. Save, then press it",
        "before you submit: a notebook that works only because of a cell run out of order, or deleted,",
        "fails here. Validate runs the visible checks only; the hidden ones still run at grading.",
        "",
        "Submit the notebook under its own name (`chNN-name.ipynb`), as your instructor asks.",
    ])
    cells, current = [], []
    for line in text.splitlines():
        if line.startswith("## ") and current:
            cells.append("\n".join(current).strip())
            current = []
        current.append(line)
    return cells + ["\n".join(current).strip()]


def notebook_json(cells) -> str:
    """The start page as notebook JSON (fixed cell ids, so a rewrite of the same text is the same file)."""
    nb = {"cells": [{"cell_type": "markdown", "id": f"start-{i}", "metadata": {}, "source": src}
                    for i, src in enumerate(cells)],
          "metadata": {"kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
                       "language_info": {"name": "python"}},
          "nbformat": 4, "nbformat_minor": 5}
    return json.dumps(nb, indent=1, ensure_ascii=False) + "\n"


def write(path: Path = START, **kwargs) -> Path:
    """Write the start page (``render``'s ``kwargs``) to ``path``."""
    path.write_text(notebook_json(render(**kwargs)), encoding="utf-8")
    return path


def stale(path: Path = START) -> bool:
    """True when ``path``'s cells are not the start page's text. Compared cell by cell, not byte for
    byte: JupyterLab rewrites a notebook it saves (the kernel's language_info, sources as lists of
    lines), and a start page a student's lab saved is still up to date."""
    try:
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    except (OSError, ValueError, KeyError):
        return True
    have = [(c.get("cell_type"), "".join(c.get("source", ""))) for c in cells]
    return have != [("markdown", src) for src in render()]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m autograder.start", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="only report whether exercises/START.ipynb is out of date")
    args = ap.parse_args(argv)
    if args.check:
        if stale():
            print("out of date: exercises/START.ipynb (run: python -m autograder.start)")
            return 1
        return 0
    print(f"wrote {write()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
