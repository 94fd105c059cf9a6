"""The campaign widget's Python side: traits and validation, the scenario (given to the JS by _constants.js), the Python
reference it is tested against (fixture freshness), and the lessonkit-drawn fallback."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import traitlets

from lessonkit import campaign as lc
from lessonkit.widgets import Campaign
from lessonkit.widgets.campaign import SCENARIO, filters, per_run_mse, python_scenario
from stale_fixtures import assert_fixture_is_fresh

ROOT = Path(__file__).resolve().parents[2]


def test_defaults_controls_and_outputs():
    w = Campaign()
    assert (w.runs, w.step, w.mismatch, w.paired) == (4, 30, 1.0, False)
    assert w.defaults == {"runs": 4, "step": 30, "mismatch": 1.0, "paired": False}
    assert w.steps == SCENARIO["steps"]
    # outputs are empty until a front end has rendered the widget
    assert w.variance_ratio == [] and w.rmse_ci == [] and w.paired_ci == [] and w.unpaired_ci == []
    w.paired_ci = [0.04, 0.06]
    assert w.paired_ci == [0.04, 0.06]


def test_validation():
    w = Campaign()
    for name, bad in (("runs", 1), ("runs", 401), ("mismatch", 0.0), ("mismatch", 20.0), ("step", -1), ("step", 40)):
        with pytest.raises(traitlets.TraitError, match=name):
            setattr(w, name, bad)
    with pytest.raises(traitlets.TraitError):
        w.steps = 80           # the scenario's length is fixed
    with pytest.raises(traitlets.TraitError):
        w.paired = "yes"


def test_python_scenario_is_honest_at_mismatch_one_and_scales_the_world():
    honest = lc.paired_campaigns(60, SCENARIO["steps"], 3, filters(), python_scenario(1.0))["A"]
    noisy = lc.paired_campaigns(60, SCENARIO["steps"], 3, filters(), python_scenario(4.0))["A"]
    assert honest.verdict("nees") == "consistent"
    assert noisy.verdict("nees") == "overconfident"
    r1 = np.mean(honest.variance_ratio(30, axes=(0, 2))["ratio"])
    r4 = np.mean(noisy.variance_ratio(30, axes=(0, 2))["ratio"])
    assert 2.5 < r4 / r1 < 6
    assert per_run_mse(honest).shape == (60,)


def test_campaign_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh("make_campaign_fixtures.py", "campaign_fixtures.json")
    committed = json.loads((ROOT / "tests/js/campaign_fixtures.json").read_text())
    # the fixture exercises the three regimes of the overlay
    ratios = [np.mean(c["ratio"]) for c in committed["cases"]]
    lo, hi = committed["cases"][0]["ratio_band"]
    assert [c["mismatch"] for c in committed["cases"]] == [1.0, 4.0, 0.25]
    assert ratios[1] > hi and ratios[2] < lo


def test_fallback_draws_the_lessonkit_campaign():
    assert Campaign(seed=9).fallback_controls()["seed"] == 9      # the static figure follows the seed
    assert Campaign._render_fallback(Campaign(seed=9).fallback_controls()) != Campaign._render_fallback(Campaign().fallback_controls())
    png = Campaign._render_fallback(Campaign().control_values())
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert "50-run" in Campaign.caption and "ellipse" in Campaign.alt


def test_campaign_module_doctests_run():
    import doctest

    import lessonkit.widgets.campaign as mod

    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 2 and result.failed == 0
