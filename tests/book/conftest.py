"""Fixtures for the book tests: one build per test session, through the same script as `make book`.

book/build.py is incremental (Sphinx re-reads changed pages, jupyter-cache re-executes changed
notebooks, and the whole cache is dropped when lessonkit changes), so calling it once per session
either reuses an up-to-date site in a few seconds or rebuilds what is stale.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from book_paths import BOOK, HTML, ROOT, WRITTEN, glued_values
from browser import serving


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


@pytest.fixture(scope="session")
def site(built_book):
    """The built site served on 127.0.0.1 (the browser is tests/browser.py's one session Chromium)."""
    with serving(built_book) as base:
        yield base
