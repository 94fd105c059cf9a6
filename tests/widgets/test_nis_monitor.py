"""nis_monitor (Chapter 3), Python side: traits and validation (its JS model comes from _constants.js), the
fallback's numpy/filterpy stream and NISMonitor alarm agree with the widget's story, fresh Node fixtures."""
from __future__ import annotations

import numpy as np
import pytest
import traitlets
from stale_fixtures import assert_fixture_is_fresh

from lessonkit.consistency import NISMonitor, chi2_band
from lessonkit.widgets import NisMonitor
from lessonkit.widgets import nis_monitor as nm



def test_defaults_are_the_lessons_monitor():
    w = NisMonitor()
    assert (w.fault, w.fault_step, w.bias_m, w.window, w.steps, w.cursor) == ("bias", 300, 2.0, 100, 600, 600)
    assert chi2_band(2, w.window) == pytest.approx((1.627, 2.411), abs=5e-4)   # the lesson's K = 100, m = 2 band
    assert w.latency is None and w.alarm_step is None and w.nis.shape == (0,)
    assert set(w.defaults) == set(w.control_values()) and "window" in w.defaults


def test_widget_class_does_not_shadow_lessonkits_monitor():
    import lessonkit.widgets as widgets
    assert widgets.NisMonitor is NisMonitor and not hasattr(widgets, "NISMonitor")
    assert NISMonitor.__module__ == "lessonkit.consistency"


def test_validation():
    w = NisMonitor()
    for name, bad in [("fault", "meteor"), ("window", 4), ("window", 201), ("bias_m", -1.0), ("noise_factor", 0.5),
                      ("dropout_fraction", 1.5), ("fault_step", 600), ("cursor", 601), ("cursor", 0)]:
        with pytest.raises(traitlets.TraitError):
            setattr(w, name, bad)
    w.fault, w.window = "jamming", 50
    assert (w.fault, w.window) == ("jamming", 50)
    with pytest.raises(ValueError, match="fault"):
        nm.simulate_channel(fault="meteor")


def test_numpy_outputs_mark_lost_fixes_as_nan():
    w = NisMonitor()
    w.nis_series = [1.5, None, 2.5]
    w.windowed_series = [None, 1.5, 2.0]
    assert w.nis.dtype == float and np.isnan(w.nis[1]) and w.nis[2] == 2.5
    assert np.isnan(w.windowed[0]) and w.windowed[2] == 2.0


def test_python_stream_tells_the_same_story():
    """numpy + filterpy (sim.run_filter) + NISMonitor: bias detected after the fault, later for a longer window."""
    truth, z, x0, run = nm.simulate_channel()
    assert truth.shape == (600, 2) and z.shape == (600, 2) and x0.shape == (2,)
    lat = {}
    for K in (20, 100, 200):
        win, alarm = nm.monitor_alarms(run.nis, K)
        assert not alarm[: K - 1].any()              # never before the window is full
        after = np.flatnonzero(alarm[300:])
        lat[K] = int(after[0]) if after.size else None
    assert all(v is not None for v in lat.values()) and lat[20] < lat[200], lat
    # honest before the fault: the 300 pre-fault NIS average near 2 (m = 2)
    assert abs(np.mean(run.nis[:300]) - 2) < 0.4
    # dropout: lost fixes are NaN, and NIS is quiet
    _, z, _, run = nm.simulate_channel(fault="dropout", dropout_fraction=0.6)
    assert np.isnan(z[300:, 0]).mean() == pytest.approx(0.6, abs=0.08) and not np.isnan(z[:300]).any()
    _, alarm = nm.monitor_alarms(run.nis, 100)
    assert not alarm[300:].any()


def test_fallback_png_reflects_the_fault():
    png_bias = NisMonitor._render_fallback(NisMonitor().control_values())
    png_none = NisMonitor._render_fallback({**NisMonitor().control_values(), "fault": "none"})
    assert png_bias[:8] == b"\x89PNG\r\n\x1a\n" and png_bias != png_none
    assert "2 m bias" in NisMonitor.caption and "[1.63, 2.41]" in NisMonitor.caption
    assert f"{chi2_band(2, 100)[0]:.2f}" == "1.63" and f"{chi2_band(2, 100)[1]:.2f}" == "2.41"


def test_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh("make_nis_monitor_fixtures.py", "nis_monitor_fixtures.json")
