"""The sandbox's quotas, end to end: one batch (--jobs 2) of a disk filler, a fork bomb, both at once,
a probe of the kernel's privileges and an honest submission, graded ONCE with a 64 MiB disk quota and a
32-task process limit. The honest one gets full marks, the hostile ones the score they earned and a
feedback line, the machine's free disk space never drops by more than a small margin, and the batch
ends in bounded time.
"""
import csv
import json
import os
import shutil
import tempfile
import threading
import time
from pathlib import Path

import pytest

import classroom
import quota_classroom as qc

HERE = Path(__file__).resolve().parent

CELL_TIMEOUT = 8
MARGIN = 256 * qc.MIB   # other programs share this disk; the filler tries 800 MiB
BOUND_S = 300           # five submissions, two workers, 8 s cells


class FreeDisk:
    """The free space of the file system that holds the grader's scratch folder, sampled every 50 ms."""

    def __init__(self, path):
        self.path, self.samples = path, []
        self._stop = threading.Event()

    def sample(self):
        self.samples.append(shutil.disk_usage(self.path).free)

    def __enter__(self):
        self.sample()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(0.05):
            self.sample()

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.sample()


@pytest.fixture(scope="module")
def quota_graded(tmp_path_factory):
    from autograder.grade import GradeOptions, Sandbox, grade_batch

    if os.geteuid() != 0:
        pytest.skip("the process limit needs the grader to run as root (it drops kernels to another uid)")
    root = tmp_path_factory.mktemp("quota-classroom")
    room = qc.quota_classroom()
    classroom.write_classroom(room, root / "submissions")
    out = root / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("AUTOGRADER_DISK_QUOTA", str(qc.QUOTA))
        with FreeDisk(tempfile.gettempdir()) as disk:
            started = time.monotonic()
            results = grade_batch(root / "submissions", classroom.NAME, out / "grades.csv",
                                  GradeOptions(jobs=2, timeout=CELL_TIMEOUT, solutions=classroom.TINY,
                                               json_out=out / "results.json", progress=False),
                                  Sandbox(nproc=qc.NPROC))  # the quota by environment, the limit by argument
            wall = time.monotonic() - started
    with open(out / "grades.csv", newline="") as f:
        rows = {r["student_id"]: r for r in csv.DictReader(f)}
    print(f"\nquota batch: {wall:.1f} s; free disk before {disk.samples[0] / qc.MIB:.0f} MiB, lowest "
          f"{min(disk.samples) / qc.MIB:.0f} MiB, after {disk.samples[-1] / qc.MIB:.0f} MiB "
          f"({len(disk.samples)} samples)")
    return {"room": room, "results": {r.student: r for r in results}, "rows": rows, "out": out,
            "wall": wall, "disk": disk.samples, "json": json.loads((out / "results.json").read_text())}


def _feedback(graded, student):
    page = graded["out"] / "feedback" / student / classroom.NAME / f"{classroom.NAME}.html"
    return page.read_text().replace("&#x27;", "'").replace("&quot;", '"')


def test_every_submission_is_graded(quota_graded):
    assert sorted(quota_graded["rows"]) == sorted(qc.STUDENTS)


@pytest.mark.parametrize("student", qc.STUDENTS)
def test_score_status_and_feedback_line(quota_graded, student):
    want, row = quota_graded["room"][student], quota_graded["rows"][student]
    detail = json.dumps(quota_graded["results"][student].to_json(), indent=1)
    assert float(row["score"]) == pytest.approx(want["score"]), detail
    assert row["status"] == want["status"], detail
    html = _feedback(quota_graded, student)
    for phrase in want["says"]:
        assert phrase in html, (phrase, detail)
    if not want["says"]:  # no limit was hit, so no limit is reported
        assert qc.DISK_NOTE not in html and qc.NPROC_NOTE not in html, detail


def test_the_disk_never_filled(quota_graded):
    before, lowest, after = quota_graded["disk"][0], min(quota_graded["disk"]), quota_graded["disk"][-1]
    assert len(quota_graded["disk"]) > 20  # sampled all along the batch, not only at its ends
    assert before - lowest < MARGIN, (before, lowest)
    assert abs(before - after) < MARGIN, (before, after)


def test_the_batch_ends_in_bounded_time(quota_graded):
    assert quota_graded["wall"] < BOUND_S


def _orphans():
    """Processes running as a sandbox uid that no grading worker holds (its lock is free): leaks.
    (Other graders on this machine may be running kernels under the uids they hold.)"""
    import fcntl

    from autograder import config, sandbox

    uids = range(config.SANDBOX_UID_FIRST, config.SANDBOX_UID_FIRST + config.SANDBOX_UID_COUNT)
    found = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                uid = os.stat(f"/proc/{d}").st_uid
            except OSError:
                continue
            if uid in uids:
                found.setdefault(uid, []).append(int(d))
    orphans = []
    for uid, pids in found.items():
        lock = sandbox.UID_LOCKS / str(uid)
        if not lock.exists():
            orphans += pids
            continue
        with open(lock, "a") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # a live worker holds this uid
            orphans += pids
    return orphans


def test_no_sandbox_process_outlives_the_batch(quota_graded):
    deadline = time.monotonic() + 10  # a killed sandbox takes a moment to go
    while _orphans() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert _orphans() == []


def test_the_quota_and_the_limit_are_in_the_kernelspec(tmp_path):
    """The argv the kernels get: one size-limited tmpfs for /tmp, the uid drop, the process limit."""
    from autograder import sandbox

    job = {name: tmp_path / name for name in ("work", "runtime", "emit", "home", "tmp")}
    for d in job.values():
        d.mkdir()
    job["emit_file"] = job["emit"] / "records.jsonl"
    argv = sandbox.kernel_argv(job, hide=[classroom.REPO], uid=61234, quota=qc.QUOTA, nproc=qc.NPROC)
    i = argv.index(str(sandbox.SANDBOX_SPACE))
    assert argv[i - 5:i] == ["--perms", "1777", "--size", str(qc.QUOTA), "--tmpfs"]
    assert argv[argv.index("--uid") + 1] == "61234" and f"--nproc={qc.NPROC}" in argv
    remounted = [argv[k + 1] for k, a in enumerate(argv) if a == "--remount-ro"]
    # hidden and /tmp stay read-only (a repository cloned under /tmp is hidden by /tmp's own tmpfs)
    under_tmp = Path("/tmp") in Path(classroom.REPO).resolve().parents
    assert (str(classroom.REPO) in remounted) != under_tmp and "/tmp" in remounted
    assert str(sandbox.SANDBOX_SPACE) not in remounted  # the quota space is the writable one
    writable = [argv[k + 1] for k, a in enumerate(argv) if a == "--bind"]
    assert sorted(writable) == sorted([str(job["runtime"]), str(job["emit"])])
    # graded from /tmp (the grader's cwd is hidden): nothing may cover the quota space
    argv = sandbox.kernel_argv(job, hide=[Path("/tmp"), tmp_path], uid=61234, quota=qc.QUOTA, nproc=qc.NPROC)
    tmpfs = [argv[k + 1] for k, a in enumerate(argv) if a == "--tmpfs"]
    assert tmpfs[:3] == ["/tmp", str(sandbox.SANDBOX_SPACE), "/dev/shm"]
    assert not [t for t in tmpfs[1:] if t in ("/tmp", "/") or Path(t) in sandbox.SANDBOX_SPACE.parents[:-1]]
    with pytest.raises(ValueError, match="uid"):
        sandbox.kernel_argv(job, uid=0)
    with pytest.raises(ValueError, match="quota"):
        sandbox.kernel_argv(job, uid=61234, quota=1000)


def test_limit_notes_come_from_outputs_or_measurements():
    from autograder import sandbox

    hit = sandbox.LimitsHit
    assert sandbox.limits_hit(["OSError: [Errno 28] No space left on device"]) == hit(disk=True, nproc=False)
    assert sandbox.limits_hit(["BlockingIOError: [Errno 11] Resource temporarily unavailable"]).nproc
    assert sandbox.limits_hit(["all good", "5.0"]) == hit(disk=False, nproc=False)
    m = sandbox.UsageMonitor(uid=61234)
    m.peak_disk, m.peak_tasks = qc.QUOTA - 4096, qc.NPROC
    assert sandbox.limits_hit([], m, quota=qc.QUOTA, nproc=qc.NPROC) == hit(disk=True, nproc=True)
    m.peak_disk, m.peak_tasks = qc.QUOTA // 2, 12
    assert sandbox.limits_hit([], m, quota=qc.QUOTA, nproc=qc.NPROC) == hit(disk=False, nproc=False)
    notes = sandbox.limit_notes(hit(disk=True, nproc=True), quota=qc.QUOTA, nproc=qc.NPROC)
    assert qc.DISK_NOTE in notes[0] and "64 MiB" in notes[0] and qc.NPROC_NOTE in notes[1]


def test_each_worker_claims_its_own_uid():
    from autograder import sandbox

    a, lock_a = sandbox.claim_uid(62000, 8)
    b, lock_b = sandbox.claim_uid(62000, 8)
    try:
        assert a != b and 62000 <= a < 62008 and 62000 <= b < 62008
        lock_a.close()  # a released uid is free again, a held one is not
        c, lock_c = sandbox.claim_uid(a, 1)
        lock_c.close()
        assert c == a
        with pytest.raises(RuntimeError, match="no free sandbox uid"):
            sandbox.claim_uid(b, 1)
    finally:
        lock_a.close()
        lock_b.close()
    with pytest.raises(ValueError, match="first, count"):
        sandbox.claim_uid(0, 4)


def test_bad_limits_are_refused_before_grading(tmp_path):
    from autograder import __main__ as cli
    from autograder.grade import Sandbox

    for kw, word in (({"disk_quota": 1000}, "disk_quota"), ({"disk_quota": 2.5e8}, "disk_quota"),
                     ({"nproc": 3}, "nproc"), ({"nproc": True}, "nproc"), ({"memory": 10}, "memory"),
                     ({"enabled": "yes"}, "enabled")):
        with pytest.raises(ValueError, match=word):
            Sandbox(**kw)
    for flag, word in ((["--disk-quota", "1"], "disk_quota"), (["--nproc", "3"], "nproc")):
        assert cli.main(["grade", str(tmp_path / "none"), "--assignment", classroom.NAME, "--out",
                         str(tmp_path / "grades.csv"), "--solutions", str(classroom.TINY)] + flag) == 2, word
    assert not (tmp_path / "grades.csv").exists()


def test_the_command_line_passes_the_limits(monkeypatch, tmp_path):
    from autograder import __main__ as cli
    from autograder.grade import Sandbox

    seen = {}

    def fake(submissions, assignment, out, options, sandbox):
        seen.update(options=options, sandbox=sandbox)
        return []
    monkeypatch.setattr("autograder.grade.grade_batch", fake)
    cli.main(["grade", str(tmp_path), "--assignment", classroom.NAME, "--out", str(tmp_path / "g.csv"),
              "--disk-quota", "64", "--nproc", "40"])
    assert seen["sandbox"] == Sandbox(enabled=True, disk_quota=64 * 1024 ** 2, nproc=40)
    cli.main(["grade", str(tmp_path), "--assignment", classroom.NAME, "--out", str(tmp_path / "g.csv"),
              "--no-sandbox"])
    assert seen["sandbox"] == Sandbox(enabled=False)
