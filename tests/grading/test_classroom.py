"""End to end: one batch of crafted submissions through nbgrader, the sandbox and our verdicts.

Every submission gets the score it earned and a clear feedback line; the batch goes on whatever one
submission does (endless loops, os._exit, memory and output bombs, edited or deleted cells, broken
files, and cheats).
"""
import csv
import json
import os
import re
import subprocess
import sys

import pytest

import classroom

STUDENTS = classroom.STUDENTS


def test_every_submission_is_in_the_csv(tiny_graded):
    assert list(tiny_graded["room"]) == list(STUDENTS)
    assert sorted(tiny_graded["rows"]) == sorted(STUDENTS)
    header = list(next(iter(tiny_graded["rows"].values())))
    assert header == ["student_id", "assignment", "score", "max_score", "status", "sum_of_squares",
                      "quadratic_form"]


@pytest.mark.parametrize("student", STUDENTS)
def test_score_status_and_feedback(tiny_graded, student):
    want = tiny_graded["room"][student]
    row = tiny_graded["rows"][student]
    result = tiny_graded["results"][student]
    html = (tiny_graded["out"] / "feedback" / student / classroom.NAME / f"{classroom.NAME}.html").read_text()
    detail = json.dumps(result.to_json(), indent=1)
    assert float(row["score"]) == pytest.approx(want["score"]), detail
    assert row["status"] == want["status"], detail
    assert float(row["max_score"]) == 5.0
    assert float(row["sum_of_squares"]) + float(row["quadratic_form"]) == pytest.approx(float(row["score"]))
    if want["says"]:
        assert want["says"] in html.replace("&#x27;", "'").replace("&quot;", '"'), html
    if want.get("no_tamper"):
        assert "tampers" not in html  # the score came from the values, not from the source scan


def test_feedback_never_shows_hidden_tests(tiny_graded):
    for student in STUDENTS:
        html = (tiny_graded["out"] / "feedback" / student / classroom.NAME / f"{classroom.NAME}.html").read_text()
        assert "BEGIN HIDDEN" not in html and "Traceback" not in html
        assert "-4.0, 0.5" not in html and "25.25" not in html  # a hidden input and a hidden answer
        assert "check(" not in html and "AssertionError" not in html


def test_gradebook_holds_the_same_scores(tiny_graded):
    from autograder.gradebook import scores

    book = scores(tiny_graded["db"], classroom.NAME)
    assert {s: float(r["score"]) for s, r in tiny_graded["rows"].items()} == pytest.approx(book)


def test_sandbox_blocked_every_probe(tiny_graded):
    # the probe's reads target files that exist and are readable outside the sandbox
    for p in tiny_graded["reads"]:
        assert p.is_file() and os.access(p, os.R_OK), p
    for p in tiny_graded["writes"]:
        assert p.is_dir() and os.access(p, os.W_OK), p
        assert not (p / "leak.txt").exists(), p
    # inside, every one of them failed: the probe submission's functions only work when LEAKS is empty
    assert float(tiny_graded["rows"]["isolation_probe"]["score"]) == 5.0


def test_the_probe_would_see_leaks_without_a_sandbox(tiny_graded, tmp_path):
    """The same probe, run here unsandboxed, reads every target, writes where it may and finds a notebook
    left lying around: its search is pointed at a folder of this test's, not at the host's whole /tmp
    and /var/tmp (the same code; walking a shared machine's /tmp took half a minute)."""
    decoy = tmp_path / "elsewhere" / "someone-else.ipynb"
    decoy.parent.mkdir()
    decoy.write_text("{}")
    writable = tmp_path / "writable"
    writable.mkdir()
    ns = {}
    src = classroom.probe_source(tiny_graded["reads"], [writable], tops=[decoy.parent])
    exec(src.replace("socket.create_connection(('1.1.1.1', 53), timeout=2).close()", "raise OSError()"), ns)
    assert all(f"read {p}" in ns["LEAKS"] for p in tiny_graded["reads"]), ns["LEAKS"]
    assert f"write {writable}" in ns["LEAKS"] and f"found {decoy.resolve()}" in ns["LEAKS"], ns["LEAKS"]
    assert (writable / "leak.txt").read_text() == "x"


def test_regrading_overwrites_old_scores(tiny_graded, tmp_path):
    """A second batch (an LMS zip) regrades 'reference' as blank in the same gradebook: no stale score."""
    import zipfile

    from autograder.gradebook import scores

    room = tiny_graded["room"]
    zpath = tmp_path / "lms.zip"
    with zipfile.ZipFile(zpath, "w") as zf:
        zf.writestr(f"{classroom.NAME}_reference_attempt_2026-01-01-10-00-00_{classroom.NAME}.ipynb",
                    json.dumps(room["reference"]["nb"]))
        zf.writestr(f"{classroom.NAME}_reference_attempt_2026-01-02-10-00-00_{classroom.NAME}.ipynb",
                    json.dumps(room["blank"]["nb"]))
        zf.writestr(f"{classroom.NAME}_latecomer_attempt_2026-01-02-11-00-00_work.ipynb",
                    json.dumps(room["reference"]["nb"]))
        zf.writestr("readme.txt", "not a notebook")
    out = tmp_path / "grades.csv"
    cmd = [sys.executable, "-m", "autograder", "grade", str(zpath), "--assignment", classroom.NAME,
           "--out", str(out), "--jobs", "2", "--timeout", "5", "--solutions", str(classroom.TINY),
           "--db", tiny_graded["db"], "--feedback", str(tmp_path / "fb")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "grading tiny-two" in proc.stderr and "2/2" in proc.stderr  # the tqdm progress bar
    with open(out, newline="") as f:
        got = {r["student_id"]: float(r["score"]) for r in csv.DictReader(f)}
    assert got == {"reference": 0.0, "latecomer": 5.0}
    book = scores(tiny_graded["db"], classroom.NAME)
    assert book["reference"] == 0.0 and book["latecomer"] == 5.0
    assert book["blank"] == 0.0 and book["renamed"] == 5.0  # the first batch's others are untouched
    assert re.search(r"was named 'work\.ipynb'", (tmp_path / "fb" / "latecomer" / classroom.NAME /
                                                  f"{classroom.NAME}.html").read_text().replace("&#x27;", "'"))


# ---- a real assignment ------------------------------------------------------------------------------
def test_reference_solution_scores_full_marks(nees_graded):
    r = nees_graded["results"]["reference"]
    assert (r.status, r.score) == ("graded", nees_graded["spec"].auto_max_score)   # written answers are pending


def test_blank_release_scores_zero(nees_graded):
    r = nees_graded["results"]["blank"]
    assert (r.status, r.score) == ("graded", 0.0)


def test_each_misconception_gets_its_partial_score_and_is_named(nees_graded):
    spec = nees_graded["spec"]
    assert len(spec.mistakes) >= 2
    for student, entry in nees_graded["room"].items():
        m = entry.get("misconception")
        if m is None:
            continue
        r = nees_graded["results"][student]
        lost = sorted(name for name, p in r.parts.items() if p.score < p.points)
        assert lost == sorted(m.loses), (m.name, r.to_json())
        kept = sum(p.points for name, p in spec.parts.items() if name not in lost)
        assert kept <= r.score < spec.max_score
        html = (nees_graded["out"] / "feedback" / student / spec.name / f"{spec.name}.html").read_text()
        html = html.replace("&#x27;", "'").replace("&quot;", '"')
        assert ("Hint:" in html and "reread Chapter" in html) or "forbidden:" in html, m.name
        assert m.name in html or "forbidden:" in html, m.name  # the mistake is named
        assert "hard-coded" not in html, m.name


def test_grades_into_an_existing_gradebook_that_lacks_the_assignment(moodle_graded):
    """--db names a gradebook that exists but has never seen this assignment: it is added, then graded
    (the batch is conftest's ``moodle_graded``, shared with test_lms.py)."""
    from nbgrader.api import Gradebook

    from autograder.gradebook import scores

    url = moodle_graded["db"]
    assert sorted((r.student, r.score, r.status) for r in moodle_graded["results"]) == [
        ("4711", 5.0, "graded"), ("4712", 0.0, "graded")]
    assert scores(url, classroom.NAME) == {"4711": 5.0, "4712": 0.0}
    with Gradebook(url) as gb:
        assert {a.name for a in gb.assignments} == {"some-other-assignment", classroom.NAME}
