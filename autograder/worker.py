"""A grading worker: runs nbgrader's autograde on one submission at a time in its own course copy.

Started by the pool (:mod:`autograder.pool`) as ``python -m autograder.worker``; says ``READY`` on
stdout once its imports are done, then reads one JSON :class:`~autograder.records.Task` per line on
stdin and answers ``DONE <job_dir>`` on stdout once ``<job_dir>/result.json`` is written. The
result holds only *raw* facts (nbgrader's success flag, which cells errored with which exception
names, the values the kernel emitted); verdicts are the parent's job.

Each task gets a fresh course directory (source + a copy of the template gradebook + this one
submission), a fresh sandboxed kernelspec and an absolute, per-job ipc prefix for the kernel's sockets,
so parallel workers share no file, port or database.
"""
from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

from autograder import atomic
from autograder.records import RawResult, Task

MAX_EMIT_BYTES = 4 * 1024 ** 2


def read_emitted(path: Path):
    """Parse the kernel's emit file: a list of ``{"part", "name", "key", "fn", "refs", "code", "value"|"error"}``.

    Only the first ``MAX_EMIT_BYTES`` are read; malformed lines are counted, not trusted.
    """
    records, bad = [], 0
    if not path.is_file():
        return records, bad
    with open(path, "rb") as f:
        data = f.read(MAX_EMIT_BYTES)
    for line in data.decode("utf-8", "replace").splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            bad += 1
            continue
        if (type(rec) is dict and type(rec.get("part")) is str and type(rec.get("name")) is str
                and (rec.get("key") is None or type(rec.get("key")) is str)
                and ("value" in rec or type(rec.get("error")) is str)):
            records.append({k: rec[k] for k in ("part", "name", "key", "fn", "refs", "code", "value", "error")
                            if k in rec})
        else:
            bad += 1
    return records, bad


def cell_errors(nb_path: Path):
    """``{grade_id: [(ename, evalue), ...]}`` for the code cells of an executed notebook."""
    out = {}
    if not nb_path.is_file():
        return out
    try:
        nb = json.loads(nb_path.read_text())
    except (ValueError, OSError):
        return out
    for i, cell in enumerate(nb.get("cells", [])):
        gid = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id") or f"cell-{i}"
        errs = [(str(o.get("ename", ""))[:100], str(o.get("evalue", ""))[:300])
                for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if errs:
            out[gid] = errs
    return out


def output_texts(nb_path: Path):
    """Every text an executed notebook's code cells printed (streams, errors and their tracebacks)."""
    if not nb_path.is_file():
        return []
    try:
        nb = json.loads(nb_path.read_text())
    except (ValueError, OSError):
        return []
    out = []
    for cell in nb.get("cells", []):
        for o in cell.get("outputs", []) if cell.get("cell_type") == "code" else []:
            for key in ("text", "ename", "evalue", "traceback"):
                v = o.get(key)
                out.append("".join(v) if isinstance(v, list) else str(v or ""))
            data = o.get("data") or {}
            v = data.get("text/plain", "")
            out.append("".join(v) if isinstance(v, list) else str(v))
    return [t for t in out if t]


_UID = None  # (uid, lock) this worker's kernels run as, claimed once (see sandbox.claim_uid)


def sandbox_uid():
    global _UID
    from autograder import sandbox

    if os.geteuid() != 0:
        return None
    if _UID is None:
        _UID = sandbox.claim_uid()
    return _UID[0]


def run_task(task: Task) -> RawResult:
    """Grade ``task`` with nbgrader's autograde in a fresh course copy under its ``job_dir``."""
    from nbgrader.apps import NbGraderAPI
    from traitlets.config import Config

    from autograder import config as agconfig
    from autograder import sandbox

    agconfig.ensure_tools_on_path()
    job = Path(task.job_dir)
    student, assignment, box = task.student, task.assignment, task.sandbox
    shutil.rmtree(job, ignore_errors=True)
    course = job / "course"
    template = Path(task.template)
    shutil.copytree(template / "source", course / "source")
    shutil.copy(template / "gradebook.db", course / "gradebook.db")
    submitted = course / "submitted" / student / assignment
    submitted.mkdir(parents=True)
    shutil.copy(task.notebook, submitted / f"{assignment}.ipynb")
    work = course / "autograded" / student / assignment
    dirs = {name: job / name for name in ("runtime", "emit", "home", "tmp", "jupyter")}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)
    work.mkdir(parents=True, exist_ok=True)
    kjob = {"work": work, "runtime": dirs["runtime"], "emit": dirs["emit"], "home": dirs["home"],
            "tmp": dirs["tmp"], "emit_file": dirs["emit"] / "records.jsonl"}
    uid = sandbox_uid() if box.enabled else None
    kjob["emit_file"].touch()
    if uid is not None:  # the kernel may append to its emit file, and create nothing else on this disk
        os.chown(kjob["emit_file"], uid, uid)
        os.chmod(kjob["emit_file"], 0o600)
    quota, nproc = box.disk_quota or agconfig.DISK_QUOTA, box.nproc or agconfig.NPROC
    kname = sandbox.write_kernelspec(dirs["jupyter"], kjob, sandbox=box.enabled,
                                     hide=[Path(h) for h in task.hide], memory=box.memory,
                                     **({"uid": uid, "quota": quota, "nproc": nproc} if box.enabled else {}))
    os.environ["JUPYTER_PATH"] = str(dirs["jupyter"])
    os.environ["JUPYTER_RUNTIME_DIR"] = str(dirs["runtime"])
    os.environ["TMPDIR"] = str(dirs["runtime"])  # jupyter_client's temporary files, visible to the kernel

    c = Config()
    c.CourseDirectory.root = str(course)
    c.CourseDirectory.db_url = f"sqlite:///{course / 'gradebook.db'}"
    agconfig.apply(c, timeout=task.timeout)
    c.Execute.kernel_name = kname
    c.KernelManager.transport = "ipc"
    c.KernelManager.ip = str(dirs["runtime"] / "kernel")
    c.KernelManager.connection_file = str(dirs["runtime"] / "kernel.json")
    api = NbGraderAPI(config=c)
    monitor = sandbox.UsageMonitor(uid) if uid is not None else None
    if monitor is None:
        res = api.autograde(assignment, student, force=True, create=True)
    else:
        with monitor:
            res = api.autograde(assignment, student, force=True, create=True)
    text = (res.get("error") or "") + "\n" + (res.get("log") or "")
    records, bad = read_emitted(kjob["emit_file"])
    errors = cell_errors(work / f"{assignment}.ipynb")
    timed_out = ("CellTimeoutError" in text or "TimeoutError" in text
                 or any(e == "CellTimeoutError" for errs in errors.values() for e, _ in errs))
    died = "DeadKernelError" in text or "Kernel died" in text or "kernel died" in text
    hit = (sandbox.limits_hit(output_texts(work / f"{assignment}.ipynb"), monitor, quota=quota, nproc=nproc)
           if box.enabled else sandbox.LimitsHit())
    return RawResult(success=bool(res.get("success")), kernel_died=died, timed_out=timed_out, records=records,
                     bad_lines=bad, cell_errors=errors, notes=sandbox.limit_notes(hit, quota=quota, nproc=nproc),
                     log_tail=text[-4000:])


def main():
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # anything else printed goes to stderr, never into the protocol
    sys.stdout = sys.stderr
    import warnings

    warnings.filterwarnings("ignore")
    from autograder.config import without_iri_format_checker

    without_iri_format_checker()   # 2.5-3 s of CPU off each worker's start
    import nbgrader.apps
    import nbgrader.converters.autograde  # noqa: F401 - imported once per worker, so no task pays for it
    proto.write("READY\n")  # the pool times a submission from here, not from this worker's start
    proto.flush()
    for line in sys.stdin:
        task = Task.from_json(json.loads(line))
        job = Path(task.job_dir)
        try:
            result = run_task(task)
        except Exception as exc:  # reported to the parent, which marks this submission
            result = RawResult(grader_error=f"{type(exc).__name__}: {exc}")
        job.mkdir(parents=True, exist_ok=True)
        atomic.write_text(job / "result.json", json.dumps(result.to_dict()))
        proto.write(f"DONE {job}\n")
        proto.flush()


if __name__ == "__main__":
    main()
