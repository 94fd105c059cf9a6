"""Distribution widget in headless chromium: toggling the failed run moves the mean a lot and the median
a little (the lesson's 0.692 -> 0.313 m and 0.315 -> 0.310 m), the worst run's slider drags the mean but
not the median, and the page's numbers equal the Python reference."""
from __future__ import annotations

import pytest

from lessonkit.widgets import Distribution
from lessonkit.widgets.distribution import LESSON_RUNS, distribution_reference

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module", params=[390, 1280], ids=["390px", "1280px"])
def page(request, widget_page):
    with widget_page([Distribution()], ".lessonkit-widget[data-widget=distribution] [data-stat=mean]",
                     width=request.param) as pg:
        yield pg


def stat(w, name):
    return float(w.locator(f"[data-stat={name}]").inner_text().split()[0].split("/")[0])


def model(page, key):
    return page.evaluate(f"() => document.querySelector('[data-lessonkit-static=distribution] .lessonkit-host').lessonkitModel.get({key!r})")


def test_toggling_the_failed_run_moves_the_mean_a_lot_and_the_median_a_little(page):
    w = page.locator(".lessonkit-widget[data-widget=distribution]")
    full, dropped = distribution_reference(LESSON_RUNS), distribution_reference(LESSON_RUNS, drop_failed=True)
    assert stat(w, "mean") == round(full["mean"], 3) and stat(w, "median") == round(full["median"], 3)
    assert w.locator("[data-stat=failures]").inner_text() == "1/10"
    assert w.locator(".lk-outlier").count() == 1 and w.locator(".lk-removed").count() == 0
    assert model(page, "outliers") == full["outliers"] and model(page, "fence") == pytest.approx(full["fence"])
    mean0, median0 = stat(w, "mean"), stat(w, "median")

    w.get_by_label("Remove the failed run").check()
    mean1, median1 = stat(w, "mean"), stat(w, "median")
    assert (mean1, median1) == (round(dropped["mean"], 3), round(dropped["median"], 3))   # 0.313 and 0.310
    assert mean0 - mean1 > 0.5 * mean0 and 0 < median0 - median1 < 0.02 * median0
    assert w.locator(".lk-removed").count() == 1 and w.locator(".lk-outlier").count() == 0
    assert w.locator(".lk-ecdf-all").count() == 1         # the ECDF of all runs stays as a ghost
    assert model(page, "n_shown") == 9 and model(page, "mean") == pytest.approx(dropped["mean"], rel=1e-12)
    assert model(page, "median_passing") == pytest.approx(dropped["median"])
    assert "the mean is the summary the outlier moves" in w.locator(".lk-verdict-text").inner_text()

    w.get_by_label("Remove the failed run").uncheck()
    assert stat(w, "mean") == mean0


def test_worst_run_slider_drags_the_mean_not_the_median(page):
    w = page.locator(".lessonkit-widget[data-widget=distribution]")
    slider = w.get_by_label("Worst run's RMSE (m)")
    assert slider.input_value() == "4.1"
    means = []
    for v in ("1", "2", "4", "8"):
        slider.fill(v)
        means.append(stat(w, "mean"))
        assert stat(w, "median") == 0.315
        assert model(page, "mean") == pytest.approx(distribution_reference(LESSON_RUNS, worst=float(v))["mean"])
    assert means == sorted(means) and means[-1] == pytest.approx((sum(LESSON_RUNS[:-1]) + 8) / 10, abs=5e-4)
    slider.fill("0.36")                  # inside the fence: no failed run any more
    assert w.locator("[data-stat=failures]").inner_text() == "0/10"
    assert "No run lies beyond the fence" in w.locator(".lk-verdict-text").inner_text()
    w.get_by_role("button", name="Reset").click()
    assert slider.input_value() == "4.1" and stat(w, "mean") == 0.692
    assert model(page, "worst_rmse") is None
    assert not w.get_by_label("Remove the failed run").is_checked()
