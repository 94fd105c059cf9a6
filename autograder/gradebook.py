"""Writing our verdicts into nbgrader's gradebook, serially, from the parent process.

Workers never touch this database: each grades in its own course copy with its own SQLite file. The
parent then stores every submission's part scores through nbgrader's ``Gradebook`` API (any
SQLAlchemy URL) as the ``auto_score`` of the test cell ``test_<part>``, overwriting what an earlier
run left, so a regrade that fails cannot leave stale scores behind.
"""
from __future__ import annotations


def record(db_url: str, results) -> int:
    """Store ``results`` (SubmissionResult list) in the gradebook at ``db_url``; returns how many."""
    import warnings

    from nbgrader.api import Gradebook
    from sqlalchemy.exc import SAWarning

    warnings.filterwarnings("ignore", category=SAWarning)  # nbgrader's own autoflush chatter
    n = 0
    with Gradebook(db_url) as gb:
        for r in results:
            gb.update_or_create_student(r.student)
            sub = gb.update_or_create_submission(r.assignment, r.student)
            by_cell = {f"test_{name}": p.score for name, p in r.parts.items()}
            manual = set(getattr(r, "manual", {}) or {})
            for nb in sub.notebooks:
                for grade in nb.grades:
                    if grade.name in by_cell:
                        grade.auto_score = float(by_cell[grade.name])
                        grade.needs_manual_grade = False
                    elif grade.name in manual and grade.manual_score is None:
                        grade.needs_manual_grade = True  # a written answer: formgrader's job
            gb.db.commit()
            n += 1
    return n


def scores(db_url: str, assignment: str) -> dict:
    """``{student: total score}`` of ``assignment`` as the gradebook reports it (for checks)."""
    from nbgrader.api import Gradebook

    with Gradebook(db_url) as gb:
        return {s.student.id: float(s.score) for s in gb.find_assignment(assignment).submissions}


def manual_scores(db_url: str, assignment: str) -> dict:
    """``{student: {grade_id: manual score or None}}`` of the manually graded cells (formgrader's)."""
    from nbgrader.api import Gradebook

    out = {}
    with Gradebook(db_url) as gb:
        for sub in gb.find_assignment(assignment).submissions:
            for nb in sub.notebooks:
                for grade in nb.grades:
                    if grade.name.startswith("test_"):
                        continue
                    out.setdefault(sub.student.id, {})[grade.name] = grade.manual_score
    return out
