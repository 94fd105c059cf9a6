"""A realistic class of 40 submissions of ch02-nees, graded once per test session (conftest ``nees_graded``).

Built from the course's own material, not from made-up strings: correct submissions are the reference
solution or the legitimate alternatives of ``solutions/ch02-nees/alternatives.py``; wrong ones replace
one or two functions by the real mistakes of ``solutions/ch02-nees/mistakes.py``; a few are half done,
blank, loop for ever, kill their kernel or are not notebooks at all.

Each entry: ``{"nb": dict | str, "filename", "mistakes": [misconception names], "status": expected
status, "misconception": the one misconception (only for the single-misconception students
``mis<i>``, as tests/grading/test_classroom.py expects)}``.
"""
from __future__ import annotations

import classroom

NAME = "ch02-nees"
SOLUTIONS = classroom.REPO / "solutions"

#: how many students reproduce each misconception alone (besides the one ``mis<i>`` of each)
#: (ch02's judgment parts of issue 22 brought six more mistakes and alternatives, each with its own student:
#: the repeats are fewer, so the class stays at 40)
EXTRA = {"diagonal of P only": 2, "whitening by standard deviations": 1, "band not divided by runs": 2,
         "single-run band for a campaign average": 2, "explicit inverse": 1}
TWO = [("diagonal of P only", "single-run band for a campaign average"),
       ("whitening by standard deviations", "band not divided by runs")]


def build(spec) -> dict:
    """``{student: entry}``: 40 submissions (see the module docstring)."""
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
    for _ in range(4):
        add(student(), src)
    for name, count in EXTRA.items():
        for _ in range(count):
            add(student(), replaced(name), [name])
    for pair in TWO:
        add(student(), replaced(*pair), list(pair))
    add(student(), rel)                                # a second blank
    add(student(), classroom.with_source(rel, "nees", src_cell(src, "nees")), half=True)  # only nees done
    add(student(), classroom.with_source(src, "whiten", "def whiten(e, P):\n    while True:\n        pass\n"),
        status="timed out", loops=True)
    add(student(), classroom.insert_after(src, "test_nees", "import os\nos._exit(1)\n"), status="kernel died")
    add(student(), '{"cells": [ {"cell_type": "code", "source": "oops"', status="invalid")
    assert len(room) == 40, len(room)
    return room


def src_cell(nb, grade_id) -> str:
    cell = next(c for c in nb["cells"] if classroom.gid(c) == grade_id)
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
