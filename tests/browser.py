"""The test suite's one headless Chromium, as a pytest plugin (loaded by tests/conftest.py).

Everything a browser test needs is defined here once: the Debian Chromium path and its flags (no
background networking, no component updates, no sync, no first-run work), ONE session-wide browser,
static-file servers on 127.0.0.1, and ``open_page`` for the widget pages (served, loaded, waited for,
console errors collected and asserted empty at teardown). Tests that use the ``browser`` fixture are
marked ``browser`` by tests/conftest.py.

``browser_thread`` is the same Chromium for a whole test process, kept in a thread of its own (so the
main thread's asyncio stays free, see ``browser``): the built-book tests, whose tests of one page come
from three modules, use it instead of launching a Chromium each time pytest moves between them.

benchmarks/widgets.py reads ``CHROMIUM`` and ``CHROMIUM_ARGS`` from this file too.
"""
from __future__ import annotations

import concurrent.futures
import contextlib
import functools
import http.server
import queue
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
    _skip_without_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


def _skip_without_chromium():
    if not shutil.which(CHROMIUM):
        pytest.skip("Debian chromium is not installed")
    pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")


class BrowserThread:
    """One Chromium driven from a thread of its own: ``run(fn, *args)`` calls ``fn(browser, *args)`` in that
    thread and returns its result (or raises its exception) in the caller's.

    Playwright's sync API is bound to the thread that started it, and keeps its asyncio loop running
    there; in a thread of its own it can stay open for the whole process without getting in the way of
    ``asyncio.run`` in the main thread (nbclient). Chromium is launched by the first ``run``."""

    def __init__(self):
        self._jobs: queue.Queue = queue.Queue()
        self._thread = threading.Thread(target=self._serve, name="chromium", daemon=True)
        self._thread.start()

    def _serve(self):
        from playwright.sync_api import sync_playwright

        with sync_playwright() as p:
            browser = None
            while (job := self._jobs.get()) is not None:
                fn, args, done = job
                try:
                    browser = browser or launch(p)
                    done.set_result(fn(browser, *args))
                except BaseException as e:  # noqa: BLE001 - handed to the caller
                    done.set_exception(e)
            if browser is not None:
                browser.close()

    def run(self, fn, *args):
        done = concurrent.futures.Future()
        self._jobs.put((fn, args, done))
        return done.result()

    def close(self):
        self._jobs.put(None)
        self._thread.join(timeout=60)


@pytest.fixture(scope="session")
def browser_thread():
    """The process's one :class:`BrowserThread` (launched on first use, closed at the end of the session)."""
    _skip_without_chromium()
    b = BrowserThread()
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
