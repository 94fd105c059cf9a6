"""lessonkit.campaign (Chapter 5): the lesson's worked numbers, campaign properties, the batched
campaign against a per-run filterpy loop, paired seeds, and bad inputs."""
import numpy as np
import pytest
from scipy import stats
from statsmodels.stats.weightstats import DescrStatsW

from lessonkit import _batched, campaign, sim
from lessonkit.campaign import (Belief, World, empirical_covariance, mse_confidence_interval, paired_difference,
                                paired_variance, rmse_band, run_campaign, runs_for_ci_width,
                                variance_ratio)
from lessonkit.consistency import chi2_band, nees as lk_nees, nis as lk_nis

I2 = np.eye(2)
CV = sim.constant_velocity()


def _fifty_runs(mean=0.25, s=0.10, M=50):
    """A length-50 sample with exactly the lesson's mean and sample standard deviation (ddof=1)."""
    d = s * np.sqrt((M - 1) / M)
    x = np.r_[np.full(M // 2, mean + d), np.full(M // 2, mean - d)]
    assert np.isclose(x.mean(), mean) and np.isclose(x.std(ddof=1), s)
    return x


# ----------------------------------------------------------------------------- worked example (Ch5)
def test_worked_mse_and_rmse_interval():
    out = mse_confidence_interval(_fifty_runs())
    assert out.runs == 50
    assert out.se == pytest.approx(0.01414, abs=5e-6)                  # Step 1: 0.10 / sqrt(50)
    assert np.round(out.mse_ci, 4).tolist() == [0.2223, 0.2777]        # Step 2
    assert out.rmse == pytest.approx(0.50)                              # Step 3
    assert np.round(out.rmse_ci, 4).tolist() == [0.4715, 0.5270]
    # same interval as scipy's normal interval and statsmodels' z-interval of the mean
    sq = _fifty_runs()
    np.testing.assert_allclose(out.mse_ci, stats.norm.interval(0.95, loc=sq.mean(), scale=out.se))
    np.testing.assert_allclose(out.mse_ci, DescrStatsW(sq).zconfint_mean(alpha=0.05))


def test_worked_runs_to_halve_and_quarter_the_interval():
    assert runs_for_ci_width(current_runs=50, shrink=2) == 200              # Step 4
    assert runs_for_ci_width(current_runs=50, shrink=4) == 800
    half = (lambda ci: (ci[1] - ci[0]) / 2)(mse_confidence_interval(_fifty_runs())["mse_ci"])
    assert runs_for_ci_width(half / 2, s=0.10) == 200
    assert runs_for_ci_width(half / 4, s=0.10) == 800
    # the returned M is the smallest that reaches the target half-width
    for h in (0.003, 0.011, 0.04):
        M = runs_for_ci_width(h, s=0.1)
        z = stats.norm.ppf(0.975)
        assert z * 0.1 / np.sqrt(M) <= h * (1 + 1e-9) and (M == 1 or z * 0.1 / np.sqrt(M - 1) > h)


def test_worked_covariance_diagnosis():
    out = variance_ratio(0.36, 0.09)                                        # Step 5
    assert out.ratio == pytest.approx(4.0) and out.sigma_factor == pytest.approx(2.0)
    mat = variance_ratio(np.diag([0.36, 0.04]), np.diag([0.09, 0.04]))
    np.testing.assert_allclose(mat.ratio, [4.0, 1.0])
    np.testing.assert_allclose(mat.sigma_factor, [2.0, 1.0])


def test_worked_pairing_identity():
    assert paired_variance(0.01, 0.01, 0.9) == pytest.approx(0.002)
    assert paired_variance(0.01, 0.01, 0.0) == pytest.approx(0.02)
    assert paired_variance(0.01, 0.01, 0.0) / paired_variance(0.01, 0.01, 0.9) == pytest.approx(10.0)


# ----------------------------------------------------------------------------------- statistics
def test_empirical_covariance_from_scratch_agrees_with_numpy():
    E = np.random.default_rng(0).standard_normal((37, 4)) @ np.diag([1.0, 0.5, 2.0, 0.1])
    mu = E.mean(axis=0)
    C = np.zeros((4, 4))
    for e in E:                                   # the lesson's outer-product loop
        C += np.outer(e - mu, e - mu)
    C /= len(E) - 1
    np.testing.assert_allclose(empirical_covariance(E), C, rtol=1e-12)
    np.testing.assert_allclose(empirical_covariance(E), np.cov(E.T), rtol=1e-12)


def test_rmse_band_matches_definition():
    E = np.random.default_rng(1).standard_normal((200, 30, 2))
    band = rmse_band(E)
    norms = np.linalg.norm(E, axis=2)
    np.testing.assert_allclose(band.bands, np.percentile(norms, [5, 50, 95], axis=0))
    np.testing.assert_allclose(band.rmse, np.sqrt((norms**2).mean(axis=0)))
    np.testing.assert_array_equal(band[50], band.bands[1])
    np.testing.assert_array_equal(band.lo, band[5])
    np.testing.assert_array_equal(band.median, band[50])
    np.testing.assert_array_equal(band.hi, band[95])
    assert not hasattr(rmse_band(E, percentiles=(10, 90)), "median")
    np.testing.assert_array_equal(band["rmse"], band.rmse)
    np.testing.assert_array_equal(band["hi"], band[95])
    assert np.all(band[5] <= band[50]) and np.all(band[50] <= band[95])
    with pytest.raises(KeyError):
        band[25]


def test_paired_difference_identity_and_library_intervals():
    rng = np.random.default_rng(2)
    shared = rng.standard_normal(400)             # the luck both filters share
    a = 0.50 + 0.1 * (0.95 * shared + np.sqrt(1 - 0.95**2) * rng.standard_normal(400))
    b = 0.47 + 0.1 * (0.95 * shared + np.sqrt(1 - 0.95**2) * rng.standard_normal(400))
    out = paired_difference(a, b)
    assert out.var_paired == pytest.approx(out.var_a + out.var_b - 2 * out.cov_ab, rel=1e-10)
    assert out.var_paired == pytest.approx(
        paired_variance(out.var_a, out.var_b, out.rho), rel=1e-10)
    np.testing.assert_allclose(out.ci, DescrStatsW(a - b).zconfint_mean(alpha=0.05))
    assert out.variance_reduction > 5                              # rho ~ 0.9 -> about 10x

    def width(ci):
        return ci[1] - ci[0]

    assert width(out.ci_unpaired) > 2 * width(out.ci)


# ---------------------------------------------------------------------------------- campaigns
@pytest.fixture(scope="module")
def honest():
    return run_campaign(runs=200, steps=120, seed=2026)


def test_default_campaign_is_honest(honest):
    res = honest
    assert res.errors.shape == (200, 120, 4) and res.nees.shape == (200, 120)
    assert res.innovations.shape == (200, 120, 2) and res.S.shape == (200, 120, 2, 2)
    lo, hi = chi2_band(4, runs=200)
    assert lo < res.time_averaged("nees") < hi
    assert res.time_averaged("nees") == pytest.approx(4.0, abs=0.15)
    lo, hi = chi2_band(2, runs=200)
    assert lo < res.time_averaged("nis") < hi
    assert res.time_averaged("nis") == pytest.approx(2.0, abs=0.1)
    assert res.verdict("nees") == "consistent"
    # this seed's NIS time average (2.0325, 24,000 white values) sits 2.5 standard errors high, just past
    # its own tight band [1.974, 2.026]: one of the ~5 % of honest campaigns a 95 % test flags (the rate is
    # checked below); step by step it is honest
    assert res.time_average_band("nis")[1] < res.time_averaged("nis") < res.band("nis")[1]
    assert np.mean(res.verdict("nis", per_step=True) == "consistent") > 0.9
    assert res.fraction_inside("nees") > 0.8
    # empirical covariance at a late step agrees with the filter's P (ratio ~ 1 per axis)
    ratio = res.variance_ratio(100).ratio
    assert np.all(np.abs(ratio - 1) < 0.35)


def test_overconfident_and_underconfident_filters_are_caught():
    over = run_campaign(100, 80, 5, belief=Belief(R=0.1 * I2))        # r_true / 10
    lo, hi = chi2_band(4, runs=100)
    assert over.time_averaged("nees") > 2 * hi
    assert over.verdict("nees") == over.verdict("nis") == "overconfident"
    assert np.all(over.variance_ratio(70, axes=(0, 2)).ratio > 1.5)
    under = run_campaign(100, 80, 5, belief=Belief(R=10.0 * I2))
    assert under.verdict("nees") == under.verdict("nis") == "underconfident"


def test_nees_nis_agree_with_lessonkit_consistency(honest):
    res = honest
    np.testing.assert_allclose(res.nees[:5], lk_nees(res.errors[:5], res.P[:5]), rtol=1e-10)
    np.testing.assert_allclose(res.nis[:5], lk_nis(res.innovations[:5], res.S[:5]), rtol=1e-10)


def test_shared_covariance_is_one_broadcast_sequence(honest):
    assert honest.shared_covariance
    assert honest.P.strides[0] == 0 and not honest.P.flags.writeable
    np.testing.assert_array_equal(honest.P[0], honest.P[-1])
    gated = run_campaign(20, 30, 1, belief=Belief(gate=0.99))
    assert not gated.shared_covariance and gated.P.strides[0] != 0


def _loop_reference(res, gate):
    """The same campaign as a per-run loop of filterpy KalmanFilter runs on the same data."""
    model = sim.constant_velocity()
    out = []
    for i in range(res.runs):
        run = sim.run_filter(model, res.measurements[i], res.config["initial_estimates"][i],
                             res.config["P0"], Q=res.config["Q_filter"], R=res.config["R_filter"],
                             gate=gate)
        out.append((run, run.nees(res.truth[i])))
    return out


@pytest.mark.parametrize("world, belief", [
    (World(), Belief()),                                                         # shared covariance
    (World(), Belief(R=0.3 * I2, gate=0.99)),                                    # per-run covariance, some rejections
    (World(faults=[{"kind": "dropout", "start": 40, "stop": 55}]), Belief()),    # same gaps: shared
    (World(faults=[{"kind": "dropout", "start": 0, "rate": 0.2}]), Belief()),    # ragged gaps: per run
    (World(faults=[{"kind": "bias", "start": 60, "bias": 2.0}]), Belief.from_model(CV.with_noise(q=0.01), gate=0.95)),
], ids=["shared", "gate", "dropout-window", "random-dropout", "gate-bias"])
def test_batched_campaign_equals_filterpy_loop(world, belief):
    res = run_campaign(8, 150, 99, world, belief)
    for i, (run, ref_nees) in enumerate(_loop_reference(res, belief.gate)):
        np.testing.assert_array_equal(res.accepted[i], run.accepted)
        np.testing.assert_allclose(res.estimates[i], run.estimates, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.P[i], run.P, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.S[i], run.S, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.innovations[i], run.innovations, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.nis[i], run.nis, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.nees[i], ref_nees, rtol=1e-9, atol=1e-9)
    if belief.gate is not None:
        assert 0 < (~res.accepted).sum()            # the gate actually rejected something


def test_batch_filter_reproduces_run_campaign():
    res = run_campaign(6, 40, 4, belief=Belief(gate=0.99))
    c = res.config
    again = campaign.batch_filter(res.measurements, c["F"], c["H"], c["Q_filter"], c["R_filter"],
                                  c["initial_estimates"], c["P0"], gate=0.99, truth=res.truth)
    np.testing.assert_array_equal(again.estimates, res.estimates)
    np.testing.assert_array_equal(again.nees, res.nees)


def test_paired_seeds_see_identical_worlds():
    a = run_campaign(runs=30, steps=40, seed=7)
    b = run_campaign(30, 40, 7, belief=Belief.from_model(CV.with_noise(q=1.0, r=0.1), P0=np.eye(4), gate=0.9))
    np.testing.assert_array_equal(a.truth, b.truth)
    np.testing.assert_array_equal(a.measurements, b.measurements)
    np.testing.assert_array_equal(a.config["initial_estimates"], b.config["initial_estimates"])
    c = run_campaign(runs=30, steps=40, seed=8)
    assert not np.array_equal(a.measurements, c.measurements)


def test_pairing_cancels_shared_luck():
    # two reasonable tunings on the same seeds: their per-run RMSEs move together, so the paired
    # comparison is far tighter than treating them as independent campaigns
    a = run_campaign(runs=100, steps=60, seed=7)
    b = run_campaign(100, 60, 7, belief=Belief(R=2.0 * I2))
    out = paired_difference(b.per_run_rmse(axes=(0, 2)), a.per_run_rmse(axes=(0, 2)))
    assert out.rho > 0.8 and out.variance_reduction > 5
    assert out.se_paired < out.se_unpaired / 2


def test_initial_errors_come_from_their_own_distribution_not_P0():
    C0 = np.diag([9.0, 0.25, 1.0, 4.0])
    a = run_campaign(4000, 2, 3, World(P0=C0), Belief(P0=np.eye(4)))
    b = run_campaign(4000, 2, 3, World(P0=C0), Belief(P0=100 * np.eye(4)))
    np.testing.assert_array_equal(a.config["initial_estimates"], b.config["initial_estimates"])
    e0 = a.truth[:, 0] - a.config["initial_estimates"]
    np.testing.assert_allclose(np.cov(e0.T), C0, atol=0.1 * C0.max())
    # a filter whose P0 is smaller than the real initial spread is overconfident at the start
    assert a.nees[:, 0].mean() > chi2_band(4, runs=4000)[1]


def test_faults_show_up_in_nis():
    res = run_campaign(60, 80, 12, World(faults=[{"kind": "bias", "start": 40, "bias": [3.0, 0.0]}]))
    nis = res.average_nis()
    assert nis[:40].mean() < chi2_band(2, runs=60)[1] < nis[40:50].mean()
    drop = run_campaign(10, 50, 12, World(faults=[{"kind": "dropout", "start": 20, "stop": 30}]))
    assert drop.shared_covariance and not drop.accepted[:, 20:30].any()
    assert np.isnan(drop.nis[:, 20:30]).all() and drop.P[0, 29, 0, 0] > drop.P[0, 19, 0, 0]


def test_squared_error_feeds_the_interval(honest):
    sq = honest.squared_error(step=-1, axes=(0, 2))
    np.testing.assert_allclose(sq, (honest.errors[:, -1][:, [0, 2]] ** 2).sum(axis=1))
    out = mse_confidence_interval(sq)
    # honest filter: expected terminal position MSE is trace of the position block of P
    P = honest.predicted_covariance(-1, axes=(0, 2))
    assert abs(out.mse - np.trace(P)) < 4 * out.se


# ---------------------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("kw, name", [
    ({"runs": 0}, "runs"),
    ({"steps": 0}, "steps"),
    ({"runs": 2.5}, "runs"),
    ({"seed": -1}, "seed"),
    ({"world": {"dt": 0.5}}, "world"),
    ({"belief": {"R": I2}}, "belief"),
    ({"belief": Belief(Q=np.eye(3))}, "Q"),
    ({"belief": Belief(R=np.eye(3))}, "R"),
    ({"belief": Belief(P0=np.eye(2))}, "P0"),
])
def test_run_campaign_bad_input(kw, name):
    args = {"runs": 3, "steps": 5, "seed": 0}
    args.update(kw)
    with pytest.raises(ValueError, match=f"^{name}"):
        run_campaign(**args)


@pytest.mark.parametrize("make, name", [
    (lambda: Belief(gate=1.0), "gate"),
    (lambda: Belief(gate=0.0), "gate"),
    (lambda: Belief(gate=1.5), "gate"),
    (lambda: Belief(Q=-np.eye(4)), "Q"),
    (lambda: Belief(Q=np.triu(np.ones((4, 4)))), "Q"),
    (lambda: Belief(R=np.array([[1.0, 2.0], [2.0, 1.0]])), "R"),
    (lambda: Belief(R=np.ones((2, 3))), "R"),
    (lambda: Belief(P0=np.zeros((4, 4))), "P0"),
    (lambda: World(P0=-np.eye(4)), "P0"),
    (lambda: World(P0=np.eye(3)), "P0"),
    (lambda: World(x0=[0.0, 1.0]), "x0"),
    (lambda: World(sim.constant_velocity(), x0=[0, 0, 0, 0], truth=np.zeros((5, 4))), "x0"),
    (lambda: World(model=object()), "model"),
    (lambda: World(model=type("M", (), {"F": np.eye(4), "H": np.eye(2, 4), "Q": np.eye(4),
                                        "R": np.zeros((2, 2))})()), "model.R"),
    (lambda: World(faults=[{"start": 3}]), "faults"),
    (lambda: World(faults={"kind": "bias", "start": 3}), "faults"),
])
def test_world_and_belief_validate_themselves(make, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        make()


def test_world_and_belief_defaults_are_the_honest_cv_campaign():
    w, b = World(), Belief().for_world(World())
    np.testing.assert_array_equal(w.Q, CV.Q)
    np.testing.assert_array_equal(b.R, CV.R)
    np.testing.assert_array_equal(b.P0, np.diag([4.0, 1.0, 4.0, 1.0]))
    assert w.dt == 1.0 and b.gate is None
    same = run_campaign(5, 10, 3, World(sim.constant_velocity()), Belief.from_model(CV))
    np.testing.assert_array_equal(same.estimates, run_campaign(5, 10, 3).estimates)


@pytest.mark.parametrize("call, name", [
    (lambda: mse_confidence_interval([0.1]), "squared_errors"),
    (lambda: mse_confidence_interval([0.1, -0.2]), "squared_errors"),
    (lambda: mse_confidence_interval([0.1, 0.2], confidence=1.2), "confidence"),
    (lambda: runs_for_ci_width(0.0, s=0.1), "half_width"),
    (lambda: runs_for_ci_width(current_runs=50), "current_runs"),
    (lambda: paired_difference([1, 2, 3], [1, 2]), "b"),
    (lambda: paired_variance(0.01, 0.01, 1.5), "rho"),
    (lambda: variance_ratio(0.36, 0.0), "predicted"),
    (lambda: empirical_covariance([[1.0, 2.0]]), "errors_at_t"),
    (lambda: rmse_band(np.zeros((3, 4, 2)), percentiles=(5, 150)), "percentiles"),
])
def test_statistics_bad_input(call, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        call()


def test_summary_and_repr_are_compact(honest):
    out = honest.summary(axes=(0, 2))
    assert out.nees_verdict == "consistent" and out.nis_verdict == honest.verdict("nis")
    assert out.nees_band == honest.band("nees") and out.nees_time_band == honest.time_average_band("nees")
    assert out["nees"] == out.nees and dict(out)["rmse"] == out.rmse     # old dict-style reads still work
    assert out.nees == pytest.approx(honest.time_averaged("nees"))
    np.testing.assert_allclose(out.rmse, np.sqrt(np.mean(honest.per_run_rmse(axes=(0, 2)) ** 2)))
    assert out.rejected_fraction == 0.0
    assert len(repr(honest)) < 200 and "shared" in repr(honest)


def test_docstring_examples_hold():
    import doctest
    from lessonkit import campaign_stats, kalman_batch

    results = [doctest.testmod(mod, optionflags=doctest.ELLIPSIS) for mod in (campaign, kalman_batch, campaign_stats)]
    assert sum(r.attempted for r in results) > 10 and all(r.failed == 0 for r in results)
    assert all(r.attempted > 0 for r in results)


# ------------------------------------------------------------------------------------ properties
from hypothesis import given, strategies as st  # noqa: E402 - the property tests keep their imports with them
from hypothesis.extra.numpy import arrays  # noqa: E402 - the property tests keep their imports with them

_finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@given(arrays(float, st.tuples(st.integers(2, 30), st.integers(1, 5)), elements=_finite))
def test_empirical_covariance_is_np_cov(E):
    np.testing.assert_allclose(empirical_covariance(E), np.atleast_2d(np.cov(E, rowvar=False)),
                               rtol=1e-9, atol=1e-9 * max(1.0, float(np.abs(E).max()) ** 2))


@given(st.integers(2, 40).flatmap(lambda M: st.tuples(arrays(float, M, elements=_finite),
                                                       arrays(float, M, elements=_finite))))
def test_paired_variance_identity_holds_for_any_sample(ab):
    a, b = ab
    out = paired_difference(a, b)
    scale = 1e-9 * max(1.0, out.var_a + out.var_b)
    assert abs(out.var_paired - (out.var_a + out.var_b - 2 * out.cov_ab)) <= scale


@given(arrays(float, (7, 3, 3), elements=st.floats(-2, 2)))
def test_batched_cholesky_helper_matches_lapack(A):
    S = A @ np.swapaxes(A, 1, 2) + 0.5 * np.eye(3)        # SPD batch
    L = _batched.chol(S, axis=1)
    dense = np.zeros_like(S)
    for i in range(3):
        for j in range(i + 1):
            dense[:, i, j] = L[i][j]
    np.testing.assert_allclose(dense, np.linalg.cholesky(S), rtol=1e-10, atol=1e-12)
    v = np.random.default_rng(0).standard_normal((7, 3))
    q = _batched.whitened_norm2(_expand1(L), v[:, :, None])
    np.testing.assert_allclose(q[:, 0], lk_nees(v, S), rtol=1e-9)


def _expand1(L):
    return _batched.expand(L, 1)


def _maneuvers(rng, M, T):
    return sim.maneuvering_truth(T, 1.0, rng, runs=M, speed=8.0)


def test_maneuvering_scenario_breaks_a_smug_filter_in_the_turns():
    world = World(truth=_maneuvers)
    res = run_campaign(60, 150, 21, world, Belief.from_model(CV.with_noise(q=0.001)))
    omega_proxy = np.abs(np.diff(np.unwrap(np.arctan2(res.truth[..., 3], res.truth[..., 1])), axis=1))
    turning = omega_proxy[:, :-1] > 1e-9                   # transitions k -> k+1 inside a turn
    late = res.nees[:, 1:-1]
    assert not turning[:, :8].any()                     # every schedule starts with >= 10 straight steps
    before_any_turn = res.nees[:, 2:9].mean()
    assert before_any_turn < chi2_band(4, runs=60 * 7)[1]
    assert np.median(late[turning]) > 20 * before_any_turn
    assert res.verdict("nees") == "overconfident"
    # the same seed pairs the worlds for another tuning, and the batched filter still equals filterpy
    wide = run_campaign(60, 150, 21, world, Belief.from_model(CV.with_noise(q=2.0)))
    np.testing.assert_array_equal(res.truth, wide.truth)
    small = run_campaign(4, 60, 21, world, Belief.from_model(CV.with_noise(q=0.5), gate=0.99))
    for i, (_run, ref_nees) in enumerate(_loop_reference(small, 0.99)):
        np.testing.assert_allclose(small.nees[i], ref_nees, rtol=1e-9, atol=1e-9)


def test_fixed_truth_array_and_its_checks():
    path = sim.maneuvering_truth(30, 1.0, turns=[(10, 5, 0.2)], x0=[0, 5, 0, 0])
    res = run_campaign(5, 30, 0, World(truth=path), Belief.from_model(CV.with_noise(q=0.5)))
    np.testing.assert_array_equal(res.truth[3], path)
    with pytest.raises(ValueError, match="^truth"):
        run_campaign(5, 31, 0, World(truth=path))
    with pytest.raises(ValueError, match="^x0"):
        World(truth=path, x0=[0, 0, 0, 0])


def test_band_feeds_the_chapter_figure(honest):
    plots = pytest.importorskip("lessonkit.plots")
    band = honest.rmse_band(axes=(0, 2))
    t = np.arange(honest.steps) * honest.config["dt"]
    fig = plots.rmse_band_figure(t, band)
    assert fig.axes[0].get_xlabel() == "time [s]"
    import matplotlib.pyplot as plt
    plt.close(fig)


def test_paired_campaigns_equal_separate_runs_and_share_the_world():
    world = World(sim.constant_velocity(q=0.2), faults=[{"kind": "dropout", "start": 0, "rate": 0.1}])
    cv = world.model
    filters = {"honest": Belief(), "trusting": Belief(R=0.1 * I2),
               "gated": Belief.from_model(cv.with_noise(q=0.01), gate=0.99)}
    out = campaign.paired_campaigns(20, 60, 5, filters, world)
    for name, belief in filters.items():
        alone = run_campaign(20, 60, 5, world, belief)
        np.testing.assert_array_equal(out[name].estimates, alone.estimates)
        np.testing.assert_array_equal(out[name].nees, alone.nees)
        assert np.shares_memory(out[name].measurements, out["honest"].measurements)
    with pytest.raises(ValueError, match="^filters"):
        campaign.paired_campaigns(5, 5, 0, {"x": {"r_filter": 2.0}})
    with pytest.raises(ValueError, match="^world"):
        campaign.paired_campaigns(5, 5, 0, {"x": Belief()}, world={"gate": 0.9})
    with pytest.raises(ValueError, match="^filters"):
        campaign.paired_campaigns(5, 5, 0, {})


def test_all_measurements_missing_is_reported_not_averaged():
    res = run_campaign(10, 20, 1, World(faults=[{"kind": "dropout", "start": 0}]))
    assert res.verdict("nees") in ("consistent", "overconfident", "underconfident")
    assert np.all(np.diff(res.P[0, :, 0, 0]) > 0)            # predict only: uncertainty only grows
    with pytest.raises(ValueError, match="^statistic"):
        res.verdict("nis")


def test_overlay_at_a_step(honest):
    ov = honest.overlay(60)
    assert ov.errors.shape == (200, 2)
    np.testing.assert_allclose(ov.empirical, np.cov(honest.errors[:, 60][:, [0, 2]].T))
    np.testing.assert_allclose(ov.predicted, honest.P[0, 60][np.ix_([0, 2], [0, 2])])
    np.testing.assert_allclose(ov.ratio, np.diag(ov.empirical) / np.diag(ov.predicted))
    assert ov.nees_average == pytest.approx(honest.average_nees()[60])


# ------------------------------------------------------------------ time-average verdicts (issue 24)
def test_the_time_average_gets_its_own_band(honest):
    """The time average pools M x T correlated values: its band is time_average_band(d, M, T, tau),
    far tighter than one step's M-run band, and tau is the per-run series' autocorrelation time."""
    from lessonkit.consistency import time_average_band

    tau = honest.integrated_autocorrelation("nees")
    assert 1.5 < tau < 5                                    # NEES of a CV filter: correlated over a few steps
    assert honest.integrated_autocorrelation("nis") == pytest.approx(1.0, abs=0.2)   # innovations are white
    lo, hi = honest.time_average_band("nees", start=10)
    assert (lo, hi) == time_average_band(4, 200, 110, tau=honest.integrated_autocorrelation("nees", start=10))
    slo, shi = honest.band("nees")
    assert slo < lo < 4 < hi < shi and (hi - lo) < (shi - slo) / 4
    assert honest.verdict("nees", start=10) == "consistent"


def test_tau_matches_a_direct_estimate_from_the_arrays(honest):
    """The lagged sums give the same autocorrelation as centring each step and pooling directly."""
    from lessonkit import _timeseries

    x = honest.nees[:, 10:]
    d = x - x.mean(axis=0)
    rho = [np.sum(d[:, :x.shape[1] - k] * d[:, k:]) / (d[:, :x.shape[1] - k].size) for k in range(30)]
    rho = np.array(rho) / rho[0]
    from_sums = _timeseries.autocorrelation(honest._lag_sums("nees"), start=10)[:30]
    np.testing.assert_allclose(from_sums, rho, rtol=1e-9, atol=1e-12)


def test_per_step_verdicts_judge_each_step_against_its_runs_band(honest):
    v = honest.verdict("nees", per_step=True, start=5)
    assert v.shape == (115,)
    lo, hi = chi2_band(4, runs=200)
    a = honest.average_nees()[5:]
    np.testing.assert_array_equal(v == "overconfident", a > hi)
    np.testing.assert_array_equal(v == "underconfident", a < lo)
    assert 0.85 < np.mean(v == "consistent") <= 1.0


@pytest.mark.slow
def test_honest_campaigns_are_flagged_at_about_the_nominal_rate():
    """Calibration: 300 honest campaigns (20 runs x 60 steps); the 95 % time-average band flags about
    5 % of them for NEES (correlated, tau ~ 2.7) and NIS (white). A band that ignored the correlation
    (tau = 1) would flag far more NEES campaigns; one step's band would flag almost none."""
    from lessonkit.consistency import time_average_band

    flagged = {"nees": 0, "nis": 0}
    naive = 0
    N = 300
    for seed in range(N):
        res = run_campaign(20, 60, 1000 + seed)
        for stat in flagged:
            flagged[stat] += res.verdict(stat) != "consistent"
        lo, hi = time_average_band(4, 20, 60)
        naive += not lo <= res.time_averaged("nees") <= hi
    for stat, k in flagged.items():
        lo, hi = stats.binom.interval(0.998, N, 0.05)       # 0.2 % chance of failing on a calibrated band
        assert lo <= k <= hi, (stat, k)
    assert naive > 2.5 * flagged["nees"]


def test_a_biased_filter_fails_the_time_average_but_not_the_single_step_band():
    """A 5 % variance mismatch: invisible to one step's 200-run band, caught by the time average's."""
    res = run_campaign(200, 120, 7, belief=Belief(R=0.95 * I2, Q=0.95 * CV.Q, P0=0.95 * np.diag([4.0, 1.0, 4.0, 1.0])))
    lo, hi = res.band("nis")
    assert lo < res.time_averaged("nis", start=10) < hi
    assert res.verdict("nis", start=10) == "overconfident"


def test_verdict_bad_input(honest):
    with pytest.raises(ValueError, match="^statistic"):
        honest.verdict("rmse")
    with pytest.raises(ValueError, match="^start"):
        honest.verdict("nees", start=120)
    with pytest.raises(ValueError, match="^confidence"):
        honest.time_average_band("nees", confidence=1.0)
