"""honest_meter (Chapter 7), Python side: traits and validation, the lesson's 17/20 example through
lessonkit, the fallback, fresh Node fixtures (its JS constants: test_contract.py)."""
from __future__ import annotations


import pytest
import traitlets
from stale_fixtures import assert_fixture_is_fresh

from lessonkit.trials import binomial_range, wilson_interval, winners_curse
from lessonkit.widgets import HonestMeter
from lessonkit.widgets import honest_meter as hm



def test_defaults():
    m = HonestMeter()
    assert (m.p_a, m.n_a, m.p_b, m.n_b, m.compare, m.reveal, m.paper_round) == (0.75, 20, 0.85, 20, False, False, 0)
    assert m.interval == [] and m.discarded is None and m.expected_interval is None
    assert set(m.defaults) >= {"p_a", "n_a", "compare", "reveal", "animate", "paper_round"}


def test_expected_interval_is_lessonkits_wilson():
    m = HonestMeter()
    m.successes_a = 17
    assert m.expected_interval == wilson_interval(17, 20)
    lo, hi = m.expected_interval
    assert (round(lo, 4), round(hi, 4)) == (0.6396, 0.9476)   # the lesson's worked 17/20


def test_validation():
    m = HonestMeter()
    for name, bad in [("p_a", 1.2), ("p_b", -0.1), ("n_a", -1), ("n_a", 1001), ("paper_round", -1), ("speed", -5)]:
        with pytest.raises(traitlets.TraitError):
            setattr(m, name, bad)
    m.n_a, m.compare = 200, True
    assert (m.n_a, m.compare) == (200, True)


def test_paper_mode_is_the_winners_curse():
    """Reporting the best of several 20-trial batches inflates the headline (lessonkit.trials.winners_curse)."""
    out = winners_curse(0.75, hm.BATCH, 10, 20000, rng=0, threshold=hm.PUBLISH_AT)
    assert out["prob_best_ge"] > 3 * out["prob_single_ge"]
    assert binomial_range(0.75, 20) == (11, 18)   # a 75% robot: 55% to 90% from run to run


def test_fallback_png():
    png = HonestMeter._render_fallback(HonestMeter().control_values())
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert HonestMeter._render_fallback({"p_a": 0.75, "n_a": 200}) != png


def test_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh("make_honest_meter_fixtures.py", "honest_meter_fixtures.json")
