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
import sys
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path

from autograder import atomic, feedback, gradebook, lms as lms_export, report
from autograder.cluster import ClusterRunner
from autograder.collect import collect_dir, collect_zip, validate
from autograder.config import ensure_tools_on_path
from autograder.pool import WorkerPool
from autograder.records import Cluster, GradeOptions, GradingError, Lms, RawResult, Sandbox, Status, Task
from autograder.sandbox import check_sandbox
from autograder.spec import load_spec
from autograder.verdict import SubmissionResult, grade as decide

__all__ = ["Cluster", "GradeOptions", "GradingError", "Lms", "RawResult", "Sandbox", "Status", "Task",
           "check_sandbox", "exit_code", "grade_batch", "write_csv"]

REPO = Path(__file__).resolve().parents[1]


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


def _gather(submissions: Path, assignment, scratch: Path, zip_regexp):
    """Step 1a: who submitted what (a folder of student folders, or an LMS zip unpacked into scratch)."""
    if submissions.is_file() and zipfile.is_zipfile(submissions):
        subs = collect_zip(submissions, assignment, scratch / "unzipped", zip_regexp)
    elif submissions.is_dir():
        subs = collect_dir(submissions, assignment)
    else:
        raise GradingError(f"SUBMISSIONS: {submissions} is neither a folder nor a zip file")
    if not subs:
        raise GradingError(f"SUBMISSIONS: no student folders or notebooks found in {submissions}")
    return subs


def _check(subs, batch: Batch):
    """Step 1b: each notebook validated (and repaired) into the scratch folder."""
    notebooks = {}
    for sub in subs:
        nb = validate(sub, batch.scratch / "inputs" / f"{sub.student}.ipynb", batch.release_nb)
        if nb is not None:
            notebooks[sub.student] = nb
    return notebooks


def _run(pool, subs, notebooks, batch: Batch, *, hide, sandbox: Sandbox, timeout, progress):
    """Step 2 (and 3, inside the kernels): one nbgrader autograde per valid submission."""
    tasks = [Task(student=sub.student, assignment=batch.spec.name,
                  notebook=str(batch.scratch / "inputs" / f"{sub.student}.ipynb"), template=str(batch.template),
                  job_dir=str(batch.scratch / "jobs" / sub.student), timeout=timeout, sandbox=sandbox,
                  hide=tuple(str(h) for h in hide), keep_autograded=bool(batch.spec.manual))
             for sub in subs if sub.student in notebooks]
    raws, lock = {}, threading.Lock()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc=f"grading {batch.spec.name}", unit="nb", file=sys.stderr)

    def done(task, raw):
        with lock:
            raws[task.student] = raw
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
            raw = raws.get(sub.student) or RawResult(grader_error="no result")
            status = raw.status
            r = decide(batch.spec, sub.student, raw, status, notebooks.get(sub.student), batch.course_cells)
            r.seconds = raw.seconds if sub.student in raws else None
            if raw.grader_error:
                r.status = Status.ERROR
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


def _record(results, batch: Batch, options: GradeOptions, lms_info):
    """Step 5: gradebook (serially, nbgrader's API), CSV, feedback pages, class report, LMS file, JSON.

    ``lms_info``: ``{student: the LMS zip file name's groups}`` for :func:`autograder.lms.write`."""
    if batch.spec.manual:
        _keep_for_formgrader(results, batch)
    gradebook.record(batch.db, results)
    if batch.spec.manual:  # written answers: what the instructor entered in formgrader, else pending
        entered = gradebook.manual_scores(batch.db, batch.spec.name)
        for r in results:
            mine = entered.get(r.student, {})
            r.manual = {gid: (pts, mine.get(gid)) for gid, pts in batch.spec.manual.items()}
    write_csv(batch.out, batch.spec, results)
    for r in results:
        feedback.write(r, batch.feedback_dir)
    report.write(batch.spec, results, batch.out.parent)   # report.html, misconceptions.csv
    lms = options.lms
    if lms is not None:
        path = Path(lms.out or lms_export.default_path(lms.kind, batch.out.parent)).resolve()
        lms_export.write(lms.kind, path, results, batch.spec.max_score, title=batch.spec.name,
                         assignment_id=lms.assignment_id, lms_info=lms_info)
    if options.json_out:
        atomic.write_text(options.json_out, json.dumps([r.to_json() for r in results], indent=1))


def grade_batch(submissions, assignment, out, options: GradeOptions | None = None,
                sandbox: Sandbox | None = None, *, log=None) -> list[SubmissionResult]:
    """Grade every submission of ``assignment`` (a folder or an LMS zip at ``submissions``) into the CSV
    ``out``; returns the list of SubmissionResult.

    ``options`` (:class:`GradeOptions`, default ``GradeOptions()``) holds the ``grade`` command's
    settings, ``sandbox`` (:class:`Sandbox`, default ``Sandbox()``: on) how student code runs, ``log``
    where warnings and notes go (default: stderr). Besides ``out`` it writes feedback HTML under
    ``options.feedback_dir`` (default ``<out dir>/feedback``), the gradebook at ``options.db`` (default
    ``sqlite:///<out dir>/gradebook.db``), the class report ``<out dir>/report.html`` with
    ``misconceptions.csv`` and, if asked, a JSON dump (``options.json_out``) and the LMS import file
    (``options.lms``). With ``options.cluster`` the submissions are graded on a Dask cluster's workers
    (:mod:`autograder.cluster`) instead of the local pool; everything else is the same.

    >>> grade_batch("submissions", "ch02-nees", "grades.csv", GradeOptions(jobs=4, lms=Lms("canvas")))  # doctest: +SKIP
    """
    options = GradeOptions() if options is None else options
    sandbox = Sandbox() if sandbox is None else sandbox
    if not isinstance(options, GradeOptions):
        raise ValueError(f"options: expected a GradeOptions record or None, got {options!r}")
    if not isinstance(sandbox, Sandbox):
        raise ValueError(f"sandbox: expected a Sandbox record or None, got {sandbox!r}")
    log = log or (lambda msg: print(msg, file=sys.stderr))
    ensure_tools_on_path()
    if sandbox.enabled and options.cluster is None:  # on a cluster, every worker checks its own sandbox
        check_sandbox()
    elif not sandbox.enabled:
        log("WARNING: --no-sandbox: student code runs with this user's rights and sees its files")
    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    solutions = Path(options.solutions or REPO / "solutions").resolve()
    feedback_dir = Path(options.feedback_dir or out.parent / "feedback").resolve()
    db = options.db or f"sqlite:///{out.parent / 'gradebook.db'}"
    scratch, pool = Path(tempfile.mkdtemp(prefix="autograder-batch-")), None
    try:
        subs = _gather(submissions, assignment, scratch, options.zip_regexp)                       # 1
        if options.lms is not None:  # refused before anything slow: an export that cannot work
            try:
                lms_export.check_ids(options.lms.kind, [s.student for s in subs])
            except ValueError as exc:
                raise GradingError(str(exc)) from None
        if options.cluster is not None:
            pool = ClusterRunner(options.cluster, options.deadline, use_sandbox=sandbox.enabled, log=log)
        else:
            pool = WorkerPool(options.jobs, options.deadline)
        pool.prestart()  # a cluster is checked now; the local workers' imports overlap the preparation
        batch = _prepare(assignment, solutions, out, feedback_dir, db, scratch)
        notebooks = _check(subs, batch)
        hide = [REPO, solutions, scratch, submissions if submissions.is_dir() else submissions.parent,
                out.parent, feedback_dir, Path.cwd()] + ([batch.db_file.parent] if batch.db_file else [])
        raws = _run(pool, subs, notebooks, batch, hide=hide, sandbox=sandbox, timeout=options.timeout,
                    progress=options.progress)                                                    # 2, 3
        results = _judge(subs, notebooks, raws, batch, options.timeout)                          # 4
        _record(results, batch, options, {s.student: s.lms or {} for s in subs})                  # 5
        return results
    finally:
        if pool is not None:
            pool.close()
        shutil.rmtree(scratch, ignore_errors=True)


def write_csv(out: Path, spec, results):
    """grades.csv: ``student_id, assignment, score, max_score, status``, one column per part and, with
    written answers, ``pending`` and one per answer (its score, or ``pending``)."""
    parts, manual = list(spec.parts), list(getattr(spec, "manual", {}))
    with atomic.open_atomic(out, "w", newline="") as f:  # a failed write leaves the old CSV
        w = csv.writer(f)
        w.writerow(["student_id", "assignment", "score", "max_score", "status"] + parts
                   + (["pending"] + manual if manual else []))
        for r in results:
            row = [r.student, r.assignment, f"{r.score:g}", f"{r.max_score:g}", str(r.status)]
            row += [f"{r.parts[p].score:g}" for p in parts]
            if manual:
                row += [f"{r.pending:g}"] + ["pending" if r.manual.get(g, (0, None))[1] is None
                                            else f"{r.manual[g][1]:g}" for g in manual]
            w.writerow(row)


def exit_code(results) -> int:
    """0 when every submission got a grade (whatever its status), 1 if the grader failed on one."""
    return 0 if all(isinstance(r, SubmissionResult) and r.status != Status.ERROR for r in results) else 1
