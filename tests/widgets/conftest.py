"""Fixtures for the widget tests: a JupyterLab server on 127.0.0.1 (the browser, the static page servers and
the widget pages come from tests/browser.py, the suite's one Chromium)."""
from __future__ import annotations

import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def jupyterlab(tmp_path_factory):
    root = tmp_path_factory.mktemp("jlab")
    nbdir, cfg, runtime, settings, data = (root / d for d in ("notebooks", "config", "runtime", "settings", "data"))
    for d in (nbdir, cfg, runtime, settings, data):
        d.mkdir()
    # no news / update checks (no request to any other host)
    notif = settings / "@jupyterlab" / "apputils-extension"
    notif.mkdir(parents=True)
    (notif / "notification.jupyterlab-settings").write_text(json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    # every cell stays in the DOM (no virtual scrolling), so tests can address cells by index
    tracker = settings / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True)
    (tracker / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    token, port = secrets.token_hex(16), free_port()
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(cfg), JUPYTER_RUNTIME_DIR=str(runtime), JUPYTER_DATA_DIR=str(data),
               JUPYTERLAB_SETTINGS_DIR=str(settings), JUPYTERLAB_WORKSPACES_DIR=str(root / "workspaces"),
               PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    log = open(root / "server.log", "w")
    proc = subprocess.Popen(
        [str(BIN / "jupyter"), "lab", "--ip=127.0.0.1", f"--port={port}", "--no-browser",
         f"--ServerApp.token={token}", f"--ServerApp.root_dir={nbdir}", "--ServerApp.port_retries=0",
         "--LabApp.news_url="] + (["--allow-root"] if os.geteuid() == 0 else []),
        env=env, stdout=log, stderr=subprocess.STDOUT, cwd=nbdir)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail(f"jupyter lab did not start:\n{(root / 'server.log').read_text()[-3000:]}")
            time.sleep(0.3)
        yield {"base": base, "token": token, "log": root / "server.log", "notebooks": nbdir}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
