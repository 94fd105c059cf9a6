"""Every page at a phone's width (390 px): the page never scrolls sideways, and figures stay legible and
reachable by keyboard.

A matplotlib figure drawn for the 9-inch desktop column would shrink its text to about 5 px on a phone;
below 640 px the book's stylesheet (book/_static/lessonkit-book.css) shows each numbered SVG figure
600 px wide and lets the whole <figure> scroll sideways: the scroll box is labelled by its caption, and
the caption's permalink is a focusable link inside it, so a keyboard can reach it and scroll it. An SVG
output outside a figure has no such link and scales to the column instead.
"""
import pytest

from book_paths import CHAPTERS
from page_visits import page_params

pytestmark = pytest.mark.browser
PAGES = ["index"] + [p.stem for p in CHAPTERS] + ["glossary", "api", "cheat-sheet", "check-your-filter"]

@pytest.mark.parametrize("page", list(page_params(PAGES)))
def test_page_fits_a_phone_and_its_figures_stay_legible(page_visit, page):
    """Read from the page's one visit at 390 px (tests/book/page_visits.py: ``FIGURES``)."""
    v = page_visit(page)
    assert v.phone_overflow <= 0, f"{page}: the page scrolls sideways by {v.phone_overflow} px at 390 px"
    for f in v.figures:
        if f["inFigure"]:
            assert f["width"] >= 599, f"{page}: {f['src']} is shrunk to {f['width']:.0f} px"
            assert f["overflowX"] == "auto", f"{page}: {f['src']}'s figure does not scroll"
            assert f["focusable"], f"{page}: {f['src']}'s scroll box has nothing a keyboard can focus"
            assert f["label"], f"{page}: {f['src']}'s scroll box has no caption to label it"
            assert f["captionWidth"] <= 390, f"{page}: {f['src']}'s caption is wider than the screen"
        else:
            assert f["width"] <= f["boxWidth"] + 0.5, f"{page}: {f['src']} overflows its column"


def test_a_wide_figure_scrolls_from_the_keyboard(browser_thread, site):
    """Tab to the figure's permalink, press the right arrow: the figure scrolls and its caption stays."""
    focused, cap_before, scrolled, cap_after = browser_thread.run(_scroll_a_wide_figure, site)
    assert focused == "fig-ch5-band"
    assert scrolled > 0
    assert cap_after == pytest.approx(cap_before, abs=1)


# the figure's scrolling has ended: it scrolled, and a scrollend came after its last scroll event
SCROLLED = """(el) => el.scrollLeft > 0 && el.lessonkitScrollEnd >= el.lessonkitScroll"""


def _scroll_a_wide_figure(browser, site):
    pg = browser.new_page(viewport={"width": 390, "height": 844})
    try:
        pg.goto(f"{site}/05-monte-carlo.html")
        pg.wait_for_load_state("load")
        fig = pg.locator("figure#fig-ch5-band")
        link = fig.locator("figcaption a.headerlink")
        link.focus()
        focused = pg.evaluate("() => document.activeElement.closest('figure')?.id")
        cap_before = fig.locator("figcaption").bounding_box()["x"]
        fig.evaluate("""(el) => {
            el.lessonkitScroll = el.lessonkitScrollEnd = 0;
            el.addEventListener('scroll', () => { el.lessonkitScroll = performance.now(); });
            el.addEventListener('scrollend', () => { el.lessonkitScrollEnd = performance.now(); });
        }""")
        for _ in range(5):
            pg.keyboard.press("ArrowRight")
        try:
            pg.wait_for_function(f"() => ({SCROLLED})(document.querySelector('figure#fig-ch5-band'))", timeout=5_000)
        except Exception:  # noqa: BLE001 - a figure that does not scroll fails the test's assertion
            pass
        return focused, cap_before, fig.evaluate("(el) => el.scrollLeft"), fig.locator("figcaption").bounding_box()["x"]
    finally:
        pg.close()


LEGEND_CLIPS = """() => [...document.querySelectorAll('[data-widget="trajectory_xray"] svg > line + text')].map((t) => {
    // the right edge of the nearest box that clips this label: an element whose overflow is not
    // visible or whose containment includes paint, from the label's own <svg> up to the page
    let clip = Infinity, e = t.ownerSVGElement;
    while (e && e !== document.documentElement) {
        const cs = getComputedStyle(e);
        if (cs.overflowX !== 'visible' || /paint|strict|content/.test(cs.contain)) {
            clip = Math.min(clip, e.getBoundingClientRect().right);
        }
        e = e.parentElement;
    }
    return [t.textContent, t.getBoundingClientRect().right, clip];
})"""


def test_trajectory_xray_legends_are_whole_on_a_phone(browser_thread, site):
    """Issue 24 item 17: at 390 px the X-ray's legend labels ("pose errors", "... dashed") were cut."""
    labels = browser_thread.run(_xray_legend_labels, site)
    names = {name for name, _, _ in labels}
    assert {"pose errors", "per-pose error (ATE terms)"} <= names, names
    assert any(name.endswith("dashed") for name in names), names
    for name, right, clip in labels:
        assert right <= clip + 0.5, f"legend label {name!r} ends at {right:.0f} px, clipped at {clip:.0f} px"
        assert right <= 390, f"legend label {name!r} runs off the screen"


def _xray_legend_labels(browser, site):
    pg = browser.new_page(viewport={"width": 390, "height": 844})
    try:
        pg.goto(f"{site}/06-ate-rpe.html")
        pg.wait_for_selector('[data-widget="trajectory_xray"] svg > line + text', timeout=20_000)
        return pg.evaluate(LEGEND_CLIPS)
    finally:
        pg.close()
