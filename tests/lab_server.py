"""The student lab (``make lab``) and the instructor's (``make instructor-lab``) as the tests run them:
lab/start.py on 127.0.0.1, a free port, a token, stopped by PID at the end. A pytest plugin (loaded by
tests/conftest.py): the ``student_lab`` fixture is the run's ONE student JupyterLab, shared by the lab
tests (tests/lab), the widgets in JupyterLab (tests/widgets/test_*jupyterlab*.py) and the chapter read
as a notebook (tests/book/test_chapter_in_jupyterlab.py), which tests/conftest.py keeps on one
pytest-xdist worker; ``instructor_lab`` is started for the module that asks for it.

The student lab serves a copy of the repository's top (``exercises/`` and ``book/`` copied, so a test
may add a notebook there and no checkpoint lands in the repository; every other entry a symlink to the
repository's, so ``solutions/``, ``autograder/``, ``tests/`` ... are there to be refused) with lab/student's configuration, exactly as ``make lab``
serves the repository itself. The instructor lab serves the repository (read only: no test writes
there) with a throwaway Jupyter configuration, data and runtime folder."""
from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def mirror(root: Path) -> Path:
    """``root`` laid out like the repository's top: exercises/ and book/ copied, every other entry a symlink."""
    root.mkdir()
    for entry in sorted(REPO.iterdir()):
        if entry.name.startswith(".") or entry.name in ("exercises", "book"):
            continue
        (root / entry.name).symlink_to(entry)
    # copied, not linked: opening a notebook writes its checkpoint beside it (.ipynb_checkpoints/)
    for name in ("exercises", "book"):
        shutil.copytree(REPO / name, root / name,
                        ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_build", "node_modules", "__pycache__"))
    return root


def http_status(url) -> int:
    try:
        with urllib.request.urlopen(url, timeout=30) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


def start_lab(tmp: Path, *, instructor: bool, root: Path, extra=()):
    """Start lab/start.py; return (process, base URL, token, log path) once /api/status answers."""
    token, port = secrets.token_hex(16), free_port()
    for d in ("config", "data", "runtime"):
        (tmp / d).mkdir()
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(tmp / "config"), JUPYTER_DATA_DIR=str(tmp / "data"),
               JUPYTER_RUNTIME_DIR=str(tmp / "runtime"), JUPYTERLAB_SETTINGS_DIR=str(tmp / "settings"),
               JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
               PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    env.pop("LESSONKIT_BOOK_BUILD", None)        # a student's kernels, not a book build
    argv = [sys.executable, str(REPO / "lab" / "start.py"), f"--port={port}", f"--root={root}",
            f"--state={tmp / 'state'}"] + (["--instructor"] if instructor else []) + \
        ["--", f"--ServerApp.token={token}", "--ServerApp.port_retries=0", *extra]
    log_path = tmp / "server.log"
    log = open(log_path, "w")
    proc = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 180   # a loaded 2-core machine can take a minute or two
    while True:
        try:
            if http_status(f"{base}/api/status?token={token}") == 200:
                break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            stop(proc)
            log.close()
            pytest.fail(f"lab/start.py did not start:\n{log_path.read_text()[-3000:]}")
        time.sleep(0.5)
    return proc, base, token, log, log_path


def sessions(lab) -> list:
    """The notebook sessions on ``lab`` (each with its ``path`` and ``kernel`` model); raises OSError (an
    HTTP error, a refused connection, a timeout) when the server does not answer."""
    with urllib.request.urlopen(f"{lab['base']}/api/sessions?token={lab['token']}", timeout=10) as r:
        return json.load(r)


def stop_kernels(lab) -> None:
    """Shut down every session's kernel on ``lab`` (a test's notebooks are done; the shared server stays)."""
    base, token = lab["base"], lab["token"]
    try:
        found = sessions(lab)
    except OSError:
        return
    for s in found:
        req = urllib.request.Request(f"{base}/api/sessions/{s['id']}?token={token}", method="DELETE")
        try:
            urllib.request.urlopen(req, timeout=30).close()
        except OSError:
            pass


@contextlib.contextmanager
def lab_setting(lab, plugin: str, values: dict):
    """User settings of ``plugin`` (e.g. ``@jupyterlab/notebook-extension:tracker``) set to ``values`` on
    ``lab`` for the block, through JupyterLab's settings API, then back to the defaults: a page opened in
    the block reads them (the widget and chapter tests want every cell of a notebook in the DOM,
    ``windowingMode: none``, while the lab tests see the student's own defaults)."""
    def put(raw):
        req = urllib.request.Request(f"{lab['base']}/lab/api/settings/{plugin}", method="PUT",
                                     data=json.dumps({"raw": raw}).encode(),
                                     headers={"Authorization": f"token {lab['token']}",
                                              "Content-Type": "application/json"})
        urllib.request.urlopen(req, timeout=30).close()

    put(json.dumps(values))
    try:
        yield
    finally:
        put("{}")


@pytest.fixture(scope="session")
def student_lab(tmp_path_factory):
    """The student lab on a copy of the repository's top (``mirror``), with the JupyterLab app exposed
    to the page (``window.jupyterapp``); ``notebooks``/``tree`` are a scratch folder under book/ (where
    the student configuration lets a notebook be) for tests that write their own notebooks."""
    tmp = tmp_path_factory.mktemp("student_lab")
    root = mirror(tmp / "root")
    scratch = root / "book" / "scratch-tests"
    scratch.mkdir()
    proc, base, token, log, log_path = start_lab(tmp, instructor=False, root=root,
                                                 extra=["--LabApp.expose_app_in_browser=True"])
    try:
        yield {"base": base, "token": token, "root": root, "log": log_path, "pid": proc.pid,
               "notebooks": scratch, "tree": "book/scratch-tests"}
    finally:
        stop(proc)
        log.close()


@pytest.fixture(scope="module")
def instructor_lab(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("instructor_lab")
    proc, base, token, log, log_path = start_lab(tmp, instructor=True, root=REPO)
    try:
        yield {"base": base, "token": token, "root": REPO, "log": log_path, "pid": proc.pid}
    finally:
        stop(proc)
        log.close()


def stop(proc):
    proc.terminate()          # by its PID: lab/start.py execs jupyter lab in the same process
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


