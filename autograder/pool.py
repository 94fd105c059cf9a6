"""Step 2 of grading: run nbgrader's autograde on each submission in a pool of worker processes.

``--jobs`` long-lived workers (:mod:`autograder.worker`), each grading one submission at a time in
its own course copy with the sandboxed kernel. A submission past its wall-clock limit is killed with
its worker (``timed out``) and a fresh worker takes over; the batch goes on. Each job is a
:class:`~autograder.records.Task`; what comes back is a :class:`~autograder.records.RawResult`: facts
only (what the kernel emitted, which cells errored), never a verdict.
"""
from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from autograder.records import RawResult, Task
from autograder.worker import read_emitted

__all__ = ["RawResult", "Task", "WorkerPool"]


def _die_with_parent():
    """In the child before exec: SIGKILL when the parent thread's process dies (Linux prctl)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:
        pass


class WorkerPool:
    """``n`` worker processes, each fed one task at a time; a task past its deadline kills its worker."""

    def __init__(self, n: int, deadline: float, *, die_with_parent: bool = False):
        self.n, self.deadline = max(1, int(n)), float(deadline)
        self.die_with_parent = bool(die_with_parent)   # a Dask worker's graders die with it (Linux)
        self.env = dict(os.environ, PYTHONUNBUFFERED="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
                        MKL_NUM_THREADS="1", PYTHONWARNINGS="ignore")

    def prestart(self):
        """Start the workers now, so their imports overlap with the parent's own preparations."""
        self._ready = [self.spawn() for _ in range(self.n)]

    def close(self):
        """Stop workers that were started but never needed."""
        for proc in getattr(self, "_ready", None) or []:
            self._kill(proc)
        self._ready = []

    def spawn(self):
        """A worker process: one started ahead by :meth:`prestart` if any is left, else a new one."""
        ready = getattr(self, "_ready", None)
        if ready:
            return ready.pop()
        return subprocess.Popen([sys.executable, "-m", "autograder.worker"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=self.env,
                                start_new_session=True, preexec_fn=_die_with_parent if self.die_with_parent else None)

    @staticmethod
    def _kill(proc):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass

    def _readline(self, proc, deadline):
        buf = b""
        fd = proc.stdout.fileno()
        while time.monotonic() < deadline:
            ready, _, _ = select.select([fd], [], [], min(1.0, max(0.0, deadline - time.monotonic())))
            if not ready:
                continue
            chunk = os.read(fd, 4096)
            if not chunk:
                return None  # the worker died
            buf += chunk
            if b"\n" in buf:
                return buf.split(b"\n", 1)[0].decode()
        return None

    def grade(self, proc, task: Task):
        """Grade one :class:`Task` on the worker process ``proc`` (started if None or dead), within the
        deadline; returns ``(proc or None if it had to be killed, RawResult)``."""
        if not isinstance(task, Task):
            raise ValueError(f"task: expected an autograder.records.Task, got {type(task).__name__}")
        if proc is None or proc.poll() is not None:
            proc = self.spawn()
        if not getattr(proc, "ready", False):  # a new worker's imports are not this submission's time
            proc.ready = self._readline(proc, time.monotonic() + self.deadline) == "READY"
        started = time.monotonic()
        try:
            proc.stdin.write((json.dumps(task.to_json()) + "\n").encode())
            proc.stdin.flush()
            line = self._readline(proc, started + self.deadline)
        except (BrokenPipeError, OSError):
            line = None
        result_file = Path(task.job_dir) / "result.json"
        if line is not None and result_file.is_file():
            result = RawResult.of(json.loads(result_file.read_text()))
        else:
            alive = proc.poll() is None
            self._kill(proc)
            proc = None
            if alive:
                result = RawResult(whole_timeout=True, timed_out=True)
            else:
                result = RawResult(grader_error="the grading worker crashed")
            # what the kernel managed to emit before it was stopped still counts
            result.records, result.bad_lines = read_emitted(Path(task.job_dir) / "emit" / "records.jsonl")
        result.seconds = round(time.monotonic() - started, 2)
        return proc, result

    def run(self, tasks, on_done):
        queue = list(tasks)
        lock = threading.Lock()

        def slot():
            proc = None
            while True:
                with lock:
                    if not queue:
                        break
                    task = queue.pop(0)
                proc, result = self.grade(proc, task)
                on_done(task, result)
            if proc is not None:
                try:
                    proc.stdin.close()
                    proc.wait(timeout=30)
                except Exception:
                    self._kill(proc)

        threads = [threading.Thread(target=slot, daemon=True) for _ in range(min(self.n, len(queue)) or 1)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.close()  # workers started but never needed
