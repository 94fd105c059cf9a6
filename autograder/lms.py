"""Grades in the LMS's own import format (``grade --lms canvas|moodle``).

**Canvas** (Grades > Import): the gradebook CSV as Canvas exports it, which its importer takes back as
it is: the columns ``Student, ID, SIS User ID, SIS Login ID, Section``, then one column for the
assignment, then a ``Points Possible`` row. Canvas finds each student by ``ID`` (its numeric user id,
which is in the file names of its "Download Submissions" zip: ``<name>_<user id>_<submission id>_<file>``)
or, for a student id that is not numeric (a folder of submissions), by ``SIS Login ID``. The
assignment column is headed ``<title> (<assignment id>)`` with ``--lms-assignment-id`` (the number in
the assignment's URL: Canvas then updates that assignment) and ``<title>`` without it (Canvas offers to
create a new assignment).

**Moodle** (the assignment's "Upload grading worksheet", feedback type "Offline grading worksheet"):
``Identifier, Full name, Grade, Maximum Grade`` with ``Identifier`` = ``Participant <id>``, the
participant id being the number in the folder names of its "Download all submissions" zip
(``<Full name>_<id>_assignsubmission_file_``).

A score is left **blank** (the LMS keeps what it has) when the grader failed on the submission
(status ``error``) or when written answers are still pending in formgrader, so that no half grade
reaches a student. Every other status exports the points earned, as in ``grades.csv``.
"""
from __future__ import annotations

import csv
from pathlib import Path

from autograder import atomic
from autograder.records import LMS_KINDS, Status, check_assignment_id

CANVAS_COLUMNS = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
MOODLE_COLUMNS = ["Identifier", "Full name", "Grade", "Maximum Grade"]


def exported_score(result) -> str:
    """The cell for ``result``: its score, or "" (leave the LMS's grade alone) for an error or a
    submission with written answers still pending."""
    if result.status == Status.ERROR or getattr(result, "pending", 0):
        return ""
    return f"{result.score:g}"


def default_path(kind: str, out_dir) -> Path:
    return Path(out_dir) / f"{kind}-grades.csv"


def canvas_header(title: str, assignment_id=None) -> list:
    """The header row: Canvas matches an assignment column by ``Title (id)``."""
    check_assignment_id(assignment_id)
    col = f"{title} ({assignment_id})" if assignment_id is not None else title
    return CANVAS_COLUMNS + [col]


def write_canvas(path, results, max_score, *, title, assignment_id=None, lms_info=None) -> Path:
    """Write the Canvas gradebook import CSV for ``results``; ``lms_info`` maps student -> the LMS zip
    file name's groups (``name``, ``student_id``, ...)."""
    lms_info = lms_info or {}
    path = Path(path)
    with atomic.open_atomic(path, "w", newline="") as f:  # a failed write leaves the old file
        w = csv.writer(f)
        w.writerow(canvas_header(title, assignment_id))
        w.writerow(["    Points Possible", "", "", "", "", f"{max_score:g}"])
        for r in results:
            info = lms_info.get(r.student) or {}
            numeric = r.student.isdigit()
            w.writerow([info.get("name") or r.student, r.student if numeric else "", "",
                        "" if numeric else r.student, "", exported_score(r)])
    return path


def write_moodle(path, results, max_score, *, lms_info=None) -> Path:
    """Write Moodle's offline grading worksheet for ``results`` (participant ids from the zip)."""
    lms_info = lms_info or {}
    path = Path(path)
    check_ids("moodle", [r.student for r in results])
    with atomic.open_atomic(path, "w", newline="") as f:  # a failed write leaves the old file
        w = csv.writer(f)
        w.writerow(MOODLE_COLUMNS)
        for r in results:
            info = lms_info.get(r.student) or {}
            w.writerow([f"Participant {r.student}", info.get("name") or "", exported_score(r), f"{max_score:g}"])
    return path


def check_ids(kind, students):
    """Raise ValueError when ``kind``'s import cannot identify these students (before grading starts)."""
    if kind not in LMS_KINDS:
        raise ValueError(f"lms: expected one of {', '.join(LMS_KINDS)}, got {kind!r}")
    bad = [s for s in students if not str(s).isdigit()]
    if kind == "moodle" and bad:
        raise ValueError(f"lms: Moodle's grading worksheet identifies a submission by its participant id (the "
                         f"number in the zip's folder names, <Full name>_<id>_assignsubmission_file_); these "
                         f"student ids are not numbers: {', '.join(map(repr, bad[:5]))}")


def write(kind, path, results, max_score, *, title, assignment_id=None, lms_info=None) -> Path:
    """Dispatch on ``kind`` (one of :data:`LMS_KINDS`)."""
    if kind == "canvas":
        return write_canvas(path, results, max_score, title=title, assignment_id=assignment_id, lms_info=lms_info)
    if kind == "moodle":
        return write_moodle(path, results, max_score, lms_info=lms_info)
    raise ValueError(f"kind: expected one of {', '.join(LMS_KINDS)}, got {kind!r}")
