"""The trajectory X-ray driven in headless chromium on a static page: the ATE/RPE ordering flips between
zigzag and drift, the Align button animates Umeyama and SE alignment shrinks the drift's ATE, and the
lesson's straight example shows what alignment forgives."""
from __future__ import annotations

import pytest

from lessonkit.widgets import TrajectoryXray
from lessonkit.widgets.trajectory_xray import xray_metrics

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([TrajectoryXray()], ".lessonkit-widget[data-widget=trajectory_xray] .lk-gauge-ate",
                     width=1100) as pg:
        yield pg


def root(page):
    return page.locator(".lessonkit-widget[data-widget=trajectory_xray]")


def state(page, *keys):
    return page.evaluate("""(keys) => {
        const m = document.querySelector('[data-lessonkit-static=trajectory_xray] .lessonkit-host').lessonkitModel;
        return Object.fromEntries(keys.map((k) => [k, m.get(k)]));
    }""", list(keys))


def bar(page, cls):
    return page.locator(f".lessonkit-widget[data-widget=trajectory_xray] {cls} rect").bounding_box()["width"]


def test_the_ordering_flips_between_zigzag_and_drift(page):
    w = root(page)
    w.get_by_role("button", name="Reset").click()
    s = state(page, "ate", "rpe", "drift_percent")
    assert s["rpe"] > 1.5 * s["ate"] and s["drift_percent"] < 1          # zigzag: jitter that cancels
    assert bar(page, ".lk-gauge-rpe") > 1.5 * bar(page, ".lk-gauge-ate")
    assert "RPE > ATE" in w.locator("[data-stat=order]").inner_text()
    w.get_by_label("Estimate", exact=True).select_option("drift")
    s = state(page, "ate", "rpe", "drift_percent")
    assert s["ate"] > 2 * s["rpe"] and s["drift_percent"] > 9           # drift: small steps that accumulate
    assert bar(page, ".lk-gauge-ate") > 2 * bar(page, ".lk-gauge-rpe")
    assert "ATE > RPE" in w.locator("[data-stat=order]").inner_text()
    # the browser's numbers are lessonkit's
    ref = xray_metrics("loop", "drift", 1.0, "none")
    assert s["ate"] == pytest.approx(ref["ate"], rel=1e-9) and s["rpe"] == pytest.approx(ref["rpe"], rel=1e-9)
    # a longer RPE step lets the drift accumulate into RPE (protocol choices change the numbers)
    w.get_by_label("RPE step Δ (frames)", exact=True).fill("10")
    assert state(page, "rpe")["rpe"] == pytest.approx(xray_metrics("loop", "drift", 1.0, "none", 10)["rpe"], rel=1e-9)
    assert state(page, "rpe")["rpe"] > 8 * s["rpe"]
    assert "10 steps" in w.locator("[data-stat=rpe]").locator("..").inner_text()
    # a larger error makes both gauges grow
    w.get_by_label("Error size (× lesson)", exact=True).fill("1.6")
    assert state(page, "ate")["ate"] > s["ate"]
    w.get_by_role("button", name="Reset").click()
    assert state(page, "rpe_delta")["rpe_delta"] == 1


def test_align_animates_umeyama_and_se_shrinks_the_drift_ate(page):
    w = root(page)
    w.get_by_role("button", name="Reset").click()
    w.get_by_label("Estimate", exact=True).select_option("drift")
    before = state(page, "ate")["ate"]
    raw = w.locator(".lk-estimate").get_attribute("points")
    w.get_by_role("button", name="Align (Umeyama)").click()
    s = state(page, "align", "ate", "ate_by_alignment", "alignment", "forgiven")
    assert s["align"] == "se" and s["alignment"]["method"] == "se" and s["alignment"]["scale"] == 1
    assert s["ate"] < 0.5 * before and s["ate"] == pytest.approx(s["ate_by_alignment"]["se"])
    assert s["forgiven"] == pytest.approx(1 - s["ate"] / before)
    page.wait_for_function("() => document.querySelector('[data-widget=trajectory_xray]').dataset.animating === 'false'")
    final = w.locator(".lk-estimate").get_attribute("points")
    assert final != raw
    assert w.locator(".lk-gauge-forgiven").count() == 1
    # replaying the animation passes through intermediate frames and lands on the same fit
    frames = page.evaluate("""() => new Promise((done) => {
        const root = document.querySelector('[data-widget=trajectory_xray]'), seen = new Set();
        const btn = [...root.querySelectorAll('button')].find((b) => b.textContent.startsWith('Align'));
        btn.click();
        const tick = () => { seen.add(root.querySelector('.lk-estimate').getAttribute('points'));
          if (root.dataset.animating === 'true') requestAnimationFrame(tick); else done(seen.size); };
        requestAnimationFrame(tick);
    })""")
    assert frames > 3
    assert w.locator(".lk-estimate").get_attribute("points") == final
    # Sim also fits scale; it can only forgive more
    w.get_by_label("Alignment", exact=True).select_option("sim")
    sim = state(page, "ate", "alignment")
    assert sim["ate"] <= s["ate"] + 1e-12 and sim["alignment"]["scale"] != 1
    w.get_by_role("button", name="Reset").click()
    assert state(page, "align")["align"] == "none"


def test_the_lessons_straight_drift_is_forgiven_by_se(page):
    w = root(page)
    w.get_by_role("button", name="Reset").click()
    w.get_by_label("Ground truth", exact=True).select_option("straight")
    s = state(page, "ate", "rpe")
    assert s["ate"] == pytest.approx(0.179, abs=5e-4) and s["rpe"] == pytest.approx(0.361, abs=5e-4)  # the lesson's Z
    w.get_by_label("Estimate", exact=True).select_option("drift")
    s = state(page, "ate", "rpe", "drift_percent")
    assert s["ate"] == pytest.approx(0.245, abs=5e-4) and s["rpe"] == pytest.approx(0.1, abs=1e-9)  # the lesson's D
    assert s["drift_percent"] == pytest.approx(10.0)
    w.get_by_label("Alignment", exact=True).select_option("se")
    se = state(page, "ate", "forgiven")
    assert se["ate"] < 0.05 * s["ate"] and se["forgiven"] > 0.95
    assert "forgives almost all" in w.locator(".lk-note").inner_text()
    w.get_by_role("button", name="Reset").click()
