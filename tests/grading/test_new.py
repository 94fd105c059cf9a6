"""``python -m autograder new`` -> ``release`` -> ``grade``, in a fresh copy of the repository.

The copy holds the repository's files as git sees them (tracked and new, not ignored); the commands
run there with ``python -m`` from its top, so they import the copy's ``autograder`` and write into the
copy only. Grading uses the real grader, in its sandbox when bubblewrap is there.
"""
import csv
import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NAME = "ch11-weighted-mean"


def _copy_repository(dest: Path) -> Path:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=REPO, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    return dest


def _run(copy, *args, timeout=900):
    proc = subprocess.run([sys.executable, "-m", "autograder", *args], cwd=copy, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, (args, proc.stdout[-2000:], proc.stderr[-3000:])
    return proc.stdout


@pytest.mark.grading
@pytest.mark.timeout(1800)
def test_new_release_grade_round_trip(tmp_path):
    copy = _copy_repository(tmp_path / "repo")
    before = {p.name for p in (copy / "exercises").iterdir()}
    out = _run(copy, "new", NAME)
    assert f"solutions/{NAME}" in out
    folder = copy / "solutions" / NAME
    # what it wrote (`new` imports the files it wrote to check them: Python may cache them in __pycache__)
    assert sorted(p.name for p in folder.iterdir() if p.name != "__pycache__") == sorted(
        [f"{NAME}.md", f"{NAME}.ipynb", "reference.py", "cases.py", "mistakes.py", "alternatives.py"])
    manifest = tomllib.loads((copy / "course.toml").read_text())
    assert [c["assignments"] for c in manifest["chapter"] if c["number"] == 11] == [[NAME]]
    # what it scaffolded: one graded function, two visible and one hidden check, a mistake with its hint,
    # a legitimate alternative and a written question with a rubric (read the way the grader reads it)
    probe = ("import json; from autograder.spec import load_spec; s = load_spec('solutions', %r); "
             "p = list(s.parts.values()); print(json.dumps([len(p), [c.visible for c in p[0].cases], "
             "[m.loses for m in s.mistakes], len(s.alternatives), s.manual, p[0].hint]))" % NAME)
    parts, visible, loses, n_alt, manual, hint = json.loads(subprocess.run(
        [sys.executable, "-c", probe], cwd=copy, capture_output=True, text=True, check=True).stdout)
    assert parts == 1 and sorted(visible) == [False, True, True] and loses == [["weighted_mean"]]
    assert n_alt >= 1 and manual == {"written_weights_choice": 1.0} and "? (reread " in hint

    _run(copy, "release", NAME)
    released = copy / "exercises" / NAME / f"{NAME}.ipynb"
    assert released.is_file() and {p.name for p in (copy / "exercises").iterdir()} == before | {NAME}
    assert "BEGIN SOLUTION" not in released.read_text() and "Rubric" not in released.read_text()
    _run(copy, "release", "--check", NAME)

    subs = tmp_path / "submissions"
    for student, nb in (("author", folder / f"{NAME}.ipynb"), ("blank", released)):
        (subs / student / NAME).mkdir(parents=True)
        shutil.copy(nb, subs / student / NAME / f"{NAME}.ipynb")
    grades = tmp_path / "out" / "grades.csv"
    sandbox = [] if shutil.which("bwrap") else ["--no-sandbox"]
    _run(copy, "grade", str(subs), "--assignment", NAME, "--out", str(grades), "--jobs", "2", "--no-progress",
         *sandbox)
    with open(grades, newline="") as f:
        rows = {r["student_id"]: r for r in csv.DictReader(f)}
    assert rows["author"]["status"] == rows["blank"]["status"] == "graded"
    assert float(rows["author"]["weighted_mean"]) == 2.5 and float(rows["author"]["score"]) == 2.5  # full marks
    assert float(rows["blank"]["score"]) == 0.0
    assert rows["author"]["written_weights_choice"] == "pending" and float(rows["author"]["max_score"]) == 3.5
    # the repository itself was not touched
    assert not (REPO / "solutions" / NAME).exists() and NAME not in (REPO / "course.toml").read_text()
