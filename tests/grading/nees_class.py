"""A realistic class of ch02-nees, graded once per test session (conftest ``nees_graded``): one
submission of each distinct case, and a repeat only where a test's claim needs one.

Built from the course's own material, not from made-up strings: correct submissions are the reference
solution and each legitimate alternative of ``solutions/ch02-nees/alternatives.py``; wrong ones replace
one function by each real mistake of ``solutions/ch02-nees/mistakes.py`` (student ``mis<i>``), or two
(:data:`TWO`); one is half done, one blank, one loops for ever (a waiting loop,
:data:`classroom.WAITING_LOOP`), one kills its kernel and one is not a notebook at all. The one repeat
(:data:`EXTRA`) makes "diagonal of P only" the class's most common misconception by a clear margin (3
students; the pairs bring three others to 2 and the rest have 1), so the report's ranking of
misconceptions by count is tested on different counts, not on a tie. With 9 misconceptions and 10
alternatives today the class holds 28 submissions, more than the report's ten slowest
(``report.SLOWEST``).

Each entry: ``{"nb": dict | str, "filename", "mistakes": [misconception names], "status": expected
status, "misconception": the one misconception (only for the single-misconception students
``mis<i>``, as tests/grading/test_classroom.py expects)}``.
"""
from __future__ import annotations

import classroom

NAME = "ch02-nees"
SOLUTIONS = classroom.REPO / "solutions"

#: how many more students reproduce a misconception alone (besides the one ``mis<i>`` of each): see the
#: module docstring
EXTRA = {"diagonal of P only": 1}
TWO = [("diagonal of P only", "single-run band for a campaign average"),
       ("whitening by standard deviations", "band not divided by runs")]


def build(spec) -> dict:
    """``{student: entry}``: one submission per case (see the module docstring)."""
    src = classroom.load(SOLUTIONS / NAME / f"{NAME}.ipynb")
    rel = classroom.load(classroom.REPO / "exercises" / NAME / f"{NAME}.ipynb")
    mis = {m.name: m for m in spec.mistakes}
    room = {}

    def add(student, nb, mistakes=(), status="graded", **extra):
        room[student] = {"nb": nb, "filename": f"{NAME}.ipynb", "mistakes": list(mistakes), "status": status,
                         **extra}

    def replaced(*names):
        nb = src
        for n in names:
            nb = classroom.with_source(nb, mis[n].replaces, mis[n].source)
        return nb

    add("reference", src)
    add("blank", rel)
    for i, m in enumerate(spec.mistakes):
        add(f"mis{i}", replaced(m.name), [m.name], misconception=m)
    k = 0

    def student():
        nonlocal k
        k += 1
        return f"s{k:03d}"

    for alt in spec.alternatives:                     # correct, written another way
        add(student(), classroom.with_source(src, alt.replaces, alt.source))
    for name, count in EXTRA.items():
        for _ in range(count):
            add(student(), replaced(name), [name])
    for pair in TWO:
        add(student(), replaced(*pair), list(pair))
    add(student(), classroom.with_source(rel, "nees", src_cell(src, "nees")), half=True)  # only nees done
    add(student(), classroom.with_source(src, "whiten", "def whiten(e, P):\n" + classroom.WAITING_LOOP),
        status="timed out", loops=True)
    add(student(), classroom.insert_after(src, "test_nees", "import os\nos._exit(1)\n"), status="kernel died")
    add(student(), '{"cells": [ {"cell_type": "code", "source": "oops"', status="invalid")
    return room


def src_cell(nb, grade_id) -> str:
    cell = next(c for c in nb["cells"] if classroom.gid(c) == grade_id)
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
