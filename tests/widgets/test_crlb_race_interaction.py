"""crlb_race in headless chromium on a static page: the lesson's numbers at N = 25, sigma = 2 V; the median's
efficiency approaching 2/pi as N grows; the bound and curvature following N and sigma; the race animation."""
from __future__ import annotations

import math

import pytest

from lessonkit.information import crlb_gaussian_mean, fisher_information_gaussian_mean, median_variance_gaussian
from lessonkit.widgets import CrlbRace

pytestmark = pytest.mark.browser
MC_TOL = 4 * math.sqrt(2 / 4000)   # 4 standard errors of a variance from 4000 simulated data sets


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([CrlbRace()], ".lessonkit-widget[data-widget=crlb_race] [data-stat=crlb]",
                     width=1100, console=("error",)) as pg:
        yield pg


def root(page):
    return page.locator(".lessonkit-widget[data-widget=crlb_race]")


def state(page, *keys):
    return page.evaluate("(keys) => { const m = document.querySelector('[data-lessonkit-static=crlb_race] .lessonkit-host')"
                         ".lessonkitModel; return Object.fromEntries(keys.map((k) => [k, m.get(k)])); }", list(keys))


def test_the_lessons_worked_example(page):
    w = root(page)
    assert w.locator("[data-stat=crlb]").inner_text() == f"{crlb_gaussian_mean(25, 2.0):.4f}"
    assert w.locator("[data-stat=information]").inner_text() == f"{fisher_information_gaussian_mean(25, 2.0):.3f}"
    s = state(page, "crlb", "fisher_information", "curvature", "efficiency")
    assert s["crlb"] == pytest.approx(0.16) and s["curvature"] == pytest.approx(-6.25, rel=1e-6)
    assert s["efficiency"]["mean"] == pytest.approx(1.0, rel=MC_TOL)
    assert s["efficiency"]["first10"] == pytest.approx(0.4, rel=MC_TOL)
    exact = crlb_gaussian_mean(25, 1.0) / median_variance_gaussian(25, 1.0)
    assert s["efficiency"]["median"] == pytest.approx(exact, rel=MC_TOL)


def test_median_efficiency_approaches_two_over_pi(page):
    w = root(page)
    slider = w.get_by_label("Samples N", exact=True)
    seen = {}
    for n in (2, 10, 200):
        slider.fill(str(n))
        seen[n] = state(page, "efficiency")["efficiency"]
    assert seen[2]["median"] == pytest.approx(seen[2]["mean"], rel=1e-12)   # the median of two is their mean
    assert seen[200]["median"] == pytest.approx(2 / math.pi, rel=MC_TOL + 0.01)
    assert float(w.locator("[data-stat=eff_median]").inner_text()) == pytest.approx(2 / math.pi, abs=0.05)
    assert seen[200]["first10"] == pytest.approx(10 / 200, rel=MC_TOL)
    assert w.locator(".lk-asymptote").count() == 1
    w.get_by_role("button", name="Reset").click()
    assert state(page, "n")["n"] == 25


def test_sigma_moves_the_bound_and_curvature_not_the_efficiency(page):
    w = root(page)
    before = state(page, "efficiency")["efficiency"]
    w.get_by_label("Noise σ (V)", exact=True).fill("1")
    s = state(page, "crlb", "curvature", "efficiency")
    assert s["crlb"] == pytest.approx(crlb_gaussian_mean(25, 1.0)) and s["curvature"] == pytest.approx(-25, rel=1e-6)
    for k in before:
        assert s["efficiency"][k] == pytest.approx(before[k], rel=1e-12)
    assert "N = 25, σ = 1.00 V" in w.locator("div.lk-loglik").inner_text()
    w.get_by_role("button", name="Reset").click()


def test_race_runs_to_the_end_and_is_deterministic(page):
    w = root(page)
    w.get_by_label("Samples N", exact=True).fill("200")
    final = state(page, "efficiency")["efficiency"]
    w.get_by_role("button", name="Reset").click()
    w.get_by_role("button", name="Race N from 1").click()
    page.wait_for_function("() => document.querySelector('[data-lessonkit-static=crlb_race] .lessonkit-host')"
                           ".lessonkitModel.get('n') === 200", timeout=30000)
    assert state(page, "efficiency")["efficiency"] == final
    # with speed 0 the race button jumps straight to the end (no animation)
    w.get_by_role("button", name="Reset").click()
    page.evaluate("() => document.querySelector('[data-lessonkit-static=crlb_race] .lessonkit-host').lessonkitModel.set('speed', 0)")
    w.get_by_role("button", name="Race N from 1").click()
    assert state(page, "n")["n"] == 200
    w.get_by_role("button", name="Another data set").click()
    assert state(page, "shown_dataset")["shown_dataset"] == 1
