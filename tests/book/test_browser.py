"""The built site in a real browser (Debian chromium driven by Playwright), with every other origin cut off.

Each page is served from 127.0.0.1; any request to another origin is aborted and counted as a failure,
as is any console error, uncaught page error or failed same-origin response. On top: MathJax rendered,
search answers, download buttons are there, and each widget is on its chapter and renders. The pages
are read from their one visit (tests/book/page_visits.py), shared with the phone and accessibility
sweeps.
"""
from __future__ import annotations

from urllib.parse import urlsplit

import pytest

from book_paths import CHAPTERS, WRITTEN
from page_visits import page_params

pytestmark = pytest.mark.browser

PAGES = ["index"] + [p.stem for p in CHAPTERS] + ["glossary", "bibliography", "genindex"]
# data-widget name -> the chapter page that embeds it
WIDGETS = {"the_lie": "00-the-lie", "anatomy": "01-error-metrics", "distribution": "01-error-metrics",
           "nees_prober": "02-nees", "nis_monitor": "03-nis", "crlb_race": "04-crlb", "campaign": "05-monte-carlo",
           "trajectory_xray": "06-ate-rpe", "honest_meter": "07-trial-statistics", "lab": "08-lab"}


class Visit:
    """One page load with its problems recorded: foreign requests (aborted), console errors, page errors."""

    def __init__(self, browser, base, path):
        self.base = base
        self.problems = []
        self.page = browser.new_page(viewport={"width": 1280, "height": 900})
        self.page.route("**/*", self._route)
        self.page.on("console", lambda m: m.type == "error" and self.problems.append(f"console: {m.text}"))
        self.page.on("pageerror", lambda e: self.problems.append(f"page error: {e}"))
        self.page.on("response", lambda r: r.status >= 400 and self.problems.append(f"HTTP {r.status} {r.url}"))
        self.page.goto(f"{base}/{path}", wait_until="load")

    def _route(self, route):
        url = route.request.url
        if urlsplit(url)[:2] != urlsplit(self.base)[:2] and not url.startswith(("data:", "blob:")):
            self.problems.append(f"foreign request: {url}")
            route.abort()
        else:
            route.continue_()

    def close(self):
        self.page.close()


@pytest.mark.parametrize("name", list(page_params(PAGES)))
def test_page_is_clean_offline(page_visit, name):
    v = page_visit(name)
    assert v.typeset >= v.math, f"{name}.html: {v.math} maths, {v.typeset} typeset by MathJax"
    assert not v.problems, f"{name}.html:\n" + "\n".join(v.problems)


@pytest.mark.parametrize("chapter", list(page_params([p.stem for p in WRITTEN])))
def test_chapter_has_rendered_math_and_download_buttons(page_visit, chapter):
    v = page_visit(chapter)
    assert v.typeset >= 1, f"{chapter}.html: no maths typeset"
    for suffix in (".ipynb", ".md"):
        assert v.downloads[suffix] == 1, suffix
    assert v.copy_buttons >= 1          # sphinx-copybutton on code cells


def test_search_finds_nees(browser_thread, site):
    hits, problems = browser_thread.run(_search_nees, site)
    assert any("02-nees.html" in h for h in hits), hits
    assert not problems, "\n".join(problems)


def _search_nees(browser, site):
    v = Visit(browser, site, "search.html?q=NEES")
    try:
        v.page.wait_for_selector("#search-results ul.search li", timeout=20_000)
        return v.page.locator("#search-results ul.search li a").evaluate_all("els => els.map(e => e.href)"), v.problems
    finally:
        v.close()


def test_the_map_names_every_widget():
    from lessonkit.widgets import WIDGET_NAMES

    assert sorted(WIDGETS) == sorted(WIDGET_NAMES)


@pytest.mark.parametrize("widget", [pytest.param(w, marks=pytest.mark.xdist_group(f"page:{WIDGETS[w]}"), id=w)
                                    for w in sorted(WIDGETS)])
def test_widget_is_on_its_chapter(page_visit, widget):
    chapter = WIDGETS[widget]
    v = page_visit(chapter)
    seen = v.widgets.get(widget)
    assert seen is not None, f"{chapter}.html has no {widget} widget"
    assert seen["count"] == 1, seen
    assert seen["drawn"], f"{widget} drew no SVG or canvas on {chapter}.html"
    assert seen["controls"] >= 1, "no controls rendered"
    assert not v.problems, "\n".join(v.problems)
