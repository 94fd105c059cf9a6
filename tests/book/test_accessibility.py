"""Every built page through axe-core (WCAG 2 A and AA rules) in Chromium, at a phone's width (390 px)
and a desktop's (1280 px): no violation.

axe-core is pinned in book/package.json and installed by `npm ci` (book/build.py), next to MathJax; it
is injected into each page here and never shipped with the site. Each page is checked once MathJax has
typeset it and the widgets have rendered, so their output is checked too.
"""
from __future__ import annotations

import json

import pytest

from book_paths import BOOK

pytestmark = pytest.mark.browser

AXE = BOOK / "node_modules" / "axe-core" / "axe.min.js"
TAGS = ["wcag2a", "wcag2aa"]          # WCAG 2.0 A and AA (2.1 adds label-content-name-mismatch on the theme's buttons)
WIDTHS = {"phone": (390, 844), "desktop": (1280, 900)}


def _pages():
    """Every page the build writes, from the sources (a clean clone collects before the book is built):
    one per book/*.md, and Sphinx's own index, module index and search pages."""
    return sorted([p.stem + ".html" for p in BOOK.glob("*.md")] + ["genindex.html", "py-modindex.html", "search.html"])


def _report(violations):
    lines = []
    for v in violations:
        targets = [", ".join(n["target"]) if isinstance(n["target"], list) else str(n["target"])
                   for n in v["nodes"]]
        lines.append(f"{v['id']} ({v['impact']}): {v['help']} on {len(targets)} node(s): {targets[:6]}")
    return "\n".join(lines)


def axe_violations(page):
    if not page.evaluate("() => typeof axe !== 'undefined'"):
        page.add_script_tag(path=str(AXE))
    result = page.evaluate("(tags) => axe.run(document, {runOnly: {type: 'tag', values: tags}})", TAGS)
    return result["violations"]


def test_axe_core_is_the_locked_version(built_book):
    lock = json.loads((BOOK / "package-lock.json").read_text())
    want = lock["packages"]["node_modules/axe-core"]["version"]
    assert json.loads((BOOK / "package.json").read_text())["dependencies"]["axe-core"] == want
    assert AXE.exists(), "axe-core is not installed: run book/build.py (npm ci)"
    assert json.loads((AXE.parent / "package.json").read_text())["version"] == want


# Pages with a known violation, each with the reason (none today: the bibliography's docutils
# markup, role="doc-biblioentry" inside role="list", is rewritten to list items by
# book/_ext/lessonkit_book.py). A page listed here is a strict xfail: the test fails once it passes.
KNOWN: dict = {}


def _params():
    for name in _pages():
        marks = [pytest.mark.xfail(reason=KNOWN[name], strict=True)] if name in KNOWN else []
        yield pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", list(_params()))
def test_page_has_no_wcag_violation(browser, site, name):
    """One load per page, checked at each width in turn (the viewport resized, the layout settled)."""
    pg = browser.new_page(viewport={"width": WIDTHS["phone"][0], "height": WIDTHS["phone"][1]})
    try:
        pg.goto(f"{site}/{name}", wait_until="load")
        if pg.locator("span.math, div.math").count():
            pg.wait_for_selector("mjx-container", timeout=20_000)
        pg.wait_for_timeout(500)     # widgets render and the theme sets tab stops after load
        found = []
        for width in ("phone", "desktop"):
            w, h = WIDTHS[width]
            if pg.viewport_size != {"width": w, "height": h}:
                pg.set_viewport_size({"width": w, "height": h})
                pg.wait_for_timeout(300)   # the theme's responsive layout (sidebar, header) settles
            violations = axe_violations(pg)
            if violations:
                found.append(f"{name} at {w} px:\n{_report(violations)}")
        assert not found, "\n".join(found)
    finally:
        pg.close()


def test_axe_finds_a_planted_violation(browser, site):
    """The check can fail: a scroll box with no keyboard access and an image without alt text."""
    pg = browser.new_page(viewport={"width": 390, "height": 844})
    try:
        pg.goto(f"{site}/index.html", wait_until="load")
        pg.evaluate("""() => {
            const box = document.createElement('div');
            box.style.cssText = 'overflow-x:auto;width:100px';
            box.innerHTML = '<p style="width:600px">wide text that must scroll</p>';
            document.querySelector('main').append(box);
            const img = document.createElement('img');
            img.src = 'data:image/gif;base64,R0lGODlhAQABAAAAACw=';
            document.querySelector('main').append(img);
        }""")
        ids = {v["id"] for v in axe_violations(pg)}
        assert {"scrollable-region-focusable", "image-alt"} <= ids, ids
    finally:
        pg.close()


def test_every_built_page_is_checked(built_book):
    """The sweep's page list (taken from the sources at collection) is exactly what the build wrote."""
    built = sorted(p.name for p in built_book.glob("*.html")) if built_book.is_dir() else []
    assert _pages() == built
