"""Grade a batch of submissions in the five steps of autograder/README.md.

1. **Collect and check** (:mod:`autograder.collect`): a folder or LMS zip; size, JSON, nbformat;
   deleted cells restored, forged grade cells made plain.
2. **Run** (:mod:`autograder.pool`): nbgrader's autograde in parallel sandboxed workers.
3. **Emit, don't judge**: in the kernel, ``check`` only records raw values (:mod:`autograder.checks`).
4. **Judge** (:mod:`autograder.verdict`) in this process, with the rulebook (:mod:`autograder.rules`).
5. **Record** (:mod:`autograder.gradebook`, :mod:`autograder.feedback`): gradebook, CSV, feedback.
"""
from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path

from autograder import atomic, feedback, gradebook, lms as lms_export, report, sandbox
from autograder.collect import (MAX_NOTEBOOK_BYTES, ZIP_REGEXP, Submission, collect_dir,  # noqa: F401
                                collect_zip, restore_missing_cells, validate)
from autograder.config import DEFAULT_CELL_TIMEOUT, ensure_tools_on_path
from autograder.pool import RawResult, WorkerPool  # noqa: F401
from autograder.spec import load_spec
from autograder.verdict import Status, SubmissionResult, grade as decide

REPO = Path(__file__).resolve().parents[1]


class GradingError(RuntimeError):
    pass


def check_sandbox():
    """Raise GradingError unless bubblewrap is installed and can create a sandbox here."""
    bw = sandbox.bwrap_path()
    if bw is None:
        raise GradingError("bwrap (bubblewrap) is not installed, so student code cannot be sandboxed. "
                           "Install it (apt-get install bubblewrap) or pass --no-sandbox to run student "
                           "code unsandboxed (only for trusted submissions).")
    probe = subprocess.run(sandbox.probe_argv(bw), capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        raise GradingError(f"bwrap cannot create a sandbox on this machine ({probe.stderr.strip()[:200]}); "
                           "fix that or pass --no-sandbox (only for trusted submissions).")


@dataclass
class Batch:
    """What the steps share: the assignment's spec, the scratch folder, the release, the outputs."""
    spec: object
    scratch: Path
    template: Path
    release_nb: dict
    course_cells: tuple      # sources of the course's locked cells (skipped by the source reading)
    out: Path
    feedback_dir: Path
    db: str
    db_file: Path | None


def _prepare(assignment, solutions, out, feedback_dir, db, scratch) -> Batch:
    """A course template (nbgrader generate_assignment), and the instructor's gradebook ready for it."""
    from nbgrader.api import Gradebook

    from autograder.release import build_course

    spec = load_spec(solutions, assignment)
    out.parent.mkdir(parents=True, exist_ok=True)
    template = build_course(scratch / "template", solutions, [assignment])
    db_file = Path(db[len("sqlite:///"):]) if db.startswith("sqlite:///") else None
    if db_file is not None and not db_file.exists():
        db_file.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(template / "gradebook.db", db_file)
    else:
        with Gradebook(db) as gb:
            known = {a.name for a in gb.assignments}
        if assignment not in known:
            build_course(scratch / "master", solutions, [assignment], db_url=db)
    release_nb = json.loads((template / "release" / assignment / f"{assignment}.ipynb").read_text())
    source_nb = json.loads(spec.notebook.read_text())
    course_cells = tuple("".join(c["source"]) if isinstance(c["source"], list) else c["source"]
                         for c in source_nb["cells"] + release_nb["cells"]
                         if c.get("cell_type") == "code" and c.get("metadata", {}).get("nbgrader", {}).get("locked"))
    return Batch(spec, scratch, template, release_nb, course_cells, out, feedback_dir, db, db_file)


def _collect(submissions: Path, assignment, batch: Batch, zip_regexp):
    """Step 1: the submissions, each validated (and repaired) into the scratch folder."""
    if submissions.is_file() and zipfile.is_zipfile(submissions):
        subs = collect_zip(submissions, assignment, batch.scratch / "unzipped", zip_regexp)
    elif submissions.is_dir():
        subs = collect_dir(submissions, assignment)
    else:
        raise GradingError(f"SUBMISSIONS: {submissions} is neither a folder nor a zip file")
    if not subs:
        raise GradingError(f"SUBMISSIONS: no student folders or notebooks found in {submissions}")
    notebooks = {}
    for sub in subs:
        nb = validate(sub, batch.scratch / "inputs" / f"{sub.student}.ipynb", batch.release_nb)
        if nb is not None:
            notebooks[sub.student] = nb
    return subs, notebooks


def _run(pool, subs, notebooks, batch: Batch, *, hide, use_sandbox, memory, timeout, progress,
         disk_quota=None, nproc=None):
    """Step 2 (and 3, inside the kernels): one nbgrader autograde per valid submission."""
    tasks = [{"job_dir": str(batch.scratch / "jobs" / sub.student), "student": sub.student,
              "assignment": batch.spec.name, "template": str(batch.template),
              "notebook": str(batch.scratch / "inputs" / f"{sub.student}.ipynb"),
              "sandbox": bool(use_sandbox), "hide": [str(h) for h in hide], "memory": int(memory),
              "timeout": int(timeout), "keep_autograded": bool(batch.spec.manual),
              "disk_quota": disk_quota, "nproc": nproc}
             for sub in subs if sub.student in notebooks]
    raws, lock = {}, threading.Lock()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc=f"grading {batch.spec.name}", unit="nb", file=sys.stderr)

    def done(task, raw):
        with lock:
            raws[task["student"]] = raw
            if bar is not None:
                bar.update(1)

    pool.run(tasks, done)
    if bar is not None:
        bar.close()
    return raws


def _judge(subs, notebooks, raws, batch: Batch, timeout):
    """Step 4: every verdict, in this process, from the raw results and the submitted sources."""
    results = []
    for sub in subs:
        if sub.problem:
            r = decide(batch.spec, sub.student, {}, Status.INVALID)
            r.notes.insert(0, f"Not graded: {sub.problem}. Every part scores 0.")
            for p in r.parts.values():
                for c in p.cases:
                    c.message = "not run: the notebook could not be read"
        else:
            raw = RawResult.of(raws.get(sub.student) or RawResult(grader_error="no result"))
            status = raw.status
            r = decide(batch.spec, sub.student, raw, status, notebooks.get(sub.student), batch.course_cells)
            r.seconds = raw.seconds if sub.student in raws else None
            if raw.grader_error:
                r.status = str(Status.ERROR)
                r.notes.insert(0, f"The grader failed on this submission ({raw.grader_error}); "
                                  "your instructor has been told.")
            elif status is Status.INVALID:
                r.notes.insert(0, "nbgrader could not process this notebook (damaged cells or metadata?): "
                                  "checks that did not run score 0.")
            elif status is Status.KERNEL_DIED:
                r.notes.insert(0, "The notebook's kernel died (os._exit, a crash or the memory limit): "
                                  "checks after that point score 0.")
            elif status is Status.TIMED_OUT:
                r.notes.insert(0, ("The submission ran out of time and was stopped"
                                   if raw.whole_timeout else
                                   f"A cell ran longer than {timeout} s and was interrupted")
                               + ": checks that did not finish score 0.")
            r.notes.extend(raw.notes)  # the sandbox's limits the kernel ran into
        if sub.note:
            r.notes.append(sub.note)
        results.append(r)
    return results


def _keep_for_formgrader(results, batch: Batch):
    """Written answers are graded in nbgrader's formgrader, which reads ``<root>/source`` and
    ``<root>/autograded``: put them beside the gradebook (the out folder is then the course root)."""
    root = batch.out.parent
    name = batch.spec.name
    (root / "source" / name).mkdir(parents=True, exist_ok=True)
    shutil.copy(batch.spec.notebook, root / "source" / name / f"{name}.ipynb")
    for r in results:
        done = batch.scratch / "jobs" / r.student / "course" / "autograded" / r.student / name
        if done.is_dir():
            dest = root / "autograded" / r.student / name
            shutil.rmtree(dest, ignore_errors=True)
            shutil.copytree(done, dest)


def _record(results, batch: Batch, json_out, lms=None):
    """Step 5: gradebook (serially, nbgrader's API), CSV, feedback pages, class report, LMS file, JSON.

    ``lms``: None or ``{"kind", "path", "assignment_id", "info": {student: zip name groups}}``."""
    if batch.spec.manual:
        _keep_for_formgrader(results, batch)
    gradebook.record(batch.db, results)
    if batch.spec.manual:  # written answers: what the instructor entered in formgrader, else pending
        entered = gradebook.manual_scores(batch.db, batch.spec.name)
        for r in results:
            mine = entered.get(r.student, {})
            r.manual = {gid: (pts, mine.get(gid)) for gid, pts in batch.spec.manual.items()}
    _write_csv(batch.out, batch.spec, results)
    for r in results:
        feedback.write(r, batch.feedback_dir)
    report.write(batch.spec, results, batch.out.parent)   # report.html, misconceptions.csv
    if lms:
        lms_export.write(lms["kind"], lms["path"], results, batch.spec.max_score, title=batch.spec.name,
                         assignment_id=lms.get("assignment_id"), lms_info=lms.get("info"))
    if json_out:
        atomic.write_text(json_out, json.dumps([r.to_json() for r in results], indent=1))


def grade_batch(submissions, assignment, out, *, jobs=2, timeout=DEFAULT_CELL_TIMEOUT, db=None,
                use_sandbox=True, solutions=None, feedback_dir=None, json_out=None, progress=True,
                submission_timeout=None, zip_regexp=ZIP_REGEXP, memory=sandbox.DEFAULT_MEMORY, log=None,
                lms=None, lms_out=None, lms_assignment_id=None, cluster=None, cluster_options=None,
                disk_quota=None, nproc=None):
    """Grade every submission of ``assignment``; returns the list of SubmissionResult.

    Writes the CSV ``out``, feedback HTML under ``feedback_dir`` (default ``<out dir>/feedback``),
    the gradebook at ``db`` (default ``sqlite:///<out dir>/gradebook.db``), the class report
    ``<out dir>/report.html`` with ``misconceptions.csv`` and, if asked, a JSON dump and the LMS
    import file (``lms`` = "canvas" or "moodle", at ``lms_out``, default ``<out dir>/<lms>-grades.csv``).
    With ``cluster`` (a dask.distributed scheduler address) the submissions are graded on its
    workers (:mod:`autograder.cluster`) instead of the local pool; everything else is the same
    (``cluster_options``: ``connect_timeout``, ``workers_timeout`` seconds). ``disk_quota`` (bytes of
    writable space per submission) and ``nproc`` (processes + threads per kernel) override
    :data:`autograder.config.DISK_QUOTA` / :data:`~autograder.config.NPROC` for this batch.
    """
    if disk_quota is not None and (isinstance(disk_quota, bool) or not isinstance(disk_quota, int)
                                   or disk_quota < 16 * 1024 ** 2):
        raise GradingError(f"disk_quota: expected a whole number of bytes, at least 16 MiB, got {disk_quota!r}")
    if nproc is not None and (isinstance(nproc, bool) or not isinstance(nproc, int) or nproc < 16):
        raise GradingError(f"nproc: expected a whole number of processes, at least 16 (the kernel itself "
                           f"runs about a dozen threads), got {nproc!r}")
    if lms is not None:
        lms_export.check_ids(lms, [])
        if lms_assignment_id is not None:
            lms_export.canvas_header("x", lms_assignment_id)
    log = log or (lambda msg: print(msg, file=sys.stderr))
    ensure_tools_on_path()
    if use_sandbox and not cluster:  # on a cluster, every worker checks its own sandbox
        check_sandbox()
    elif not use_sandbox:
        log("WARNING: --no-sandbox: student code runs with this user's rights and sees its files")
    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    solutions = Path(solutions or REPO / "solutions").resolve()
    feedback_dir = Path(feedback_dir or out.parent / "feedback").resolve()
    db = db or f"sqlite:///{out.parent / 'gradebook.db'}"
    scratch = Path(tempfile.mkdtemp(prefix="autograder-batch-"))
    deadline = submission_timeout or max(120, 10 * timeout)
    if cluster:
        from autograder.cluster import ClusterError, ClusterRunner

        try:
            pool = ClusterRunner(cluster, deadline, use_sandbox=use_sandbox, log=log, **(cluster_options or {}))
            pool.prestart()  # connect, wait for a worker, check the workers' sandboxes
        except ClusterError as exc:
            shutil.rmtree(scratch, ignore_errors=True)
            raise GradingError(str(exc)) from None
    else:
        pool = WorkerPool(jobs, deadline)
        pool.prestart()  # the workers' imports overlap the preparation
    try:
        batch = _prepare(assignment, solutions, out, feedback_dir, db, scratch)
        subs, notebooks = _collect(submissions, assignment, batch, zip_regexp)                    # 1
        lms_job = None
        if lms is not None:
            try:
                lms_export.check_ids(lms, [s.student for s in subs])
            except ValueError as exc:
                raise GradingError(str(exc)) from None
            lms_job = {"kind": lms, "path": Path(lms_out or lms_export.default_path(lms, out.parent)).resolve(),
                       "assignment_id": lms_assignment_id, "info": {s.student: s.lms or {} for s in subs}}
        hide = [REPO, solutions, scratch, submissions if submissions.is_dir() else submissions.parent,
                out.parent, feedback_dir, Path.cwd()] + ([batch.db_file.parent] if batch.db_file else [])
        raws = _run(pool, subs, notebooks, batch, hide=hide, use_sandbox=use_sandbox, memory=memory,
                    timeout=timeout, progress=progress, disk_quota=disk_quota, nproc=nproc)        # 2, 3
        results = _judge(subs, notebooks, raws, batch, timeout)                                    # 4
        _record(results, batch, json_out, lms_job)                                                 # 5
        return results
    finally:
        pool.close()
        shutil.rmtree(scratch, ignore_errors=True)


def _write_csv(out: Path, spec, results):
    parts, manual = list(spec.parts), list(getattr(spec, "manual", {}))
    with atomic.open_atomic(out, "w", newline="") as f:  # a failed write leaves the old CSV
        w = csv.writer(f)
        w.writerow(["student_id", "assignment", "score", "max_score", "status"] + parts
                   + (["pending"] + manual if manual else []))
        for r in results:
            row = [r.student, r.assignment, f"{r.score:g}", f"{r.max_score:g}", r.status]
            row += [f"{r.parts[p].score:g}" for p in parts]
            if manual:
                row += [f"{r.pending:g}"] + ["pending" if r.manual.get(g, (0, None))[1] is None
                                            else f"{r.manual[g][1]:g}" for g in manual]
            w.writerow(row)


def exit_code(results) -> int:
    """0 when every submission got a grade (whatever its status), 1 if the grader failed on one."""
    return 0 if all(isinstance(r, SubmissionResult) and r.status != Status.ERROR.value for r in results) else 1
