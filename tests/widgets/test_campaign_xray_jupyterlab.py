"""The campaign and trajectory X-ray widgets in a live JupyterLab: controls moved in the browser reach
the kernel's traits, traits set in the kernel redraw the widgets, the outputs the front end computes are
readable from Python (``Campaign().paired_ci``, ``TrajectoryXray().ate``), and the plots are drawn at the
output area's measured width. The server is the session's (tests/widgets/conftest.py); the cell helpers
are tests/widgets/test_jupyterlab.py's."""
from __future__ import annotations


import pytest
from test_jupyterlab import FIGURES_AT_SCREEN_WIDTH, _run_cell, _run_first_cell, open_notebook

pytestmark = pytest.mark.browser

CELLS = [
    "from lessonkit.widgets import Campaign, TrajectoryXray\ncw = Campaign()\ncw",
    "xw = TrajectoryXray()\nxw",
    "print('FROM-BROWSER', cw.runs, cw.paired, cw.band_shown, "
    "(cw.paired_ci[1] - cw.paired_ci[0]) < (cw.unpaired_ci[1] - cw.unpaired_ci[0]), "
    "xw.mode, xw.align, xw.ate < xw.ate_by_alignment['none'], xw.ate > xw.rpe)",
    "cw.mismatch = 4.0\nxw.path = 'straight'",
    "import time; time.sleep(0.5)\n"
    "print('FROM-KERNEL', cw.verdict, min(cw.variance_ratio) > 2, xw.ate < 0.05 * xw.ate_by_alignment['none'], "
    "round(xw.drift_percent, 1))",
]


def test_campaign_and_xray_sync_both_ways(jupyterlab, browser, tmp_path):
    with open_notebook(jupyterlab, browser, tmp_path, "ch05_06", CELLS, width=1280) as (page, errors, foreign):
        camp = _run_first_cell(page).locator(".lessonkit-widget[data-widget=campaign]")
        camp.locator("[data-stat=rmse]").wait_for(timeout=25_000)
        xray = _run_cell(page, 1).locator(".lessonkit-widget[data-widget=trajectory_xray]")
        xray.locator("[data-stat=ate]").wait_for(timeout=25_000)
        page.wait_for_timeout(300)   # one animation frame for the ResizeObserver re-draw
        for root in (camp, xray):
            sizes = root.evaluate(FIGURES_AT_SCREEN_WIDTH)
            assert sizes and all(abs(w - vb) <= 1 for w, vb in sizes), sizes
        # browser -> kernel
        camp.get_by_label("Runs M", exact=True).fill("50")
        camp.get_by_label("Paired seeds", exact=True).check()
        assert camp.locator(".lk-band").count() == 1 and camp.locator(".lk-ci-paired").count() == 1
        xray.get_by_label("Estimate", exact=True).select_option("drift")
        xray.get_by_role("button", name="Align (Umeyama)").click()
        page.wait_for_timeout(800)
        cell = _run_cell(page, 2)
        cell.locator(".jp-OutputArea-output", has_text="FROM-BROWSER").wait_for(timeout=30_000)
        text = cell.locator(".jp-OutputArea-output").inner_text()
        assert "FROM-BROWSER 50 True True True drift se True True" in text, text
        # kernel -> browser: the widgets redraw and write their new outputs back
        _run_cell(page, 3)
        page.wait_for_function(
            "() => document.querySelector('.lessonkit-widget[data-widget=campaign] .lk-verdict')?.dataset.verdict === 'overconfident'",
            timeout=30_000)
        xray.locator(".lk-note", has_text="straight path").wait_for(timeout=30_000)
        cell = _run_cell(page, 4)
        cell.locator(".jp-OutputArea-output", has_text="FROM-KERNEL").wait_for(timeout=30_000)
        assert "FROM-KERNEL overconfident True True 10.0" in cell.locator(".jp-OutputArea-output").inner_text()
        assert errors == [], errors
        assert foreign == [], foreign
