"""Chapter 4: Fisher information and the Cramer-Rao bound.

Worked numbers first (sigma = 2 V, N = 25), then Monte Carlo confirmation, fusion of correlated
sensors, the posterior CRLB recursion (equal to the Kalman filter's P when the measurement is linear)
and the EKF campaign against it, then bad inputs.
"""
import math

import numpy as np
import pytest
import statsmodels.api as sm
from filterpy.kalman import ExtendedKalmanFilter, KalmanFilter
from hypothesis import given, settings, strategies as st

from lessonkit.information import (
    _range_bearing_ekf,
    crlb_gaussian_mean,
    efficiency,
    ekf_vs_pcrlb,
    fisher_information_gaussian_mean,
    fused_information,
    median_variance_gaussian,
    posterior_crlb,
    range_bearing_information,
)
from lessonkit.sim import constant_velocity


def _cv_model(dt, q):
    model = constant_velocity(dt, q)  # state [x, vx, y, vy]
    return np.array(model.F), np.array(model.Q)


# --- worked example: sigma = 2 V, N = 25 -----------------------------------------------------------

def test_voltage_example_step_by_step():
    assert fisher_information_gaussian_mean(1, 2.0) == pytest.approx(0.25)      # per sample
    assert fisher_information_gaussian_mean(25, 2.0) == pytest.approx(6.25)     # adds over samples
    crlb = crlb_gaussian_mean(25, 2.0)
    assert crlb == pytest.approx(0.16)                                          # V^2
    assert math.sqrt(crlb) == pytest.approx(0.4)                                # V
    assert crlb == pytest.approx(1 / fisher_information_gaussian_mean(25, 2.0))
    assert efficiency(crlb, 2.0**2 / 25) == pytest.approx(1.0)                  # sample mean
    assert efficiency(crlb, 2.0**2 / 10) == pytest.approx(0.4)                  # first 10 only
    assert crlb_gaussian_mean(25, 1.0) == pytest.approx(0.04)                   # halve sigma: quarter


def test_monte_carlo_confirms_the_floor():
    # 200k datasets of 25 samples, as in the lesson. The sample variance of M = 200k estimates has a
    # relative standard error sqrt(2 / M) = 0.32 % (Gaussian estimators); we allow 4 of them (1.3 %).
    rng = np.random.default_rng(0)
    z = rng.normal(3.0, 2.0, (200_000, 25))
    crlb = crlb_gaussian_mean(25, 2.0)
    v_mean = z.mean(axis=1).var()
    v_first10 = z[:, :10].mean(axis=1).var()
    v_median = np.median(z, axis=1).var()
    tol = 4 * math.sqrt(2 / 200_000)
    assert v_mean == pytest.approx(0.16, rel=tol)
    assert v_first10 == pytest.approx(0.40, rel=tol)
    assert efficiency(crlb, v_mean) == pytest.approx(1.0, rel=tol)
    assert efficiency(crlb, v_first10) == pytest.approx(0.4, rel=tol)
    # the median: its exact variance at N = 25 (odd, so one order statistic) by quadrature, 0.648
    # efficiency; asymptotically 2/pi = 0.637, the lesson's "about 64 %"
    exact = crlb / median_variance_gaussian(25, 2.0)
    assert exact == pytest.approx(0.648, abs=5e-4)
    assert efficiency(crlb, v_median) == pytest.approx(exact, rel=tol)
    assert efficiency(crlb, v_median) > 2 / math.pi  # the small-n median is a bit better than 2/pi


def test_median_variance_tends_to_pi_over_2n():
    assert median_variance_gaussian(1, 3.0) == pytest.approx(9.0, rel=1e-8)  # one sample: its variance
    # asymptotic expansion: Var ~ pi sigma^2 / (2 n) (1 + O(1/n))
    for n in (101, 401, 1601):
        assert crlb_gaussian_mean(n, 1.0) / median_variance_gaussian(n, 1.0) == pytest.approx(2 / math.pi, rel=3 / n)


@pytest.mark.parametrize("n", [4, 5, 10, 24])
def test_median_variance_matches_simulation(n):
    # odd n: one order statistic; even n: the mean of the two middle ones (np.median's definition)
    rng = np.random.default_rng(n)
    v = np.median(rng.standard_normal((200_000, n)), axis=1).var()
    assert v == pytest.approx(median_variance_gaussian(n), rel=4 * math.sqrt(2 / 200_000))


def test_median_of_two_is_the_mean_and_even_n_tends_to_2_over_pi():
    assert median_variance_gaussian(2, 3.0) == pytest.approx(4.5, rel=1e-8)
    for n in (100, 400, 1600):
        assert crlb_gaussian_mean(n, 1.0) / median_variance_gaussian(n, 1.0) == pytest.approx(2 / math.pi, rel=3 / n)


# --- fusing sensors ---------------------------------------------------------------------------------

def test_two_independent_receivers():
    info = fused_information([2.0, 2.0])
    assert info == pytest.approx(0.5)
    assert 1 / info == pytest.approx(2.0)
    sd_two, sd_one = math.sqrt(1 / info), math.sqrt(1 / fused_information([2.0]))
    assert (sd_two, sd_one) == (pytest.approx(1.414, abs=5e-4), pytest.approx(2.0))
    assert 1 - sd_two / sd_one == pytest.approx(0.29, abs=0.005)  # 29 %, not 50 %


def test_correlated_receivers_are_worth_barely_more_than_one():
    info = fused_information([2.0, 2.0], 0.8)
    assert info == pytest.approx(2 / (4 * 1.8), rel=1e-12)
    assert info == pytest.approx(0.2778, abs=5e-5)
    one = fused_information([2.0])
    assert one < info < 1.12 * one
    # as rho -> 1 a second identical receiver adds nothing
    infos = [fused_information([2.0, 2.0], r) for r in (0.9, 0.99, 0.999999)]
    assert np.all(np.diff(infos) < 0)
    assert infos[-1] == pytest.approx(one, rel=1e-5)


@settings(max_examples=80, deadline=None)
@given(k=st.integers(1, 8), sigma=st.floats(0.1, 10), frac=st.floats(0.01, 0.99))
def test_equicorrelated_closed_form(k, sigma, frac):
    lower = -1 / (k - 1) if k > 1 else -0.99
    rho = lower + frac * (1 - lower)
    expected = k / (sigma**2 * (1 + (k - 1) * rho))
    assert fused_information(np.full(k, sigma), rho) == pytest.approx(expected, rel=1e-8)


@settings(max_examples=60, deadline=None)
@given(sigmas=st.lists(st.floats(0.1, 10), min_size=1, max_size=6), seed=st.integers(0, 2**32 - 1))
def test_fused_information_agrees_with_statsmodels_gls(sigmas, seed):
    s = np.array(sigmas)
    k = s.size
    # independent sensors: information adds
    assert fused_information(s) == pytest.approx(np.sum(1 / s**2), rel=1e-10)
    # a random correlation matrix: the GLS estimate of a common mean has covariance 1 / I
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((k, k + 2))
    C = A @ A.T
    C = C / np.sqrt(np.outer(np.diag(C), np.diag(C)))
    np.fill_diagonal(C, 1.0)
    Sigma = C * np.outer(s, s)
    gls = sm.GLS(rng.standard_normal(k), np.ones((k, 1)), sigma=Sigma).fit()
    assert fused_information(s, C) == pytest.approx(1 / gls.normalized_cov_params[0, 0], rel=1e-6)


def test_matrix_and_scalar_correlation_agree():
    C = np.full((3, 3), 0.3)
    np.fill_diagonal(C, 1.0)
    assert fused_information([1.0, 2.0, 3.0], C) == pytest.approx(fused_information([1.0, 2.0, 3.0], 0.3))


# --- posterior CRLB -----------------------------------------------------------------------------------

def test_pcrlb_equals_kalman_filter_covariance_for_a_linear_measurement():
    F, Q = _cv_model(1.0, 0.05)
    H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    R = np.diag([4.0, 1.0])
    P0 = np.diag([25.0, 1.0, 16.0, 2.0])
    Jz = H.T @ np.linalg.solve(R, H)
    steps = 40
    bound = posterior_crlb(F, Q, P0, np.broadcast_to(Jz, (steps, 4, 4)))
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.F, kf.Q, kf.H, kf.R, kf.P = F, Q, H, R, P0.copy()
    kf.x = np.zeros((4, 1))
    rng = np.random.default_rng(0)
    for k in range(steps):  # update-then-predict, as everywhere in lessonkit
        kf.update(rng.standard_normal((2, 1)))  # P does not depend on the measured values
        np.testing.assert_allclose(bound[k], kf.P, rtol=1e-9, atol=1e-12)
        kf.predict()


def test_pcrlb_without_measurements_is_pure_prediction():
    F, Q = _cv_model(0.5, 0.2)
    P0 = np.diag([1.0, 0.1, 1.0, 0.1])
    bound = posterior_crlb(F, Q, P0, np.zeros((5, 4, 4)))
    P = P0
    np.testing.assert_allclose(bound[0], P0)
    for k in range(1, 5):
        P = F @ P @ F.T + Q
        np.testing.assert_allclose(bound[k], P, rtol=1e-12)


def test_pcrlb_information_form_matches_covariance_form():
    # J_{k+1} = (Q + F J_k^-1 F^T)^-1 + Jz written literally (tests only: explicit inverses)
    rng = np.random.default_rng(2)
    F, Q = _cv_model(1.0, 0.1)
    P0 = np.diag([9.0, 9.0, 1.0, 1.0])
    Jz = np.zeros((10, 4, 4))
    for k in range(10):
        G = rng.standard_normal((4, 2))
        Jz[k] = G @ G.T  # rank 2, like a position-only sensor
    bound = posterior_crlb(F, Q, P0, Jz)
    J = np.linalg.inv(P0) + Jz[0]
    np.testing.assert_allclose(bound[0], np.linalg.inv(J), rtol=1e-8, atol=1e-12)
    for k in range(1, 10):
        J = np.linalg.inv(Q + F @ np.linalg.inv(J) @ F.T) + Jz[k]
        np.testing.assert_allclose(bound[k], np.linalg.inv(J), rtol=1e-8, atol=1e-12)


def test_range_bearing_information_matches_numerical_jacobian():
    rng = np.random.default_rng(4)
    sensor = np.array([3.0, -2.0])
    sr, sb = 1.5, 0.02
    R = np.diag([sr**2, sb**2])

    def h(p):
        d = p - sensor
        return np.array([np.hypot(*d), np.arctan2(d[1], d[0])])

    for p in rng.uniform(-200, 200, (5, 2)):
        eps = 1e-6
        H = np.column_stack([(h(p + eps * e) - h(p - eps * e)) / (2 * eps) for e in np.eye(2)])
        expected = H.T @ np.linalg.solve(R, H)
        np.testing.assert_allclose(range_bearing_information(p, sr, sb, sensor), expected, rtol=1e-6)
    batch = rng.uniform(10, 50, (3, 7, 2))
    assert range_bearing_information(batch, sr, sb, sensor).shape == (3, 7, 2, 2)


def test_batched_ekf_agrees_with_filterpy_extended_kalman_filter():
    rng = np.random.default_rng(8)
    F, Q = _cv_model(1.0, 0.01)
    R = np.diag([4.0, 0.05**2])
    sensor = np.array([10.0, -5.0])
    x0 = np.array([-150.0, 5.0, 150.0, 0.0])
    P0 = np.diag([900.0, 0.09, 900.0, 0.09])
    runs, steps = 3, 25
    z = np.stack([rng.uniform(150, 250, runs), rng.uniform(-np.pi, np.pi, runs)], axis=-1)
    z = np.broadcast_to(z, (steps, runs, 2)) + rng.normal(0, [2.0, 0.05], (steps, runs, 2))
    est, covs = _range_bearing_ekf(z, x0, P0, F, Q, R, sensor)

    def hx(x):
        d = x[[0, 2], 0] - sensor
        return np.array([[np.hypot(*d)], [np.arctan2(d[1], d[0])]])

    def jac(x):
        d = x[[0, 2], 0] - sensor
        r2 = d @ d
        r = math.sqrt(r2)
        return np.array([[d[0] / r, 0, d[1] / r, 0], [-d[1] / r2, 0, d[0] / r2, 0]])

    def residual(a, b):
        y = a - b
        y[1] = (y[1] + np.pi) % (2 * np.pi) - np.pi
        return y

    for i in range(runs):
        ekf = ExtendedKalmanFilter(dim_x=4, dim_z=2)
        ekf.F, ekf.Q, ekf.R, ekf.P, ekf.x = F, Q, R, P0.copy(), x0.reshape(4, 1).copy()
        for k in range(steps):
            ekf.update(z[k, i].reshape(2, 1), jac, hx, residual=residual)
            np.testing.assert_allclose(est[k, i], ekf.x[:, 0], rtol=1e-8, atol=1e-8)
            np.testing.assert_allclose(covs[k, i], ekf.P, rtol=1e-8, atol=1e-10)
            ekf.predict()


# --- the EKF campaign ---------------------------------------------------------------------------------

def test_ekf_attains_the_bound_when_nearly_linear():
    # far target (500 m), 1 m initial error, precise bearing: linearisation errors are negligible.
    out = ekf_vs_pcrlb(1000, 40, seed=3, q=0.001, sigma_bearing=0.01, x0=(300.0, -2.0, 400.0, 0.0),
                       P0=np.diag([1.0, 0.05**2, 1.0, 0.05**2]))
    ratio = out["rmse_position"] / out["pcrlb_position"]
    # per-step RMSE relative SE ~ 1 / (2 sqrt(1000)) = 1.6 %; the time average is at least as precise,
    # so 0.97..1.08 allows 2 SE below and a few percent of residual (Jensen) looseness above
    assert 0.97 < ratio.mean() < 1.08
    assert np.all(ratio > 1 - 4 / (2 * math.sqrt(1000)))
    # and the EKF is consistent: time-averaged NEES near its 4 degrees of freedom
    assert out["nees"].mean() == pytest.approx(4.0, rel=0.05)
    np.testing.assert_allclose(out["ekf_position_sd"], out["pcrlb_position"], rtol=0.08)


def test_ekf_never_beats_the_bound_and_pays_for_linearisation_early():
    runs = 600
    out = ekf_vs_pcrlb(runs, 60, seed=0)
    assert out["rmse_position"].shape == out["pcrlb_position"].shape == out["time"].shape == (60,)
    assert out["bound"].shape == (60, 4, 4)
    ratio = out["rmse_position"] / out["pcrlb_position"]
    # RMSE >= sqrt(PCRLB) at every step up to 4 Monte Carlo standard errors (1 / (2 sqrt(runs)))
    assert np.all(ratio >= 1 - 4 / (2 * math.sqrt(runs)))
    # the 30 m initial error: the first updates are poor linearisations (gap > 30 %, NEES > 4)
    assert ratio[:5].mean() > 1.3
    assert out["nees"][:5].mean() > 5.0
    # then it settles about a quarter above the floor (documented; a 600-run mean over 40 steps)
    assert 1.1 < ratio[20:].mean() < 1.45
    # the default geometry keeps truths away from the sensor, so the bound is smooth (no 1/r^2 dips)
    # once past the initial transient: step-to-step changes stay below 3 % (a close pass dips ~10 %)
    b = out["pcrlb_position"][10:]
    assert np.all(np.abs(np.diff(b)) / b[:-1] < 0.03)
    # the first measurement already shrinks the 30 m per-axis prior to a few metres
    assert out["pcrlb_position"][0] < 0.25 * math.sqrt(1800)


def test_ekf_campaign_is_reproducible_by_seed():
    a = ekf_vs_pcrlb(50, 10, seed=9)
    b = ekf_vs_pcrlb(50, 10, seed=9)
    c = ekf_vs_pcrlb(50, 10, seed=10)
    np.testing.assert_array_equal(a["rmse_position"], b["rmse_position"])
    assert not np.array_equal(a["rmse_position"], c["rmse_position"])


# --- bad inputs -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("fn", [crlb_gaussian_mean, fisher_information_gaussian_mean])
@pytest.mark.parametrize("n, sigma, name", [
    (0, 2.0, "n"), (-3, 2.0, "n"), (2.5, 2.0, "n"), (math.nan, 2.0, "n"),
    (25, 0.0, "sigma"), (25, -1.0, "sigma"), (25, math.nan, "sigma"), (25, math.inf, "sigma"),
])
def test_gaussian_mean_bad_inputs(fn, n, sigma, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        fn(n, sigma)


@given(sigma=st.one_of(st.floats(max_value=0.0), st.just(math.nan)))
def test_nonpositive_sigma_rejected(sigma):
    with pytest.raises(ValueError, match="^sigma:"):
        crlb_gaussian_mean(25, sigma)


@pytest.mark.parametrize("args, name", [
    ((0.0, 0.16), "crlb"), ((0.16, 0.0), "variance"), ((0.16, -1.0), "variance"), ((math.nan, 0.1), "crlb"),
])
def test_efficiency_bad_inputs(args, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        efficiency(*args)


@pytest.mark.parametrize("n, sigma, name", [(0, 1.0, "n"), (2.5, 1.0, "n"), (5, 0.0, "sigma")])
def test_median_variance_bad_inputs(n, sigma, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        median_variance_gaussian(n, sigma)


@pytest.mark.parametrize("sigmas, rho, name", [
    ([2.0, 2.0], 1.0, "rho"), ([2.0, 2.0], -1.0, "rho"), ([2.0, 2.0, 2.0], -0.5, "rho"),
    ([2.0, 2.0], math.nan, "rho"), ([2.0, 0.0], 0.0, "sigmas"), ([2.0, -1.0], 0.0, "sigmas"),
    ([], 0.0, "sigmas"), ([[2.0, 2.0]], 0.0, "sigmas"), ([2.0, math.nan], 0.0, "sigmas"),
    ([1.0, 1.0], np.eye(3), "rho"), ([1.0, 1.0], np.array([[1.0, 0.5], [0.5, 2.0]]), "rho"),
    ([1.0, 1.0, 1.0], np.array([[1, .9, -.9], [.9, 1, .9], [-.9, .9, 1.0]]), "rho"),  # not PD
])
def test_fused_information_bad_inputs(sigmas, rho, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        fused_information(sigmas, rho)


@given(rho=st.one_of(st.floats(max_value=-0.5), st.floats(min_value=1.0)))
def test_equicorrelation_outside_admissible_range(rho):
    with pytest.raises(ValueError, match="^rho:"):
        fused_information([1.0, 1.0, 1.0], rho)


def test_posterior_crlb_bad_inputs():
    F, Q = _cv_model(1.0, 0.1)
    P0 = np.eye(4)
    Jz = np.zeros((3, 4, 4))
    with pytest.raises(ValueError, match="^F:"):
        posterior_crlb(np.ones((4, 3)), Q, P0, Jz)
    with pytest.raises(ValueError, match="^Q:"):
        posterior_crlb(F, -Q, P0, Jz)
    with pytest.raises(ValueError, match="^P0:"):
        posterior_crlb(F, Q, np.zeros((4, 4)), Jz)
    with pytest.raises(ValueError, match="^measurement_information:"):
        posterior_crlb(F, Q, P0, np.zeros((4, 4)))
    with pytest.raises(ValueError, match="^measurement_information:"):
        posterior_crlb(F, Q, P0, -np.broadcast_to(np.eye(4), (3, 4, 4)))


@pytest.mark.parametrize("kwargs, name", [
    ({"runs": 1}, "runs"), ({"steps": 0}, "steps"), ({"sigma_range": 0.0}, "sigma_range"),
    ({"sigma_bearing": -0.1}, "sigma_bearing"), ({"x0": (1.0, 2.0)}, "x0"), ({"P0": -np.eye(4)}, "P0"),
    ({"q": math.nan}, "q"),
])
def test_ekf_campaign_bad_inputs(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        ekf_vs_pcrlb(**{"runs": 10, "steps": 5, **kwargs})


def test_range_bearing_rejects_position_on_the_sensor():
    with pytest.raises(ValueError, match="^positions:"):
        range_bearing_information([[0.0, 0.0]], 1.0, 0.1)
