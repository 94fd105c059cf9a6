"""The Chapter 1 widgets in a live JupyterLab on 127.0.0.1: traits sync both ways (a control moved in the
browser is read from Python, a trait set from Python redraws the widget and its outputs come back), and
the plots are drawn at the output area's measured width (the figure mechanism's ResizeObserver)."""
from __future__ import annotations


import pytest
from test_jupyterlab import FIGURES_AT_SCREEN_WIDTH, _run_cell, _run_first_cell, open_notebook

from lessonkit.widgets.anatomy import Anatomy
from lessonkit.widgets.distribution import LESSON_RUNS, distribution_reference

pytestmark = pytest.mark.browser

CELLS = [
    "from lessonkit.widgets import Anatomy, Distribution\nan = Anatomy()\nan",
    "ds = Distribution()\nds",
    "print('FROM-BROWSER', an.regime, round(an.time_outside, 4), round(an.reference()['time_outside'], 4), "
    "ds.drop_failed, round(ds.mean, 3), round(ds.median, 3), ds.n_shown)",
    "an.regime = 'drift'\nds.drop_failed = False\nds.worst_rmse = 8.0",
    "import time; time.sleep(0.5)\nprint('FROM-KERNEL', an.regime, round(an.terminal, 4) == round(an.reference()['terminal'], 4), "
    "round(ds.mean, 3), ds.failed_runs)",
]


def test_anatomy_and_distribution_sync_both_ways(jupyterlab, browser, tmp_path):
    with open_notebook(jupyterlab, browser, tmp_path, "ch1", CELLS) as (page, errors, foreign):
        an = _run_first_cell(page).locator(".lessonkit-widget[data-widget=anatomy]")
        an.locator("[data-stat=rmse]").wait_for(timeout=25_000)
        ds = _run_cell(page, 1).locator(".lessonkit-widget[data-widget=distribution]")
        ds.locator("[data-stat=mean]").wait_for(timeout=25_000)
        page.wait_for_timeout(300)   # one animation frame for the ResizeObserver re-draw
        for root in (an, ds):
            sizes = root.evaluate(FIGURES_AT_SCREEN_WIDTH)
            assert sizes and all(abs(w - vb) <= 1 for w, vb in sizes), sizes
        # browser -> kernel
        an.get_by_label("Error regime").select_option("transient")
        ds.get_by_label("Remove the failed run").check()
        page.wait_for_timeout(500)
        cell = _run_cell(page, 2)
        cell.locator(".jp-OutputArea-output", has_text="FROM-BROWSER").wait_for(timeout=30_000)
        text = cell.locator(".jp-OutputArea-output").inner_text()
        tr = round(Anatomy(regime="transient").reference()["time_outside"], 4)
        dropped = distribution_reference(LESSON_RUNS, drop_failed=True)
        expected = f"FROM-BROWSER transient {tr} {tr} True {round(dropped['mean'], 3)} {round(dropped['median'], 3)} 9"
        assert expected in text, text
        # kernel -> browser -> kernel
        _run_cell(page, 3)
        page.wait_for_function(
            "() => document.querySelector('.lessonkit-widget[data-widget=anatomy] select[name=regime]')?.value === 'drift'",
            timeout=30_000)
        cell = _run_cell(page, 4)
        cell.locator(".jp-OutputArea-output", has_text="FROM-KERNEL").wait_for(timeout=30_000)
        eight = distribution_reference(LESSON_RUNS, worst=8.0)
        assert f"FROM-KERNEL drift True {round(eight['mean'], 3)} [8.0]" in cell.locator(".jp-OutputArea-output").inner_text()
        assert ds.get_by_label("Worst run's RMSE (m)").input_value() == "8"
        assert errors == [], errors
        assert foreign == [], foreign
