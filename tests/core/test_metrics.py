"""Chapter 1 metrics: the lesson's worked numbers first, then properties, cross-checks, bad inputs."""
import doctest

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import lessonkit
from lessonkit import metrics
from lessonkit.metrics import (
    aggregate_runs,
    ecdf,
    error_over_time,
    error_signal,
    five_number_summary,
    rmse,
    rmse_per_axis,
    terminal_error,
    wrap_angle,
)

EX = np.array([0.3, -0.4, 0.5, 0.2, -0.1])
EY = np.array([0.1, 0.2, -0.3, 0.4, 0.0])
TEN_RUNS = np.array([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10])


@pytest.fixture
def five_step():
    truth = np.zeros((5, 2))
    est = -np.column_stack([EX, EY])  # so that truth - est = [ex, ey]
    return truth, est


# ---------------------------------------------------------------- the five-step worked example
def test_five_step_error_signal_is_truth_minus_estimate(five_step):
    truth, est = five_step
    np.testing.assert_allclose(error_signal(truth, est), np.column_stack([EX, EY]))


def test_five_step_per_axis_and_combined_rmse(five_step):
    truth, est = five_step
    np.testing.assert_allclose(rmse_per_axis(truth, est), [0.33166, 0.24495], atol=5e-6)
    assert rmse(truth, est) == pytest.approx(0.41231, abs=5e-6)
    # the lesson's intermediate sums: mean squares 0.11, 0.06 and 0.17
    np.testing.assert_allclose(rmse_per_axis(truth, est) ** 2, [0.11, 0.06])
    assert rmse(truth, est) ** 2 == pytest.approx(0.17)


def test_five_step_pythagorean_identity(five_step):
    truth, est = five_step
    rx, ry = rmse_per_axis(truth, est)
    assert rmse(truth, est) == pytest.approx(np.hypot(rx, ry), rel=1e-12)


def test_five_step_terminal_error_trap(five_step):
    truth, est = five_step
    assert terminal_error(truth, est) == pytest.approx(0.1)
    assert isinstance(terminal_error(truth, est), float)
    ratio = rmse(truth, est) / terminal_error(truth, est)
    assert round(ratio, 1) == 4.1


def test_five_step_error_over_time_peak(five_step):
    truth, est = five_step
    eot = error_over_time(truth, est)
    assert eot.shape == (5,)
    assert int(np.argmax(eot)) == 2
    assert eot.max() == pytest.approx(0.5831, abs=5e-5)
    assert eot.max() == pytest.approx(np.sqrt(0.34))
    assert eot[-1] == pytest.approx(terminal_error(truth, est))


# ---------------------------------------------------------------- ten runs: aggregation, box, ECDF
def test_ten_runs_honest_report():
    r = aggregate_runs(TEN_RUNS, fail_threshold=1.0)
    assert r["median"] == pytest.approx(0.315)
    assert r["mean"] == pytest.approx(0.692)
    assert r["max"] == pytest.approx(4.10)
    assert r["min"] == pytest.approx(0.28)
    assert (r["failures"], r["runs"]) == (1, 10)
    assert r["failure_rate"] == pytest.approx(0.1)


def test_ten_runs_drop_the_failure():
    r = aggregate_runs(TEN_RUNS, fail_threshold=1.0)
    assert round(r["mean_passing"], 3) == 0.313
    assert r["median_passing"] == pytest.approx(0.310)
    # the same numbers by literally dropping the failed run
    kept = TEN_RUNS[TEN_RUNS <= 1.0]
    assert r["mean_passing"] == pytest.approx(kept.mean())
    assert r["median_passing"] == pytest.approx(np.median(kept))


def test_aggregate_threshold_is_strict_and_all_failed_gives_nan():
    r = aggregate_runs([1.0, 2.0, 3.0], fail_threshold=2.0)
    assert r["failures"] == 1  # 2.0 is not above 2.0
    r = aggregate_runs([5.0, 6.0], fail_threshold=1.0)
    assert r["failures"] == 2 and np.isnan(r["mean_passing"]) and np.isnan(r["median_passing"])


def test_ten_runs_five_number_summary():
    s = five_number_summary(TEN_RUNS)
    assert s["min"] == pytest.approx(0.28)
    assert s["q1"] == pytest.approx(0.300)
    assert s["median"] == pytest.approx(0.315)
    assert s["q3"] == pytest.approx(0.3375)
    assert s["max"] == pytest.approx(4.10)
    assert s["iqr"] == pytest.approx(0.0375)
    assert s["upper_fence"] == pytest.approx(0.39375)
    assert s["lower_fence"] == pytest.approx(0.300 - 1.5 * 0.0375)
    np.testing.assert_allclose(s["outliers"], [4.10])
    assert s["whisker_high"] == pytest.approx(0.35)
    assert s["whisker_low"] == pytest.approx(0.28)


def test_ten_runs_ecdf_reaches_ninety_percent_at_035():
    xs, F = ecdf(TEN_RUNS)
    np.testing.assert_allclose(xs, np.sort(TEN_RUNS))
    np.testing.assert_allclose(F, np.arange(1, 11) / 10)
    assert F[xs == 0.35] == pytest.approx([0.9])
    # the flat plateau: nothing between 0.35 and 4.10
    assert not np.any((xs > 0.35) & (xs < 4.10))
    assert F[-1] == 1.0


# ---------------------------------------------------------------- properties
finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(hnp.arrays(float, hnp.array_shapes(min_dims=2, max_dims=3, max_side=6), elements=finite), st.data())
def test_pythagorean_identity_holds_for_any_batch(err, data):
    est = data.draw(hnp.arrays(float, err.shape, elements=finite))
    truth = est + err
    per_axis = rmse_per_axis(truth, est)
    assert per_axis.shape == (err.shape[-1],)
    assert rmse(truth, est) == pytest.approx(np.sqrt(np.sum(per_axis**2)), rel=1e-9, abs=1e-9)


def test_batched_runs_shapes_and_pooling():
    rng = np.random.default_rng(3)
    truth = rng.normal(size=(4, 7, 3))
    est = truth + rng.normal(scale=0.2, size=truth.shape)
    eot = error_over_time(truth, est)
    assert eot.shape == (4, 7)
    np.testing.assert_allclose(eot[2], error_over_time(truth[2], est[2]))
    term = terminal_error(truth, est)
    assert term.shape == (4,)
    np.testing.assert_allclose(term, eot[:, -1])
    # pooling over runs and time equals pooling the flattened (M*T, n) array
    np.testing.assert_allclose(rmse_per_axis(truth, est), rmse_per_axis(truth.reshape(-1, 3), est.reshape(-1, 3)))
    assert rmse(truth, est) == pytest.approx(np.sqrt(np.mean(eot**2)))


def test_rmse_punishes_one_spike_more_than_uniform_error():
    # same total absolute error 1.0 over 10 steps: uniform 0.1 each vs one 1.0 spike
    truth = np.zeros((10, 1))
    uniform = np.full((10, 1), 0.1)
    spike = np.zeros((10, 1))
    spike[4] = 1.0
    assert rmse(truth, spike) > 3 * rmse(truth, uniform)


def test_wrap_angle_pi_maps_to_minus_pi_and_heading_example():
    assert wrap_angle(np.pi) == -np.pi
    assert wrap_angle(-np.pi) == -np.pi
    assert isinstance(wrap_angle(0.5), float)
    d = wrap_angle(np.deg2rad(359.0) - np.deg2rad(1.0))
    assert np.rad2deg(d) == pytest.approx(-2.0)
    np.testing.assert_allclose(wrap_angle(np.array([0.0, 2 * np.pi, 3 * np.pi, -3.5 * np.pi])),
                               [0.0, 0.0, -np.pi, 0.5 * np.pi], atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_angle_range_and_equivalence(a):
    w = wrap_angle(a)
    assert -np.pi <= w < np.pi
    k = (a - w) / (2 * np.pi)
    assert k == pytest.approx(round(k), abs=1e-9)


def test_wrap_angle_edge_just_below_odd_multiple_of_pi():
    a = np.array([np.nextafter(-np.pi, 0.0), np.nextafter(np.pi, 0.0), np.nextafter(-np.pi, -4.0), -1e-17])
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)


def test_error_signal_wraps_heading_component():
    truth = np.array([[1.0, 2.0, np.deg2rad(359.0)]])
    est = np.array([[0.5, 2.5, np.deg2rad(1.0)]])
    e = error_signal(truth, est, angle_axes=[2])
    np.testing.assert_allclose(e[0, :2], [0.5, -0.5])
    assert np.rad2deg(e[0, 2]) == pytest.approx(-2.0)
    np.testing.assert_allclose(error_signal(truth, est, angle_axes=[-1]), e)
    # without wrapping the naive difference is the 358-degree nonsense the lesson warns about
    assert np.rad2deg(error_signal(truth, est)[0, 2]) == pytest.approx(358.0)


# ---------------------------------------------------------------- cross-checks with libraries
def test_ecdf_agrees_with_scipy_including_ties():
    from scipy import stats

    rng = np.random.default_rng(7)
    for x in (TEN_RUNS, rng.exponential(size=200), np.round(rng.normal(size=300), 1)):
        xs, F = ecdf(x)
        ref = stats.ecdf(x).cdf
        # at each distinct value, the step function equals the last fraction of its tied points
        last = np.r_[xs[1:] != xs[:-1], True]
        np.testing.assert_allclose(xs[last], ref.quantiles)
        np.testing.assert_allclose(F[last], ref.probabilities)
        np.testing.assert_allclose(F[last], ref.evaluate(xs[last]))


def test_five_number_summary_agrees_with_matplotlib_boxplot_stats():
    from matplotlib.cbook import boxplot_stats

    rng = np.random.default_rng(11)
    for x in (TEN_RUNS, np.r_[rng.normal(size=80), [6.0, -7.0]], rng.lognormal(size=51)):
        s = five_number_summary(x)
        (ref,) = boxplot_stats(x, whis=1.5)
        assert s["q1"] == pytest.approx(ref["q1"])
        assert s["median"] == pytest.approx(ref["med"])
        assert s["q3"] == pytest.approx(ref["q3"])
        assert s["iqr"] == pytest.approx(ref["iqr"])
        assert s["whisker_low"] == pytest.approx(ref["whislo"])
        assert s["whisker_high"] == pytest.approx(ref["whishi"])
        np.testing.assert_allclose(s["outliers"], np.sort(ref["fliers"]))


def test_from_scratch_accumulation_agrees_with_vectorised(five_step):
    """The lesson's teaching version: explicit per-step accumulation of squared errors."""
    truth, est = five_step
    err = truth - est
    sx = sy = 0.0
    for t in range(err.shape[0]):
        sx += err[t, 0] ** 2
        sy += err[t, 1] ** 2
    T = err.shape[0]
    np.testing.assert_allclose(rmse_per_axis(truth, est), [np.sqrt(sx / T), np.sqrt(sy / T)])
    assert rmse(truth, est) == pytest.approx(np.sqrt((sx + sy) / T))


def test_docstring_examples_run():
    result = doctest.testmod(metrics, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_public_names_resolve_from_package_root():
    for name in metrics.__all__:
        assert getattr(lessonkit, name) is getattr(metrics, name)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: error_signal(np.zeros((5, 2)), np.zeros((5, 3))), "est"),
        (lambda: error_signal(np.zeros((5, 2)), np.zeros((4, 2))), "est"),
        (lambda: error_signal([[np.nan, 0.0]], [[0.0, 0.0]]), "truth"),
        (lambda: error_signal([[0.0, 0.0]], [[np.inf, 0.0]]), "est"),
        (lambda: error_signal([["a", "b"]], [[0.0, 0.0]]), "truth"),
        (lambda: error_signal(np.zeros((2, 3)), np.zeros((2, 3)), angle_axes=[3]), "angle_axes"),
        (lambda: error_signal(np.zeros((2, 3)), np.zeros((2, 3)), angle_axes=[1.5]), "angle_axes"),
        (lambda: rmse(np.zeros(3), np.zeros(3)), "truth"),
        (lambda: rmse_per_axis(np.zeros((0, 2)), np.zeros((0, 2))), "truth"),
        (lambda: error_over_time(np.zeros(4), np.zeros(4)), "truth"),
        (lambda: terminal_error(np.zeros((3, 2)), np.zeros((3, 2, 1))), "est"),
        (lambda: wrap_angle([0.0, np.nan]), "a"),
        (lambda: aggregate_runs([[0.1, 0.2]], 1.0), "values"),
        (lambda: aggregate_runs([], 1.0), "values"),
        (lambda: aggregate_runs([0.1, np.nan], 1.0), "values"),
        (lambda: aggregate_runs([0.1, 0.2], np.nan), "fail_threshold"),
        (lambda: aggregate_runs([0.1, 0.2], "1.0"), "fail_threshold"),
        (lambda: five_number_summary([]), "x"),
        (lambda: five_number_summary(np.ones((2, 2))), "x"),
        (lambda: ecdf([1.0, np.inf]), "x"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(name + ":"), str(info.value)


@settings(max_examples=40, deadline=None)
@given(hnp.array_shapes(min_dims=2, max_dims=3, max_side=5), hnp.array_shapes(min_dims=2, max_dims=3, max_side=5))
def test_any_shape_mismatch_is_rejected(shape_a, shape_b):
    assume(shape_a != shape_b)
    with pytest.raises(ValueError, match="^est:"):
        rmse(np.zeros(shape_a), np.zeros(shape_b))
