"""nbgrader configuration of the course, for the plain ``nbgrader`` CLI.

Copy (or symlink) this file into an nbgrader course root, or pass ``--config`` with its path. The
``python -m autograder`` CLI builds the same settings programmatically (``autograder.config.apply``) and
adds the sandboxed kernel, the ipc transport and the per-worker course copies on top.
"""
from autograder.config import apply

c = get_config()  # noqa: F821 - provided by traitlets when nbgrader loads this file
apply(c)
