"""Fixtures for the book tests: one build per test session, through the same script as `make book`.

book/build.py is incremental (Sphinx re-reads changed pages, jupyter-cache re-executes changed
notebooks, and the whole cache is dropped when lessonkit changes), so calling it once per session
either reuses an up-to-date site in a few seconds or rebuilds what is stale.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from book_paths import BOOK, HTML, WRITTEN, glued_values
from browser import serving
from book_build import book_build_dir, start_book_build
from page_visits import visit_once

# the book's local Sphinx extensions (book/_ext: lessonkit_book, notebook_source), for the tests that build
# a page with them or convert a chapter: the one path entry of the book tests
sys.path.insert(0, str(BOOK / "_ext"))


BUILD_TIMEOUT = 1800   # s: a fresh clone's build on a loaded 2-core machine


@pytest.fixture(scope="session")
def built_book() -> Path:
    """The site built once per run: the build tests/conftest.py started in the background when the run's
    tests were collected (every xdist worker waits for the same one), or, when nothing started it (a
    test selected by node id after collection), a build of its own."""
    d = book_build_dir()
    if not (d / "started").exists():
        start_book_build()
    deadline = time.monotonic() + BUILD_TIMEOUT
    while not (d / "rc").exists():
        if time.monotonic() > deadline:
            pytest.fail(f"the book build did not finish in {BUILD_TIMEOUT} s (log: {d / 'build.log'})")
        time.sleep(1.0)
    rc = int((d / "rc").read_text() or 1)
    if rc:
        log = (d / "build.log").read_text(errors="replace") if (d / "build.log").exists() else ""
        pytest.fail(f"book build failed (exit {rc}):\n{log[-8000:]}")
    return HTML


@pytest.fixture(scope="session")
def glue(built_book) -> dict:
    """{chapter stem: {glue name: value}} for every executed chapter."""
    return {p.stem: glued_values(p) for p in WRITTEN}


@pytest.fixture(scope="session")
def site(built_book):
    """The built site served on 127.0.0.1."""
    with serving(built_book) as base:
        yield base


@pytest.fixture
def page_visit(browser_thread, site):
    """``page_visit(name)``: the one recorded visit of ``<name>.html`` (tests/book/page_visits.py), in the
    process's one Chromium (tests/browser.py: the tests of a page come from three modules, and a module's
    ``browser`` would be launched again each time pytest moves from one to the next)."""
    return lambda name: visit_once(browser_thread, site, name)
