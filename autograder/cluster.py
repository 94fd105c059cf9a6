"""Step 2 on a Dask cluster (``grade --cluster ADDRESS``): each Dask task grades one submission.

The client (``grade_batch``) does everything else exactly as with the local pool: collect and check,
judge, gradebook, CSV, feedback, report, LMS file. Only the run moves:

* **What travels.** The course template (nbgrader's ``source/`` with the hidden tests and the
  template gradebook, some tens of kB compressed) is packed once and goes with every task, with the
  submission's notebook bytes (not scattered: a worker that dies cannot take the only copy along);
  ``solutions/`` (reference, cases) never leaves the client, since verdicts are decided there.
  Workers need the same environment as the client (the course installed, ``bwrap``), no shared
  file system.
* **On the worker** the task unpacks the template once per worker process (cached by its digest),
  writes the notebook into a fresh job folder and hands it to a long-lived grading process of that
  worker thread (:class:`autograder.pool.WorkerPool`: nbgrader's autograde, the bubblewrap sandbox,
  the per-submission deadline, a fresh process after a kill), then returns a :class:`WorkerReply`
  (the :class:`~autograder.records.RawResult`: facts, never a verdict). The job folder is removed.
* **A worker that dies mid-submission** (crash, OOM killer, a lost node) does not lose it: the
  scheduler runs the task again on another worker. The scheduler counts such deaths per task and
  gives up after ``distributed.scheduler.allowed-failures`` + 1 of them (set it to 1: graded again
  once; Dask's default is 3); the client then records the submission as ``error`` ("the grading
  worker died ..."), so a submission that kills every worker it lands on costs a bounded number of
  worker restarts and the batch goes on. The client keeps a few tasks per worker thread in flight
  (:data:`WINDOW`), as one task group, so that the scheduler queues them; with
  ``worker-saturation`` 1.0 it then sends a worker only as many as it has threads, and only the
  submission that was running counts a death, never one merely waiting there.
* **Failures of the cluster itself** are clear errors: an address that does not answer within
  :attr:`Cluster.connect_timeout` seconds, a scheduler without workers for
  :attr:`Cluster.workers_timeout` seconds, a worker whose sandbox does not work (:func:`worker_check`).
"""
from __future__ import annotations

import atexit
import hashlib
import io
import os
import shutil
import tarfile
import tempfile
import threading
import time
import uuid
from dataclasses import dataclass, field, replace
from pathlib import Path

from autograder import config
from autograder.pool import WorkerPool
from autograder.records import Cluster, GradingError, RawResult, Task
from autograder.sandbox import check_sandbox

#: tasks in flight per worker thread: enough for the scheduler to queue them (one group of more than
#: twice the threads is "root-ish"), few enough that the notebooks do not pile up in its memory
WINDOW = 4
#: the scheduler settings under which a worker's death costs exactly one regrade of the submission that
#: was running there (and none of a submission merely waiting for that worker)
RECOMMENDED = {"allowed_failures": 1, "worker_saturation": 1.0}


class ClusterError(GradingError):
    """The cluster cannot be used (no scheduler, no workers, broken worker sandbox)."""


@dataclass(frozen=True)
class WorkerReply:
    """What :func:`grade_on_worker` sends back: the raw result and, when the task asked to keep it,
    the autograded folder's files (relative path -> bytes)."""
    raw: RawResult
    files: dict = field(default_factory=dict)


@dataclass(frozen=True)
class WorkerCheck:
    """What :func:`worker_check` finds on one worker: ``error`` None or why it cannot grade, and the
    digest of its grading code (:func:`code_digest`)."""
    error: str | None
    code: str


# ---- worker side ------------------------------------------------------------------------------------
_LOCAL = threading.local()
_READY: list = []            # grading processes started ahead by worker_check, taken by the first tasks
_COURSES: dict = {}
_COURSES_LOCK = threading.Lock()


def _worker_root() -> Path:
    """This worker's scratch folder: inside the Dask worker's own ``local_directory`` (which Dask
    removes when the worker closes), else a temporary folder removed when the process exits."""
    try:
        from distributed import get_worker
        base = Path(get_worker().local_directory)
    except (ImportError, ValueError, AttributeError):
        base = None
    if base is not None:
        root = base / "autograder"
    else:
        root = Path(tempfile.gettempdir()) / f"autograder-dask-{os.getpid()}"
        if not root.exists():
            atexit.register(shutil.rmtree, root, ignore_errors=True)
    root.mkdir(parents=True, exist_ok=True)
    return root


def _course(blob: bytes) -> Path:
    """The template unpacked on this worker (once per worker process and template)."""
    digest = hashlib.sha256(blob).hexdigest()[:16]
    with _COURSES_LOCK:
        path = _COURSES.get(digest)
        if path is not None and path.is_dir():
            return path
        path = _worker_root() / "courses" / digest
        shutil.rmtree(path, ignore_errors=True)
        path.mkdir(parents=True)
        with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as tf:
            tf.extractall(path, filter="data")
        _COURSES[digest] = path
        return path


def grade_on_worker(task: Task, course_blob: bytes, notebook: bytes, deadline: float) -> WorkerReply:
    """The Dask task: grade one submission here (its paths are the client's: this worker's own
    replace them)."""
    import autograder

    course = _course(course_blob)
    root = _worker_root()
    job = root / "jobs" / f"{task.student}-{uuid.uuid4().hex[:8]}"
    job.mkdir(parents=True)
    try:
        (job / "input.ipynb").write_bytes(notebook)
        repo = Path(autograder.__file__).resolve().parents[1]
        hide = list(task.hide) + [str(root), os.getcwd()] + ([str(repo)] if (repo / "solutions").is_dir() else [])
        local = replace(task, job_dir=str(job / "job"), template=str(course), notebook=str(job / "input.ipynb"),
                        hide=tuple(hide))
        pool = getattr(_LOCAL, "pool", None)
        if pool is None or pool.deadline != float(deadline):
            pool = _LOCAL.pool = WorkerPool(1, deadline, die_with_parent=True)
            _LOCAL.proc = None
        proc = getattr(_LOCAL, "proc", None)
        if proc is None:
            with _COURSES_LOCK:
                proc = _READY.pop() if _READY else None
        _LOCAL.proc, raw = pool.grade(proc, local)
        files = {}
        if task.keep_autograded:
            done = Path(local.job_dir) / "course" / "autograded" / task.student / task.assignment
            for f in sorted(done.rglob("*")) if done.is_dir() else []:
                if f.is_file() and f.stat().st_size < 50 * 2**20:
                    files[str(f.relative_to(done))] = f.read_bytes()
        return WorkerReply(raw, files)
    finally:
        shutil.rmtree(job, ignore_errors=True)


def worker_check(use_sandbox: bool, deadline: float | None = None) -> WorkerCheck:
    """Run on every worker before a batch: can this worker grade, and with which grading code (a
    worker with another version of the course is reported)? With ``deadline``, one grading process
    per worker thread is started now, so that its imports overlap the client's preparation (as the
    local pool's ``prestart``)."""
    error = None
    try:
        config.ensure_tools_on_path()
        if use_sandbox:
            check_sandbox()
    except Exception as exc:  # GradingError and anything else: reported to the client
        error = f"{type(exc).__name__}: {exc}"
    if error is None and deadline is not None:
        try:
            from distributed import get_worker

            threads = int(get_worker().state.nthreads)
        except Exception:
            threads = 1
        with _COURSES_LOCK:
            alive = [p for p in _READY if p.poll() is None]
            _READY[:] = alive
            spawner = WorkerPool(1, deadline, die_with_parent=True)
            _READY.extend(spawner.spawn() for _ in range(max(0, threads - len(alive))))
    return WorkerCheck(error, code_digest())


def code_digest() -> str:
    """Digest of the grading code that runs on a worker (the kernel side travels in the notebook)."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in ("worker.py", "sandbox.py", "config.py", "pool.py", "cluster.py", "records.py"):
        f = here / name
        h.update(f.read_bytes() if f.is_file() else b"")
    return h.hexdigest()[:12]


# ---- client side ------------------------------------------------------------------------------------
def pack_course(template: Path) -> bytes:
    """The parts of a course template a worker needs (``source/``, ``gradebook.db``), as tar.gz bytes."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz", compresslevel=3) as tf:
        tf.add(template / "source", arcname="source")
        tf.add(template / "gradebook.db", arcname="gradebook.db")
    return buf.getvalue()


class ClusterRunner:
    """The local pool's interface (``prestart``, ``run(tasks, on_done)``, ``close``) over a Dask cluster."""

    def __init__(self, cluster: Cluster, deadline: float, *, use_sandbox: bool = True, log=None):
        if not isinstance(cluster, Cluster):
            raise ValueError(f"cluster: expected a Cluster record, got {cluster!r}")
        self.address = cluster.address
        self.deadline = float(deadline)
        self.use_sandbox = bool(use_sandbox)
        self.connect_timeout, self.workers_timeout = float(cluster.connect_timeout), float(cluster.workers_timeout)
        self.log = log or (lambda msg: None)
        self.client = None
        self.allowed_failures = None

    def prestart(self):
        """Connect, wait for a worker, check every worker's sandbox (errors come before any grading)."""
        import logging

        from distributed import Client

        logging.getLogger("distributed.client").setLevel(logging.CRITICAL)  # our own messages instead
        try:
            self.client = Client(self.address, timeout=self.connect_timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"--cluster: no Dask scheduler answered at {self.address} within "
                               f"{self.connect_timeout:g} s ({type(exc).__name__}). Is `dask scheduler` running "
                               "there, and is the port reachable from this machine?") from None
        try:
            self.client.wait_for_workers(1, timeout=self.workers_timeout)
        except (TimeoutError, OSError):
            self.close()
            raise ClusterError(f"--cluster: the scheduler at {self.address} has no workers after "
                               f"{self.workers_timeout:g} s; start some with `dask worker {self.address}`") from None
        checks = self.client.run(worker_check, self.use_sandbox, self.deadline)
        bad = {w: c.error for w, c in checks.items() if c.error}
        if bad:
            self.close()
            raise ClusterError("--cluster: these workers cannot grade: " + "; ".join(
                f"{w}: {e}" for w, e in sorted(bad.items())))
        mine = code_digest()
        other = sorted(w for w, c in checks.items() if c.code != mine)
        if other:
            self.log(f"WARNING: --cluster: {len(other)} worker(s) run other grading code than this client "
                     f"({', '.join(other[:3])}): install the same version of the course on every machine")
        try:
            settings = self.client.run_on_scheduler(_scheduler_settings)
        except Exception:
            settings = {}
        self.allowed_failures = settings.get("allowed_failures")
        off = {k: v for k, v in settings.items() if v != RECOMMENDED[k]}
        if off:
            self.log("note: the scheduler has " + ", ".join(f"{k.replace('_', '-')}={v}" for k, v in off.items())
                     + "; with allowed-failures=1 and worker-saturation=1.0 a worker's death costs exactly one "
                     "regrade of the submission it was running (see autograder/README.md, 'On a Dask cluster')")
        self.log(f"grading on the Dask cluster at {self.address}: {len(checks)} worker(s), "
                 f"{sum(self.client.nthreads().values())} thread(s)")

    def close(self):
        if self.client is not None:
            try:
                self.client.close(timeout=10)
            except Exception:
                pass
            self.client = None

    def _slots(self) -> int:
        try:
            return max(1, sum(self.client.nthreads().values()))
        except Exception:
            return 1

    def run(self, tasks, on_done):
        import queue as queues

        from distributed.scheduler import KilledWorker

        if self.client is None:
            self.prestart()
        token = uuid.uuid4().hex[:8]
        blobs = {}
        queue = list(tasks)
        flying = {}
        finished = queues.Queue()   # futures put here by their done-callbacks
        no_workers_since = None
        while queue or flying:
            while queue and len(flying) < WINDOW * self._slots() + 1:
                task = queue.pop(0)
                tpl = Path(task.template)
                if tpl not in blobs:  # in every task, not scattered: a dead worker cannot take it along
                    blobs[tpl] = pack_course(tpl)
                remote = replace(task, job_dir="", template="", notebook="")  # the client's paths stay here
                fut = self.client.submit(grade_on_worker, remote, blobs[tpl], Path(task.notebook).read_bytes(),
                                         self.deadline, pure=False,
                                         key=(f"grade-{task.assignment}", f"{task.student}-{token}"))
                flying[fut] = (task, time.monotonic())
                fut.add_done_callback(finished.put)
            done = []
            try:
                done.append(finished.get(timeout=5))
                while True:
                    done.append(finished.get_nowait())
            except queues.Empty:
                pass
            for fut in done:
                if fut not in flying:
                    continue
                task, started = flying.pop(fut)
                on_done(task, self._result(fut, task, started, KilledWorker))
            if not done:
                if self.client.nthreads():
                    no_workers_since = None
                elif no_workers_since is None:
                    no_workers_since = time.monotonic()
                elif time.monotonic() - no_workers_since > self.workers_timeout:
                    for fut, (task, _started) in list(flying.items()) + [(None, (t, None)) for t in queue]:
                        if fut is not None:
                            fut.cancel()
                        on_done(task, RawResult(grader_error=f"no Dask worker left at {self.address}"))
                    flying.clear()
                    queue.clear()

    def _result(self, fut, task: Task, started, killed_type) -> RawResult:
        if fut.status == "finished":
            reply = fut.result()
            raw = reply.raw
            if reply.files:
                dest = Path(task.job_dir) / "course" / "autograded" / task.student / task.assignment
                for rel, data in reply.files.items():
                    target = (dest / rel).resolve()
                    if dest.resolve() in target.parents:
                        target.parent.mkdir(parents=True, exist_ok=True)
                        target.write_bytes(data)
            return raw
        try:
            exc = fut.exception()
        except Exception as e:  # cancelled and the like
            exc = e
        if isinstance(exc, killed_type):
            tries = (self.allowed_failures + 1) if isinstance(self.allowed_failures, int) else "several"
            return RawResult(grader_error=f"the grading worker died each time this submission ran ({tries} "
                                          "times on the Dask cluster); it was not graded",
                             seconds=round(time.monotonic() - started, 2))
        return RawResult(grader_error=f"{type(exc).__name__}: {str(exc)[:300]}",
                         seconds=round(time.monotonic() - started, 2))


def _scheduler_settings(dask_scheduler=None):
    """The scheduler's own values of the settings in :data:`RECOMMENDED`."""
    return {"allowed_failures": getattr(dask_scheduler, "allowed_failures", None),
            "worker_saturation": getattr(dask_scheduler, "WORKER_SATURATION", None)}
