"""The campaign widget driven in headless chromium on a static page: the band appears only past ten
runs, the variance ratio follows the mismatch, paired seeds collapse the comparison's interval, and the
RMSE interval narrows as runs accumulate."""
from __future__ import annotations

import math

import pytest

from lessonkit.widgets import Campaign

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([Campaign()], ".lessonkit-widget[data-widget=campaign] .lk-verdict", width=1100) as pg:
        yield pg


def root(page):
    return page.locator(".lessonkit-widget[data-widget=campaign]")


def state(page, *keys):
    return page.evaluate("""(keys) => {
        const m = document.querySelector('[data-lessonkit-static=campaign] .lessonkit-host').lessonkitModel;
        return Object.fromEntries(keys.map((k) => [k, m.get(k)]));
    }""", list(keys))


def reset(page):
    root(page).get_by_role("button", name="Reset").click()


def test_the_band_appears_only_past_ten_runs(page):
    w, runs = root(page), root(page).get_by_label("Runs M", exact=True)
    reset(page)
    assert w.locator(".lk-spaghetti").count() == 4 and w.locator(".lk-band").count() == 0
    runs.fill("10")
    assert w.locator(".lk-spaghetti").count() == 10 and w.locator(".lk-band").count() == 0
    assert state(page, "band_shown")["band_shown"] is False
    runs.fill("11")
    assert w.locator(".lk-band").count() == 1 and w.locator(".lk-median").count() == 1
    assert w.locator(".lk-spaghetti").count() == 0 and state(page, "band_shown")["band_shown"] is True
    # the button appends ten runs at a time
    reset(page)
    w.get_by_role("button", name="Add 10 runs").click()
    assert state(page, "runs")["runs"] == 14 and w.locator(".lk-band").count() == 1
    reset(page)
    assert state(page, "runs")["runs"] == 4 and w.locator(".lk-band").count() == 0


def test_the_variance_ratio_rises_with_the_mismatch(page):
    w = root(page)
    reset(page)
    w.get_by_label("Runs M", exact=True).fill("200")
    mismatch = w.get_by_label("World noise ÷ assumed", exact=True)
    seen = []
    for factor in (0.25, 1.0, 4.0):
        mismatch.fill(str(math.log10(factor)))       # the slider moves in log10 units
        s = state(page, "variance_ratio", "verdict", "ratio_band", "mean_ratio")
        seen.append((sum(s["variance_ratio"]) / 2, s["verdict"]))
        # the readout shows the number its badge judges: the mean of the two ratios, beside its band
        assert s["mean_ratio"] == pytest.approx(sum(s["variance_ratio"]) / 2, rel=1e-12)
        shown = float(w.locator("[data-stat=ratio_mean]").inner_text())
        assert shown == pytest.approx(s["mean_ratio"], abs=0.006)
        lo, hi = s["ratio_band"]
        m = s["mean_ratio"]
        assert s["verdict"] == ("overconfident" if m > hi else "underconfident" if m < lo else "consistent")
    ratios = [r for r, _ in seen]
    assert ratios == sorted(ratios) and ratios[2] > 3 * ratios[1] > 9 * ratios[0] / 2, seen
    assert [v for _, v in seen] == ["underconfident", "consistent", "overconfident"]
    assert w.locator(".lk-verdict").get_attribute("data-verdict") == "overconfident"
    # the predicted ellipse is dashed (and purple when overconfident); the empirical one solid
    pred, emp = w.locator(".lk-ellipse-predicted"), w.locator(".lk-ellipse-empirical")
    assert pred.get_attribute("stroke-dasharray") and emp.get_attribute("stroke-dasharray") is None
    assert pred.get_attribute("stroke") == "#7b3fa0"
    # at mismatch 4 the cloud's ellipse is larger than the predicted one
    assert float(emp.get_attribute("rx")) > 1.5 * float(pred.get_attribute("rx"))
    reset(page)


def test_the_timestep_marker_sweeps_the_overlay(page):
    w = root(page)
    reset(page)
    w.get_by_label("Runs M", exact=True).fill("60")
    step = w.get_by_label("Timestep t (s)", exact=True)
    marks, ratios = [], []
    for k in ("0", "10", "39"):
        step.fill(k)
        marks.append(float(w.locator(".lk-marker").get_attribute("x1")))
        ratios.append(state(page, "variance_ratio")["variance_ratio"])
        assert f"t = {k} s" in w.locator(".lk-overlay").inner_text()
    assert marks == sorted(marks) and len(set(marks)) == 3
    assert ratios[0] != ratios[1] != ratios[2]
    # the marker can be dragged on the error plot too: a click at the plot's left edge picks t = 0
    fig = w.locator(".lk-errors svg")
    box = fig.bounding_box()
    width = fig.evaluate("(svg) => svg.viewBox.baseVal.width")      # the plot's margins: 64 and 14 units
    scale = box["width"] / width
    fig.click(position={"x": 64 * scale + 1, "y": box["height"] / 2})
    assert state(page, "step")["step"] == 0 and step.input_value() == "0"
    fig.click(position={"x": (width - 14) * scale - 1, "y": box["height"] / 2})
    assert state(page, "step")["step"] == 39
    reset(page)


def test_paired_seeds_collapse_the_comparison_interval(page):
    w = root(page)
    reset(page)
    w.get_by_label("Runs M", exact=True).fill("50")
    s = state(page, "paired_ci", "unpaired_ci", "variance_reduction")

    def width(ci):
        return ci[1] - ci[0]

    assert width(s["paired_ci"]) < 0.5 * width(s["unpaired_ci"]), s
    assert s["paired_ci"][0] > 0 > s["unpaired_ci"][0]   # paired: B is worse; independent: cannot tell
    assert s["variance_reduction"] > 4
    assert w.locator(".lk-ci-paired").count() == 0
    assert "cannot tell" in w.locator("[data-stat=compare]").inner_text()
    w.get_by_label("Paired seeds", exact=True).check()
    bars = [w.locator(f"{cls} line").first.bounding_box()["width"] for cls in (".lk-ci-unpaired", ".lk-ci-paired")]
    assert bars[1] < 0.5 * bars[0], bars
    assert w.locator(".lk-ci-paired").get_attribute("data-active") == "true"
    assert "B is worse" in w.locator("[data-stat=compare]").inner_text()
    reset(page)
    assert w.get_by_label("Paired seeds", exact=True).is_checked() is False


def test_the_rmse_interval_tightens_as_runs_accumulate(page):
    w = root(page)
    reset(page)
    widths = []
    for m in ("25", "100", "400"):
        w.get_by_label("Runs M", exact=True).fill(m)
        lo, hi = state(page, "rmse_ci")["rmse_ci"]
        widths.append(hi - lo)
        assert lo < state(page, "rmse")["rmse"] < hi
    # width ~ 1/sqrt(M): each 4x the runs about halves it
    assert 0.35 < widths[1] / widths[0] < 0.7 and 0.35 < widths[2] / widths[1] < 0.7, widths
    reset(page)
