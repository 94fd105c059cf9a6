"""One visit per built page, shared by the page sweeps (offline, phone, accessibility, math and widgets).

Loading a page of the book in Chromium, waiting for MathJax and the widgets, and running axe-core over it
twice is most of what a page check costs. ``page_visit(name)`` loads the page once per test process (in
the process's one Chromium, tests/browser.py's ``browser_thread``) and records everything the sweeps
check, at a phone's width (390 px) and then, resized, a desktop's (1280 px). Each width is checked once
the page has settled: maths typeset, widgets drawn, fonts loaded, and the theme's tab stops on the boxes
that scroll (set 300 ms after MathJax's and the widgets' changes and after a resize) where it puts them.

- problems: requests to any other origin (aborted), console errors, uncaught page errors and failed
  same-origin responses, over the whole visit;
- maths: the ``span.math``/``div.math`` elements and the MathJax containers typeset from them;
- the phone layout: how far the page scrolls sideways, and every SVG figure's width, scroll box,
  caption and focusable link (``FIGURES``);
- axe-core's WCAG 2 A/AA violations at each width;
- at the desktop width: the notebook and source download links, the copy buttons, and each widget's
  root, whether it drew (an SVG or canvas) and how many controls it has.

The sweeps' tests of one page are put in one pytest-xdist group (``page_params``), so the page is visited
once per run, not once per sweep.
"""
from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from urllib.parse import urlsplit

import pytest

from book_paths import BOOK

AXE = BOOK / "node_modules" / "axe-core" / "axe.min.js"
AXE_TAGS = ["wcag2a", "wcag2aa"]   # WCAG 2.0 A and AA (2.1 adds label-content-name-mismatch on the theme's buttons)
WIDTHS = {"phone": (390, 844), "desktop": (1280, 900)}

FIGURES = """() => [...document.querySelectorAll('.bd-article img[src$=".svg"]')].map((img) => {
    const fig = img.closest('figure');
    const box = fig || img.parentElement;
    const cap = fig && fig.querySelector(':scope > figcaption');
    return {
        src: img.getAttribute('src'),
        width: img.getBoundingClientRect().width,
        inFigure: !!fig,
        overflowX: getComputedStyle(box).overflowX,
        boxWidth: box.clientWidth,
        // something inside the scroll box that can take keyboard focus (a hidden link cannot)
        focusable: !!fig && [...fig.querySelectorAll('a[href], [tabindex]:not([tabindex="-1"])')]
            .some((el) => getComputedStyle(el).visibility !== 'hidden' && el.getClientRects().length > 0),
        label: cap ? cap.textContent.trim() : '',
        captionWidth: cap ? cap.getBoundingClientRect().width : 0,
    };
})"""

WIDGET_ROOTS = """() => {
    const out = {};
    for (const root of document.querySelectorAll('.lessonkit-widget[data-widget]')) {
        const name = root.dataset.widget;
        const seen = out[name] || {count: 0, drawn: false, controls: 0};
        seen.count += 1;
        seen.drawn = seen.drawn || root.querySelector('svg, canvas') !== null;
        seen.controls = Math.max(seen.controls, root.querySelectorAll('input, select, button').length);
        out[name] = seen;
    }
    return out;
}"""
ALL_WIDGETS_DRAWN = """() => [...document.querySelectorAll('.lessonkit-widget[data-widget]')]
    .every((root) => root.querySelector('svg, canvas') !== null)"""


@dataclass
class PageVisit:
    name: str
    problems: list = field(default_factory=list)
    math: int = 0
    typeset: int = 0
    phone_overflow: float = 0.0
    figures: list = field(default_factory=list)
    axe: dict = field(default_factory=dict)        # width name -> violations
    downloads: dict = field(default_factory=dict)  # ".ipynb"/".md" -> links to _sources/<page><suffix>
    copy_buttons: int = 0
    widgets: dict = field(default_factory=dict)    # data-widget -> {"count", "drawn", "controls"}


# The theme (pydata-sphinx-theme) makes each of these boxes a tab stop exactly when it scrolls, 300 ms after
# the last change to #main-content (MathJax, the widgets) and after each resize: its own invariant.
TAB_STOPS_SET = """() => [...document.querySelectorAll(
        'pre, .nboutput > .output_area, .cell_output > .output, .jp-RenderedHTMLCommon, .pst-scrollable-table-container')]
    .every((e) => e.tabIndex === (e.scrollWidth > e.clientWidth || e.scrollHeight > e.clientHeight ? 0 : -1))"""
# Set once a resize has been followed by the theme's 300 ms debounce: a listener added after the theme's,
# so on each resize event its timer is set after theme's timers of the same delay, and fires after them.
FOLLOW_RESIZE = """() => {
    window.lessonkitResized = false;
    let timer = null;
    window.addEventListener('resize', () => {
        clearTimeout(timer);
        timer = setTimeout(() => { window.lessonkitResized = true; }, 300);
    });
}"""
# Only the violations come back: axe builds full node details (selectors, related nodes) for the result
# types asked for, and the passes are a hundred times larger (megabytes on api.html).
AXE_RUN = """(tags) => axe.run(document, {runOnly: {type: 'tag', values: tags}, resultTypes: ['violations']})
    .then((result) => result.violations)"""
LATE_ERRORS = 0.8   # s: the page stays open at least this long after its load event (late scripts' errors)


def axe_violations(page):
    if not page.evaluate("() => typeof axe !== 'undefined'"):
        page.add_script_tag(path=str(AXE))      # inlined: no request
    return page.evaluate(AXE_RUN, AXE_TAGS)


def _settle(page, condition, timeout=10_000):
    """Wait for ``condition`` (a function run in the page); a page that never gets there is checked as it
    is (what does not settle shows up in the checks: math not typeset, a widget not drawn, a scroll box
    that is no tab stop)."""
    try:
        page.wait_for_function(condition, timeout=timeout)
    except Exception:  # noqa: BLE001 - see above
        pass


def _foreign(base):
    """A pattern for every URL that is not on ``base``'s origin, data: or blob:, matched in Playwright's driver
    (the requests of the site itself never make a round trip to Python); the route handler checks again."""
    return re.compile(rf"^(?!{re.escape(base)}(?:[/?#]|$)|data:|blob:)")


def _visit(browser, base, name) -> PageVisit:
    rec = PageVisit(name)
    page = browser.new_page(viewport={"width": WIDTHS["phone"][0], "height": WIDTHS["phone"][1]})

    def route(r):
        url = r.request.url
        if urlsplit(url)[:2] != urlsplit(base)[:2] and not url.startswith(("data:", "blob:")):
            rec.problems.append(f"foreign request: {url}")
            r.abort()
        else:
            r.continue_()

    page.route(_foreign(base), route)
    page.on("console", lambda m: m.type == "error" and rec.problems.append(f"console: {m.text}"))
    page.on("pageerror", lambda e: rec.problems.append(f"page error: {e}"))
    page.on("response", lambda r: r.status >= 400 and rec.problems.append(f"HTTP {r.status} {r.url}"))
    try:
        page.goto(f"{base}/{name}.html", wait_until="load")
        loaded = time.monotonic()
        rec.math = page.locator("span.math, div.math").count()
        if rec.math:
            page.wait_for_selector("mjx-container", timeout=20_000)
        if page.locator(".lessonkit-widget[data-widget]").count():
            _settle(page, ALL_WIDGETS_DRAWN, timeout=20_000)   # one that did not draw is recorded below
        page.evaluate("() => document.fonts.ready.then(() => true)")
        _settle(page, TAB_STOPS_SET)
        rec.typeset = page.locator("mjx-container").count()
        rec.phone_overflow = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
        rec.figures = page.evaluate(FIGURES)
        rec.axe["phone"] = axe_violations(page)
        page.evaluate(FOLLOW_RESIZE)
        page.set_viewport_size({"width": WIDTHS["desktop"][0], "height": WIDTHS["desktop"][1]})
        _settle(page, "() => window.lessonkitResized")   # the theme's responsive layout (sidebar, header) settles
        _settle(page, TAB_STOPS_SET)
        rec.axe["desktop"] = axe_violations(page)
        rec.downloads = {s: page.locator(f'a[href$="_sources/{name}{s}"]').count() for s in (".ipynb", ".md")}
        rec.copy_buttons = page.locator(".copybtn").count()
        rec.widgets = page.evaluate(WIDGET_ROOTS)
        late = LATE_ERRORS - (time.monotonic() - loaded)
        if late > 0:
            page.wait_for_timeout(late * 1000)
    finally:
        page.close()
    return rec


_VISITS: dict = {}


def visit_once(browser_thread, base, name: str) -> PageVisit:
    """The :class:`PageVisit` of ``<name>.html`` on the site at ``base``, loaded once per test process in
    ``browser_thread`` (the ``page_visit`` fixture of tests/book/conftest.py)."""
    key = (base, name)
    if key not in _VISITS:
        _VISITS[key] = browser_thread.run(_visit, base, name)
    return _VISITS[key]


def page_params(names, marks_of=None):
    """``names`` as pytest params, each in the xdist group of its page (so its one visit is shared)."""
    for name in names:
        marks = [pytest.mark.xdist_group(f"page:{name}")] + list((marks_of or {}).get(name, ()))
        yield pytest.param(name, marks=marks, id=name)
