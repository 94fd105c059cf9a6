"""The typed records of a grading batch: what the caller asks for, what a worker is told, what it says.

* :class:`GradeOptions` (with :class:`Lms` and :class:`Cluster`) and :class:`Sandbox`: the settings of
  :func:`autograder.grade.grade_batch`, one field per ``grade`` flag, each checked when the record is
  made (a bad value raises ValueError naming the field);
* :class:`Task`: one submission for a grading worker (the local pool's or a Dask worker's);
* :class:`RawResult`: what the worker reports back, facts only (never a verdict);
* :class:`Status`: what happened to a submission (the ``status`` column of grades.csv).

This module imports no other grading step, so every step can import it (no cycles).
"""
from __future__ import annotations

import enum
import os
import re
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from autograder.collect import ZIP_REGEXP
from autograder.config import DEFAULT_CELL_TIMEOUT, DEFAULT_MEMORY

#: the smallest writable space and process limit a sandboxed kernel can start with
MIN_DISK_QUOTA = 16 * 1024 ** 2
MIN_NPROC = 16          # the kernel itself runs about a dozen threads
MIN_MEMORY = 256 * 1024 ** 2
CONNECT_TIMEOUT = 10.0  # seconds for the Dask scheduler to answer
WORKERS_TIMEOUT = 300.0  # seconds a scheduler may stay without workers
LMS_KINDS = ("canvas", "moodle")   # the import formats autograder.lms writes
_ADDRESS = re.compile(r"^(?:(tcp|tls|ws|wss|inproc|ucx)://)?[^\s/:]+(?::\d{1,5})?$")


class GradingError(RuntimeError):
    """A batch cannot be graded (no sandbox, no submissions, an unreachable cluster, ...)."""


class Status(enum.StrEnum):
    """What happened to a submission (the CSV's ``status`` column; compares equal to its text)."""
    GRADED = "graded"
    KERNEL_DIED = "kernel died"
    TIMED_OUT = "timed out"
    INVALID = "invalid"
    ERROR = "error"          # the grader itself failed on this submission



# ---- checks shared by the records -------------------------------------------------------------------
def _whole(name, value, lowest, what):
    if isinstance(value, bool) or not isinstance(value, int) or value < lowest:
        raise ValueError(f"{name}: expected {what}, got {value!r}")


def _seconds(name, value, *, optional=False):
    if optional and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ValueError(f"{name}: expected a positive number of seconds, got {value!r}")


def _path(record, name, *, optional=True):
    """Field ``name`` as a Path (None stays None when ``optional``)."""
    value = getattr(record, name)
    if value is None and optional:
        return
    if not isinstance(value, (str, os.PathLike)) or not str(value):
        raise ValueError(f"{name}: expected a path, got {value!r}")
    object.__setattr__(record, name, Path(value))


def check_assignment_id(value):
    """Canvas's assignment id: None or a whole number (the one in the assignment's URL)."""
    if value is not None and (isinstance(value, bool) or not str(value).isdigit()):
        raise ValueError(f"assignment_id: expected Canvas's numeric assignment id, got {value!r}")


def _flag(name, value):
    if not isinstance(value, bool):
        raise ValueError(f"{name}: expected True or False, got {value!r}")


# ---- what the caller asks for ------------------------------------------------------------------------
@dataclass(frozen=True)
class Sandbox:
    """How student code runs: in the bubblewrap sandbox (``enabled``, the default; ``--no-sandbox``
    turns it off, for trusted code only) with ``memory`` bytes of address space, ``disk_quota`` bytes
    of writable space (``--disk-quota`` MiB) and at most ``nproc`` processes + threads (``--nproc``).
    ``disk_quota`` / ``nproc`` None: the grading worker's :data:`autograder.config.DISK_QUOTA` /
    :data:`~autograder.config.NPROC` (``$AUTOGRADER_DISK_QUOTA``, ``$AUTOGRADER_NPROC``)."""
    enabled: bool = True
    memory: int = DEFAULT_MEMORY
    disk_quota: int | None = None
    nproc: int | None = None

    def __post_init__(self):
        _flag("enabled", self.enabled)
        _whole("memory", self.memory, MIN_MEMORY, f"a whole number of bytes, at least {MIN_MEMORY // 2**20} MiB")
        if self.disk_quota is not None:
            _whole("disk_quota", self.disk_quota, MIN_DISK_QUOTA,
                   f"a whole number of bytes, at least {MIN_DISK_QUOTA // 2**20} MiB")
        if self.nproc is not None:
            _whole("nproc", self.nproc, MIN_NPROC, f"a whole number of processes, at least {MIN_NPROC} "
                   "(the kernel itself runs about a dozen threads)")


@dataclass(frozen=True)
class Lms:
    """Also write the grades in an LMS's import format: ``kind`` "canvas" or "moodle" (``--lms``), at
    ``out`` (``--lms-out``, default ``<out dir>/<kind>-grades.csv``); Canvas's numeric
    ``assignment_id`` (``--lms-assignment-id``) makes the import update that assignment."""
    kind: str
    out: Path | None = None
    assignment_id: int | str | None = None

    def __post_init__(self):
        if self.kind not in LMS_KINDS:
            raise ValueError(f"kind: expected one of {', '.join(LMS_KINDS)}, got {self.kind!r}")
        _path(self, "out")
        check_assignment_id(self.assignment_id)


@dataclass(frozen=True)
class Cluster:
    """Grade on a dask.distributed scheduler's workers (``--cluster ADDRESS``): give up when it does not
    answer within ``connect_timeout`` seconds or has no workers for ``workers_timeout`` seconds."""
    address: str
    connect_timeout: float = CONNECT_TIMEOUT
    workers_timeout: float = WORKERS_TIMEOUT

    def __post_init__(self):
        address = self.address.strip() if isinstance(self.address, str) else self.address
        if not isinstance(address, str) or not _ADDRESS.match(address):
            raise ValueError(f"address: --cluster {self.address!r} is not a Dask scheduler address (expected "
                             "e.g. tcp://scheduler-host:8786)")
        object.__setattr__(self, "address", address)
        _seconds("connect_timeout", self.connect_timeout)
        _seconds("workers_timeout", self.workers_timeout)


@dataclass(frozen=True)
class GradeOptions:
    """Everything :func:`autograder.grade.grade_batch` may be told besides what to grade and the sandbox.

    ``jobs`` parallel grading workers (ignored on a ``cluster``); ``timeout`` seconds per cell;
    ``submission_timeout`` wall-clock seconds per submission (None: ``max(120, 10 x timeout)``);
    ``solutions`` folder (None: the repository's); ``feedback_dir`` (None: ``<out dir>/feedback``);
    ``db`` the gradebook's SQLAlchemy URL (None: ``sqlite:///<out dir>/gradebook.db``); ``json_out``
    a file for the full results; ``zip_regexp`` the file names of an LMS zip; ``progress`` a progress
    bar on stderr; ``lms`` an :class:`Lms` export; ``cluster`` a :class:`Cluster` to grade on.
    """
    jobs: int = 2
    timeout: int = DEFAULT_CELL_TIMEOUT
    submission_timeout: float | None = None
    solutions: Path | None = None
    feedback_dir: Path | None = None
    db: str | None = None
    json_out: Path | None = None
    zip_regexp: str = ZIP_REGEXP
    progress: bool = True
    lms: Lms | None = None
    cluster: Cluster | None = None

    def __post_init__(self):
        _whole("jobs", self.jobs, 1, "a whole number of workers, at least 1")
        _whole("timeout", self.timeout, 1, "a whole number of seconds per cell, at least 1")
        _seconds("submission_timeout", self.submission_timeout, optional=True)
        for name in ("solutions", "feedback_dir", "json_out"):
            _path(self, name)
        if self.db is not None and (not isinstance(self.db, str) or "://" not in self.db):
            raise ValueError(f"db: expected an SQLAlchemy URL such as sqlite:///gradebook.db, got {self.db!r}")
        try:
            re.compile(self.zip_regexp)
        except (TypeError, re.error) as exc:
            raise ValueError(f"zip_regexp: expected a regular expression, got {self.zip_regexp!r} ({exc})") from None
        _flag("progress", self.progress)
        if self.lms is not None and not isinstance(self.lms, Lms):
            raise ValueError(f"lms: expected an Lms(kind, ...) record or None, got {self.lms!r}")
        if self.cluster is not None and not isinstance(self.cluster, Cluster):
            raise ValueError(f"cluster: expected a Cluster(address, ...) record or None, got {self.cluster!r}")

    @property
    def deadline(self) -> float:
        """Wall-clock seconds one submission may take."""
        return float(self.submission_timeout or max(120, 10 * self.timeout))


# ---- what a worker is told, and what it says ---------------------------------------------------------
@dataclass(frozen=True)
class Task:
    """One submission for a grading worker: grade ``notebook`` of ``student`` in a fresh course copy
    under ``job_dir`` made from the course ``template``, ``timeout`` seconds per cell, under
    ``sandbox``, with the paths ``hide`` covered; ``keep_autograded``: the autograded notebook is
    wanted back (written answers go to formgrader). Travels as JSON (:meth:`to_json`) to the local
    pool's workers and pickled to Dask's."""
    student: str
    assignment: str
    notebook: str
    template: str
    job_dir: str
    timeout: int
    sandbox: Sandbox
    hide: tuple = ()
    keep_autograded: bool = False

    def __post_init__(self):
        for name in ("student", "assignment"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise ValueError(f"{name}: expected a non-empty string, got {getattr(self, name)!r}")
        for name in ("notebook", "template", "job_dir"):
            if not isinstance(getattr(self, name), (str, os.PathLike)):
                raise ValueError(f"{name}: expected a path, got {getattr(self, name)!r}")
            object.__setattr__(self, name, str(getattr(self, name)))
        _whole("timeout", self.timeout, 1, "a whole number of seconds per cell, at least 1")
        if not isinstance(self.sandbox, Sandbox):
            raise ValueError(f"sandbox: expected a Sandbox record, got {self.sandbox!r}")
        object.__setattr__(self, "hide", tuple(str(h) for h in self.hide))
        _flag("keep_autograded", self.keep_autograded)

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict) -> "Task":
        return cls(**dict(data, sandbox=Sandbox(**data["sandbox"]), hide=tuple(data.get("hide", ()))))


@dataclass
class RawResult:
    """What one worker reports about one submission (JSON in ``<job>/result.json``): facts only."""
    success: bool = False
    kernel_died: bool = False
    timed_out: bool = False
    whole_timeout: bool = False       # the submission's wall-clock limit, not one cell's
    records: list = field(default_factory=list)   # the kernel's emitted check records
    bad_lines: int = 0
    cell_errors: dict = field(default_factory=dict)  # grade_id -> [(ename, evalue)]
    grader_error: str | None = None   # the grader itself failed (worker crash, exception)
    notes: list = field(default_factory=list)  # sandbox limits the kernel ran into (disk quota, processes)
    log_tail: str = ""
    seconds: float = 0.0

    @classmethod
    def of(cls, data) -> "RawResult":
        """A RawResult from its JSON dict (unknown keys ignored)."""
        if isinstance(data, cls):
            return data
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in dict(data or {}).items() if k in known})

    def to_dict(self) -> dict:
        return asdict(self)

    def get(self, key, default=None):  # mapping-style reads (the verdict also takes plain dicts)
        return getattr(self, key, default)

    @property
    def status(self) -> Status:
        if self.whole_timeout:
            return Status.TIMED_OUT
        if self.kernel_died:
            return Status.KERNEL_DIED
        if self.timed_out:
            return Status.TIMED_OUT
        if not self.success:
            return Status.INVALID
        return Status.GRADED
