"""Grade a batch of submissions: collect, validate, execute in parallel sandboxes, decide, record.

1. **Collect**: nbgrader's layout ``SUBMISSIONS/<student>/<assignment>/<assignment>.ipynb`` or an LMS
   zip whose file names follow nbgrader's ZipCollect convention (``--zip-regexp``).
2. **Validate** each notebook in the parent (size, JSON, nbformat); a broken one is ``invalid``.
3. **Execute**: ``--jobs`` long-lived worker processes (``autograder.worker``), each running nbgrader's
   autograde on one submission at a time in its own course copy, with the sandboxed kernel. A
   submission that exceeds its wall-clock limit is killed with its worker (``timed out``), which is
   replaced; the batch goes on.
4. **Decide** in this process (``autograder.verdict``) from the values the kernels emitted.
5. **Record**: gradebook (serially, nbgrader's API), CSV, per-student feedback HTML.
"""
from __future__ import annotations

import csv
import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

from autograder import feedback, gradebook, sandbox
from autograder.config import DEFAULT_CELL_TIMEOUT, ensure_tools_on_path
from autograder.spec import load_spec
from autograder.verdict import SubmissionResult, grade as decide

REPO = Path(__file__).resolve().parents[1]
MAX_NOTEBOOK_BYTES = 20 * 1024 ** 2
#: nbgrader's documented ZipCollect example, widened to file names with dashes and dots
ZIP_REGEXP = r".*_(?P<student_id>\w+)_attempt_(?P<timestamp>[0-9\-]+)_(?P<file_id>[\w\-.]+)"
_SAFE_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.@\-]{0,99}$")


class GradingError(RuntimeError):
    pass


@dataclass
class Submission:
    student: str
    path: Path | None
    problem: str | None = None   # set: the submission is invalid, and this says why
    note: str | None = None      # set: graded, with this remark (e.g. renamed notebook)


# ---- 1. collect ---------------------------------------------------------------------------------------
def collect_dir(root: Path, assignment: str) -> list:
    subs = []
    for sdir in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        student = sdir.name
        if not _SAFE_ID.match(student):
            print(f"autograder: skipping folder {student!r}: not a usable student id "
                  "(letters, digits, _ . @ - only)", file=sys.stderr)
            continue
        adir = sdir / assignment
        expected = adir / f"{assignment}.ipynb"
        if expected.is_file():
            subs.append(Submission(student, expected))
            continue
        others = sorted(adir.glob("*.ipynb")) if adir.is_dir() else []
        others = [o for o in others if not o.name.startswith(".")]
        if len(others) == 1:
            subs.append(Submission(student, others[0],
                                   note=f"your notebook was named {others[0].name!r}; it was graded as "
                                        f"{assignment}.ipynb (please keep the name next time)"))
        elif others:
            subs.append(Submission(student, None, problem=f"several notebooks and none named {assignment}.ipynb: "
                                   + ", ".join(o.name for o in others)))
        else:
            subs.append(Submission(student, None, problem=f"no notebook found in {student}/{assignment}/"))
    return subs


def collect_zip(zpath: Path, assignment: str, dest: Path, regexp: str = ZIP_REGEXP) -> list:
    """Extract the notebooks of an LMS zip (latest attempt per student) into ``dest``."""
    latest = {}
    with zipfile.ZipFile(zpath) as zf:
        for info in zf.infolist():
            base = os.path.basename(info.filename)
            if info.is_dir() or not base.endswith(".ipynb"):
                continue
            m = re.match(regexp, base)
            if not m or not _SAFE_ID.match(m.group("student_id")):
                print(f"autograder: skipping {info.filename!r} in the zip: its name does not match "
                      f"--zip-regexp {regexp!r}", file=sys.stderr)
                continue
            gd = m.groupdict()
            key = gd["student_id"]
            stamp = gd.get("timestamp") or ""
            if key not in latest or stamp > latest[key][0]:
                latest[key] = (stamp, info, gd.get("file_id", base))
        subs = []
        for student in sorted(latest):
            stamp, info, file_id = latest[student]
            if info.file_size > MAX_NOTEBOOK_BYTES:
                subs.append(Submission(student, None, problem="notebook larger than 20 MB"))
                continue
            out = dest / student / assignment / f"{assignment}.ipynb"
            out.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, open(out, "wb") as dst:
                shutil.copyfileobj(src, dst, length=1 << 20)
            stem = file_id[:-6] if file_id.endswith(".ipynb") else file_id
            note = None if stem == assignment else (f"your notebook was named {file_id!r}; it was graded as "
                                                    f"{assignment}.ipynb")
            subs.append(Submission(student, out, note=note))
    return subs


# ---- 2. validate --------------------------------------------------------------------------------------
def validate(sub: Submission, dest: Path, release_nb: dict | None = None) -> dict | None:
    """Check one notebook; on success write a clean copy to ``dest`` and return the notebook dict.

    With ``release_nb``, deleted nbgrader cells are restored first (:func:`restore_missing_cells`).
    """
    import nbformat

    if sub.problem:
        return None
    try:
        size = sub.path.stat().st_size
        if size > MAX_NOTEBOOK_BYTES:
            sub.problem = f"the notebook is larger than {MAX_NOTEBOOK_BYTES // 2**20} MB"
            return None
        text = sub.path.read_text(encoding="utf-8")
        if not text.strip():
            sub.problem = "the notebook file is empty (0 bytes of JSON)"
            return None
        json.loads(text)
    except UnicodeDecodeError:
        sub.problem = "the notebook is not UTF-8 text"
        return None
    except ValueError as exc:
        sub.problem = f"the notebook is not valid JSON ({str(exc)[:80]})"
        return None
    try:
        nb = nbformat.reads(text, as_version=4)
        nbformat.validate(nb)
    except Exception as exc:  # nbformat raises several kinds
        sub.problem = f"the file is not a valid Jupyter notebook ({type(exc).__name__})"
        return None
    submitted = json.loads(nbformat.writes(nb))
    if release_nb is not None:
        repaired, restored, dropped = restore_missing_cells(submitted, release_nb)
        notes = [sub.note] if sub.note else []
        if restored:
            notes.append("Deleted cells were restored before grading: " + ", ".join(restored) + ".")
        if dropped:
            notes.append("Cells with grading metadata the assignment does not have were graded as plain "
                         "cells: " + ", ".join(dropped) + ".")
        if restored or dropped:
            sub.note = " ".join(notes)
            nb = nbformat.from_dict(repaired)
    dest.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, dest)
    return submitted


def _gid(cell):
    return (cell.get("metadata", {}).get("nbgrader") or {}).get("grade_id")


def restore_missing_cells(nb: dict, release_nb: dict):
    """Put back every nbgrader cell of the release that the submission deleted.

    Returns ``(notebook, restored grade ids, grade ids of forged cells made plain)``.

    A deleted solution cell comes back as the release's stub, a deleted test or locked cell as the
    release's (nbgrader then overwrites test and locked cells with the source, hidden tests included).
    Each comes back after the nearest earlier release cell still present. (nbgrader's own
    ``add_missing_cells`` fails with a KeyError when neighbouring cells are missing too.) Cells with
    nbgrader metadata the release does not know (forged grade cells) lose that metadata.
    """
    known = {_gid(c) for c in release_nb.get("cells", []) if _gid(c)}
    cells, dropped = [], []
    for c in nb.get("cells", []):
        meta = c.get("metadata", {})
        nbg = meta.get("nbgrader")
        if nbg is not None and (not isinstance(nbg, dict) or _gid(c) not in known):
            # an nbgrader cell the course does not have (forged or pasted): it becomes a plain cell
            dropped.append(str(nbg.get("grade_id") if isinstance(nbg, dict) else "?"))
            c = dict(c, metadata={k: v for k, v in meta.items() if k != "nbgrader"})
        cells.append(c)
    present = {_gid(c) for c in cells if _gid(c)}
    restored = []
    anchor = -1  # index in ``cells`` after which the next restored cell goes
    for rcell in release_nb.get("cells", []):
        g = _gid(rcell)
        if g is None:
            continue
        if g in present:
            anchor = next(i for i, c in enumerate(cells) if _gid(c) == g)
            continue
        cells.insert(anchor + 1, json.loads(json.dumps(rcell)))
        anchor += 1
        restored.append(g)
    nb = dict(nb, cells=cells)
    return nb, restored, dropped


# ---- 3. execute ---------------------------------------------------------------------------------------
class WorkerPool:
    """``n`` worker processes, each fed one task at a time; a task past its deadline kills its worker."""

    def __init__(self, n: int, deadline: float):
        self.n, self.deadline = max(1, int(n)), float(deadline)
        self.env = dict(os.environ, PYTHONUNBUFFERED="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
                        MKL_NUM_THREADS="1", PYTHONWARNINGS="ignore")

    def prestart(self):
        """Start the workers now, so their imports overlap with the parent's own preparations."""
        self._ready = [self._spawn() for _ in range(self.n)]

    def _spawn(self):
        ready = getattr(self, "_ready", None)
        if ready:
            return ready.pop()
        return subprocess.Popen([sys.executable, "-m", "autograder.worker"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=self.env,
                                start_new_session=True)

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
                if proc is None or proc.poll() is not None:
                    proc = self._spawn()
                started = time.monotonic()
                try:
                    proc.stdin.write((json.dumps(task) + "\n").encode())
                    proc.stdin.flush()
                    line = self._readline(proc, started + self.deadline)
                except (BrokenPipeError, OSError):
                    line = None
                result_file = Path(task["job_dir"]) / "result.json"
                if line is not None and result_file.is_file():
                    result = json.loads(result_file.read_text())
                else:
                    alive = proc.poll() is None
                    self._kill(proc)
                    proc = None
                    if alive:
                        result = {"success": False, "whole_timeout": True, "timed_out": True, "records": [],
                                  "cell_errors": {}}
                    else:
                        result = {"success": False, "grader_error": "the grading worker crashed", "records": [],
                                  "cell_errors": {}}
                    # what the kernel managed to emit before it was stopped still counts
                    from autograder.worker import read_emitted
                    result["records"], result["bad_lines"] = read_emitted(
                        Path(task["job_dir"]) / "emit" / "records.jsonl")
                result["seconds"] = round(time.monotonic() - started, 2)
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
        for proc in getattr(self, "_ready", None) or []:  # started but never needed
            self._kill(proc)
        self._ready = []


def _status(raw) -> str:
    if raw.get("whole_timeout"):
        return "timed out"
    if raw.get("kernel_died"):
        return "kernel died"
    if raw.get("timed_out"):
        return "timed out"
    if not raw.get("success"):
        return "invalid"
    return "graded"


# ---- the whole batch ----------------------------------------------------------------------------------
def check_sandbox():
    """Raise GradingError unless bubblewrap is installed and can create a sandbox here."""
    bw = sandbox.bwrap_path()
    if bw is None:
        raise GradingError("bwrap (bubblewrap) is not installed, so student code cannot be sandboxed. "
                           "Install it (apt-get install bubblewrap) or pass --no-sandbox to run student "
                           "code unsandboxed (only for trusted submissions).")
    probe = subprocess.run([bw, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--unshare-pid",
                            "--unshare-net", "--die-with-parent", "--cap-drop", "ALL", "true"],
                           capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        raise GradingError(f"bwrap cannot create a sandbox on this machine ({probe.stderr.strip()[:200]}); "
                           "fix that or pass --no-sandbox (only for trusted submissions).")


def grade_batch(submissions, assignment, out, *, jobs=2, timeout=DEFAULT_CELL_TIMEOUT, db=None,
                use_sandbox=True, solutions=None, feedback_dir=None, json_out=None, progress=True,
                submission_timeout=None, zip_regexp=ZIP_REGEXP, memory=sandbox.DEFAULT_MEMORY, log=None):
    """Grade every submission of ``assignment``; returns the list of SubmissionResult.

    Writes the CSV ``out``, feedback HTML under ``feedback_dir`` (default ``<out dir>/feedback``),
    the gradebook at ``db`` (default ``sqlite:///<out dir>/gradebook.db``) and, if asked, a JSON dump.
    """
    from nbgrader.api import Gradebook

    log = log or (lambda msg: print(msg, file=sys.stderr))
    ensure_tools_on_path()
    if use_sandbox:
        check_sandbox()
    else:
        log("WARNING: --no-sandbox: student code runs with this user's rights and sees its files")
    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    solutions = Path(solutions or REPO / "solutions").resolve()
    spec = load_spec(solutions, assignment)
    out.parent.mkdir(parents=True, exist_ok=True)
    feedback_dir = Path(feedback_dir or out.parent / "feedback").resolve()
    db = db or f"sqlite:///{out.parent / 'gradebook.db'}"
    submission_timeout = submission_timeout or max(120, 10 * timeout)

    batch = Path(tempfile.mkdtemp(prefix="autograder-batch-"))
    pool = WorkerPool(jobs, submission_timeout)
    pool.prestart()
    try:
        from autograder.release import build_course
        template = build_course(batch / "template", solutions, [assignment])
        # the instructor's gradebook needs the assignment's cells: copy a fresh SQLite, else generate
        db_file = Path(db[len("sqlite:///"):]) if db.startswith("sqlite:///") else None
        if db_file is not None and not db_file.exists():
            db_file.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(template / "gradebook.db", db_file)
        else:
            with Gradebook(db) as gb:
                known = {a.name for a in gb.assignments}
            if assignment not in known:
                build_course(batch / "master", solutions, [assignment], db_url=db)

        if submissions.is_file() and zipfile.is_zipfile(submissions):
            subs = collect_zip(submissions, assignment, batch / "unzipped", zip_regexp)
        elif submissions.is_dir():
            subs = collect_dir(submissions, assignment)
        else:
            raise GradingError(f"SUBMISSIONS: {submissions} is neither a folder nor a zip file")
        if not subs:
            raise GradingError(f"SUBMISSIONS: no student folders or notebooks found in {submissions}")

        hide = [REPO, solutions, batch, submissions if submissions.is_dir() else submissions.parent,
                out.parent, feedback_dir, Path.cwd()]
        if db_file is not None:
            hide.append(db_file.parent)
        notebooks, tasks = {}, []
        release_nb = json.loads((template / "release" / assignment / f"{assignment}.ipynb").read_text())
        for sub in subs:
            clean = batch / "inputs" / f"{sub.student}.ipynb"
            nb = validate(sub, clean, release_nb)
            if nb is None:
                continue
            notebooks[sub.student] = nb
            tasks.append({"job_dir": str(batch / "jobs" / sub.student), "student": sub.student,
                          "assignment": assignment, "template": str(template), "notebook": str(clean),
                          "sandbox": bool(use_sandbox), "hide": [str(h) for h in hide],
                          "memory": int(memory), "timeout": int(timeout)})

        raws = {}
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=len(tasks), desc=f"grading {assignment}", unit="nb", file=sys.stderr)
        lock = threading.Lock()

        def done(task, raw):
            with lock:
                raws[task["student"]] = raw
                if bar is not None:
                    bar.update(1)

        pool.run(tasks, done)
        if bar is not None:
            bar.close()

        results = []
        for sub in subs:
            if sub.problem:
                r = decide(spec, sub.student, {}, "invalid")
                r.notes.insert(0, f"Not graded: {sub.problem}. Every part scores 0.")
                for p in r.parts.values():
                    for c in p.cases:
                        c.message = "not run: the notebook could not be read"
            else:
                raw = raws.get(sub.student, {"success": False, "grader_error": "no result"})
                status = _status(raw)
                r = decide(spec, sub.student, raw, status, notebooks.get(sub.student))
                if raw.get("grader_error"):
                    r.status = "error"
                    r.notes.insert(0, f"The grader failed on this submission ({raw['grader_error']}); "
                                      "your instructor has been told.")
                elif status == "invalid":
                    r.notes.insert(0, "nbgrader could not process this notebook (damaged cells or metadata?): "
                                      "checks that did not run score 0.")
                elif status == "kernel died":
                    r.notes.insert(0, "The notebook's kernel died (os._exit, a crash or the memory limit): "
                                      "checks after that point score 0.")
                elif status == "timed out":
                    r.notes.insert(0, ("The submission ran out of time and was stopped"
                                       if raw.get("whole_timeout") else
                                       f"A cell ran longer than {timeout} s and was interrupted")
                                   + ": checks that did not finish score 0.")
            if sub.note:
                r.notes.append(sub.note)
            results.append(r)

        gradebook.record(db, results)
        _write_csv(out, spec, results)
        for r in results:
            feedback.write(r, feedback_dir)
        if json_out:
            Path(json_out).write_text(json.dumps([r.to_json() for r in results], indent=1))
        return results
    finally:
        for proc in getattr(pool, "_ready", None) or []:
            pool._kill(proc)
        shutil.rmtree(batch, ignore_errors=True)


def _write_csv(out: Path, spec, results):
    parts = list(spec.parts)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["student_id", "assignment", "score", "max_score", "status"] + parts)
        for r in results:
            w.writerow([r.student, r.assignment, f"{r.score:g}", f"{r.max_score:g}", r.status]
                       + [f"{r.parts[p].score:g}" for p in parts])


def exit_code(results) -> int:
    """0 when every submission got a grade (whatever its status), 1 if the grader failed on one."""
    return 0 if all(isinstance(r, SubmissionResult) and r.status != "error" for r in results) else 1
