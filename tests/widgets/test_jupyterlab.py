"""A live JupyterLab on 127.0.0.1: run a notebook cell that shows the lab widget, move a control in the
browser, and check that traitlets sync both ways (front end -> kernel and kernel -> front end)."""
from __future__ import annotations

import contextlib
import json
import os
import time
from pathlib import Path

import pytest

from lab_server import sessions, stop_kernels

pytestmark = pytest.mark.browser

CELLS = [
    "from lessonkit.widgets import Lab\nlab = Lab()\nlab",
    "print('FROM-BROWSER', lab.regime, lab.preset, lab.nees.shape, lab.nis.shape)",
    "lab.apply_preset('underconfident_r')",
    "import time; time.sleep(0.5)\nprint('FROM-KERNEL', lab.regime, round(lab.avg_nis, 2) < 1.0)",
]


def _notebook(cells):
    return {
        "cells": [{"cell_type": "code", "execution_count": None, "id": f"c{i}", "metadata": {}, "outputs": [],
                   "source": src} for i, src in enumerate(cells)],
        "metadata": {"kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
                     "language_info": {"name": "python"}},
        "nbformat": 4, "nbformat_minor": 5,
    }


def _wait_kernel_idle(lab, notebook, timeout=60):
    """Wait until ``lab`` reports the session of ``notebook`` (its file name) with a started, idle
    kernel. Only that kernel counts: the lab is shared, and another test's notebook may still have one.

    While a kernel is starting on a loaded machine the sessions endpoint can answer 500 for a moment;
    such answers are retried until the deadline, and the last one is reported if it never settles."""
    deadline = time.monotonic() + timeout
    last, state = None, "no session"
    while time.monotonic() < deadline:
        try:
            found = sessions(lab)
        except OSError as exc:
            last, found = exc, []
        mine = [s for s in found if (s.get("path") or "").split("/")[-1] == notebook and s.get("kernel")]
        if mine:
            state = mine[0]["kernel"].get("execution_state")
            if state == "idle":
                return
        time.sleep(0.3)
    log = lab.get("log")
    tail = log.read_text()[-3000:] if log is not None and log.exists() else ""
    pytest.fail(f"the kernel of {notebook} did not become idle (its state: {state}; last error: {last})\n{tail}")


def _run_first_cell(page):
    """Run cell 0 until its prompt shows it ran (the server may have other kernels idle already while
    this notebook's own kernel is still starting); return the cell."""
    prompt = page.locator(".jp-Notebook .jp-CodeCell").nth(0).locator(".jp-InputPrompt")
    for _attempt in range(6):
        cell = _run_cell(page, 0)
        try:
            page.wait_for_function("(el) => /\\[\\d+\\]/.test(el.textContent)", arg=prompt.element_handle(),
                                   timeout=10_000)
            return cell
        except Exception:  # noqa: BLE001 - not run yet: the kernel was not connected; try again
            continue
    pytest.fail("the notebook's first cell never ran (kernel not connected)")


def _run_cell(page, index):
    cell = page.locator(".jp-Notebook .jp-CodeCell").nth(index)
    cell.locator(".jp-InputArea-editor").click()
    page.keyboard.press("Shift+Enter")
    return cell


# every figure's SVG is as wide (in user units) as its container on screen
FIGURES_AT_SCREEN_WIDTH = """(root) => [...root.querySelectorAll('.lk-figure')].map((f) => {
  const svg = f.querySelector('svg');
  return [Math.round(f.getBoundingClientRect().width), svg ? svg.viewBox.baseVal.width : -1];
})"""


@contextlib.contextmanager
def open_notebook(jupyterlab, browser, tmp_path, name, cells, width=1200):
    """Write ``<name>.ipynb``, open it in a fresh JupyterLab workspace and wait for its kernel; yield
    ``(page, errors, foreign)`` (page errors and requests to any other origin, collected throughout).
    On a failure the page is screenshotted into ``tmp_path``; the browser context is always closed."""
    base, token = jupyterlab["base"], jupyterlab["token"]
    (jupyterlab["notebooks"] / f"{name}.ipynb").write_text(json.dumps(_notebook(cells)))
    context = browser.new_context(viewport={"width": width, "height": 1000})
    page = context.new_page()
    errors, foreign = [], []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: r.url.startswith(("http:", "https:")) and not r.url.startswith(base) and foreign.append(r.url))
    try:
        page.goto(f"{base}/lab/workspaces/{name}/tree/{jupyterlab['tree']}/{name}.ipynb?token={token}&reset")  # a fresh workspace
        page.wait_for_selector(".jp-Notebook .jp-CodeCell", timeout=60_000)
        page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status=idle]", timeout=60_000)
        _wait_kernel_idle(jupyterlab, f"{name}.ipynb")
        yield page, errors, foreign
    except Exception:
        page.screenshot(path=str(tmp_path / f"jupyterlab_{name}_failure.png"))  # kept by pytest's tmp_path
        raise
    finally:
        context.close()
        stop_kernels(jupyterlab)     # the lab is shared by the run's JupyterLab tests


def test_lab_widget_renders_and_syncs_both_ways(jupyterlab, browser, tmp_path):
    with open_notebook(jupyterlab, browser, tmp_path, "lab", CELLS) as (page, errors, foreign):
        out = _run_first_cell(page)
        root = out.locator(".lessonkit-widget[data-widget=lab]")
        root.wait_for(timeout=25_000)
        badge = root.locator(".lk-badge")
        assert badge.get_attribute("data-regime") == "HONEST"
        # browser -> kernel: pick a preset in the widget, then read the traits from Python
        root.get_by_label("Preset").select_option("overconfident_r")
        assert badge.get_attribute("data-regime") == "OVERCONFIDENT"
        page.wait_for_timeout(500)
        cell = _run_cell(page, 1)
        cell.locator(".jp-OutputArea-output", has_text="FROM-BROWSER").wait_for(timeout=30_000)
        text = cell.locator(".jp-OutputArea-output").inner_text()
        assert "FROM-BROWSER OVERCONFIDENT overconfident_r (400,) (400,)" in text, text
        # kernel -> browser: apply a preset from Python; the widget recomputes and writes back
        _run_cell(page, 2)
        page.wait_for_function(
            "() => document.querySelector('.lessonkit-widget[data-widget=lab] .lk-badge')?.dataset.regime === 'UNDERCONFIDENT'",
            timeout=30_000)
        cell = _run_cell(page, 3)
        cell.locator(".jp-OutputArea-output", has_text="FROM-KERNEL").wait_for(timeout=30_000)
        assert "FROM-KERNEL UNDERCONFIDENT True" in cell.locator(".jp-OutputArea-output").inner_text()
        root.screenshot(path=str(tmp_path / "jupyterlab_lab.png"))
        assert errors == [], errors
        assert foreign == [], foreign


# ---------------------------------------------------------------- every widget, both directions
_SNAPSHOT = ("import json\n"
             "def outputs(w):\n"
             "    skip = set(w.traits(control=True)) | {'defaults', 'layout', 'tabbable', 'tooltip', 'keys'}\n"
             "    return json.dumps({k: v for k, v in w.get_state().items() if not k.startswith('_') and k not in skip},\n"
             "                      sort_keys=True, default=str)\n")


def _every_widget_cells():
    """Per widget four cells: show it; snapshot its outputs; (browser moves the probe) report; reset from Python."""
    from lessonkit.widgets import WIDGET_NAMES

    cells = ["from lessonkit.widgets import registry\n" + _SNAPSHOT + "W, BEFORE = {}, {}"]
    for name in WIDGET_NAMES:
        cells += [f"W[{name!r}] = registry()[{name!r}]()\nW[{name!r}]",
                  f"BEFORE[{name!r}] = outputs(W[{name!r}])\nprint('BEFORE-{name}')",
                  f"w = W[{name!r}]\nprint('MOVED-{name}', w.control_values() != w.defaults, "
                  f"outputs(w) != BEFORE[{name!r}])",
                  f"with W[{name!r}].hold_sync():\n    for k, v in W[{name!r}].defaults.items():\n"
                  f"        setattr(W[{name!r}], k, v)\nprint('RESET-{name}')"]
    return cells, list(WIDGET_NAMES)


def test_every_widget_syncs_both_ways(jupyterlab, browser, tmp_path):
    """For each registered widget: it renders in JupyterLab; moving its probe control in the browser
    changes the control trait and the front end's outputs in the kernel; setting the trait back from
    the kernel moves the browser's control back."""
    cells, names = _every_widget_cells()
    from lessonkit.widgets import registry

    with open_notebook(jupyterlab, browser, tmp_path, "every", cells) as (page, errors, foreign):

        def printed(index, marker):
            cell = _run_cell(page, index)
            out = cell.locator(".jp-OutputArea-output", has_text=marker)
            out.wait_for(timeout=30_000)
            return out.inner_text().strip()

        _run_first_cell(page)
        for i, name in enumerate(names):
            show = 1 + 4 * i
            root = _run_cell(page, show).locator(f".lessonkit-widget[data-widget={name}]")
            root.locator("svg").first.wait_for(timeout=25_000)
            label, values = registry()[name].probe
            control = root.get_by_label(label, exact=True)
            first_value = control.input_value()
            page.wait_for_timeout(300)
            printed(show + 1, f"BEFORE-{name}")
            control.fill(str(values[-1]))                      # browser -> kernel
            page.wait_for_timeout(500)
            text = printed(show + 2, f"MOVED-{name}")
            assert text == f"MOVED-{name} True True", f"{name}: the move did not reach the kernel ({text})"
            printed(show + 3, f"RESET-{name}")                 # kernel -> browser
            page.wait_for_function("([el, v]) => el.value === v", arg=[control.element_handle(), first_value],
                                   timeout=15_000)
        page.screenshot(path=str(tmp_path / "jupyterlab_every.png"), full_page=True)
        assert errors == [], errors
        assert foreign == [], foreign


# ---------------------------------------------------------------- the keyboard reaches the sliders
def test_arrow_key_moves_a_slider_in_jupyterlab(jupyterlab, browser, tmp_path):
    """JupyterLab's notebook shortcuts take the arrow keys from a focused slider unless the widget (root and
    controls) carries data-lm-suppress-shortcuts: focus a slider, press ArrowRight twice, and the value
    moves in the page and in the kernel."""
    cells = ["from lessonkit.widgets import TheLie\nw = TheLie()\nw",
             "print('SIGMA-B', w.sigma_b)"]
    with open_notebook(jupyterlab, browser, tmp_path, "keyboard", cells) as (page, errors, foreign):
        out = _run_first_cell(page)
        root = out.locator(".lessonkit-widget[data-widget=the_lie]")
        root.wait_for(timeout=25_000)
        assert root.get_attribute("data-lm-suppress-shortcuts") == "true"
        slider = root.get_by_label("Filter B claimed σ (m)")
        assert slider.get_attribute("data-lm-suppress-shortcuts") == "true"
        assert slider.input_value() == "0.05"
        slider.focus()
        page.keyboard.press("ArrowRight")
        page.keyboard.press("ArrowRight")
        page.wait_for_function("(el) => el.value === '0.07'", arg=slider.element_handle(), timeout=10_000)
        page.wait_for_timeout(500)
        cell = _run_cell(page, 1)
        cell.locator(".jp-OutputArea-output", has_text="SIGMA-B").wait_for(timeout=30_000)
        assert "SIGMA-B 0.07" in cell.locator(".jp-OutputArea-output").inner_text()
        root.screenshot(path=str(tmp_path / "jupyterlab_keyboard.png"))
        if os.environ.get("LESSONKIT_SHOT_DIR"):     # the closing note's screenshot: the page, kernel's reply below
            page.screenshot(path=str(Path(os.environ["LESSONKIT_SHOT_DIR"]) / "jupyterlab-keyboard-slider.png"))
        assert errors == [], errors
        assert foreign == [], foreign
