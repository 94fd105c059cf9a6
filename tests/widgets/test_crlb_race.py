"""crlb_race (Chapter 4), Python side: traits and validation, the lesson's worked numbers through lessonkit,
the numpy Monte Carlo behind the fallback against the exact variances, fresh Node fixtures (its JS constants: test_contract.py)."""
from __future__ import annotations


import numpy as np
import pytest
import traitlets
from stale_fixtures import assert_fixture_is_fresh

from lessonkit.information import crlb_gaussian_mean, efficiency, fisher_information_gaussian_mean, median_variance_gaussian
from lessonkit.widgets import CrlbRace
from lessonkit.widgets import crlb_race as cr



def test_defaults_are_the_lessons_worked_example():
    w = CrlbRace()
    assert (w.n, w.sigma) == (25, 2.0)
    assert w.expected_crlb == pytest.approx(crlb_gaussian_mean(25, 2.0)) == pytest.approx(0.16)
    assert fisher_information_gaussian_mean(w.n, w.sigma) == pytest.approx(6.25)
    eff = w.expected_efficiency
    assert eff["mean"] == 1.0 and eff["first10"] == pytest.approx(0.4)
    assert eff["median"] == pytest.approx(efficiency(0.16, median_variance_gaussian(25, 2.0)))
    assert 0.64 < eff["median"] < 0.66
    assert w.efficiency == {} and w.crlb is None   # filled in by the front end


def test_validation():
    w = CrlbRace()
    for name, bad in [("n", 0), ("n", 201), ("sigma", 0.1), ("sigma", 5.0), ("datasets", 10)]:
        with pytest.raises(traitlets.TraitError):
            setattr(w, name, bad)
    w.n_max = 50
    with pytest.raises(traitlets.TraitError, match="n_max"):
        w.n = 60


def test_numpy_race_matches_the_exact_variances():
    n = (10, 25, 101)
    v = cr.race_variances(n, datasets=20000, seed=1)
    tol = 4 * np.sqrt(2 / 20000)
    for i, k in enumerate(n):
        assert v["mean"][i] * k == pytest.approx(1.0, rel=tol)
        assert v["first10"][i] == pytest.approx(1 / min(k, 10), rel=tol)
        assert v["median"][i] == pytest.approx(median_variance_gaussian(k, 1.0), rel=tol)
    # the median's efficiency approaches 2/pi
    assert 1 / (101 * v["median"][-1]) == pytest.approx(2 / np.pi, rel=tol + 0.01)


def test_fallback_png_changes_with_n():
    a = CrlbRace._render_fallback({"n": 25, "sigma": 2.0, "shown_dataset": 0})
    b = CrlbRace._render_fallback({"n": 100, "sigma": 2.0, "shown_dataset": 0})
    assert a[:8] == b"\x89PNG\r\n\x1a\n" and a != b
    assert "−6.25" in CrlbRace.caption and f"{-fisher_information_gaussian_mean(25, 2.0):.2f}" == "-6.25"


def test_node_fixtures_are_up_to_date():
    assert_fixture_is_fresh("make_crlb_race_fixtures.py", "crlb_race_fixtures.json")
