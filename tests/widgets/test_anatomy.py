"""Anatomy widget, Python side: traits and validation, the Python run against lessonkit.metrics and the
lesson's stories, the fallback figure, and the freshness of the Chapter 1 Node fixtures."""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
import traitlets

from lessonkit import metrics
from lessonkit.widgets import Anatomy, registry
from lessonkit.widgets._jsrng import JsRng
from lessonkit.widgets.anatomy import REGIMES, scenario
from stale_fixtures import assert_fixture_is_fresh

ROOT = Path(__file__).resolve().parents[2]


def test_registered_with_controls_outputs_and_defaults():
    assert registry()["anatomy"] is Anatomy
    w = Anatomy()
    assert (w.regime, w.envelope, w.seed, w.steps, w.dt) == ("steady", 1.0, 6, 300, 0.1)
    assert w.defaults == {"regime": "steady", "envelope": 1.0}
    assert w.rmse is None and w.errors.shape == (0,)       # outputs arrive from the front end
    w.error_norm = [0.1, 0.5]
    assert isinstance(w.errors, np.ndarray) and w.errors.tolist() == [0.1, 0.5]
    assert Anatomy.probe[0] == "Safety envelope (m)"


def test_validation_of_the_controls():
    w = Anatomy()
    with pytest.raises(traitlets.TraitError):
        w.regime = "sideways"
    with pytest.raises(traitlets.TraitError):
        w.envelope = 0.0          # below the slider
    with pytest.raises(traitlets.TraitError):
        w.envelope = 10.0
    for bad, name in ((dict(regime="sideways"), "regime"), (dict(steps=1), "steps"), (dict(dt=0.0), "dt"),
                      (dict(sigma=-0.1), "sigma"), (dict(rho=1.0), "rho"), (dict(seed="six"), "seed")):
        with pytest.raises(ValueError, match=f"^{name}:"):
            scenario(**{"regime": "steady", **bad})
    with pytest.raises(ValueError, match="^seed:"):
        JsRng(1.5)


def test_reference_uses_lessonkit_metrics_on_the_widgets_run():
    w = Anatomy(regime="turns", envelope=0.8)
    run = w.run()
    ref = w.reference()
    norms = metrics.error_over_time(run["truth"], run["est"])
    assert ref["rmse"] == pytest.approx(np.sqrt(np.mean(norms**2)))
    assert ref["mae"] == pytest.approx(norms.mean())
    assert ref["terminal"] == pytest.approx(norms[-1])
    assert ref["max"] == pytest.approx(norms.max())
    assert ref["time_outside"] == pytest.approx(np.mean(norms > 0.8))
    assert ref["margin"] == pytest.approx(0.8 - norms.max())
    assert run["truth"].shape == run["est"].shape == (300, 2)


def test_the_regimes_tell_the_lessons_stories():
    ref = {r: Anatomy(regime=r).reference() for r in REGIMES}
    assert ref["steady"]["time_outside"] == 0.0
    # spikes in turns: averaged away by RMSE/MAE, kept by the max
    assert ref["turns"]["max"] > 3 * ref["turns"]["rmse"]
    run = Anatomy(regime="turns").run()
    norms = metrics.error_over_time(run["truth"], run["est"])
    assert run["in_turn"][np.argmax(norms)]
    # drift: the terminal error is the worst summary
    assert ref["drift"]["terminal"] > 1.5 * ref["drift"]["rmse"]
    # transient: terminal error hides it (the lesson: a small terminal error, ~40% of the time outside)
    tr = ref["transient"]
    assert tr["terminal"] < tr["rmse"] / 4
    assert 0.35 < tr["time_outside"] < 0.5
    # the same noise under every regime: before the transient begins the runs coincide
    a, b = scenario("steady")["est"], scenario("transient")["est"]
    np.testing.assert_array_equal(a[:40], b[:40])


def test_the_circuit_has_straights_and_turns():
    run = scenario("steady")
    assert 0.3 < run["in_turn"].mean() < 0.6
    step = np.linalg.norm(np.diff(run["truth"], axis=0), axis=1)
    assert np.allclose(step[~run["in_turn"][1:] & ~run["in_turn"][:-1]], 1.0)   # 10 m/s * 0.1 s on straights
    assert run["truth"][:, 1].min() == pytest.approx(0.0) and run["truth"][:, 1].max() == pytest.approx(40.0, abs=0.05)


@pytest.mark.parametrize("regime", list(REGIMES))
def test_fallback_is_a_png_for_every_regime(regime):
    png = Anatomy._render_fallback({"regime": regime, "envelope": 1.0})
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert width >= 500 and height >= 400


def test_chapter1_fixtures_are_up_to_date():
    assert_fixture_is_fresh('make_chapter1_fixtures.py', 'chapter1_fixtures.json')
