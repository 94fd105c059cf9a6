"""Writing our verdicts into nbgrader's gradebook, serially, from the parent process.

Workers never touch this database: each grades in its own course copy with its own SQLite file. The
parent then stores every submission's part scores through nbgrader's ``Gradebook`` API (any
SQLAlchemy URL) as the ``auto_score`` of the test cell ``test_<part>``, overwriting what an earlier
run left, so a regrade that fails cannot leave stale scores behind.

A batch is recorded atomically, in ONE database transaction: nbgrader's ``Gradebook`` methods commit
after every row they create, so during :func:`record` the session's ``commit`` only flushes, and the
one real commit comes after the last submission. If anything fails before it (an exception, a full
disk, a killed grader), the transaction rolls back and the gradebook keeps exactly its previous
contents. For SQLite that is SQLite's own guarantee (the rollback journal: a commit either reaches the
database file completely or, after a crash, is undone on the next open; ``SQLITE_FULL`` aborts the
transaction), for other SQLAlchemy URLs the server's. Replacing the database *file* by a graded copy
would also be atomic, but it would silently discard scores an instructor enters in formgrader while
a batch runs, and it only works for SQLite files.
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
        commit = gb.db.commit
        gb.db.commit = gb.db.flush  # nbgrader's per-row commits become flushes inside one transaction
        try:
            n = _record_all(gb, results)
        except BaseException:
            gb.db.rollback()
            raise
        finally:
            gb.db.commit = commit
        commit()
    return n


def _record_all(gb, results) -> int:
    n = 0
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
        gb.db.flush()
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
