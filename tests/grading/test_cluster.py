"""Grading on a Dask cluster (``--cluster``), on a ``distributed.LocalCluster`` bound to 127.0.0.1 only.

Two shared batches: the hostile tiny classroom (every result must equal the local pool's, from
``tiny_graded``), and a small unsandboxed batch whose submissions kill the Dask worker they run on
(once, or every time). Plus a closed port and a malformed address, which must fail fast and clearly.
"""
import json
import socket
import time
from pathlib import Path

import pytest

import classroom

distributed = pytest.importorskip("distributed")


def _json(result):
    data = result.to_json()
    data.pop("seconds")
    return data


@pytest.fixture(scope="module")
def cluster():
    import dask

    # a submission whose worker dies is graded again elsewhere once (Dask's default: 3 times), and a
    # worker holds only the task it runs (Dask's default sends it 1.1 per thread): the recommended settings.
    # The cluster manager closes a worker that has not come back lost-worker-timeout after one of its
    # deaths (default 15 s): when its nanny's restart of a later death straddles that mark, the worker
    # was closed for good and `deaths` waited in vain for two workers (seen on a loaded machine).
    # The scheduler's HTTP server (health routes, no dashboard without Bokeh) takes a free loopback port:
    # with dashboard_address=None it takes 8787, and tests/core/test_harness.py's cluster, alive at the
    # same time on the other pytest worker, then warned "Port 8787 is already in use".
    with dask.config.set({"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                          "distributed.deploy.lost-worker-timeout": "10 minutes"}):
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address="127.0.0.1:0") as lc:
            assert lc.scheduler_address.startswith("tcp://127.0.0.1:")
            assert lc.dashboard_link.startswith("http://127.0.0.1:"), lc.dashboard_link
            yield lc


@pytest.fixture(scope="module")
def cluster_graded(cluster, tiny_graded, tmp_path_factory):
    """The hostile classroom again, now on the cluster's two workers, sandboxed, as tiny_graded was."""
    from autograder.grade import Cluster, GradeOptions, grade_batch

    root = tmp_path_factory.mktemp("cluster-classroom")
    classroom.write_classroom(tiny_graded["room"], root / "submissions")
    out = root / "out"
    logs = []
    t0 = time.monotonic()
    results = grade_batch(root / "submissions", classroom.NAME, out / "grades.csv",
                          GradeOptions(timeout=8, solutions=classroom.TINY, progress=False,
                                       cluster=Cluster(cluster.scheduler_address)), log=logs.append)
    return {"results": {r.student: r for r in results}, "out": out, "logs": logs,
            "seconds": time.monotonic() - t0}


def test_the_cluster_was_used(cluster_graded):
    assert any("grading on the Dask cluster at tcp://127.0.0.1:" in m and "2 worker(s)" in m
               for m in cluster_graded["logs"]), cluster_graded["logs"]


@pytest.mark.parametrize("student", classroom.STUDENTS)
def test_same_result_as_the_local_pool(cluster_graded, tiny_graded, student):
    """Scores, statuses, every check's verdict and message, every note: the same as the local pool's."""
    mine, local = cluster_graded["results"][student], tiny_graded["results"][student]
    assert _json(mine) == _json(local)
    assert (mine.seconds is None) == (local.seconds is None)


def test_same_files_as_the_local_pool(cluster_graded, tiny_graded):
    assert (cluster_graded["out"] / "grades.csv").read_text() == (tiny_graded["out"] / "grades.csv").read_text()
    assert (cluster_graded["out"] / "misconceptions.csv").read_text() == \
        (tiny_graded["out"] / "misconceptions.csv").read_text()
    for student in classroom.STUDENTS:
        rel = Path("feedback") / student / classroom.NAME / f"{classroom.NAME}.html"
        assert (cluster_graded["out"] / rel).read_text() == (tiny_graded["out"] / rel).read_text(), student
    from autograder.gradebook import scores

    # (tiny_graded's own gradebook is regraded by a test of test_classroom.py: compare with its CSV)
    assert scores(f"sqlite:///{cluster_graded['out'] / 'gradebook.db'}", classroom.NAME) == \
        {s: float(r["score"]) for s, r in tiny_graded["rows"].items()}
    assert (cluster_graded["out"] / "report.html").is_file()


# ---- workers that die mid-submission ---------------------------------------------------------------------
#: kills the Dask worker process that runs this notebook's grader (the parent of ``autograder.worker``);
#: only possible without the sandbox (its PID namespace hides every other process)
KILL_WORKER = """
import os, signal
def _cmd(pid):
    with open(f'/proc/{pid}/cmdline', 'rb') as fh:
        return fh.read().replace(b'\\0', b' ').decode()
def _ppid(pid):
    with open(f'/proc/{pid}/stat') as fh:
        return int(fh.read().rsplit(')', 1)[1].split()[1])
def kill_my_dask_worker():
    pid = os.getpid()
    while pid > 1 and 'autograder.worker' not in _cmd(pid):
        pid = _ppid(pid)
    worker = _ppid(pid)
    assert 'multiprocessing' in _cmd(worker) or 'distributed' in _cmd(worker), _cmd(worker)
    os.kill(worker, signal.SIGKILL)
"""


@pytest.fixture(scope="module")
def deaths(cluster, tmp_path_factory):
    from autograder.grade import Cluster, GradeOptions, Sandbox, grade_batch

    root = tmp_path_factory.mktemp("cluster-deaths")
    marker = root / "died-once"
    room = classroom.tiny_classroom([], [])
    ok = room["reference"]["nb"]
    once = classroom.insert_after(ok, "setup", KILL_WORKER + f"""
if not os.path.exists({str(marker)!r}):
    open({str(marker)!r}, 'w').close()
    kill_my_dask_worker()
""")
    always = classroom.insert_after(ok, "setup", KILL_WORKER + "\nkill_my_dask_worker()\n")
    batch = {"reference": ok, "misconception": room["misconception"]["nb"], "dies_once": once,
             "kills_always": always, "blank": room["blank"]["nb"]}
    classroom.write_classroom({s: {"nb": nb, "filename": f"{classroom.NAME}.ipynb"} for s, nb in batch.items()},
                              root / "submissions")
    client = distributed.Client(cluster.scheduler_address, set_as_default=False)
    pids_before = set(client.run(lambda: __import__("os").getpid()).values())
    results = grade_batch(root / "submissions", classroom.NAME, root / "out" / "grades.csv",
                          GradeOptions(timeout=8, solutions=classroom.TINY, progress=False,
                                       cluster=Cluster(cluster.scheduler_address)),
                          Sandbox(enabled=False), log=lambda m: None)
    client.wait_for_workers(2, timeout=120)   # the nannies restart the killed workers
    pids_after = set(client.run(lambda: __import__("os").getpid()).values())
    client.close()
    return {"results": {r.student: r for r in results}, "marker": marker, "before": pids_before,
            "after": pids_after}


def test_a_worker_that_dies_mid_submission_does_not_lose_it(deaths):
    r = deaths["results"]["dies_once"]
    assert deaths["marker"].exists()                   # the first attempt ran, and killed its worker
    assert (r.status, r.score) == ("graded", 5.0), r.to_json()   # graded again, on another worker
    assert deaths["before"] - deaths["after"]          # at least one worker process really died


def test_a_submission_that_kills_every_worker_is_given_up_after_two_deaths(deaths):
    r = deaths["results"]["kills_always"]
    assert r.status == "error" and r.score == 0.0
    assert "died each time this submission ran (2 times" in " ".join(r.notes), r.notes
    assert all("not run" in c.message for p in r.parts.values() for c in p.cases)


def test_the_rest_of_the_batch_is_graded_as_usual(deaths):
    got = {s: (r.status, r.score) for s, r in deaths["results"].items() if s not in ("dies_once", "kills_always")}
    assert got == {"reference": ("graded", 5.0), "misconception": ("graded", 2.0), "blank": ("graded", 0.0)}


# ---- a cluster that is not there ----------------------------------------------------------------------
def _closed_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_closed_port_is_a_clear_error_quickly(tmp_path):
    from autograder.grade import Cluster, GradeOptions, GradingError, grade_batch

    classroom.write_classroom({"solo": {"nb": json.loads((classroom.TINY / classroom.NAME / f"{classroom.NAME}.ipynb")
                                                         .read_text()), "filename": f"{classroom.NAME}.ipynb"}},
                              tmp_path / "subs")
    address = f"tcp://127.0.0.1:{_closed_port()}"
    t0 = time.monotonic()
    with pytest.raises(GradingError, match="no Dask scheduler answered at " + address.replace(".", r"\.")):
        grade_batch(tmp_path / "subs", classroom.NAME, tmp_path / "out" / "grades.csv",
                    GradeOptions(solutions=classroom.TINY, progress=False, cluster=Cluster(address, connect_timeout=3)))
    assert time.monotonic() - t0 < 15
    assert not (tmp_path / "out" / "grades.csv").exists()


def test_a_malformed_address_is_refused_at_once(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "autograder", "grade", str(tmp_path), "--assignment", classroom.NAME,
                           "--out", str(tmp_path / "g.csv"), "--solutions", str(classroom.TINY),
                           "--cluster", "tcp://127.0.0.1:8786/extra path"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "is not a Dask scheduler address (expected e.g. tcp://scheduler-host:8786)" in proc.stderr


def test_written_answers_come_back_for_formgrader(cluster, tmp_path):
    """An assignment with a written answer: the autograded notebook the worker made is put beside the
    gradebook as with the local pool (formgrader reads it there), and the answer is pending."""
    from autograder.grade import Cluster, GradeOptions, grade_batch

    name, gid = "ch10-mission-margin", "written_release_finding"
    src = classroom.load(classroom.REPO / "solutions" / name / f"{name}.ipynb")
    answered = classroom.with_source(src, gid, "It passes with 97.7 %, but a 9 % drift regression fails it.")
    classroom.write_classroom({"ana": {"nb": answered, "filename": f"{name}.ipynb"}}, tmp_path / "subs", name)
    (r,) = grade_batch(tmp_path / "subs", name, tmp_path / "out" / "grades.csv",
                       GradeOptions(progress=False, cluster=Cluster(cluster.scheduler_address)), log=lambda m: None)
    assert r.status == "graded" and r.pending > 0 and r.score == pytest.approx(r.max_score - r.pending)
    kept = tmp_path / "out" / "autograded" / "ana" / name / f"{name}.ipynb"
    assert "a 9 % drift regression fails it" in kept.read_text()
