"""Every page at a phone's width (390 px): the page never scrolls sideways, and figures stay legible.

A matplotlib figure drawn for the 9-inch desktop column would shrink its text to about 5 px on a phone;
below 640 px the book's stylesheet shows each SVG figure 600 px wide inside a box of its own that
scrolls sideways (book/_static/lessonkit-book.css).
"""
import pytest

from book_paths import CHAPTERS

pytestmark = pytest.mark.browser
PAGES = ["index"] + [p.stem for p in CHAPTERS] + ["glossary", "api"]


@pytest.mark.parametrize("page", PAGES)
def test_page_fits_a_phone_and_its_figures_stay_legible(browser, site, page):
    pg = browser.new_page(viewport={"width": 390, "height": 844})
    try:
        pg.goto(f"{site}/{page}.html")
        pg.wait_for_load_state("load")
        overflow = pg.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
        assert overflow <= 0, f"{page}: the page scrolls sideways by {overflow} px at 390 px"
        widths = pg.evaluate("""() => [...document.querySelectorAll('.bd-article img[src$=".svg"]')]
            .map((img) => [img.getBoundingClientRect().width,
                           getComputedStyle(img.parentElement).overflowX])""")
        for width, parent_overflow in widths:
            assert width >= 599, f"{page}: an SVG figure is shrunk to {width:.0f} px"
            assert parent_overflow == "auto", f"{page}: a wide figure without its own scroll box"
    finally:
        pg.close()
