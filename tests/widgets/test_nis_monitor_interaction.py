"""nis_monitor in headless chromium on a static page: a GPS bias raises the latching alarm after a latency
that grows with the window; the lamp follows the streamed time; dropout starves NIS; the whiteness view
sees a manoeuvre; the front end's outputs agree with lessonkit's NISMonitor on the same NIS series."""
from __future__ import annotations

import numpy as np
import pytest

from lessonkit.consistency import NISMonitor
from lessonkit.widgets import NisMonitor

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def page(widget_page):
    with widget_page([NisMonitor()], ".lessonkit-widget[data-widget=nis_monitor] [data-lamp=alarm]",
                     width=1100, console=("error",)) as pg:
        yield pg


def root(page):
    return page.locator(".lessonkit-widget[data-widget=nis_monitor]")


def state(page, *keys):
    return page.evaluate("(keys) => { const m = document.querySelector('[data-lessonkit-static=nis_monitor] .lessonkit-host')"
                         ".lessonkitModel; return Object.fromEntries(keys.map((k) => [k, m.get(k)])); }", list(keys))


def latency_at(page, window):
    root(page).get_by_label("Window length K", exact=True).fill(str(window))
    return state(page, "latency")["latency"]


def test_bias_alarm_latency_grows_with_the_window(page):
    w = root(page)
    lamp = w.locator("[data-lamp=alarm]")
    assert lamp.get_attribute("data-state") == "high"           # default: 2 m GPS bias from step 300
    assert int(w.locator("[data-stat=latency]").inner_text()) == state(page, "latency")["latency"]
    lat = {K: latency_at(page, K) for K in (10, 50, 100, 200)}
    assert all(v is not None for v in lat.values()), lat
    assert lat[10] < lat[100] < lat[200], lat
    # the readout and the trade plot follow the slider
    assert "K = 200" in w.locator(".lk-window").inner_text()
    assert w.locator(".lk-trade-latency").count() == 1
    w.get_by_role("button", name="Reset").click()
    assert state(page, "window")["window"] == 100


def test_outputs_agree_with_lessonkits_monitor(page):
    s = state(page, "nis_series", "windowed_series", "alarm_step", "fault_step", "window", "false_alarms")
    nis = np.array(s["nis_series"], float)
    mon = NISMonitor(m=2, window=s["window"])
    alarms = []
    for k, v in enumerate(nis):
        r = mon.update([np.sqrt(v), 0.0], np.eye(2))
        assert r["windowed"] == pytest.approx(s["windowed_series"][k], rel=1e-12)
        alarms.append(r["alarm"])
    alarms = np.array(alarms)
    assert s["alarm_step"] == s["fault_step"] + int(np.flatnonzero(alarms[s["fault_step"]:])[0])
    assert not alarms[: s["window"] - 1].any()


def test_shorter_window_more_false_alarms(page):
    w = root(page)
    rate = {}
    for K in (10, 100):
        w.get_by_label("Window length K", exact=True).fill(str(K))
        rate[K] = float(w.locator("[data-stat=false_alarm_rate]").inner_text())
    assert rate[10] > 2 * rate[100], rate
    w.get_by_role("button", name="Reset").click()


def test_lamp_follows_the_stream_and_skip_ends_it(page):
    w = root(page)
    alarm_step = state(page, "alarm_step")["alarm_step"]
    w.get_by_label("Time shown (step)", exact=True).fill(str(alarm_step - 2))
    assert w.locator("[data-lamp=alarm]").get_attribute("data-state") == "ok"
    assert "not yet detected" in w.locator(".lk-readout").inner_text()
    w.get_by_role("button", name="Skip to end").click()
    assert state(page, "cursor")["cursor"] == 600
    assert w.locator("[data-lamp=alarm]").get_attribute("data-state") == "high"
    # playing the stream is deterministic: it ends on the same picture
    final = w.locator(".lk-window").inner_html()
    w.get_by_role("button", name="Play stream").click()
    page.wait_for_function("() => document.querySelector('[data-lessonkit-static=nis_monitor] .lessonkit-host')"
                           ".lessonkitModel.get('cursor') === 600", timeout=30000)
    assert w.locator(".lk-window").inner_html() == final


def test_faults_none_dropout_and_manoeuvre(page):
    w = root(page)
    fault = w.get_by_label("Fault", exact=True)
    fault.select_option("none")
    assert w.locator("[data-lamp=alarm]").get_attribute("data-state") == "ok"
    assert state(page, "alarm_step")["alarm_step"] is None
    fault.select_option("dropout")
    w.get_by_label("Fault size", exact=True).fill("0.8")
    assert int(w.locator("[data-stat=lost]").inner_text()) > 150
    assert w.locator("[data-stat=latency]").inner_text() == "not detected"
    assert np.isnan(np.array(state(page, "nis_series")["nis_series"], float)).sum() > 150
    fault.select_option("manoeuvre")
    w.get_by_label("Fault size", exact=True).fill("0.6")
    s = state(page, "acf", "acf_bound", "latency")
    assert sum(abs(r) > s["acf_bound"] for r in s["acf"]) >= 3 and s["latency"] is not None
    fault.select_option("noise")
    assert state(page, "noise_factor")["noise_factor"] == 3.0     # each fault keeps its own size
    w.get_by_role("button", name="Reset").click()
    assert fault.input_value() == "bias" and state(page, "weave_accel")["weave_accel"] == 0.3
