"""The widgets' text/html bundles on a static page in headless chromium: render, respond, stay offline."""
from __future__ import annotations

import math
from urllib.parse import urlsplit

import pytest

from lessonkit.widgets import Lab, NeesProber, TheLie, static_page

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([TheLie(), NeesProber(), Lab()], ".lessonkit-widget[data-widget=lab] .lk-badge", width=1000) as pg:
        yield pg


def widget(page, name):
    return page.locator(f".lessonkit-widget[data-widget={name}]")


def percent(locator):
    return float(locator.inner_text().rstrip("%"))


def test_every_widget_renders_its_root_once(page):
    for name in ("the_lie", "nees_prober", "lab"):
        root = widget(page, name)
        assert root.count() == 1
        assert root.locator("svg").count() >= 1
        assert root.get_attribute("class") == "lessonkit-widget"
        # every control is a native, labelled input
        for ctl in root.locator("input, select").all():
            cid = ctl.get_attribute("id")
            assert root.locator(f'label[for="{cid}"]').count() == 1, cid
        assert root.locator("button", has_text="Reset").count() == 1


def test_the_lie_counter_climbs_as_b_claims_more(page):
    w = widget(page, "the_lie")
    a, b = w.locator("[data-stat=contain_a]"), w.locator("[data-stat=contain_b]")
    assert w.locator("[data-stat=rmse_a]").inner_text() == w.locator("[data-stat=rmse_b]").inner_text() == "0.50 m"
    assert 90 <= percent(a) <= 99 and percent(b) < 10
    assert w.locator(".lk-ellipses-b").count() == 0
    w.get_by_label("Show 95% ellipses").check()
    assert w.locator(".lk-ellipses-b ellipse").count() > 10
    slider = w.get_by_label("Filter B claimed σ (m)")
    seen = [percent(b)]
    for v in ("0.15", "0.3", "0.5"):
        slider.fill(v)
        seen.append(percent(b))
    assert seen == sorted(seen) and seen[-1] > 85, seen
    slider.focus()
    page.keyboard.press("ArrowLeft")  # keyboard works: one step down from 0.50
    assert slider.input_value() == "0.49"
    w.get_by_role("button", name="Reset").click()
    assert slider.input_value() == "0.05" and percent(b) < 10
    assert w.locator(".lk-ellipses-b").count() == 0


def test_prober_verdict_follows_the_claimed_scale(page):
    w = widget(page, "nees_prober")
    verdict = w.locator(".lk-verdict")
    assert verdict.get_attribute("data-verdict") == "consistent"
    scale = w.get_by_label("Claimed P scale")
    scale.fill(str(math.log10(0.3)))  # the slider moves in log10 units
    assert verdict.get_attribute("data-verdict") == "overconfident"
    assert int(w.locator("[data-stat=outside3]").inner_text()) > 2
    assert w.locator(".lk-dots-out").count() == 1
    scale.fill(str(math.log10(4.0)))
    assert verdict.get_attribute("data-verdict") == "underconfident"
    w.get_by_label("True error correlation ρ").fill("-0.85")
    w.get_by_role("button", name="Reset").click()
    assert verdict.get_attribute("data-verdict") == "consistent"


def test_lab_presets_change_the_badge_and_hide_truth_blanks_nees(page):
    w = widget(page, "lab")
    badge = w.locator(".lk-badge")
    assert badge.get_attribute("data-regime") == "HONEST"
    preset = w.get_by_label("Preset")
    expected = {"overconfident_r": "OVERCONFIDENT", "underconfident_r": "UNDERCONFIDENT",
                "q_near_zero": "OVERCONFIDENT", "both_scaled": "COMPENSATING", "honest": "HONEST"}
    for name, regime in expected.items():
        preset.select_option(name)
        assert badge.get_attribute("data-regime") == regime, name
    preset.select_option("overconfident_r")
    assert w.locator("[data-lamp=nis]").get_attribute("data-state") == "high"
    assert w.locator(".lk-nees-dots").count() == 2 and w.locator(".lk-truth").count() == 2
    w.get_by_label("Hide truth").check()
    assert w.locator(".lk-nees").get_attribute("data-hidden") == "true"
    assert w.locator(".lk-nees-dots").count() == 0 and w.locator(".lk-truth").count() == 0
    assert w.locator("[data-lamp=nees]").get_attribute("data-state") == "off"
    assert w.locator(".lk-nis-dots").count() == 2  # NIS survives deployment
    # a dial move switches the preset selector to "custom"
    w.get_by_label("R filter (m²)").fill("0.6")
    assert preset.input_value() == "custom"
    w.get_by_role("button", name="Reset").click()
    assert badge.get_attribute("data-regime") == "HONEST" and w.locator(".lk-nees-dots").count() == 2


def test_in_page_model_receives_the_front_end_outputs(page):
    state = page.evaluate("""() => {
        const m = document.querySelector('[data-lessonkit-static=lab] .lessonkit-host').lessonkitModel;
        return { n: m.get('nees_series').length, regime: m.get('regime'), nis: m.get('avg_nis') };
    }""")
    assert state["n"] == 400 and state["regime"] == "HONEST" and 1.5 < state["nis"] < 2.5


def test_no_console_errors_and_only_same_origin_requests(page, tmp_path):
    page.screenshot(path=str(tmp_path / "static_widgets.png"), full_page=True)
    requests = page.lessonkit_requests
    assert page.lessonkit_errors == []
    origin = urlsplit(page.lessonkit_base).netloc
    foreign = [u for u in requests if urlsplit(u).scheme in ("http", "https") and urlsplit(u).netloc != origin]
    assert foreign == [], foreign
    assert any(u.endswith("/index.html") for u in requests)  # the log really recorded requests


def test_two_copies_on_one_page_are_independent(browser, serve_dir, tmp_path):
    (tmp_path / "twice.html").write_text(static_page([NeesProber(), NeesProber(p_scale=0.3)]), encoding="utf-8")
    pg = browser.new_page()
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    try:
        pg.goto(f"{serve_dir(tmp_path)}/twice.html")
        roots = pg.locator(".lessonkit-widget[data-widget=nees_prober]")
        roots.nth(1).locator(".lk-verdict").wait_for()
        assert roots.count() == 2
        verdicts = [roots.nth(i).locator(".lk-verdict").get_attribute("data-verdict") for i in range(2)]
        assert verdicts == ["consistent", "overconfident"]
        assert pg.locator("style[data-lessonkit-css]").count() == 1
        ids = pg.evaluate("() => [...document.querySelectorAll('[id]')].map((e) => e.id)")
        assert len(ids) == len(set(ids)), "duplicate element ids"
        roots.nth(0).get_by_label("Claimed P scale").fill("0.6")  # x4: underconfident; the other is untouched
        assert roots.nth(0).locator(".lk-verdict").get_attribute("data-verdict") == "underconfident"
        assert roots.nth(1).locator(".lk-verdict").get_attribute("data-verdict") == "overconfident"
        assert errors == []
    finally:
        pg.close()


def test_lab_lanes_mark_the_values_beyond_their_axis(page):
    """The NEES lane's log axis ends at 1000: a value above it is a red mark on the top edge and counted,
    not a dot pinned to the edge. Which steps leave the axis comes from the Python twin of the page's run."""
    w = widget(page, "lab")
    preset = w.get_by_label("Preset")
    preset.select_option("honest")
    assert w.locator(".lk-nees-above").count() == 0 and w.locator(".lk-nees-offaxis").count() == 0
    preset.select_option("q_near_zero")
    lab = Lab()
    lab.apply_preset("q_near_zero")
    above = int((lab.nees > 1000).sum())    # 1000: the lane's axis maximum (LANE_AXIS in lab.js)
    assert above >= 1
    assert w.locator(".lk-nees-above").text_content() == f"▲ {above} above 1000"
    assert w.locator(".lk-nees-offaxis").get_attribute("d").count("M") == above
    w.get_by_role("button", name="Reset").click()
