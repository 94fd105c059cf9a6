"""The student lab's server configuration (``make lab``: JUPYTER_CONFIG_DIR=lab/student, see lab/start.py).

What a student sees from the repository's top: ``exercises/`` (with START.ipynb, the start page) and
``book/`` (the chapters, which open as live Jupytext notebooks). Every other top-level entry
(``solutions/``, ``autograder/``, ``tests/``, ``build/``, ``*.egg-info``, ...) is neither listed by the
file browser nor served by the contents API, the /files/ handler or a /lab/tree/... URL: the contents
manager answers 404 for it. Terminals are off. nbgrader's instructor server extensions (formgrader,
assignment list, course list) are off; its Validate extension stays on.

Out of view is not secret: the notebook kernels run as the user, so in a clone of the repository code
can still read solutions/. What students are handed is the bundle (``python -m autograder bundle``),
which has no solutions at all.
"""
import os
from pathlib import Path

from jupyter_server.files.handlers import FilesHandler
from jupyter_server.services.contents.largefilemanager import AsyncLargeFileManager
from tornado import web
from traitlets import default

try:
    from jupytext.config import JUPYTEXT_CONFIG_FILES
except ImportError:   # a lab without Jupytext (the chapters then open as text)
    JUPYTEXT_CONFIG_FILES = []

c = get_config()  # noqa: F821 - defined by traitlets when it loads this file

#: the top-level entries of the served folder a student sees (everything else is refused: a 404)
VISIBLE_TOP = ("exercises", "book")
#: reachable at the top but not listed: Jupytext's configuration files (not pyproject.toml: the
#: project's own file, so Jupytext's configuration for the course is a jupytext.toml)
CONFIG_TOP = tuple(JUPYTEXT_CONFIG_FILES)
#: not listed below the top either (the book's build output and tooling, caches); reachable by URL
HIDDEN_BELOW = ["_build", "_ext", "node_modules", "__pycache__", "*.egg-info", "*.pyc", "build.py",
                "package.json", "package-lock.json", "_config.yml", "_toc.yml", "references.bib"]


def refused(path) -> bool:
    """True for an API path outside what the student lab serves (any ``..`` is refused: the server
    would resolve ``exercises/../solutions`` inside its root)."""
    parts = [p for p in str(path).replace("\\", "/").split("/") if p not in ("", ".")]
    if ".." in parts:
        return True
    if not parts:
        return False
    return parts[0] not in VISIBLE_TOP and not (len(parts) == 1 and parts[0] in CONFIG_TOP)


class StudentContentsManager(AsyncLargeFileManager):
    """The default contents manager with every path outside VISIBLE_TOP refused, so it cannot be
    listed, opened, saved, renamed into, copied or downloaded, by the file browser or by URL
    (/api/contents/..., /files/..., /lab/tree/...)."""

    @default("files_handler_class")
    def _files_handler_class_default(self):
        return FilesHandler              # /files/ through this manager (not a static handler on root_dir)

    @default("files_handler_params")
    def _files_handler_params_default(self):
        return {"path": self.root_dir}   # StaticFileHandler's argument; FilesHandler.get does not use it

    def _get_os_path(self, path):
        self._refuse(path)
        return super()._get_os_path(path)

    async def file_exists(self, path=""):
        return not refused(path) and await super().file_exists(path)

    async def dir_exists(self, path):
        return not refused(path) and await super().dir_exists(path)

    async def is_hidden(self, path):
        return refused(path) or await super().is_hidden(path)

    # checkpoints live beside the file (.ipynb_checkpoints/): none is made, listed or restored there
    async def create_checkpoint(self, path):
        self._refuse(path)
        return await super().create_checkpoint(path)

    async def list_checkpoints(self, path):
        self._refuse(path)
        return await super().list_checkpoints(path)

    async def restore_checkpoint(self, checkpoint_id, path):
        self._refuse(path)
        return await super().restore_checkpoint(checkpoint_id, path)

    async def delete_checkpoint(self, checkpoint_id, path):
        self._refuse(path)
        return await super().delete_checkpoint(checkpoint_id, path)

    @staticmethod
    def _refuse(path):
        if refused(path):
            raise web.HTTPError(404, f"{path!r} is not part of the student lab")

    def should_list(self, name):
        # the top's listing asks about every entry: leave out the refused ones (a name is only a name
        # here, so an entry further down that has a refused top-level name is left out too)
        return name not in _unlisted_top(self.root_dir) and super().should_list(name)


def _unlisted_top(root):
    try:
        return set(os.listdir(root)) - set(VISIBLE_TOP)
    except OSError:
        return set()


def _guard_validate():
    """nbgrader's Validate service takes a path of its own (not through the contents manager): refuse
    the same paths there, so it cannot run, and report the test cells of, a notebook in solutions/."""
    try:
        from nbgrader.server_extensions.validate_assignment import handlers
    except ImportError:   # no nbgrader: no Validate button either
        return
    validate = handlers.ValidateAssignmentHandler.validate_notebook
    if getattr(validate, "student_lab", False):
        return

    def guarded(self, path):
        StudentContentsManager._refuse(path)
        return validate(self, path)

    guarded.student_lab = True
    handlers.ValidateAssignmentHandler.validate_notebook = guarded


_guard_validate()
c.ServerApp.contents_manager_class = StudentContentsManager
# the grader's files are refused above; listed here too, so no listing shows them under any folder
GRADER_GLOBS = ["solutions", "autograder", "tests", "build", "*.egg-info", "lab", "benchmarks", "gradebook.db"]
c.ContentsManager.hide_globs = ["__pycache__", "*.pyc", "*.pyo", ".DS_Store", "*~", *HIDDEN_BELOW, *GRADER_GLOBS]
c.ServerApp.terminals_enabled = False
c.ServerApp.jpserver_extensions = {
    "nbgrader.server_extensions.formgrader": False,
    "nbgrader.server_extensions.assignment_list": False,
    "nbgrader.server_extensions.course_list": False,
    "nbgrader.server_extensions.validate_assignment": True,
    "jupyter_server_terminals": False,
}
# JupyterLab's settings defaults for students: lab/student/settings/overrides.json (chapters open as
# Jupytext notebooks, no news fetching); page_config.json beside it turns off the plugins.
c.LabApp.app_settings_dir = str(Path(__file__).resolve().parent / "settings")
c.LabServerApp.app_settings_dir = c.LabApp.app_settings_dir
