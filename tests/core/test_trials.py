"""Chapter 7: small-n trial statistics. Worked numbers first, then properties, cross-checks, bad inputs."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import stats
from statsmodels.stats.power import NormalIndPower
from statsmodels.stats.proportion import proportion_confint, proportion_effectsize
from statsmodels.stats.rates import confint_poisson

from lessonkit.trials import (
    binomial_range,
    poisson_exposure_needed,
    poisson_rate_interval,
    spl,
    two_proportion_sample_size,
    wald_interval,
    wilson_center_halfwidth,
    wilson_interval,
    winners_curse,
)

counts = st.integers(1, 2000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n)))
levels = st.floats(0.5, 0.999)


# --- worked examples -------------------------------------------------------------------------------

def test_wilson_17_of_20_step_by_step():
    center, half = wilson_center_halfwidth(17, 20)
    assert center == pytest.approx(0.7936, abs=5e-5)
    assert half == pytest.approx(0.15403, abs=5e-6)
    lo, hi = wilson_interval(17, 20)
    assert (lo, hi) == (pytest.approx(0.6396, abs=5e-5), pytest.approx(0.9476, abs=5e-5))
    # asymmetric near the top: about 21 points down from 85 %, about 10 up
    assert 0.85 - lo == pytest.approx(0.21, abs=0.005)
    assert hi - 0.85 == pytest.approx(0.10, abs=0.005)


def test_wilson_14_of_20_overlaps_17_of_20():
    lo, hi = wilson_interval(14, 20)
    assert lo == pytest.approx(0.48, abs=0.005)
    assert hi == pytest.approx(0.85, abs=0.005)
    assert lo < wilson_interval(17, 20)[0] < hi  # the two robots cannot be told apart


def test_17_vs_14_of_20_is_not_a_significant_difference():
    from statsmodels.stats.proportion import proportions_ztest
    _, pvalue = proportions_ztest([17, 14], [20, 20])
    assert pvalue > 0.2  # the 15-point headline gap is well inside joint sampling noise


def test_claiming_above_80_percent_takes_hundreds_of_trials():
    # the lesson says "roughly 100+"; at an observed 85 % the Wilson lower end clears 80 % only
    # at n = 260 (100 trials give a lower end of 0.767)
    assert wilson_interval(85, 100)[0] < 0.8
    assert wilson_interval(221, 260)[0] > 0.8
    assert all(wilson_interval(round(0.85 * n), n)[0] <= 0.8 for n in range(20, 260, 20))


def test_wald_claims_certainty_at_20_of_20_and_spills_below_zero():
    assert wald_interval(20, 20) == (1.0, 1.0)
    lo, _ = wald_interval(1, 10)
    assert lo < 0.0  # not clipped: the defect is the point
    assert wilson_interval(20, 20)[0] < 0.9  # Wilson stays honest about 20 trials


def test_binomial_range_of_a_75_percent_robot():
    assert binomial_range(0.75, 20) == (11, 18)


def test_spl_worked_example():
    episodes = [(1, 10, 12), (1, 8, 8), (0, 1, 1), (1, 5, 20), (0, 1, 1)]
    assert spl(episodes) == pytest.approx(0.41667, abs=5e-6)
    assert np.mean([e[0] for e in episodes]) == pytest.approx(0.6)
    assert spl(iter(episodes)) == spl(episodes)  # any iterable, including a generator


def test_rare_events_need_thousands_of_km():
    out = poisson_exposure_needed(0.01, relative_halfwidth=0.5)  # 1 intervention per 100 km
    assert 1000 < out["exposure"] < 10_000
    # one digit at that exposure: the exact interval spans about 0.5 to 1.5 per 100 km
    lo, hi = poisson_rate_interval(out["events"], out["exposure"])
    assert (hi - lo) / 2 <= 0.5 * 0.01
    # and one event fewer is not yet enough (the count is the smallest that works)
    lo1, hi1 = poisson_rate_interval(out["events"] - 1, 1.0)
    assert (hi1 - lo1) / 2 > 0.5 * (out["events"] - 1)
    # 100 km (one expected event) tells you almost nothing: the interval spans a factor of > 100
    lo, hi = poisson_rate_interval(1, 100)
    assert hi / lo > 100


def test_winners_curse_best_of_five_is_biased_high():
    out = winners_curse(0.75, 20, 5, 40_000, rng=np.random.default_rng(11))
    assert out["mean_single"] == pytest.approx(0.75, abs=0.005)  # SE ~ 0.097/sqrt(40k) = 0.0005
    assert out["mean_best"] > 0.75 + 0.05
    assert out["bias"] == pytest.approx(out["mean_best"] - 0.75)
    assert out["prob_best_ge"] > 2.5 * out["prob_single_ge"]
    assert out["best_rates"].shape == (40_000,)


def test_sample_size_for_85_vs_70():
    # independent evaluation of the documented formula
    p1, p2 = 0.85, 0.70
    z_a, z_b = stats.norm.ppf(0.975), stats.norm.ppf(0.8)
    pbar = (p1 + p2) / 2
    n = (z_a * np.sqrt(2 * pbar * (1 - pbar)) + z_b * np.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2 / (p1 - p2) ** 2
    assert two_proportion_sample_size(p1, p2) == math.ceil(n) == 121
    assert two_proportion_sample_size(p2, p1) == 121  # symmetric in the two arms


# --- properties ------------------------------------------------------------------------------------

@settings(max_examples=150, deadline=None)
@given(kn=counts, confidence=levels)
def test_wilson_endpoints_invert_the_score_test(kn, confidence):
    k, n = kn
    lo, hi = wilson_interval(k, n, confidence)
    z = stats.norm.ppf(0.5 + confidence / 2)
    p = k / n
    assert 0.0 <= lo <= p <= hi <= 1.0
    # at an interior endpoint p0 the score statistic |p - p0| / sqrt(p0 (1-p0) / n) equals z
    for p0 in (lo, hi):
        if 1e-9 < p0 < 1 - 1e-9:
            score = abs(p - p0) / math.sqrt(p0 * (1 - p0) / n)
            assert score == pytest.approx(z, rel=1e-6)


def test_wilson_interval_covers_roughly_nominal_at_small_n():
    # exact coverage (sum of binomial pmf over k whose interval contains p) for a grid of p at n=20
    n = 20
    ks = np.arange(n + 1)
    ivals = np.array([wilson_interval(k, n) for k in ks])
    cover = []
    for p in np.linspace(0.05, 0.95, 91):
        inside = (ivals[:, 0] <= p) & (p <= ivals[:, 1])
        cover.append(stats.binom.pmf(ks[inside], n, p).sum())
    # Wilson's coverage oscillates around 95 %; its average over p is close to nominal, unlike Wald's
    assert np.mean(cover) == pytest.approx(0.95, abs=0.015)
    wald = np.array([wald_interval(k, n) for k in ks])
    wald_cover = [stats.binom.pmf(ks[(wald[:, 0] <= p) & (p <= wald[:, 1])], n, p).sum()
                  for p in np.linspace(0.05, 0.95, 91)]
    assert np.mean(wald_cover) < np.mean(cover) - 0.03


@settings(max_examples=100, deadline=None)
@given(p=st.floats(0, 1), n=st.integers(1, 500), confidence=levels)
def test_binomial_range_is_the_central_range(p, n, confidence):
    lo, hi = binomial_range(p, n, confidence)
    a = 1 - confidence
    assert 0 <= lo <= hi <= n
    assert stats.binom.cdf(hi, n, p) - stats.binom.cdf(lo - 1, n, p) >= confidence - 1e-9
    # no smaller upper end / larger lower end keeps a/2 in each tail
    assert hi == 0 or stats.binom.cdf(hi - 1, n, p) < 1 - a / 2 + 1e-12
    assert stats.binom.cdf(lo, n, p) >= a / 2 - 1e-12


@settings(max_examples=80, deadline=None)
@given(events=st.integers(0, 5000), exposure=st.floats(0.1, 1e5), confidence=levels)
def test_poisson_interval_endpoints_put_alpha_half_in_each_tail(events, exposure, confidence):
    lo, hi = poisson_rate_interval(events, exposure, confidence)
    a = 1 - confidence
    assert 0 <= lo <= events / exposure <= hi
    # at the upper rate, seeing <= events has probability a/2; at the lower rate, >= events too
    assert stats.poisson.cdf(events, hi * exposure) == pytest.approx(a / 2, rel=1e-6)
    if events > 0:
        assert stats.poisson.sf(events - 1, lo * exposure) == pytest.approx(a / 2, rel=1e-6)
    else:
        assert lo == 0.0


def test_winners_curse_matches_order_statistic_of_binomials():
    p, n, b = 0.75, 20, 5
    out = winners_curse(p, n, b, 50_000, rng=3, threshold=0.9)
    m = np.arange(n + 1)
    cdf_max = stats.binom.cdf(m, n, p) ** b
    pmf_max = np.diff(np.concatenate([[0.0], cdf_max]))
    exact_mean = (m * pmf_max).sum() / n
    exact_ge = 1 - stats.binom.cdf(17, n, p) ** b  # >= 18/20 = 90 %
    sd_best = math.sqrt(((m / n - exact_mean) ** 2 * pmf_max).sum())
    # Monte Carlo mean within 4 standard errors (SE = sd / sqrt(50k) ~ 0.0003)
    assert out["mean_best"] == pytest.approx(exact_mean, abs=4 * sd_best / math.sqrt(50_000))
    assert out["prob_best_ge"] == pytest.approx(exact_ge, abs=4 * math.sqrt(exact_ge * (1 - exact_ge) / 50_000))
    assert out["prob_single_ge"] == pytest.approx(stats.binom.sf(17, n, p), abs=0.01)
    # seeded: reproducible
    assert winners_curse(p, n, b, 1000, rng=5)["mean_best"] == winners_curse(p, n, b, 1000, rng=5)["mean_best"]


@settings(max_examples=60, deadline=None)
@given(p1=st.floats(0.05, 0.95), p2=st.floats(0.05, 0.95), alpha=st.floats(0.001, 0.2), power=st.floats(0.5, 0.99))
def test_sample_size_is_the_smallest_n_reaching_power(p1, p2, alpha, power):
    if abs(p1 - p2) < 0.02:
        return
    n = two_proportion_sample_size(p1, p2, alpha, power)
    z_a = stats.norm.ppf(1 - alpha / 2)
    pbar = (p1 + p2) / 2

    def approx_power(m):  # the same normal approximation, solved the other way round
        return stats.norm.cdf((abs(p1 - p2) * math.sqrt(m) - z_a * math.sqrt(2 * pbar * (1 - pbar)))
                              / math.sqrt(p1 * (1 - p1) + p2 * (1 - p2)))

    assert approx_power(n) >= power - 1e-9
    assert n == 1 or approx_power(n - 1) < power


# --- cross-checks against other libraries ----------------------------------------------------------

@settings(max_examples=200, deadline=None)
@given(kn=counts, confidence=levels)
def test_wilson_agrees_with_statsmodels_and_scipy(kn, confidence):
    k, n = kn
    ours = wilson_interval(k, n, confidence)
    sm = proportion_confint(k, n, alpha=1 - confidence, method="wilson")
    sp = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    np.testing.assert_allclose(ours, sm, atol=1e-12)
    np.testing.assert_allclose(ours, (sp.low, sp.high), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(kn=counts, confidence=levels)
def test_wald_agrees_with_statsmodels_normal_inside_unit_interval(kn, confidence):
    k, n = kn
    lo, hi = wald_interval(k, n, confidence)
    sm_lo, sm_hi = proportion_confint(k, n, alpha=1 - confidence, method="normal")  # statsmodels clips
    assert sm_lo == pytest.approx(max(lo, 0.0), abs=1e-12)
    assert sm_hi == pytest.approx(min(hi, 1.0), abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(events=st.integers(0, 5000), exposure=st.floats(0.1, 1e5), confidence=levels)
def test_poisson_interval_agrees_with_statsmodels_exact(events, exposure, confidence):
    ours = poisson_rate_interval(events, exposure, confidence)
    lo, hi = confint_poisson(events, exposure, method="exact-c", alpha=1 - confidence)
    lo = 0.0 if events == 0 else lo  # statsmodels returns nan for the lower end at zero events
    np.testing.assert_allclose(ours, (lo, hi), rtol=1e-9)


def test_sample_size_agrees_with_statsmodels_arcsine_power():
    # statsmodels uses Cohen's arcsine effect size h = 2 asin sqrt(p1) - 2 asin sqrt(p2) and
    # n = 2 (z_a + z_b)^2 / h^2. It stabilises the variance instead of pooling it, so the two designs
    # differ; for rates between 0.2 and 0.9 they agree to within 6 %, which is what we assert.
    for p1, p2 in [(0.85, 0.70), (0.5, 0.6), (0.3, 0.2), (0.9, 0.75), (0.6, 0.8)]:
        ours = two_proportion_sample_size(p1, p2)
        sm = NormalIndPower().solve_power(effect_size=proportion_effectsize(p1, p2), alpha=0.05, power=0.8, ratio=1)
        assert ours == pytest.approx(sm, rel=0.06), (p1, p2, ours, sm)
    sm = NormalIndPower().solve_power(effect_size=proportion_effectsize(0.85, 0.70), alpha=0.05, power=0.8)
    assert math.ceil(sm) == 119  # the lesson's question, the library's answer, vs our 121


def test_simulated_z_test_reaches_power_at_computed_sample_size():
    # a simulation of the z-test at the computed n reaches the requested power (within MC error)
    rng = np.random.default_rng(1)
    n = two_proportion_sample_size(0.85, 0.70)
    a = rng.binomial(n, 0.85, 20_000) / n
    b = rng.binomial(n, 0.70, 20_000) / n
    pool = (a + b) / 2
    z = (a - b) / np.sqrt(2 * pool * (1 - pool) / n)
    # power 0.8 requested; SE of a 20k-run proportion ~ 0.003
    assert np.mean(np.abs(z) > stats.norm.ppf(0.975)) == pytest.approx(0.8, abs=0.02)


# --- bad inputs ------------------------------------------------------------------------------------

@pytest.mark.parametrize("fn", [wilson_interval, wald_interval, wilson_center_halfwidth])
@pytest.mark.parametrize("k, n, confidence, name", [
    (21, 20, 0.95, "k"), (-1, 20, 0.95, "k"), (2.5, 20, 0.95, "k"), (math.nan, 20, 0.95, "k"),
    (0, 0, 0.95, "n"), (1, 20.5, 0.95, "n"), (True, 20, 0.95, "k"),
    (1, 20, 0.0, "confidence"), (1, 20, 1.0, "confidence"), (1, 20, 95, "confidence"),
    (1, 20, math.nan, "confidence"),
])
def test_interval_bad_inputs(fn, k, n, confidence, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        fn(k, n, confidence)


@given(confidence=st.one_of(st.floats(max_value=0.0), st.floats(min_value=1.0), st.just(math.nan)))
def test_confidence_outside_unit_interval_is_rejected_everywhere(confidence):
    for call in (lambda: wilson_interval(3, 10, confidence), lambda: binomial_range(0.5, 10, confidence),
                 lambda: poisson_rate_interval(3, 10.0, confidence), lambda: wald_interval(3, 10, confidence)):
        with pytest.raises(ValueError, match="confidence"):
            call()


@given(p=st.one_of(st.floats(max_value=-1e-12), st.floats(min_value=1 + 1e-9), st.just(math.nan)))
def test_probability_outside_closed_unit_interval_is_rejected(p):
    with pytest.raises(ValueError, match="^p:"):
        binomial_range(p, 20)
    with pytest.raises(ValueError, match="^p:"):
        winners_curse(p, 20, 5, 10, rng=0)


@pytest.mark.parametrize("episodes, name", [
    ([], "episodes"), ("abc", "episodes"), (5, "episodes"), ([(1, 10)], "episodes"),
    ([(2, 10, 12)], "success"), ([(0.5, 10, 12)], "success"), ([(-1, 10, 12)], "success"),
    ([(1, 0, 12)], "shortest"), ([(1, 10, -1)], "actual"), ([(1, math.nan, 1)], "shortest"),
])
def test_spl_bad_inputs(episodes, name):
    with pytest.raises(ValueError, match=name):
        spl(episodes)


@pytest.mark.parametrize("args, name", [
    ((-1, 10.0), "events"), ((1.5, 10.0), "events"), ((3, 0.0), "exposure"), ((3, -2.0), "exposure"),
    ((3, math.nan), "exposure"),
])
def test_poisson_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        poisson_rate_interval(*args)


@pytest.mark.parametrize("kwargs, name", [
    ({"rate": 0.0}, "rate"), ({"rate": 0.01, "relative_halfwidth": 0.0}, "relative_halfwidth"),
    ({"rate": 0.01, "relative_halfwidth": 1.0}, "relative_halfwidth"),
])
def test_exposure_needed_bad_inputs(kwargs, name):
    with pytest.raises(ValueError, match=name):
        poisson_exposure_needed(**kwargs)


@pytest.mark.parametrize("args, name", [
    ((0.75, 0, 5, 10), "n"), ((0.75, 20, 0, 10), "batches"), ((0.75, 20, 5, 0), "trials"),
    ((0.75, 20, 5.5, 10), "batches"),
])
def test_winners_curse_bad_inputs(args, name):
    with pytest.raises(ValueError, match=name):
        winners_curse(*args, rng=0)


@pytest.mark.parametrize("args, name", [
    ((0.7, 0.7), "p2"), ((0.0, 0.7), "p1"), ((0.85, 1.0), "p2"), ((math.nan, 0.7), "p1"),
    ((0.85, 0.7, 0.0), "alpha"), ((0.85, 0.7, 0.05, 1.0), "power"), ((0.85, 0.7, 0.05, 0.3), "power"),
])
def test_sample_size_bad_inputs(args, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        two_proportion_sample_size(*args)
