"""Anatomy widget in headless chromium: switching the regime changes the readouts as the lesson says,
the envelope slider moves the time outside, the vehicle drives, Reset restores, and the numbers the page
shows and writes back equal lessonkit.metrics on the same run."""
from __future__ import annotations

import pytest

from lessonkit.widgets import Anatomy, static_page

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module", params=[390, 1280], ids=["390px", "1280px"])
def page(request, widget_page):
    with widget_page([Anatomy()], ".lessonkit-widget[data-widget=anatomy] [data-stat=rmse]", width=request.param) as pg:
        yield pg


def stat(w, name):
    return float(w.locator(f"[data-stat={name}]").inner_text().split()[0].rstrip("%m"))


def model(page, key):
    return page.evaluate(f"() => document.querySelector('[data-lessonkit-static=anatomy] .lessonkit-host').lessonkitModel.get({key!r})")


def test_regimes_change_the_readouts_as_the_lesson_says(page):
    w = page.locator(".lessonkit-widget[data-widget=anatomy]")
    regime = w.get_by_label("Error regime")
    assert regime.input_value() == "steady" and stat(w, "time_outside") == 0.0
    seen = {}
    for name in ("steady", "turns", "drift", "transient"):
        regime.select_option(name)
        ref = Anatomy(regime=name).reference()
        seen[name] = {k: stat(w, k) for k in ("rmse", "mae", "terminal", "max", "time_outside")}
        # what the page prints is lessonkit's number, rounded
        assert seen[name]["rmse"] == pytest.approx(ref["rmse"], abs=0.005)
        assert seen[name]["terminal"] == pytest.approx(ref["terminal"], abs=0.005)
        assert seen[name]["time_outside"] == pytest.approx(100 * ref["time_outside"], abs=0.05)
        # and what it writes back is the same to rounding error
        assert model(page, "time_outside") == pytest.approx(ref["time_outside"], abs=1e-12)
        assert model(page, "mae") == pytest.approx(ref["mae"], rel=1e-9)
        assert len(model(page, "error_norm")) == 300
    tr, steady = seen["transient"], seen["steady"]
    # the transient: terminal error looks better than steady's RMSE, yet ~40% of the run is outside
    assert tr["terminal"] < tr["rmse"] / 4 and tr["terminal"] <= steady["rmse"]
    assert 35 < tr["time_outside"] < 50
    assert "terminal-only report hides" in w.locator(".lk-verdict-text").inner_text()
    assert seen["drift"]["terminal"] > seen["drift"]["rmse"]          # drift: worst at the end
    assert seen["turns"]["max"] > 3 * seen["turns"]["rmse"]           # spikes: averaged away
    assert w.locator(".lk-turn").count() >= 2 and w.locator(".lk-outside-span").count() >= 1


def test_envelope_slider_moves_the_time_outside_and_the_keyboard_works(page):
    w = page.locator(".lessonkit-widget[data-widget=anatomy]")
    w.get_by_label("Error regime").select_option("transient")
    env = w.get_by_label("Safety envelope (m)")
    fractions = []
    for v in ("0.5", "1", "2", "3"):
        env.fill(v)
        fractions.append(stat(w, "time_outside"))
        assert model(page, "time_outside") == pytest.approx(Anatomy(regime="transient", envelope=float(v)).reference()["time_outside"])
    assert fractions == sorted(fractions, reverse=True) and fractions[-1] == 0.0
    # the margin follows the envelope one for one (envelope - max error)
    assert stat(w, "margin") == pytest.approx(3 - stat(w, "max"), abs=0.011)
    env.fill("1")
    env.focus()
    page.keyboard.press("ArrowRight")
    assert env.input_value() == "1.05" and model(page, "envelope") == pytest.approx(1.05)


def test_the_vehicle_drives_and_reset_restores(page):
    w = page.locator(".lessonkit-widget[data-widget=anatomy]")
    w.get_by_label("Error regime").select_option("drift")
    vehicle = w.locator(".lk-vehicle")
    end = vehicle.get_attribute("points")
    w.get_by_label("Time (s)").fill("8")
    assert vehicle.get_attribute("points") != end and "t = 8.0 s" in w.locator(".lk-now").inner_text()
    assert "in a turn" in w.locator(".lk-now").inner_text()           # 8 s in: the first turn (6 to 12.3 s)
    play = w.get_by_role("button", name="Play")
    play.click()
    page.wait_for_timeout(400)
    assert w.get_by_role("button", name="Pause").get_attribute("aria-pressed") == "true"
    w.get_by_role("button", name="Pause").click()
    moved = float(w.get_by_label("Time (s)").input_value())
    assert moved > 8.0
    w.get_by_role("button", name="Reset").click()
    assert w.get_by_label("Error regime").input_value() == "steady"
    assert w.get_by_label("Safety envelope (m)").input_value() == "1"
    assert vehicle.get_attribute("points") == end          # the vehicle back at the end of the run
    assert stat(w, "rmse") == pytest.approx(Anatomy().reference()["rmse"], abs=0.005)


FIGURE_WIDTHS = """(root) => [...root.querySelectorAll('.lk-figure')].map((f) => [Math.floor(f.getBoundingClientRect().width),
  f.querySelector('svg').viewBox.baseVal.width])"""


def test_figures_redraw_at_the_new_width_when_the_page_is_resized(browser, serve_dir, tmp_path):
    """The shared figure mechanism: each SVG is drawn in CSS pixels at its container's width, and a
    resize (a phone turned sideways) re-draws it at the new width; text stays at its size."""
    (tmp_path / "index.html").write_text(static_page([Anatomy()]), encoding="utf-8")
    pg = browser.new_page(viewport={"width": 390, "height": 900})
    try:
        pg.goto(f"{serve_dir(tmp_path)}/index.html")
        root = pg.locator(".lessonkit-widget[data-widget=anatomy]")
        root.locator("svg").first.wait_for()
        narrow = root.evaluate(FIGURE_WIDTHS)
        assert all(abs(w - vb) <= 1 for w, vb in narrow) and max(w for w, _ in narrow) < 390, narrow
        pg.set_viewport_size({"width": 1280, "height": 900})
        pg.wait_for_function("""(root) => [...root.querySelectorAll('.lk-figure')].every((f) =>
            Math.abs(f.getBoundingClientRect().width - f.querySelector('svg').viewBox.baseVal.width) <= 1)""",
                             arg=root.element_handle(), timeout=5_000)
        wide = root.evaluate(FIGURE_WIDTHS)
        assert max(w for w, _ in wide) > 2 * max(w for w, _ in narrow), (narrow, wide)
        # layered figures: every overlay has its base's viewBox and sits exactly on top of it
        layers = root.evaluate("""(r) => [...r.querySelectorAll('.lk-figure.lk-layered')]
            .map((f) => [...f.querySelectorAll(':scope > .lk-layer > svg')]
            .map((svg) => {
                const b = svg.getBoundingClientRect();
                return [svg.getAttribute('viewBox'), Math.round(b.left), Math.round(b.top), Math.round(b.width), Math.round(b.height)];
            }))""")
        assert len(layers) == 2 and all(len(f) == 2 and f[0] == f[1] for f in layers), layers
        sizes = root.evaluate("(r) => [...r.querySelectorAll('svg text')].map((t) => getComputedStyle(t).fontSize)")
        assert sizes and min(float(s.rstrip("px")) for s in sizes) >= 11
    finally:
        pg.close()
