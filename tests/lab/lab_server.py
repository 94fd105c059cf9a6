"""The student lab (``make lab``) and the instructor's (``make instructor-lab``) as the tests run them:
lab/start.py on 127.0.0.1, a free port, a token, stopped by PID at the end of the module.

The student lab serves a copy of the repository's top (``exercises/`` and ``book/`` copied, so a test
may add a notebook there and no checkpoint lands in the repository; every other entry a symlink to the
repository's, so ``solutions/``, ``autograder/``, ``tests/`` ... are there to be refused) with lab/student's configuration, exactly as ``make lab``
serves the repository itself. The instructor lab serves the repository (read only: no test writes
there) with a throwaway Jupyter configuration, data and runtime folder."""
from __future__ import annotations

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

REPO = Path(__file__).resolve().parents[2]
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


def start_lab(tmp: Path, *, instructor: bool, root: Path):
    """Start lab/start.py; return (process, base URL, token, log path) once /api/status answers."""
    token, port = secrets.token_hex(16), free_port()
    for d in ("config", "data", "runtime"):
        (tmp / d).mkdir()
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(tmp / "config"), JUPYTER_DATA_DIR=str(tmp / "data"),
               JUPYTER_RUNTIME_DIR=str(tmp / "runtime"), JUPYTERLAB_SETTINGS_DIR=str(tmp / "settings"),
               JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
               PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    argv = [sys.executable, str(REPO / "lab" / "start.py"), f"--port={port}", f"--root={root}",
            f"--state={tmp / 'state'}"] + (["--instructor"] if instructor else []) + \
        ["--", f"--ServerApp.token={token}", "--ServerApp.port_retries=0"]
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


def stop(proc):
    proc.terminate()          # by its PID: lab/start.py execs jupyter lab in the same process
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


