"""Written (manually graded) answers: nbgrader "manually graded answer" cells with a rubric in the
source notebook; the grader leaves them to formgrader, reports their points as pending in grades.csv
and the feedback, and a manual score entered in the gradebook reaches the CSV on the next run."""
import csv
import json
from pathlib import Path

import pytest

import classroom

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

WRITTEN = {"ch05-campaigns": "written_real_improvement", "ch06-trajectories": "written_alignment_choice",
           "ch09-drills": "written_interview_answer", "ch10-mission-margin": "written_release_finding"}


@pytest.mark.parametrize("assignment", sorted(WRITTEN))
def test_written_answer_cells_carry_a_rubric_that_the_release_removes(assignment):
    src = json.loads((REPO / "solutions" / assignment / f"{assignment}.ipynb").read_text())
    rel = json.loads((REPO / "exercises" / assignment / f"{assignment}.ipynb").read_text())
    gid = WRITTEN[assignment]

    def cell(nb):
        return next(c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade_id") == gid)

    meta = cell(src)["metadata"]["nbgrader"]
    assert cell(src)["cell_type"] == "markdown" and meta["grade"] and meta["solution"] and meta["points"] > 0
    assert "Rubric" in "".join(cell(src)["source"])
    assert "".join(cell(rel)["source"]).strip() == "YOUR ANSWER HERE"
    assert "Rubric" not in json.dumps(rel)


def _rows(path):
    with open(path, newline="") as f:
        return {r["student_id"]: r for r in csv.DictReader(f)}


def test_pending_points_then_a_manual_score_reaches_the_csv(tmp_path):
    from nbgrader.api import Gradebook

    from autograder.grade import GradeOptions, grade_batch
    from autograder.spec import load_spec

    name = "ch10-mission-margin"
    gid = WRITTEN[name]
    spec = load_spec(REPO / "solutions", name)
    src = classroom.load(REPO / "solutions" / name / f"{name}.ipynb")
    answered = classroom.with_source(src, gid, "It passes with 97.7 %, but a 9 % drift regression fails it.")
    classroom.write_classroom({"ana": {"nb": answered, "filename": f"{name}.ipynb"}}, tmp_path / "subs", name)
    out = tmp_path / "out" / "grades.csv"
    db = f"sqlite:///{tmp_path / 'out' / 'gradebook.db'}"
    (r,) = grade_batch(tmp_path / "subs", name, out, GradeOptions(jobs=1, progress=False, db=db))
    auto = sum(p.points for p in spec.parts.values())
    row = _rows(out)["ana"]
    # every written answer is pending until marked (ch10 has two since issue 22)
    assert row[gid] == "pending" and float(row["pending"]) == pytest.approx(sum(spec.manual.values()))
    assert float(row["score"]) == pytest.approx(auto) and float(row["max_score"]) == pytest.approx(spec.max_score)
    html = (tmp_path / "out" / "feedback" / "ana" / name / f"{name}.html").read_text()
    assert "pending" in html
    # formgrader's course layout beside the gradebook: the source and the student's autograded notebook
    kept = tmp_path / "out" / "autograded" / "ana" / name / f"{name}.ipynb"
    assert "a 9 % drift regression fails it" in kept.read_text()
    assert (tmp_path / "out" / "source" / name / f"{name}.ipynb").is_file()
    with Gradebook(db) as gb:  # what formgrader does when the instructor marks the answer
        grade = gb.find_grade(gid, name, name, "ana")
        assert grade.needs_manual_grade
        grade.manual_score = 0.6
        gb.db.commit()
    grade_batch(tmp_path / "subs", name, out, GradeOptions(jobs=1, progress=False, db=db))
    row = _rows(out)["ana"]
    assert row[gid] == "0.6" and float(row["pending"]) == pytest.approx(sum(spec.manual.values()) - spec.manual[gid])
    assert float(row["score"]) == pytest.approx(auto + 0.6)
