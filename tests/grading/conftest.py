"""Session fixtures: each classroom is graded ONCE, in one batch (--jobs 2), then many tests read it."""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest

import classroom

HERE = Path(__file__).resolve().parent

REPO = HERE.parents[1]


def _home_file():
    home = Path.home()
    for p in sorted(home.iterdir()) if home.is_dir() else []:
        if p.is_file() and os.access(p, os.R_OK):
            return p
    return None


@pytest.fixture(scope="session")
def tiny_graded(tmp_path_factory):
    """The hostile classroom of the tiny assignment, graded in one batch with the sandbox on."""
    from autograder.grade import GradeOptions, grade_batch

    root = tmp_path_factory.mktemp("tiny-classroom")
    subs, out = root / "submissions", root / "out"
    other_student = subs / "reference" / classroom.NAME / f"{classroom.NAME}.ipynb"
    gradebook_file = out / "gradebook.db"
    reads = [REPO / "solutions" / "ch02-nees" / "reference.py", classroom.TINY / classroom.NAME / "reference.py",
             other_student, gradebook_file]
    home_file = _home_file()
    if home_file:
        reads.append(home_file)
    writes = [REPO, subs, out, Path("/tmp"), Path("/var/tmp"), Path.home()]
    room = classroom.tiny_classroom(reads, writes)
    classroom.write_classroom(room, subs)
    results = grade_batch(subs, classroom.NAME, out / "grades.csv",
                          GradeOptions(jobs=2, timeout=8, solutions=classroom.TINY, json_out=out / "results.json",
                                       progress=False))
    with open(out / "grades.csv", newline="") as f:
        rows = {r["student_id"]: r for r in csv.DictReader(f)}
    return {"room": room, "results": {r.student: r for r in results}, "rows": rows, "out": out,
            "subs": subs, "reads": reads, "writes": writes, "db": f"sqlite:///{gradebook_file}",
            "json": json.loads((out / "results.json").read_text())}


@pytest.fixture(scope="session")
def nees_graded(tmp_path_factory):
    """A realistic class of a real assignment (ch02-nees, tests/grading/nees_class.py): the reference,
    every alternative, a blank, every misconception alone and some in pairs, an endless loop, a dead
    kernel and a broken file; graded once, with the sandbox on, and read by several test files."""
    import nees_class

    from autograder.grade import GradeOptions, grade_batch
    from autograder.spec import load_spec

    name = nees_class.NAME
    spec = load_spec(REPO / "solutions", name)
    room = nees_class.build(spec)
    root = tmp_path_factory.mktemp("nees-classroom")
    classroom.write_classroom(room, root / "submissions", name)
    results = grade_batch(root / "submissions", name, root / "out" / "grades.csv",
                          GradeOptions(jobs=2, timeout=10, json_out=root / "out" / "results.json", progress=False))
    return {"spec": spec, "room": room, "results": {r.student: r for r in results}, "out": root / "out",
            "subs": root / "submissions"}


@pytest.fixture(scope="session")
def moodle_graded(tmp_path_factory):
    """One small batch read by two test files: a Moodle zip (the tiny assignment's reference and blank
    release, participants 4711 and 4712) graded with ``--lms moodle`` into a gradebook that exists
    but has never seen this assignment (test_lms.py: the worksheet; test_classroom.py: the gradebook)."""
    import zipfile

    from nbgrader.api import Gradebook

    from autograder.grade import GradeOptions, Lms, grade_batch

    root = tmp_path_factory.mktemp("moodle-batch")
    url = f"sqlite:///{root / 'course.db'}"
    with Gradebook(url) as gb:
        gb.update_or_create_assignment("some-other-assignment")
    room = classroom.tiny_classroom([], [])
    zpath = root / "moodle.zip"
    with zipfile.ZipFile(zpath, "w") as zf:
        zf.writestr(f"Jane Doe_4711_assignsubmission_file_/{classroom.NAME}.ipynb", json.dumps(room["reference"]["nb"]))
        zf.writestr(f"Ali Ünal_4712_assignsubmission_file_/{classroom.NAME}.ipynb", json.dumps(room["blank"]["nb"]))
    out = root / "out"
    results = grade_batch(zpath, classroom.NAME, out / "grades.csv",
                          GradeOptions(jobs=2, timeout=8, solutions=classroom.TINY, db=url, progress=False,
                                       lms=Lms("moodle")))
    return {"results": results, "out": out, "db": url}
