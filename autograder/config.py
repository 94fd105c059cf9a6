"""nbgrader settings shared by ``autograder/nbgrader_config.py`` (plain ``nbgrader`` CLI) and the grader."""
from __future__ import annotations

import functools
import os
import sys

DEFAULT_CELL_TIMEOUT = 30  # seconds per cell; nbgrader interrupts the kernel, later cells still run
DEFAULT_MEMORY = 2 * 1024 ** 3  # bytes of address space per student kernel (RLIMIT_AS)


def _env_int(name, default):
    value = os.environ.get(name, "").strip()
    if not value:
        return default
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"{name}: expected an integer, got {value!r}") from None


#: bytes of writable space per submission: its work dir, $HOME and /tmp share one size-limited tmpfs
#: inside the sandbox (a full one fails the student's writes with ENOSPC; the host disk is untouched).
#: Override with the environment variable AUTOGRADER_DISK_QUOTA (bytes).
DISK_QUOTA = _env_int("AUTOGRADER_DISK_QUOTA", 256 * 1024 ** 2)
#: most processes + threads the student's kernel may run at once (RLIMIT_NPROC of its sandbox uid; the
#: kernel itself uses about a dozen threads). Override with AUTOGRADER_NPROC.
NPROC = _env_int("AUTOGRADER_NPROC", 64)
#: the unprivileged uids (and equal gids) the sandboxed kernels run as: each grading worker claims one
#: of SANDBOX_UID_COUNT uids from SANDBOX_UID_FIRST on (ones that /etc/passwd knows are skipped), so
#: parallel submissions never share a process count. Override with AUTOGRADER_SANDBOX_UID_FIRST.
SANDBOX_UID_FIRST = _env_int("AUTOGRADER_SANDBOX_UID_FIRST", 61000)
SANDBOX_UID_COUNT = _env_int("AUTOGRADER_SANDBOX_UID_COUNT", 256)


def without_iri_format_checker():
    """Keep jsonschema from loading its IRI format checker, ``rfc3987_syntax``, in this process.

    That package builds about 40 Earley parsers when it is imported, and jsonschema imports it with
    itself, so every process that imports nbformat (each grading worker, each ``python -m autograder``
    command) spent 2.5-3 s of CPU on it (python-jsonschema/jsonschema#1428). Nothing the grader runs
    uses the ``iri`` formats: nbformat validates notebooks without a format checker, and nbgrader's and
    Jupyter's schemas use no ``iri`` format. jsonschema then leaves only those two formats unchecked.
    Call it before nbformat or jsonschema is imported (afterwards it changes nothing); only the grader's
    own processes call it, never a library import."""
    sys.modules.setdefault("rfc3987_syntax", None)   # a None entry: `import rfc3987_syntax` raises ImportError


def apply(c, *, timeout: int = DEFAULT_CELL_TIMEOUT):
    """Put the course's nbgrader settings into the traitlets config ``c``.

    * ``Execute.timeout``: per-cell limit (it is this one, not ``ExecutePreprocessor.timeout``, that
      nbgrader honours); on timeout nbgrader interrupts the kernel and carries on;
    * ``Execute.iopub_timeout``: once a cell's reply has come, how long to wait for the rest of its
      output (nbgrader's default, 4 s, with ``raise_on_iopub_timeout``). On a loaded machine the output
      can lag that long behind a cell that finished in time, and nbgrader then recorded a timeout: a
      correct submission came back ``timed out`` with every check passed. The wait ends as soon as the
      output is in, so it costs nothing otherwise; as long as the cell limit, it bounds a cell at twice that;
    * ``OverwriteCells.add_missing_cells``: a deleted test or locked cell comes back from the source
      (otherwise it would silently be left ungraded);
    * ``LimitOutput``: megabytes of printing are cut to a few hundred lines;
    * ``ClearSolutions`` / ``ClearHiddenTests`` use nbgrader's default markers.
    """
    c.Execute.timeout = int(timeout)
    c.Execute.interrupt_on_timeout = True
    c.Execute.iopub_timeout = int(timeout)
    c.Execute.startup_timeout = 120
    c.OverwriteCells.add_missing_cells = True
    c.LimitOutput.max_lines = 200
    c.LimitOutput.max_traceback = 40
    c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
    c.Autograde.create_student = True
    c.GenerateAssignment.create_assignment = True
    return c


def ensure_tools_on_path():
    """nbgrader runs ``alembic`` through $PATH: put this interpreter's bin directory first."""
    bindir = os.path.dirname(sys.executable)
    parts = os.environ.get("PATH", "").split(os.pathsep)
    if bindir not in parts:
        os.environ["PATH"] = os.pathsep.join([bindir] + [p for p in parts if p])


@functools.lru_cache(maxsize=None)
def _alembic_head() -> str:
    """nbgrader's gradebook schema version: the head revision of its own migration scripts, read in this
    process (what ``nbgrader.api.get_alembic_version`` asks an ``alembic heads`` subprocess for)."""
    from alembic.script import ScriptDirectory
    from nbgrader import dbutil

    return ScriptDirectory(dbutil.ALEMBIC_DIR).get_current_head()


def quick_gradebook_version():
    """Make nbgrader stamp each new gradebook with :func:`_alembic_head`, found once per process, instead
    of starting ``alembic heads`` each time (a new Python process: seconds per gradebook, and every
    grading batch creates one, for its course template). The same revision is written; if it cannot be
    read this way (several heads, a broken install), nbgrader's own subprocess is used."""
    import nbgrader.api

    original = getattr(nbgrader.api.get_alembic_version, "__wrapped__", nbgrader.api.get_alembic_version)

    def get_alembic_version() -> str:
        try:
            return _alembic_head()
        except Exception:
            return original()

    get_alembic_version.__wrapped__ = original
    nbgrader.api.get_alembic_version = get_alembic_version
