"""Every built page through axe-core (WCAG 2 A and AA rules) in Chromium, at a phone's width (390 px)
and a desktop's (1280 px): no violation.

axe-core is pinned in book/package.json and installed by `npm ci` (book/build.py), next to MathJax; it
is injected into each page here and never shipped with the site. Each page is checked once MathJax has
typeset it and the widgets have rendered, so their output is checked too; the page is loaded once for
all the page sweeps (tests/book/page_visits.py).
"""
from __future__ import annotations

import json

import pytest

from book_paths import BOOK
from page_visits import AXE, WIDTHS, axe_violations, page_params

pytestmark = pytest.mark.browser


def _pages():
    """Every page the build writes (names without .html), from the sources (a clean clone collects before
    the book is built): one per book/*.md, and Sphinx's own index, module index and search pages."""
    return sorted([p.stem for p in BOOK.glob("*.md")] + ["genindex", "py-modindex", "search"])


def _report(violations):
    lines = []
    for v in violations:
        targets = [", ".join(n["target"]) if isinstance(n["target"], list) else str(n["target"])
                   for n in v["nodes"]]
        lines.append(f"{v['id']} ({v['impact']}): {v['help']} on {len(targets)} node(s): {targets[:6]}")
    return "\n".join(lines)


def test_axe_core_is_the_locked_version(built_book):
    lock = json.loads((BOOK / "package-lock.json").read_text())
    want = lock["packages"]["node_modules/axe-core"]["version"]
    assert json.loads((BOOK / "package.json").read_text())["dependencies"]["axe-core"] == want
    assert AXE.exists(), "axe-core is not installed: run book/build.py (npm ci)"
    assert json.loads((AXE.parent / "package.json").read_text())["version"] == want


# Pages with a known violation, each with the reason (none today: the bibliography's docutils
# markup, role="doc-biblioentry" inside role="list", is rewritten to list items by
# book/_ext/lessonkit_book.py). A page (name without .html) listed here is a strict xfail: the test fails once it passes.
KNOWN: dict = {}


@pytest.mark.parametrize("name", list(page_params(
    _pages(), {name: [pytest.mark.xfail(reason=why, strict=True)] for name, why in KNOWN.items()})))
def test_page_has_no_wcag_violation(page_visit, name):
    """Checked at each width of the page's one visit (loaded at 390 px, then resized to 1280 px)."""
    visit = page_visit(name)
    found = [f"{name}.html at {WIDTHS[width][0]} px:\n{_report(visit.axe[width])}"
             for width in WIDTHS if visit.axe[width]]
    assert not found, "\n".join(found)


def test_axe_finds_a_planted_violation(browser_thread, site):
    """The check can fail: a scroll box with no keyboard access and an image without alt text."""
    ids = {v["id"] for v in browser_thread.run(_planted_violations, site)}
    assert {"scrollable-region-focusable", "image-alt"} <= ids, ids


def _planted_violations(browser, site):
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
        return axe_violations(pg)
    finally:
        pg.close()


def test_every_built_page_is_checked(built_book):
    """The sweep's page list (taken from the sources at collection) is exactly what the build wrote."""
    built = sorted(p.name for p in built_book.glob("*.html")) if built_book.is_dir() else []
    assert sorted(f"{name}.html" for name in _pages()) == built
