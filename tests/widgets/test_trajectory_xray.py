"""The trajectory X-ray's Python side: traits and validation, the loop (given to the JS by _constants.js), the Python reference
(lessonkit.trajectory on the widget's paths, the lesson's worked example) and the fixtures' freshness."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import traitlets

from lessonkit.widgets import TrajectoryXray
from lessonkit.widgets.trajectory_xray import LOOP, ground_truth, xray_metrics, xray_paths
from stale_fixtures import assert_fixture_is_fresh

ROOT = Path(__file__).resolve().parents[2]


def test_defaults_and_validation():
    w = TrajectoryXray()
    assert (w.mode, w.path, w.amount, w.align) == ("zigzag", "loop", 1.0, "none")
    assert w.defaults == {"mode": "zigzag", "path": "loop", "amount": 1.0, "align": "none", "rpe_delta": 1}
    assert w.ate is None and w.alignment == {} and w.ate_by_alignment == {}
    for name, bad in (("mode", "wobble"), ("path", "maze"), ("align", "first"), ("amount", -0.1), ("amount", 3.0),
                      ("rpe_delta", 0), ("rpe_delta", 11)):
        with pytest.raises(traitlets.TraitError):
            setattr(w, name, bad)


def test_python_reference_validates_its_arguments():
    with pytest.raises(ValueError, match="path"):
        ground_truth("maze")
    with pytest.raises(ValueError, match="mode"):
        xray_paths("loop", "wobble")
    with pytest.raises(ValueError, match="amount"):
        xray_paths("loop", "drift", -1.0)
    with pytest.raises(ValueError, match="align"):
        xray_metrics(align="first")


def test_the_loop_closes_and_is_evenly_sampled():
    gt, psi, s = ground_truth("loop")
    assert len(gt) == LOOP["intervals"] + 1
    np.testing.assert_allclose(gt[-1], gt[0], atol=1e-12)
    length = 2 * (LOOP["straight_x"] + LOOP["straight_y"]) + 2 * np.pi * LOOP["radius"]
    assert s[-1] == pytest.approx(length)
    np.testing.assert_allclose(np.diff(s), length / LOOP["intervals"])
    # headings are tangent: they match a central difference of the arc-length parametrisation
    from lessonkit.widgets.trajectory_xray import _loop_pose

    eps = 1e-6
    for sk, hk in zip(s[1:-1], psi[1:-1]):
        (x1, y1), _ = _loop_pose(sk + eps)
        (x0, y0), _ = _loop_pose(sk - eps)
        assert np.angle(np.exp(1j * (np.arctan2(y1 - y0, x1 - x0) - hk))) == pytest.approx(0.0, abs=1e-6)


def test_worked_example_and_the_corrected_lesson():
    z = xray_metrics("straight", "zigzag")
    d = xray_metrics("straight", "drift")
    assert z["ate"] == pytest.approx(np.sqrt(0.032)) and z["rpe"] == pytest.approx(np.sqrt(0.13))
    assert d["ate"] == pytest.approx(np.sqrt(0.06)) and d["rpe"] == pytest.approx(0.1)
    assert d["drift_percent"] == pytest.approx(10.0)
    # a straight drift at the wrong heading: SE alignment forgives almost all of it
    assert d["ate_by_alignment"]["se"] < 0.05 * d["ate_by_alignment"]["none"]
    # on the loop the same bias survives SE alignment in part
    loop = xray_metrics("loop", "drift")
    assert 0.2 < loop["ate_by_alignment"]["se"] / loop["ate_by_alignment"]["none"] < 0.6
    zl = xray_metrics("loop", "zigzag")
    assert zl["rpe"] > 1.5 * zl["ate"] and loop["ate"] > 2 * loop["rpe"]


def test_trajectory_xray_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh('make_trajectory_xray_fixtures.py', 'trajectory_xray_fixtures.json')
    committed = json.loads((ROOT / "tests/js/trajectory_xray_fixtures.json").read_text())
    # lessonkit and evo agree on the loop (the Node test compares the JS with both)
    for row in committed["evo"]:
        ref = xray_metrics("loop", row["mode"])
        assert ref["rpe"] == pytest.approx(row["rpe"], rel=1e-9)
        for a in ("none", "se", "sim"):
            assert ref["ate_by_alignment"][a] == pytest.approx(row[f"ate_{a}"], rel=1e-9)


@pytest.mark.parametrize("align", ["none", "se", "sim"])
def test_fallback_renders_for_each_alignment(align):
    png = TrajectoryXray._render_fallback({"mode": "zigzag", "path": "loop", "amount": 1.0, "align": align, "rpe_delta": 1})
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_trajectory_xray_module_doctests_run():
    import doctest

    import lessonkit.widgets.trajectory_xray as mod

    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 4 and result.failed == 0


@pytest.mark.filterwarnings("error")
def test_fallback_at_zero_error_and_a_long_rpe_step():
    for controls in ({"mode": "drift", "path": "straight", "amount": 0.0, "align": "sim", "rpe_delta": 10},
                     {"mode": "mixed", "path": "loop", "amount": 2.0, "align": "se", "rpe_delta": 5}):
        assert TrajectoryXray._render_fallback(controls)[:8] == b"\x89PNG\r\n\x1a\n"
