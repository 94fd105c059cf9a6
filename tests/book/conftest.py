"""Fixtures for the book tests: one build per test session, through the same script as `make book`.

book/build.py is incremental (Sphinx re-reads changed pages, jupyter-cache re-executes changed
notebooks, and the whole cache is dropped when lessonkit changes), so calling it once per session
either reuses an up-to-date site in a few seconds or rebuilds what is stale.
"""
from __future__ import annotations

import functools
import http.server
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from book_paths import BOOK, HTML, ROOT, WRITTEN, glued_values


@pytest.fixture(scope="session")
def built_book() -> Path:
    proc = subprocess.run([sys.executable, str(BOOK / "build.py"), "--quiet"], cwd=ROOT,
                          capture_output=True, text=True, timeout=900)
    if proc.returncode:
        pytest.fail(f"book build failed (exit {proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return HTML


@pytest.fixture(scope="session")
def glue(built_book) -> dict:
    """{chapter stem: {glue name: value}} for every executed chapter."""
    return {p.stem: glued_values(p) for p in WRITTEN}


CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def site(built_book):
    if not shutil.which(CHROMIUM):
        pytest.skip("Debian chromium is not installed")
    pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(built_book)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="module")
def browser(site):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()
