"""nbgrader settings shared by ``autograder/nbgrader_config.py`` (plain ``nbgrader`` CLI) and the grader."""
from __future__ import annotations

DEFAULT_CELL_TIMEOUT = 30  # seconds per cell; nbgrader interrupts the kernel, later cells still run


def apply(c, *, timeout: int = DEFAULT_CELL_TIMEOUT):
    """Put the course's nbgrader settings into the traitlets config ``c``.

    * ``Execute.timeout``: per-cell limit (it is this one, not ``ExecutePreprocessor.timeout``, that
      nbgrader honours); on timeout nbgrader interrupts the kernel and carries on;
    * ``OverwriteCells.add_missing_cells``: a deleted test or locked cell comes back from the source
      (otherwise it would silently be left ungraded);
    * ``LimitOutput``: megabytes of printing are cut to a few hundred lines;
    * ``ClearSolutions`` / ``ClearHiddenTests`` use nbgrader's default markers.
    """
    c.Execute.timeout = int(timeout)
    c.Execute.interrupt_on_timeout = True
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
    import os
    import sys

    bindir = os.path.dirname(sys.executable)
    parts = os.environ.get("PATH", "").split(os.pathsep)
    if bindir not in parts:
        os.environ["PATH"] = os.pathsep.join([bindir] + [p for p in parts if p])
