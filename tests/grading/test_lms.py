"""Grades in the LMS's import format: Canvas's gradebook CSV and Moodle's grading worksheet, with the
student ids taken from the file names of the LMS's own submission zips."""
import csv
import json
import subprocess
import sys
import zipfile

import pytest

import classroom
from autograder import lms
from autograder.collect import match_zip_name
from autograder.verdict import SubmissionResult


@pytest.fixture(scope="module")
def room():
    """The tiny assignment's crafted notebooks (only built, not graded)."""
    return classroom.tiny_classroom([], [])


def result(student, score, status="graded", max_score=5.0, pending=False):
    r = SubmissionResult(student, classroom.NAME, status, max_score)
    from autograder.verdict import PartResult

    r.parts["all"] = PartResult("all", max_score, score)
    if pending:
        r.manual = {"written": (1.0, None)}
    return r


# ---- file names of the LMSs' zips ----------------------------------------------------------------------
@pytest.mark.parametrize("name, kind, student, who", [
    ("tiny-two_s42_attempt_2026-01-01-10-00-00_tiny-two.ipynb", "nbgrader", "s42", None),
    ("doejane_12345_998877_tiny-two.ipynb", "canvas", "12345", "doejane"),
    ("doejane_late_12345_998877_tiny-two-1.ipynb", "canvas", "12345", "doejane"),
    ("submissions/Jane Doe_4711_assignsubmission_file_/tiny-two.ipynb", "moodle", "4711", "Jane Doe"),
    ("Jane Doe_4711_assignsubmission_file_tiny-two.ipynb", "moodle", "4711", "Jane Doe"),
])
def test_zip_names_of_each_lms(name, kind, student, who):
    got_kind, groups = match_zip_name(name)
    assert (got_kind, groups["student_id"], groups.get("name")) == (kind, student, who)


def test_names_that_match_no_lms_are_refused():
    assert match_zip_name("homework.ipynb") is None
    assert match_zip_name("doejane_12345_tiny-two.ipynb") is None            # Canvas has two numbers
    assert match_zip_name("x_../../etc_attempt_1_tiny-two.ipynb") is None     # not a usable student id


# ---- the exact formats ---------------------------------------------------------------------------------
def test_canvas_csv_format(tmp_path):
    results = [result("12345", 5.0), result("777", 2.5, status="timed out"), result("jdoe", 0.0, status="invalid"),
               result("888", 0.0, status="error"), result("999", 3.0, pending=True)]
    info = {"12345": {"name": "doejane"}, "777": {"name": "roefirst"}}
    path = lms.write("canvas", tmp_path / "canvas.csv", results, 6.0, title="tiny-two", assignment_id=4242,
                     lms_info=info)
    text = path.read_text(encoding="utf-8")
    assert text.splitlines() == [
        "Student,ID,SIS User ID,SIS Login ID,Section,tiny-two (4242)",
        "    Points Possible,,,,,6",
        "doejane,12345,,,,5",
        "roefirst,777,,,,2.5",          # a time-out still gets the points of the checks that finished
        "jdoe,,,jdoe,,0",               # a non-numeric id is a login id
        "888,888,,,,",                  # the grader failed: blank, Canvas keeps its grade
        "999,999,,,,",                  # written answers pending: blank until formgrader
    ]
    assert path.read_bytes().count(b"\r\n") == 7   # csv's RFC 4180 line ends, which Canvas (and Excel) read
    rows = list(csv.reader(text.splitlines()))
    assert all(len(r) == 6 for r in rows)


def test_canvas_header_without_an_assignment_id_creates_a_new_assignment(tmp_path):
    assert lms.canvas_header("ch02-nees") == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "ch02-nees"]
    with pytest.raises(ValueError, match="assignment_id"):
        lms.canvas_header("ch02-nees", "12a")


def test_moodle_worksheet_format(tmp_path):
    results = [result("4711", 4.0), result("4712", 0.0, status="kernel died"), result("4713", 1.0, status="error")]
    path = lms.write("moodle", tmp_path / "m.csv", results, 5.0, title="tiny-two",
                     lms_info={"4711": {"name": "Jane Doe"}, "4712": {"name": "Ali Ünal"}})
    assert path.read_text(encoding="utf-8").splitlines() == [
        "Identifier,Full name,Grade,Maximum Grade",
        "Participant 4711,Jane Doe,4,5",
        "Participant 4712,Ali Ünal,0,5",
        "Participant 4713,,,5",
    ]


def test_moodle_needs_participant_ids():
    with pytest.raises(ValueError, match="participant id"):
        lms.check_ids("moodle", ["4711", "jdoe"])
    with pytest.raises(ValueError, match="lms"):
        lms.check_ids("blackboard", [])
    lms.check_ids("canvas", ["jdoe", "12"])


# ---- end to end: an LMS zip in, the LMS file out ----------------------------------------------------------
def test_canvas_zip_to_canvas_csv_through_the_cli(room, tmp_path):
    zpath = tmp_path / "submissions.zip"
    with zipfile.ZipFile(zpath, "w") as zf:
        zf.writestr(f"doejane_12345_900001_{classroom.NAME}.ipynb", json.dumps(room["reference"]["nb"]))
        zf.writestr(f"roefirst_late_777_900002_{classroom.NAME}-1.ipynb", json.dumps(room["misconception"]["nb"]))
        zf.writestr(f"smithann_31_900003_{classroom.NAME}.ipynb", "{ not json")
    out = tmp_path / "out" / "grades.csv"
    cmd = [sys.executable, "-m", "autograder", "grade", str(zpath), "--assignment", classroom.NAME, "--out", str(out),
           "--jobs", "2", "--timeout", "8", "--solutions", str(classroom.TINY), "--lms", "canvas",
           "--lms-assignment-id", "5150", "--no-progress"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    canvas = out.parent / "canvas-grades.csv"
    assert f"canvas import file: {canvas}" in proc.stdout
    assert canvas.read_text().splitlines() == [
        f"Student,ID,SIS User ID,SIS Login ID,Section,{classroom.NAME} (5150)",
        "    Points Possible,,,,,5",
        "doejane,12345,,,,5",           # in grades.csv's order (student ids sorted as text)
        "smithann,31,,,,0",             # not a notebook: invalid, 0 points
        "roefirst,777,,,,2",            # the late, renamed one: graded
    ]
    with open(out, newline="") as f:   # the same students and scores as grades.csv
        assert {r["student_id"]: r["score"] for r in csv.DictReader(f)} == {"31": "0", "777": "2", "12345": "5"}
    assert (out.parent / "report.html").is_file() and (out.parent / "misconceptions.csv").is_file()


def test_moodle_zip_to_moodle_worksheet(moodle_graded):
    """conftest's ``moodle_graded``: a Moodle zip graded with ``Lms("moodle")`` (shared with test_classroom.py)."""
    results = moodle_graded["results"]
    assert sorted((r.student, r.score) for r in results) == [("4711", 5.0), ("4712", 0.0)]
    assert (moodle_graded["out"] / "moodle-grades.csv").read_text(encoding="utf-8").splitlines() == [
        "Identifier,Full name,Grade,Maximum Grade", "Participant 4711,Jane Doe,5,5", "Participant 4712,Ali Ünal,0,5"]


def test_moodle_export_of_a_folder_is_refused_before_grading(room, tmp_path):
    from autograder.grade import GradeOptions, GradingError, Lms, grade_batch

    classroom.write_classroom({"jdoe": room["reference"]}, tmp_path / "subs")
    with pytest.raises(GradingError, match="participant id"):
        grade_batch(tmp_path / "subs", classroom.NAME, tmp_path / "out" / "grades.csv",
                    GradeOptions(solutions=classroom.TINY, progress=False, lms=Lms("moodle")))
    assert not (tmp_path / "out" / "grades.csv").exists()
