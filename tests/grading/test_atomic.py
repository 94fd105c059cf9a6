"""Atomic outputs: a write that fails half way (a full disk) leaves the previous file or gradebook intact."""
import errno
import os
import shutil
import stat
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from autograder import atomic

import classroom

HERE = Path(__file__).resolve().parent


def _disk_fills_after(monkeypatch, room: int):
    """Make every file opened through ``os.fdopen`` accept ``room`` bytes, then raise ENOSPC."""
    real = os.fdopen

    def fdopen(fd, mode="r", *a, **k):
        f = real(fd, mode, *a, **k)
        written = [0]
        write = f.write

        def limited(data):
            if written[0] + len(data) > room:
                head = data[:max(0, room - written[0])]
                write(head)
                f.flush()
                written[0] += len(head)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            written[0] += len(data)
            return write(data)

        f.write = limited
        return f

    monkeypatch.setattr(os, "fdopen", fdopen)


def _leftovers(directory: Path):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


def test_write_replaces_the_file_and_keeps_its_mode(tmp_path):
    p = tmp_path / "grades.csv"
    p.write_text("old\n")
    p.chmod(0o640)
    atomic.write_text(p, "new\n")
    assert p.read_text() == "new\n"
    assert stat.S_IMODE(p.stat().st_mode) == 0o640
    atomic.write_bytes(tmp_path / "fresh.bin", b"\x00\x01")
    assert (tmp_path / "fresh.bin").read_bytes() == b"\x00\x01"
    assert stat.S_IMODE((tmp_path / "fresh.bin").stat().st_mode) == 0o644
    assert _leftovers(tmp_path) == []


def test_full_disk_mid_write_leaves_the_previous_file(tmp_path, monkeypatch):
    p = tmp_path / "results.json"
    p.write_text('{"old": true}\n')
    _disk_fills_after(monkeypatch, room=10)
    with pytest.raises(OSError) as info:
        atomic.write_text(p, '{"new": "' + "x" * 10000 + '"}\n')
    assert info.value.errno == errno.ENOSPC
    assert p.read_text() == '{"old": true}\n'
    assert _leftovers(tmp_path) == []


def test_the_same_failure_truncates_a_plain_write(tmp_path, monkeypatch):
    """The control: without the temporary file, the same full disk leaves half a file."""
    p = tmp_path / "results.json"
    p.write_text('{"old": true}\n')
    _disk_fills_after(monkeypatch, room=10)
    with pytest.raises(OSError):
        with os.fdopen(os.open(p, os.O_WRONLY | os.O_TRUNC), "w") as f:
            f.write('{"new": "' + "x" * 10000 + '"}\n')
    assert p.read_text() == '{"new": "x'


def test_an_exception_in_the_block_leaves_the_previous_file(tmp_path):
    p = tmp_path / "grades.csv"
    p.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic.open_atomic(p, "w") as f:
            f.write("half")
            raise RuntimeError("grader crashed")
    assert p.read_text() == "old\n" and _leftovers(tmp_path) == []
    with pytest.raises(ValueError, match="mode"):
        with atomic.open_atomic(p, "a"):
            pass


def _result(student, score_a, score_b, status="graded"):
    from autograder.verdict import PartResult, SubmissionResult

    return SubmissionResult(student=student, assignment=classroom.NAME, status=status, max_score=5.0,
                            parts={"sum_of_squares": PartResult("sum_of_squares", 2.0, score_a),
                                   "quadratic_form": PartResult("quadratic_form", 3.0, score_b)})


def test_csv_and_feedback_survive_a_full_disk(tmp_path, monkeypatch):
    from autograder import feedback, grade

    spec = SimpleNamespace(parts={"sum_of_squares": 2.0, "quadratic_form": 3.0}, manual={})
    out = tmp_path / "grades.csv"
    grade.write_csv(out, spec, [_result("ada", 2.0, 3.0), _result("bob", 0.0, 1.0)])
    page = feedback.write(_result("ada", 2.0, 3.0), tmp_path / "feedback")
    good_csv, good_page = out.read_text(), page.read_text()
    assert "ada,tiny-two,5,5,graded,2,3" in good_csv and "5 / 5" in good_page
    _disk_fills_after(monkeypatch, room=40)
    with pytest.raises(OSError):
        grade.write_csv(out, spec, [_result("ada", 0.0, 0.0), _result("bob", 2.0, 3.0)])
    with pytest.raises(OSError):
        feedback.write(_result("ada", 0.0, 0.0), tmp_path / "feedback")
    assert out.read_text() == good_csv
    assert page.read_text() == good_page
    assert _leftovers(tmp_path) == [] and _leftovers(page.parent) == []


@pytest.fixture(scope="module")
def gradebook_url(tmp_path_factory):
    """A gradebook that knows the tiny assignment, with a first batch of three recorded."""
    from autograder import gradebook
    from autograder.release import build_course

    course = build_course(tmp_path_factory.mktemp("atomic-course"), classroom.TINY, [classroom.NAME])
    url = f"sqlite:///{course / 'gradebook.db'}"
    gradebook.record(url, [_result("ada", 2.0, 3.0), _result("bob", 1.0, 1.0), _result("cy", 0.0, 0.0)])
    return url


def test_the_gradebook_is_stamped_with_nbgraders_own_schema_version(gradebook_url):
    """build_course reads the schema version in process (autograder.config.quick_gradebook_version): it
    is the one nbgrader's ``alembic heads`` subprocess gives, so nbgrader's upgrades treat it as theirs."""
    import sqlite3

    import nbgrader.api

    from autograder import config

    assert hasattr(nbgrader.api.get_alembic_version, "__wrapped__")  # the quick one is installed
    stamped = sqlite3.connect(gradebook_url[len("sqlite:///"):]).execute("select version_num from alembic_version")
    assert [row[0] for row in stamped] == [nbgrader.api.get_alembic_version.__wrapped__()] == [config._alembic_head()]


def test_a_batch_that_fails_half_way_leaves_the_gradebook_as_it_was(gradebook_url, monkeypatch):
    from nbgrader.api import Gradebook

    from autograder import gradebook

    before = gradebook.scores(gradebook_url, classroom.NAME)
    assert before == {"ada": 5.0, "bob": 2.0, "cy": 0.0}
    real = Gradebook.update_or_create_submission
    calls = []

    def fails_on_the_third(self, assignment, student, **kw):
        calls.append(student)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, assignment, student, **kw)

    monkeypatch.setattr(Gradebook, "update_or_create_submission", fails_on_the_third)
    with pytest.raises(OSError):  # ada and bob regraded and a new student dan, then the disk is full
        gradebook.record(gradebook_url, [_result("ada", 0.0, 0.0), _result("dan", 2.0, 3.0),
                                         _result("bob", 2.0, 3.0)])
    assert calls == ["ada", "dan", "bob"]
    monkeypatch.setattr(Gradebook, "update_or_create_submission", real)
    assert gradebook.scores(gradebook_url, classroom.NAME) == before  # no half batch, no new student
    with Gradebook(gradebook_url) as gb:
        assert "dan" not in {s.id for s in gb.students}
    # and the same batch without the failure goes in whole
    gradebook.record(gradebook_url, [_result("ada", 0.0, 0.0), _result("dan", 2.0, 3.0),
                                     _result("bob", 2.0, 3.0)])
    assert gradebook.scores(gradebook_url, classroom.NAME) == {"ada": 0.0, "bob": 5.0, "cy": 0.0, "dan": 5.0}


#: bytes left free on the tiny disk before the batch: with nbgrader's per-row commits about 80 of the 201
#: submissions would get in before the disk is full (tried), the whole batch needs about twice as much
FULL_DISK_ROOM = 200_000
_FULL_DISK = r'''
import errno, os, shutil, subprocess, sys
import classroom   # tests/grading is on PYTHONPATH (the test's environment for this process)
from autograder import gradebook
from test_atomic import _result
disk = os.path.join(WORK, "disk")
os.makedirs(disk)
# a private mount namespace (unshare -m): this tmpfs vanishes with this process
subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", disk], check=True)
db = os.path.join(disk, "gradebook.db")
shutil.copy(SOURCE_DB, db)
url = "sqlite:///" + db
before = gradebook.scores(url, classroom.NAME)
with open(os.path.join(disk, "filler"), "wb") as f:  # leave ROOM bytes: some rows fit, the batch does not
    room = shutil.disk_usage(disk).free - ROOM
    f.write(b"x" * room)
batch = [_result(f"late{i:03d}", 2.0, 3.0) for i in range(200)] + [_result("ada", 0.0, 0.0)]
try:
    gradebook.record(url, batch)
    print("RECORDED")
except Exception as exc:
    print("FAILED", type(exc).__name__, str(exc).splitlines()[0][:120])
os.remove(os.path.join(disk, "filler"))
after = gradebook.scores(url, classroom.NAME)
import sqlite3
print("INTEGRITY", sqlite3.connect(db).execute("pragma integrity_check").fetchone()[0])
print("SAME" if after == before else f"CHANGED {len(after)} students, was {len(before)}")
'''


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which("unshare"), reason="needs root to mount a tiny tmpfs")
def test_a_really_full_disk_leaves_the_gradebook_as_it_was(gradebook_url, tmp_path):
    """The gradebook on a 1 MiB file system that fills up half way through a 201-submission batch."""
    import subprocess

    src = gradebook_url[len("sqlite:///"):]
    script = (f"REPO, HERE, WORK, SOURCE_DB = {str(classroom.REPO)!r}, {str(HERE)!r}, {str(tmp_path)!r}, "
              f"{src!r}\nROOM = {FULL_DISK_ROOM}\n" + _FULL_DISK)
    proc = subprocess.run(["unshare", "--mount", "--propagation", "private", sys.executable, "-c", script],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=str(HERE)))
    lines = proc.stdout.splitlines()
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert any(line.startswith("FAILED") and "database or disk is full" in line for line in lines), proc.stdout
    assert "INTEGRITY ok" in lines and "SAME" in lines, proc.stdout
