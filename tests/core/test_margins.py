"""Chapter 8/10 calculators: the lesson's worked numbers, properties, cross-checks, bad inputs."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import optimize, stats

from lessonkit.margins import breakeven_drift, fusion_step_1d, mission_pass_probability


# --- worked examples -------------------------------------------------------------------------------

def test_overconfident_fusion_step_matches_lesson():
    out = fusion_step_1d(1.0, 1.0, 4.0)
    assert out["K"] == pytest.approx(0.5)
    assert out["reported"] == pytest.approx(0.5)
    assert out["actual"] == pytest.approx(1.25)
    assert out["ratio"] == pytest.approx(2.5)


def test_honest_fusion_step_reports_what_it_gets():
    out = fusion_step_1d(1.0, 4.0, 4.0)
    assert out["K"] == pytest.approx(0.2)
    assert out["reported"] == pytest.approx(0.8)
    assert out["actual"] == pytest.approx(0.8)
    assert out["ratio"] == pytest.approx(1.0)
    # the twist: the honest filter reports more but achieves less error than the overconfident one
    assert out["actual"] < fusion_step_1d(1.0, 1.0, 4.0)["actual"]


def test_mission_pass_probability_worked_numbers():
    assert mission_pass_probability(0.01, 200, 0.5, 3) == pytest.approx(0.9772, abs=5e-5)
    assert mission_pass_probability(0.0125, 200, 0.5, 3) == pytest.approx(0.8413, abs=5e-5)


def test_breakeven_drift_worked_number_and_round_trip():
    d = breakeven_drift(200, 0.5, 3)
    assert d == pytest.approx(0.010888, abs=5e-7)
    assert mission_pass_probability(d, 200, 0.5, 3) == pytest.approx(0.95, abs=1e-12)
    # the same root found numerically by brentq on the pass-probability curve
    root = optimize.brentq(lambda x: mission_pass_probability(x, 200, 0.5, 3) - 0.95, 0.0, 0.02, xtol=1e-14)
    assert d == pytest.approx(root, abs=1e-10)


# --- properties ------------------------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(prior=st.floats(0.01, 100), r_assumed=st.floats(0.01, 100), r_true=st.one_of(st.just(0.0), st.floats(1e-6, 100)))
def test_fusion_step_is_the_variance_of_the_actual_error(prior, r_assumed, r_true):
    out = fusion_step_1d(prior, r_assumed, r_true)
    # independent derivation: error after update is (1-K) e_prior - K v, Var = a^T C a
    a = np.array([1 - out["K"], -out["K"]])
    assert out["ratio"] == pytest.approx(out["actual"] / out["reported"], rel=1e-12)
    C = np.diag([prior, r_true])
    assert out["actual"] == pytest.approx(a @ C @ a, rel=1e-12, abs=1e-15)
    # the honest gain minimises the actual variance over all gains
    honest = fusion_step_1d(prior, r_true, r_true) if r_true > 0 else None
    if honest is not None:
        assert honest["actual"] <= out["actual"] * (1 + 1e-12)
        assert honest["ratio"] == pytest.approx(1.0)
    # overconfident (assumed < true) means ratio > 1, underconfident ratio < 1
    if r_assumed < r_true:
        assert out["ratio"] > 1
    elif r_assumed > r_true:
        assert out["ratio"] < 1


def test_fusion_step_agrees_with_a_monte_carlo_update():
    rng = np.random.default_rng(7)
    m = 400_000
    e_prior = rng.normal(0, 1.0, m)
    v = rng.normal(0, 2.0, m)
    K = fusion_step_1d(1.0, 1.0, 4.0)["K"]
    err = e_prior - K * (e_prior + v)  # estimate = prior + K (z - prior), z = x + v
    # sample variance of 400k draws: relative standard error sqrt(2/m) ~ 0.22 %; allow 1 %
    assert np.var(err) == pytest.approx(1.25, rel=0.01)


def test_pass_probability_is_vectorised_and_decreasing_in_drift():
    d = np.linspace(0, 0.03, 31)
    p = mission_pass_probability(d, 200, 0.5, 3)
    assert p.shape == d.shape
    assert np.all(np.diff(p) < 0)
    np.testing.assert_allclose(p, stats.norm.sf((d * 200 - 3) / 0.5), rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(length=st.floats(10, 1000), sd=st.floats(0.05, 2), radius=st.floats(0.5, 10),
       target=st.floats(0.5, 0.999))
def test_breakeven_round_trip(length, sd, radius, target):
    z = stats.norm.ppf(target)
    if radius - z * sd <= 0 or radius - z * sd > length:
        with pytest.raises(ValueError, match="radius"):
            breakeven_drift(length, sd, radius, target)
        return
    d = breakeven_drift(length, sd, radius, target)
    assert mission_pass_probability(d, length, sd, radius) == pytest.approx(target, abs=1e-9)


# --- bad inputs ------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, name", [
    ((0.0, 1.0, 4.0), "prior"),
    ((-1.0, 1.0, 4.0), "prior"),
    ((1.0, 0.0, 4.0), "r_assumed"),
    ((1.0, 1.0, -4.0), "r_true"),
    ((math.nan, 1.0, 4.0), "prior"),
    ((1.0, math.inf, 4.0), "r_assumed"),
    ((1.0, 1.0, "4"), "r_true"),
])
def test_fusion_step_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        fusion_step_1d(*args)


@pytest.mark.parametrize("args, name", [
    ((-0.01, 200, 0.5, 3), "drift_fraction"),
    ((1.5, 200, 0.5, 3), "drift_fraction"),
    ((math.nan, 200, 0.5, 3), "drift_fraction"),
    ((0.01, 0, 0.5, 3), "length"),
    ((0.01, 200, 0.0, 3), "sd"),
    ((0.01, 200, 0.5, -3), "radius"),
])
def test_pass_probability_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        mission_pass_probability(*args)


@given(target=st.one_of(st.floats(max_value=0.0), st.floats(min_value=1.0), st.just(math.nan)))
def test_breakeven_rejects_targets_outside_unit_interval(target):
    with pytest.raises(ValueError, match="target"):
        breakeven_drift(200, 0.5, 3, target)


def test_breakeven_rejects_impossible_spec():
    with pytest.raises(ValueError, match="radius"):
        breakeven_drift(200, 2.0, 3, 0.95)  # 1.645 * 2 m > 3 m before any drift
