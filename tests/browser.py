"""The test suite's one headless Chromium, as a pytest plugin (loaded by tests/conftest.py).

Everything a browser test needs is defined here once: the Debian Chromium path and its flags (no
background networking, no component updates, no sync, no first-run work), ONE session-wide browser,
static-file servers on 127.0.0.1, and ``open_page`` for the widget pages (served, loaded, waited for,
console errors collected and asserted empty at teardown). Tests that use the ``browser`` fixture are
marked ``browser`` by tests/conftest.py.

benchmarks/widgets.py reads ``CHROMIUM`` and ``CHROMIUM_ARGS`` from this file too.
"""
from __future__ import annotations

import contextlib
import functools
import http.server
import shutil
import threading

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
)


def launch(playwright):
    """Debian Chromium with the suite's flags, from a started ``sync_playwright()``."""
    return playwright.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS))


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep pytest's output clean
        pass


@contextlib.contextmanager
def serving(directory):
    """Serve ``directory`` on 127.0.0.1 (a free port) for the block; yields the base URL."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(directory)))
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="module")
def browser():
    """One Chromium per test module (each test opens its own page or context in it).

    Not per session: Playwright's sync API keeps an asyncio event loop running in the main thread
    while it is open, and a later module that runs notebooks through nbclient (``asyncio.run``) would
    fail with "asyncio.run() cannot be called from a running event loop". Closing it at the end of
    each module keeps the grading and notebook tests free of it."""
    if not shutil.which(CHROMIUM):
        pytest.skip("Debian chromium is not installed")
    sync_api = pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")
    with sync_api.sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


@pytest.fixture(scope="session")
def serve_dir():
    """``serve_dir(path)`` -> base URL; one server per directory, all shut down at the end of the session."""
    stack, urls = contextlib.ExitStack(), {}

    def start(path):
        key = str(path)
        if key not in urls:
            urls[key] = stack.enter_context(serving(path))
        return urls[key]

    with stack:
        yield start


@contextlib.contextmanager
def open_page(browser, base, path, ready, width=1100, height=900, console=("error", "warning")):
    """A page of ``browser`` at ``base/path``, waited for until ``ready`` (a CSS selector) is there.

    Console messages of the types in ``console`` and uncaught page errors are collected in
    ``page.lessonkit_errors`` (``"type: text"``), every request URL in ``page.lessonkit_requests``; when
    the block ends without an exception the errors must be none."""
    page = browser.new_page(viewport={"width": width, "height": height})
    errors, requests = [], []
    page.on("console", lambda m: m.type in console and errors.append(f"{m.type}: {m.text}"))
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.on("request", lambda r: requests.append(r.url))
    page.lessonkit_errors, page.lessonkit_requests, page.lessonkit_base = errors, requests, base
    try:
        page.goto(f"{base}/{path}")
        page.wait_for_selector(ready)
        yield page
        assert errors == [], errors
    finally:
        page.close()


@pytest.fixture(scope="module")
def widget_page(browser, serve_dir, tmp_path_factory):
    """``with widget_page(widgets, ready, width=...) as page``: the widgets alone on a static page.

    Module-scoped page fixtures of the widget tests are built on it, so each test file writes its page
    once and keeps one tab open for all its tests."""

    @contextlib.contextmanager
    def make(widgets, ready, **kwargs):
        from lessonkit.widgets import static_page

        site = tmp_path_factory.mktemp("widget_site")
        (site / "index.html").write_text(static_page(list(widgets)), encoding="utf-8")
        with open_page(browser, serve_dir(site), "index.html", ready, **kwargs) as page:
            yield page

    return make
