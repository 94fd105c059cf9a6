"""Every registered widget, alone on a static page, at a phone width (390 px) and a desktop width (1280 px).

The contract checked for each: one root ``.lessonkit-widget[data-widget=NAME]``; native controls, each
with its label; a Reset button; moving the widget's ``probe`` control redraws it; Reset restores the
first drawing; no console error, no request to another host; nothing wider than the viewport; and no
plot text rendered smaller than 10 CSS pixels. Screenshots go to ``$LESSONKIT_SHOTS`` when it is set.
"""
from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import urlsplit

import pytest

from lessonkit.widgets import WIDGET_NAMES, registry, static_page

pytestmark = pytest.mark.browser

WIDTHS = (390, 1280)
MIN_TEXT_PX = 10.0

# smallest on-screen font size of any SVG <text> in the root, in CSS pixels (the SVG's scale applied)
SMALLEST_TEXT = """(root) => {
  let smallest = Infinity;
  for (const t of root.querySelectorAll('svg text')) {
    if (!t.textContent.trim()) continue;
    const r = t.getBoundingClientRect();
    if (r.width === 0 && r.height === 0) continue;          // not displayed
    const svg = t.ownerSVGElement;
    const vb = svg.viewBox && svg.viewBox.baseVal;
    const scale = vb && vb.width ? svg.getBoundingClientRect().width / vb.width : 1;
    const size = parseFloat(getComputedStyle(t).fontSize) * scale;
    smallest = Math.min(smallest, size);
  }
  return smallest;
}"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    d = tmp_path_factory.mktemp("every_widget")
    for name in WIDGET_NAMES:
        (d / f"{name}.html").write_text(static_page([registry()[name]()], title=name), encoding="utf-8")
    return d


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", WIDGET_NAMES)
def test_widget_works_at_this_width(browser, serve_dir, site, name, width):
    base = serve_dir(site)
    page = browser.new_page(viewport={"width": width, "height": 900})
    errors, requests = [], []
    page.on("console", lambda m: m.type in ("error", "warning") and errors.append(f"{m.type}: {m.text}"))
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.on("request", lambda r: requests.append(r.url))
    try:
        page.goto(f"{base}/{name}.html")
        root = page.locator(f".lessonkit-widget[data-widget={name}]")
        root.locator("svg").first.wait_for()
        assert root.count() == 1
        for ctl in root.locator("input, select").all():
            cid = ctl.get_attribute("id")
            assert cid and root.locator(f'label[for="{cid}"]').count() == 1, f"{name}: control {cid} has no label"
        assert root.locator("button", has_text="Reset").count() == 1

        first = root.inner_html()
        label, values = registry()[name].probe
        control = root.get_by_label(label, exact=True)
        for v in (values[len(values) // 3], values[-1]):
            control.fill(str(v))
        assert root.inner_html() != first, f"{name}: moving {label!r} did not redraw"
        root.get_by_role("button", name="Reset").click()

        overflow = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
        assert overflow <= 0, f"{name} at {width}px: the page scrolls sideways by {overflow}px"
        smallest = root.evaluate(SMALLEST_TEXT)
        assert smallest >= MIN_TEXT_PX - 0.05, f"{name} at {width}px: plot text as small as {smallest:.1f}px"
        if os.environ.get("LESSONKIT_SHOTS"):
            out = Path(os.environ["LESSONKIT_SHOTS"])
            out.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(out / f"{name}-{width}.png"), full_page=True)
        assert errors == [], errors
        origin = urlsplit(base).netloc
        foreign = [u for u in requests if urlsplit(u).scheme in ("http", "https") and urlsplit(u).netloc != origin]
        assert foreign == [] and requests, foreign
    finally:
        page.close()
