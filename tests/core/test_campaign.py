"""lessonkit.campaign (Chapter 5): the lesson's worked numbers, campaign properties, the batched
campaign against a per-run filterpy loop, paired seeds, and bad inputs."""
import numpy as np
import pytest
from scipy import stats
from statsmodels.stats.weightstats import DescrStatsW

from lessonkit import _batched, campaign, sim
from lessonkit.campaign import (empirical_covariance, mse_confidence_interval, paired_difference,
                                paired_variance, rmse_band, run_campaign, runs_for_ci_width,
                                variance_ratio)
from lessonkit.consistency import chi2_band, nees as lk_nees, nis as lk_nis


def _fifty_runs(mean=0.25, s=0.10, M=50):
    """A length-50 sample with exactly the lesson's mean and sample standard deviation (ddof=1)."""
    d = s * np.sqrt((M - 1) / M)
    x = np.r_[np.full(M // 2, mean + d), np.full(M // 2, mean - d)]
    assert np.isclose(x.mean(), mean) and np.isclose(x.std(ddof=1), s)
    return x


# ----------------------------------------------------------------------------- worked example (Ch5)
def test_worked_mse_and_rmse_interval():
    out = mse_confidence_interval(_fifty_runs())
    assert out["runs"] == 50
    assert out["se"] == pytest.approx(0.01414, abs=5e-6)                  # Step 1: 0.10 / sqrt(50)
    assert np.round(out["mse_ci"], 4).tolist() == [0.2223, 0.2777]        # Step 2
    assert out["rmse"] == pytest.approx(0.50)                              # Step 3
    assert np.round(out["rmse_ci"], 4).tolist() == [0.4715, 0.5270]
    # same interval as scipy's normal interval and statsmodels' z-interval of the mean
    sq = _fifty_runs()
    np.testing.assert_allclose(out["mse_ci"], stats.norm.interval(0.95, loc=sq.mean(), scale=out["se"]))
    np.testing.assert_allclose(out["mse_ci"], DescrStatsW(sq).zconfint_mean(alpha=0.05))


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
    assert out["ratio"] == pytest.approx(4.0) and out["sigma_factor"] == pytest.approx(2.0)
    mat = variance_ratio(np.diag([0.36, 0.04]), np.diag([0.09, 0.04]))
    np.testing.assert_allclose(mat["ratio"], [4.0, 1.0])
    np.testing.assert_allclose(mat["sigma_factor"], [2.0, 1.0])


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
    assert out["var_paired"] == pytest.approx(out["var_a"] + out["var_b"] - 2 * out["cov_ab"], rel=1e-10)
    assert out["var_paired"] == pytest.approx(
        paired_variance(out["var_a"], out["var_b"], out["rho"]), rel=1e-10)
    np.testing.assert_allclose(out["ci"], DescrStatsW(a - b).zconfint_mean(alpha=0.05))
    assert out["variance_reduction"] > 5                              # rho ~ 0.9 -> about 10x
    width = lambda ci: ci[1] - ci[0]
    assert width(out["ci_unpaired"]) > 2 * width(out["ci"])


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
    assert res.verdict("nees") == res.verdict("nis") == "consistent"
    assert res.fraction_inside("nees") > 0.8
    # empirical covariance at a late step agrees with the filter's P (ratio ~ 1 per axis)
    ratio = res.variance_ratio(100)["ratio"]
    assert np.all(np.abs(ratio - 1) < 0.35)


def test_overconfident_and_underconfident_filters_are_caught():
    over = run_campaign(runs=100, steps=80, seed=5, r_filter=0.1)        # r_true / 10
    lo, hi = chi2_band(4, runs=100)
    assert over.time_averaged("nees") > 2 * hi
    assert over.verdict("nees") == over.verdict("nis") == "overconfident"
    assert np.all(over.variance_ratio(70, axes=(0, 2))["ratio"] > 1.5)
    under = run_campaign(runs=100, steps=80, seed=5, r_filter=10.0)
    assert under.verdict("nees") == under.verdict("nis") == "underconfident"


def test_nees_nis_agree_with_lessonkit_consistency(honest):
    res = honest
    np.testing.assert_allclose(res.nees[:5], lk_nees(res.errors[:5], res.P[:5]), rtol=1e-10)
    np.testing.assert_allclose(res.nis[:5], lk_nis(res.innovations[:5], res.S[:5]), rtol=1e-10)


def test_shared_covariance_is_one_broadcast_sequence(honest):
    assert honest.shared_covariance
    assert honest.P.strides[0] == 0 and not honest.P.flags.writeable
    np.testing.assert_array_equal(honest.P[0], honest.P[-1])
    gated = run_campaign(runs=20, steps=30, seed=1, gate=0.99)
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


@pytest.mark.parametrize("kw", [
    {},                                                        # shared covariance
    {"gate": 0.99, "r_filter": 0.3},                           # per-run covariance, some rejections
    {"faults": [{"kind": "dropout", "start": 40, "stop": 55}]},              # same gaps: shared
    {"faults": [{"kind": "dropout", "start": 0, "rate": 0.2}]},              # ragged gaps: per run
    {"gate": 0.95, "q_filter": 0.01, "faults": [{"kind": "bias", "start": 60, "bias": 2.0}]},
], ids=["shared", "gate", "dropout-window", "random-dropout", "gate-bias"])
def test_batched_campaign_equals_filterpy_loop(kw):
    res = run_campaign(runs=8, steps=150, seed=99, **kw)
    for i, (run, ref_nees) in enumerate(_loop_reference(res, kw.get("gate"))):
        np.testing.assert_array_equal(res.accepted[i], run.accepted)
        np.testing.assert_allclose(res.estimates[i], run.estimates, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.P[i], run.P, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.S[i], run.S, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.innovations[i], run.innovations, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.nis[i], run.nis, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(res.nees[i], ref_nees, rtol=1e-9, atol=1e-9)
    if "gate" in kw:
        assert 0 < (~res.accepted).sum()            # the gate actually rejected something


def test_batch_filter_reproduces_run_campaign():
    res = run_campaign(runs=6, steps=40, seed=4, gate=0.99)
    c = res.config
    again = campaign.batch_filter(res.measurements, c["F"], c["H"], c["Q_filter"], c["R_filter"],
                                  c["initial_estimates"], c["P0"], gate=0.99, truth=res.truth)
    np.testing.assert_array_equal(again.estimates, res.estimates)
    np.testing.assert_array_equal(again.nees, res.nees)


def test_paired_seeds_see_identical_worlds():
    a = run_campaign(runs=30, steps=40, seed=7)
    b = run_campaign(runs=30, steps=40, seed=7, r_filter=0.1, q_filter=1.0, P0=np.eye(4), gate=0.9)
    np.testing.assert_array_equal(a.truth, b.truth)
    np.testing.assert_array_equal(a.measurements, b.measurements)
    np.testing.assert_array_equal(a.config["initial_estimates"], b.config["initial_estimates"])
    c = run_campaign(runs=30, steps=40, seed=8)
    assert not np.array_equal(a.measurements, c.measurements)


def test_pairing_cancels_shared_luck():
    # two reasonable tunings on the same seeds: their per-run RMSEs move together, so the paired
    # comparison is far tighter than treating them as independent campaigns
    a = run_campaign(runs=100, steps=60, seed=7)
    b = run_campaign(runs=100, steps=60, seed=7, r_filter=2.0)
    out = paired_difference(b.per_run_rmse(axes=(0, 2)), a.per_run_rmse(axes=(0, 2)))
    assert out["rho"] > 0.8 and out["variance_reduction"] > 5
    assert out["se_paired"] < out["se_unpaired"] / 2


def test_initial_errors_come_from_their_own_distribution_not_P0():
    C0 = np.diag([9.0, 0.25, 1.0, 4.0])
    a = run_campaign(runs=4000, steps=2, seed=3, init_error_cov=C0, P0=np.eye(4))
    b = run_campaign(runs=4000, steps=2, seed=3, init_error_cov=C0, P0=100 * np.eye(4))
    np.testing.assert_array_equal(a.config["initial_estimates"], b.config["initial_estimates"])
    e0 = a.truth[:, 0] - a.config["initial_estimates"]
    np.testing.assert_allclose(np.cov(e0.T), C0, atol=0.1 * C0.max())
    # a filter whose P0 is smaller than the real initial spread is overconfident at the start
    assert a.nees[:, 0].mean() > chi2_band(4, runs=4000)[1]


def test_faults_show_up_in_nis():
    res = run_campaign(runs=60, steps=80, seed=12, faults=[{"kind": "bias", "start": 40, "bias": [3.0, 0.0]}])
    nis = res.average_nis()
    assert nis[:40].mean() < chi2_band(2, runs=60)[1] < nis[40:50].mean()
    drop = run_campaign(runs=10, steps=50, seed=12, faults=[{"kind": "dropout", "start": 20, "stop": 30}])
    assert drop.shared_covariance and not drop.accepted[:, 20:30].any()
    assert np.isnan(drop.nis[:, 20:30]).all() and drop.P[0, 29, 0, 0] > drop.P[0, 19, 0, 0]


def test_squared_error_feeds_the_interval(honest):
    sq = honest.squared_error(step=-1, axes=(0, 2))
    np.testing.assert_allclose(sq, (honest.errors[:, -1][:, [0, 2]] ** 2).sum(axis=1))
    out = mse_confidence_interval(sq)
    # honest filter: expected terminal position MSE is trace of the position block of P
    P = honest.predicted_covariance(-1, axes=(0, 2))
    assert abs(out["mse"] - np.trace(P)) < 4 * out["se"]


# ---------------------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("kw, name", [
    ({"runs": 0}, "runs"),
    ({"steps": 0}, "steps"),
    ({"runs": 2.5}, "runs"),
    ({"seed": -1}, "seed"),
    ({"gate": 1.0}, "gate"),
    ({"gate": 0.0}, "gate"),
    ({"gate": 1.5}, "gate"),
    ({"Q_filter": -np.eye(4)}, "Q_filter"),
    ({"Q_filter": np.triu(np.ones((4, 4)))}, "Q_filter"),
    ({"R_filter": np.array([[1.0, 2.0], [2.0, 1.0]])}, "R_filter"),
    ({"R_true": np.zeros((2, 2))}, "R_true"),
    ({"Q_true": np.eye(3)}, "Q_true"),
    ({"r_filter": -1.0}, "r_filter"),
    ({"P0": np.zeros((4, 4))}, "P0"),
    ({"init_error_cov": -np.eye(4)}, "init_error_cov"),
    ({"q_filter": 0.1, "Q_filter": np.eye(4)}, "Q_filter"),
    ({"model": sim.constant_velocity(), "dt": 0.5}, "dt"),
    ({"faults": [{"start": 3}]}, "faults"),
])
def test_run_campaign_bad_input(kw, name):
    args = {"runs": 3, "steps": 5, "seed": 0}
    args.update(kw)
    with pytest.raises(ValueError, match=f"^{name}"):
        run_campaign(**args)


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
    assert out["nees_verdict"] == out["nis_verdict"] == "consistent"
    assert out["nees"] == pytest.approx(honest.time_averaged("nees"))
    np.testing.assert_allclose(out["rmse"], np.sqrt(np.mean(honest.per_run_rmse(axes=(0, 2)) ** 2)))
    assert out["rejected_fraction"] == 0.0
    assert len(repr(honest)) < 200 and "shared" in repr(honest)


def test_docstring_examples_hold():
    import doctest
    from lessonkit import campaign_stats, kalman_batch

    results = [doctest.testmod(mod, optionflags=doctest.ELLIPSIS) for mod in (campaign, kalman_batch, campaign_stats)]
    assert sum(r.attempted for r in results) > 10 and all(r.failed == 0 for r in results)
    assert all(r.attempted > 0 for r in results)


# ------------------------------------------------------------------------------------ properties
from hypothesis import given, strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402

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
    scale = 1e-9 * max(1.0, out["var_a"] + out["var_b"])
    assert abs(out["var_paired"] - (out["var_a"] + out["var_b"] - 2 * out["cov_ab"])) <= scale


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
    res = run_campaign(runs=60, steps=150, seed=21, truth=_maneuvers, q_filter=0.001)
    omega_proxy = np.abs(np.diff(np.unwrap(np.arctan2(res.truth[..., 3], res.truth[..., 1])), axis=1))
    turning = omega_proxy[:, :-1] > 1e-9                   # transitions k -> k+1 inside a turn
    late = res.nees[:, 1:-1]
    assert not turning[:, :8].any()                     # every schedule starts with >= 10 straight steps
    before_any_turn = res.nees[:, 2:9].mean()
    assert before_any_turn < chi2_band(4, runs=60 * 7)[1]
    assert np.median(late[turning]) > 20 * before_any_turn
    assert res.verdict("nees") == "overconfident"
    # the same seed pairs the worlds for another tuning, and the batched filter still equals filterpy
    wide = run_campaign(runs=60, steps=150, seed=21, truth=_maneuvers, q_filter=2.0)
    np.testing.assert_array_equal(res.truth, wide.truth)
    small = run_campaign(runs=4, steps=60, seed=21, truth=_maneuvers, q_filter=0.5, gate=0.99)
    for i, (run, ref_nees) in enumerate(_loop_reference(small, 0.99)):
        np.testing.assert_allclose(small.nees[i], ref_nees, rtol=1e-9, atol=1e-9)


def test_fixed_truth_array_and_its_checks():
    path = sim.maneuvering_truth(30, 1.0, turns=[(10, 5, 0.2)], x0=[0, 5, 0, 0])
    res = run_campaign(runs=5, steps=30, seed=0, truth=path, q_filter=0.5)
    np.testing.assert_array_equal(res.truth[3], path)
    with pytest.raises(ValueError, match="^truth"):
        run_campaign(runs=5, steps=31, seed=0, truth=path)
    with pytest.raises(ValueError, match="^x0"):
        run_campaign(runs=5, steps=30, seed=0, truth=path, x0=[0, 0, 0, 0])


def test_band_feeds_the_chapter_figure(honest):
    plots = pytest.importorskip("lessonkit.plots")
    band = honest.rmse_band(axes=(0, 2))
    t = np.arange(honest.steps) * honest.config["dt"]
    fig = plots.rmse_band_figure(t, band)
    assert fig.axes[0].get_xlabel() == "time [s]"
    import matplotlib.pyplot as plt
    plt.close(fig)


def test_paired_campaigns_equal_separate_runs_and_share_the_world():
    filters = {"honest": {}, "trusting": {"r_filter": 0.1}, "gated": {"gate": 0.99, "q_filter": 0.01}}
    out = campaign.paired_campaigns(20, 60, 5, filters, q_true=0.2,
                                    faults=[{"kind": "dropout", "start": 0, "rate": 0.1}])
    for name, cfg in filters.items():
        alone = run_campaign(20, 60, 5, q_true=0.2, faults=[{"kind": "dropout", "start": 0, "rate": 0.1}],
                             **cfg)
        np.testing.assert_array_equal(out[name].estimates, alone.estimates)
        np.testing.assert_array_equal(out[name].nees, alone.nees)
        assert np.shares_memory(out[name].measurements, out["honest"].measurements)
    with pytest.raises(ValueError, match="^filters"):
        campaign.paired_campaigns(5, 5, 0, {"x": {"r_true": 2.0}})
    with pytest.raises(ValueError, match="^gate"):
        campaign.paired_campaigns(5, 5, 0, {"x": {}}, gate=0.9)
    with pytest.raises(ValueError, match="^filters"):
        campaign.paired_campaigns(5, 5, 0, {})


def test_all_measurements_missing_is_reported_not_averaged():
    res = run_campaign(10, 20, 1, faults=[{"kind": "dropout", "start": 0}])
    assert res.verdict("nees") in ("consistent", "overconfident", "underconfident")
    assert np.all(np.diff(res.P[0, :, 0, 0]) > 0)            # predict only: uncertainty only grows
    with pytest.raises(ValueError, match="^statistic"):
        res.verdict("nis")


def test_overlay_at_a_step(honest):
    ov = honest.overlay(60)
    assert ov["errors"].shape == (200, 2)
    np.testing.assert_allclose(ov["empirical"], np.cov(honest.errors[:, 60][:, [0, 2]].T))
    np.testing.assert_allclose(ov["predicted"], honest.P[0, 60][np.ix_([0, 2], [0, 2])])
    np.testing.assert_allclose(ov["ratio"], np.diag(ov["empirical"]) / np.diag(ov["predicted"]))
    assert ov["nees_average"] == pytest.approx(honest.average_nees()[60])
