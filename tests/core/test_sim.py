"""lessonkit.sim: the CV model, truth generators, faults, and the filterpy single run."""
import numpy as np
import pytest
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter
from filterpy.stats import NEES
from scipy import stats

from lessonkit import sim
from lessonkit.consistency import chi2_band, nees


# ------------------------------------------------------------------------------------------- model
def test_constant_velocity_matrices_match_filterpy_discretisation():
    model = sim.constant_velocity(dt=0.5, q=0.3, r=2.0)
    expected_Q = Q_continuous_white_noise(dim=2, dt=0.5, spectral_density=0.3, block_size=2)
    np.testing.assert_allclose(model.Q, expected_Q, rtol=1e-14)
    # per-axis blocks in [x, vx, y, vy] order: position advances by v dt
    x = np.array([1.0, 2.0, -3.0, 4.0])
    np.testing.assert_allclose(model.F @ x, [1.0 + 0.5 * 2.0, 2.0, -3.0 + 0.5 * 4.0, 4.0])
    np.testing.assert_array_equal(model.H @ x, [1.0, -3.0])
    np.testing.assert_array_equal(model.R, 2.0 * np.eye(2))
    assert (model.n, model.m) == (4, 2)


def test_with_noise_keeps_geometry():
    m = sim.constant_velocity(dt=2.0, q=0.1, r=1.0)
    o = m.with_noise(r=0.1)
    np.testing.assert_array_equal(o.F, m.F)
    np.testing.assert_array_equal(o.Q, m.Q)
    np.testing.assert_allclose(o.R, 0.1 * np.eye(2))


@pytest.mark.parametrize("kw, name", [({"dt": 0}, "dt"), ({"q": -1}, "q"), ({"r": 0}, "r")])
def test_constant_velocity_bad_input(kw, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        sim.constant_velocity(**kw)


# ------------------------------------------------------------------------------------------- truth
def test_noise_free_truth_is_a_straight_line():
    model = sim.constant_velocity(dt=0.5, q=0.0)
    X = sim.simulate_truth(model, 5, np.random.default_rng(0), x0=[1.0, 2.0, 0.0, -1.0])
    np.testing.assert_allclose(X[:, 0], 1.0 + 2.0 * 0.5 * np.arange(5))
    np.testing.assert_allclose(X[:, 2], -0.5 * np.arange(5))


def test_process_noise_has_covariance_Q():
    model = sim.constant_velocity(q=0.5)
    X = sim.simulate_truth(model, 3, np.random.default_rng(1), runs=20000)
    w = X[:, 1] - X[:, 0] @ model.F.T          # one-step residuals, should be N(0, Q)
    np.testing.assert_allclose(np.cov(w, rowvar=False), model.Q, atol=0.03 * model.Q.max())


def test_single_run_equals_one_run_batch():
    model = sim.constant_velocity()
    a = sim.simulate_truth(model, 30, np.random.default_rng(5))
    b = sim.simulate_truth(model, 30, np.random.default_rng(5), runs=1)
    np.testing.assert_array_equal(a, b[0])


def test_measurement_noise_has_covariance_R():
    model = sim.constant_velocity(r=0.25)
    X = np.zeros((20000, 4))
    Z = sim.simulate_measurements(X, model.H, model.R, np.random.default_rng(2))
    np.testing.assert_allclose(np.cov(Z, rowvar=False), model.R, atol=0.01)


def test_truth_bad_input():
    model = sim.constant_velocity()
    with pytest.raises(ValueError, match="^steps"):
        sim.simulate_truth(model, 0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="^rng"):
        sim.simulate_truth(model, 5, 42)
    with pytest.raises(ValueError, match="^x0"):
        sim.simulate_truth(model, 5, np.random.default_rng(0), x0=[0.0, 1.0])


# ------------------------------------------------------------------------------------ maneuvering
def test_coordinated_turn_keeps_speed_and_rotates_heading():
    omega, dt, speed = 0.1, 0.5, 8.0
    X = sim.maneuvering_truth(60, dt, turns=[(10, 30, omega)], x0=[0, speed, 0, 0])
    v = X[:, [1, 3]]
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]), speed, rtol=1e-12)
    heading = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    np.testing.assert_allclose(heading[40] - heading[10], 30 * omega * dt, atol=1e-12)
    np.testing.assert_allclose(heading[:11], 0.0, atol=1e-12)       # straight before the turn
    # during the turn the position stays on a circle of radius speed/omega
    p = X[10:41][:, [0, 2]]
    centre = p[0] + np.array([0.0, speed / omega])                    # left turn from heading east
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), speed / omega, rtol=1e-10)
    # straight legs integrate velocity exactly
    np.testing.assert_allclose(X[45, [0, 2]] - X[44, [0, 2]], dt * X[44, [1, 3]], rtol=1e-12)


def test_random_schedule_is_reproducible_and_turns():
    a = sim.maneuvering_truth(200, 1.0, np.random.default_rng(3))
    b = sim.maneuvering_truth(200, 1.0, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    heading = np.unwrap(np.arctan2(a[:, 3], a[:, 1]))
    assert np.ptp(np.diff(heading)) > 0.05                            # some steps turn, some do not
    assert np.sum(np.abs(np.diff(heading)) < 1e-12) > 50


def test_maneuvering_bad_input():
    with pytest.raises(ValueError, match="^rng"):
        sim.maneuvering_truth(10, 1.0)                                 # random schedule needs an rng
    with pytest.raises(ValueError, match="^turns"):
        sim.maneuvering_truth(10, 1.0, turns=[(1, 2)], x0=[0, 1, 0, 0])


# ------------------------------------------------------------------------------------------ faults
def test_bias_and_dropout_only_inside_window_and_input_untouched():
    z = np.arange(20.0).reshape(10, 2)
    before = z.copy()
    b = sim.inject_fault(z, "bias", 3, 6, bias=[0.02, -1.0])
    np.testing.assert_array_equal(z, before)
    inside = ((np.arange(10) >= 3) & (np.arange(10) < 6))[:, None]
    np.testing.assert_allclose(b - z, np.where(inside, [0.02, -1.0], 0.0))
    d = sim.inject_fault(z, "dropout", 7)
    assert np.isnan(d[7:]).all() and np.isfinite(d[:7]).all()


def test_noise_scale_multiplies_noise_std():
    R = np.diag([1.0, 4.0])
    rng = np.random.default_rng(4)
    z = rng.standard_normal((40000, 2)) @ np.sqrt(R)
    f = sim.inject_fault(z, "noise_scale", 20000, scale=3.0, R=R, rng=rng)
    np.testing.assert_array_equal(f[:20000], z[:20000])
    ratio = f[20000:].var(axis=0) / np.diag(R)
    np.testing.assert_allclose(ratio, 9.0, rtol=0.04)


def test_random_dropout_rate_in_a_batch():
    z = np.zeros((50, 400, 2))
    d = sim.inject_fault(z, "dropout", 100, 300, rate=0.25, rng=np.random.default_rng(0))
    missing = np.isnan(d[..., 0])
    assert not missing[:, :100].any() and not missing[:, 300:].any()
    assert abs(missing[:, 100:300].mean() - 0.25) < 0.01
    assert np.array_equal(np.isnan(d[..., 0]), np.isnan(d[..., 1]))  # whole rows drop


@pytest.mark.parametrize("kw, name", [
    ({"kind": "spoof", "start": 0}, "kind"),
    ({"kind": "bias", "start": 0}, "bias"),
    ({"kind": "noise_scale", "start": 0, "scale": 0.5, "R": np.eye(2)}, "scale"),
    ({"kind": "noise_scale", "start": 0, "scale": 2.0}, "R"),
    ({"kind": "bias", "start": 11, "bias": 1.0}, "start"),
    ({"kind": "dropout", "start": 5, "stop": 2}, "stop"),
])
def test_fault_bad_input(kw, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        sim.inject_fault(np.zeros((10, 2)), **kw)


# -------------------------------------------------------------------------------------- filter run
def _scenario(T=400, seed=0, q=0.1, r=1.0):
    model = sim.constant_velocity(q=q, r=r)
    rng = np.random.default_rng(seed)
    X = sim.simulate_truth(model, T, rng)
    Z = sim.simulate_measurements(X, model.H, model.R, rng)
    return model, X, Z


def test_run_filter_matches_a_bare_filterpy_loop():
    model, X, Z = _scenario(T=60)
    run = sim.run_filter(model, Z, X[0], 4 * np.eye(4))
    kf = KalmanFilter(4, 2)
    kf.F, kf.H, kf.Q, kf.R, kf.x, kf.P = model.F, model.H, model.Q, model.R, X[0].copy(), 4 * np.eye(4)
    for k in range(60):
        kf.update(Z[k])
        np.testing.assert_allclose(run.estimates[k], kf.x, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(run.P[k], kf.P, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(run.nis[k], kf.mahalanobis**2, rtol=1e-10)
        kf.predict()
    np.testing.assert_allclose(run.nees(X), nees(X - run.estimates, run.P), rtol=1e-10)


def test_honest_single_run_nis_is_chi2_m():
    # innovations of a correctly specified filter are white, so the time average is chi2(m T)/T
    model, X, Z = _scenario(T=2000, seed=11)
    run = sim.run_filter(model, Z, X[0], 4 * np.eye(4))
    lo, hi = chi2_band(2, runs=2000, confidence=0.999)
    assert lo < run.nis.mean() < hi


def test_dropout_rows_are_predict_only():
    model, X, Z = _scenario(T=30)
    Zd = sim.inject_fault(Z, "dropout", 10, 15)
    run = sim.run_filter(model, Zd, X[0], 4 * np.eye(4))
    assert not run.accepted[10:15].any() and run.accepted[:10].all() and run.accepted[15:].all()
    assert np.isnan(run.innovations[10:15]).all() and np.isnan(run.nis[10:15]).all()
    for k in range(10, 15):       # estimate = prediction of the previous posterior, covariance grows
        np.testing.assert_allclose(run.estimates[k], model.F @ run.estimates[k - 1])
        np.testing.assert_allclose(run.P[k], model.F @ run.P[k - 1] @ model.F.T + model.Q)
    assert run.P[14, 0, 0] > run.P[9, 0, 0]


def test_gate_rejects_an_outlier_and_only_it():
    model, X, Z = _scenario(T=40)
    Zo = Z.copy()
    Zo[20] += [50.0, 0.0]
    run = sim.run_filter(model, Zo, X[0], 4 * np.eye(4), gate=0.99)
    assert not run.accepted[20]
    assert run.nis[20] > stats.chi2.ppf(0.99, 2)
    np.testing.assert_allclose(run.estimates[20], model.F @ run.estimates[19])
    clean = sim.run_filter(model, Z, X[0], 4 * np.eye(4), gate=0.99)
    ungated = sim.run_filter(model, Z, X[0], 4 * np.eye(4))
    np.testing.assert_array_equal(clean.accepted, clean.nis <= stats.chi2.ppf(0.99, 2))
    if clean.accepted.all():
        np.testing.assert_allclose(clean.estimates, ungated.estimates)


def test_filterpy_nees_matches_lessonkit():
    model, X, Z = _scenario(T=50)
    run = sim.run_filter(model, Z, X[0], 4 * np.eye(4))
    np.testing.assert_allclose(NEES(X, run.estimates, run.P), nees(X - run.estimates, run.P), rtol=1e-9)


def test_run_filter_bad_input():
    model, X, Z = _scenario(T=10)
    with pytest.raises(ValueError, match="^gate"):
        sim.run_filter(model, Z, X[0], np.eye(4), gate=1.0)
    with pytest.raises(ValueError, match="^P0"):
        sim.run_filter(model, Z, X[0], -np.eye(4))
    with pytest.raises(ValueError, match="^R"):
        sim.run_filter(model, Z, X[0], np.eye(4), R=np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(ValueError, match="^measurements"):
        sim.run_filter(model, Z[:, :1], X[0], np.eye(4))
    with pytest.raises(ValueError, match="^model"):
        sim.run_filter(object(), Z, X[0], np.eye(4))


def test_docstring_examples_hold():
    import doctest
    import importlib

    attempted = 0
    for sub in ("state", "models", "truth", "faults", "runs", "scenarios"):
        result = doctest.testmod(importlib.import_module(f"lessonkit.sim.{sub}"), optionflags=doctest.ELLIPSIS)
        assert result.failed == 0, sub
        attempted += result.attempted
    assert attempted > 5


def test_batched_maneuvers_match_single_runs():
    turns = [(5, 10, 0.15), (30, 8, -0.2)]
    x0 = np.array([[0.0, 10.0, 0.0, 0.0], [5.0, 0.0, -3.0, 7.0], [1.0, -4.0, 2.0, 4.0]])
    batch = sim.maneuvering_truth(50, 0.5, turns=turns, x0=x0, runs=3)
    for i in range(3):
        single = sim.maneuvering_truth(50, 0.5, turns=turns, x0=x0[i])
        np.testing.assert_allclose(batch[i], single, rtol=1e-12, atol=1e-9)


def test_batched_random_maneuvers_differ_per_run_and_keep_speed():
    X = sim.maneuvering_truth(120, 1.0, np.random.default_rng(8), runs=40, speed=6.0)
    assert X.shape == (40, 120, 4)
    np.testing.assert_allclose(np.hypot(X[..., 1], X[..., 3]), 6.0, rtol=1e-12)
    assert np.std(X[:, -1, 0]) > 10.0                        # runs spread out: different schedules/headings
    again = sim.maneuvering_truth(120, 1.0, np.random.default_rng(8), runs=40, speed=6.0)
    np.testing.assert_array_equal(X, again)
