"""Chapters 2-3 consistency tests: worked numbers, chi-square properties, library cross-checks, bad input."""
import doctest
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import lessonkit
from lessonkit import consistency
from lessonkit.consistency import (
    NISMonitor,
    bounds_sheet,
    chi2_band,
    consistency_verdict,
    innovation_autocorrelation,
    innovation_mean_test,
    nees,
    nees_2x2_adjugate,
    nis,
    validation_gate,
)

E = np.array([0.3, -0.4])
P_DIAG = np.diag([0.09, 0.04])
P_CORR = np.array([[0.09, 0.02], [0.02, 0.04]])
NU = np.array([1.2, -0.8])
S = np.array([[4.0, 1.0], [1.0, 2.0]])


def random_spd(rng, n):
    A = rng.normal(size=(n, n))
    return A @ A.T + 0.3 * np.eye(n)


def binomial_ok(k, N, p, level=0.999):
    """True when k successes out of N are plausible for success probability p (two-sided)."""
    lo, hi = stats.binom.interval(level, N, p)
    return lo <= k <= hi


# ---------------------------------------------------------------- worked numbers (Ch0, Ch2, Ch3)
def test_chapter0_one_dimensional_normalised_error():
    assert nees([0.5], [[0.25]]) == pytest.approx(1.0)
    assert nees([0.5], [[0.0025]]) == pytest.approx(100.0)
    assert isinstance(nees([0.5], [[0.25]]), float)


def test_nees_worked_example_diagonal_and_correlated():
    assert nees(E, P_DIAG) == pytest.approx(5.0)
    assert nees(E, P_CORR) == pytest.approx(7.125)
    # correlation that the error pattern contradicts makes the same error less plausible
    assert nees(E, P_CORR) > nees(E, P_DIAG)
    lo, hi = chi2_band(2)
    assert lo < nees(E, P_CORR) < hi  # "just inside 7.378"


def test_single_and_averaged_bands():
    np.testing.assert_allclose(chi2_band(2), [0.0506, 7.3778], atol=5e-5)
    np.testing.assert_allclose(chi2_band(2, runs=50), [1.4844, 2.5912], atol=5e-5)
    np.testing.assert_allclose(chi2_band(2, runs=100), [1.6273, 2.4106], atol=5e-5)
    lo1, hi1 = chi2_band(1)
    assert lo1 == pytest.approx(0.00098, abs=5e-6)
    assert hi1 == pytest.approx(5.0239, abs=5e-5)
    np.testing.assert_allclose(chi2_band(1, runs=50), [0.6471, 1.4284], atol=5e-5)


def test_verdicts_from_the_lesson():
    assert consistency_verdict(7.1, dof=2, runs=50) == "overconfident"
    assert consistency_verdict(0.4, dof=2, runs=100) == "underconfident"
    assert consistency_verdict(2.0, dof=2, runs=100) == "consistent"
    # a windowed NIS average of 3.0 over 100 steps is a definite fault
    assert consistency_verdict(3.0, dof=2, runs=100) == "overconfident"


def test_band_edges_count_as_consistent():
    lo, hi = chi2_band(2, runs=10)
    assert consistency_verdict(lo, 2, 10) == consistency_verdict(hi, 2, 10) == "consistent"
    assert consistency_verdict(np.nextafter(hi, np.inf), 2, 10) == "overconfident"
    assert consistency_verdict(np.nextafter(lo, 0.0), 2, 10) == "underconfident"


def test_validation_gates():
    assert validation_gate(2) == pytest.approx(9.21, abs=5e-3)
    assert validation_gate(1) == pytest.approx(6.63, abs=5e-3)


def test_bounds_sheet_matches_bands():
    sheet = bounds_sheet(2)
    assert list(sheet) == [1, 10, 50, 100]
    np.testing.assert_allclose(sheet[100], [1.6273, 2.4106], atol=5e-5)
    for runs, band in sheet.items():
        assert band == chi2_band(2, runs)
    assert list(bounds_sheet(3, run_counts=[5, 20])) == [5, 20]


def test_nis_worked_example_and_monitor_first_update():
    assert nis(NU, S) == pytest.approx(1.0514, abs=5e-5)
    assert nis(NU, S) == pytest.approx(7.36 / 7)  # (1.2*3.2 + 0.8*4.4)/7, the hand steps
    mon = NISMonitor(m=2)
    r = mon.update(NU, S)
    assert r["nis"] == pytest.approx(1.0514, abs=5e-5)
    assert r["windowed"] == pytest.approx(r["nis"])
    assert (r["lo"], r["hi"]) == pytest.approx((1.627, 2.411), abs=5e-4)
    assert (r["count"], r["full"], r["alarm"]) == (1, False, False)
    assert r["nis"] < validation_gate(2) and not r["gated"]


def test_death_spiral_numbers():
    assert nis([2.0], [[4.0]]) == pytest.approx(1.0)
    assert nis([2.0], [[0.25]]) == pytest.approx(16.0)
    assert nis([2.0], [[0.25]]) > validation_gate(1)
    mon = NISMonitor(m=1, window=10)
    assert mon.update([2.0], [[0.25]])["gated"] is True
    assert mon.update([2.0], [[4.0]])["gated"] is False


# ---------------------------------------------------------------- properties
@pytest.mark.parametrize("statistic", [nees, nis])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_gaussian_errors_give_chi_square_statistics(statistic, n):
    rng = np.random.default_rng(100 + n)
    P = random_spd(rng, n)
    N = 4000
    e = rng.normal(size=(N, n)) @ np.linalg.cholesky(P).T  # e ~ N(0, P)
    q = statistic(e, P)
    assert q.shape == (N,)
    se = np.sqrt(2 * n / N)  # sd of the mean of N chi2(n)
    assert abs(q.mean() - n) < 4 * se
    lo, hi = chi2_band(n)
    inside = np.count_nonzero((q >= lo) & (q <= hi))
    assert binomial_ok(inside, N, 0.95)
    # and the whole distribution matches chi2(n)
    assert stats.kstest(q, stats.chi2(n).cdf).pvalue > 1e-3


@pytest.mark.parametrize("n", [2, 4])
def test_claimed_covariance_too_small_is_caught(n):
    """The same coverage check must fail when P is 2x too small: the test can tell."""
    rng = np.random.default_rng(200 + n)
    P = random_spd(rng, n)
    N = 4000
    e = rng.normal(size=(N, n)) @ np.linalg.cholesky(P).T
    q = nees(e, P / 2)
    lo, hi = chi2_band(n)
    inside = np.count_nonzero((q >= lo) & (q <= hi))
    assert not binomial_ok(inside, N, 0.95)
    assert q.mean() == pytest.approx(2 * n, rel=0.1)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_run_average_lands_in_its_band_95_percent_of_the_time(m):
    rng = np.random.default_rng(300 + m)
    S_true = random_spd(rng, m)
    campaigns, runs = 1500, 50
    nu = rng.normal(size=(campaigns, runs, m)) @ np.linalg.cholesky(S_true).T
    averages = nis(nu, S_true).mean(axis=1)
    verdicts = [consistency_verdict(a, m, runs) for a in averages]
    assert binomial_ok(verdicts.count("consistent"), campaigns, 0.95)
    # both tails are roughly 2.5% each
    assert binomial_ok(verdicts.count("overconfident"), campaigns, 0.025)
    assert binomial_ok(verdicts.count("underconfident"), campaigns, 0.025)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.floats(1e-3, 1e3), st.integers(0, 2**32 - 1))
def test_nees_invariant_to_common_rescaling(n, c, seed):
    rng = np.random.default_rng(seed)
    P = random_spd(rng, n)
    e = rng.normal(size=n)
    assert nees(c * e, c**2 * P) == pytest.approx(nees(e, P), rel=1e-8)


def test_broadcasting_matches_a_loop():
    rng = np.random.default_rng(5)
    Ps = np.stack([random_spd(rng, 3) for _ in range(6)])
    es = rng.normal(size=(6, 3))
    looped = np.array([nees(es[i], Ps[i]) for i in range(6)])
    np.testing.assert_allclose(nees(es, Ps), looped)
    # one covariance for many errors, and one error against many covariances
    np.testing.assert_allclose(nees(es, Ps[0]), [nees(x, Ps[0]) for x in es])
    np.testing.assert_allclose(nees(es[0], Ps), [nees(es[0], p) for p in Ps])
    # (runs, time) leading axes, with one P or with one P per step
    e3 = rng.normal(size=(2, 6, 3))
    assert nees(e3, Ps[1]).shape == (2, 6)
    np.testing.assert_allclose(nees(e3, Ps[1])[1], [nees(x, Ps[1]) for x in e3[1]])
    np.testing.assert_allclose(nees(e3, Ps)[0], [nees(e3[0, t], Ps[t]) for t in range(6)])


def test_monitor_ring_buffer_matches_a_deque_reference():
    rng = np.random.default_rng(8)
    K = 7
    mon = NISMonitor(m=2, window=K)
    ref = deque(maxlen=K)
    for t in range(25):
        nu = rng.normal(size=2)
        r = mon.update(nu, S)
        ref.append(float(nu @ np.linalg.solve(S, nu)))
        assert r["windowed"] == pytest.approx(np.mean(ref))
        assert r["count"] == len(ref) and r["steps"] == t + 1
        assert r["full"] == (len(ref) == K)
    mon.reset()
    assert mon.count == 0 and np.isnan(mon.windowed)
    assert mon.update(NU, S)["windowed"] == pytest.approx(1.0514, abs=5e-5)


def _stream(rng, steps, S_true):
    L = np.linalg.cholesky(S_true)
    return rng.normal(size=(steps, S_true.shape[0])) @ L.T


def test_monitor_alarms_when_S_is_four_times_too_small():
    rng = np.random.default_rng(21)
    S_true = np.array([[2.0, 0.5], [0.5, 1.0]])
    mon = NISMonitor(m=2, window=100)
    alarms = [mon.update(nu, S_true / 4)["alarm"] for nu in _stream(rng, 300, S_true)]
    assert not any(alarms[:99])  # warming up: no verdict yet
    assert all(alarms[99:])
    assert mon.windowed == pytest.approx(8.0, rel=0.25)  # NIS scales with the 4x lie


def test_monitor_alarms_when_S_is_four_times_too_large():
    rng = np.random.default_rng(22)
    S_true = np.eye(2)
    mon = NISMonitor(m=2, window=100)
    alarms = [mon.update(nu, 4 * S_true)["alarm"] for nu in _stream(rng, 200, S_true)]
    assert all(alarms[99:])
    assert mon.windowed < mon.lo


def test_monitor_mostly_quiet_on_an_honest_stream():
    rng = np.random.default_rng(23)
    S_true = np.array([[2.0, 0.5], [0.5, 1.0]])
    mon = NISMonitor(m=2, window=100)
    alarms = np.array([mon.update(nu, S_true)["alarm"] for nu in _stream(rng, 3000, S_true)])
    # overlapping windows make alarms bursty, so only a loose bound: nominal rate is 5%
    assert alarms[99:].mean() < 0.15


def test_whiteness_flags_correlated_innovations_and_passes_white_ones():
    rng = np.random.default_rng(31)
    N = 800
    white = rng.normal(size=N)
    ar = np.empty(N)  # AR(1), phi = 0.6: what a too-small Q leaves in the innovations
    ar[0] = rng.normal()
    for t in range(1, N):
        ar[t] = 0.6 * ar[t - 1] + rng.normal()
    res = innovation_autocorrelation(np.column_stack([white, ar]), max_lag=10)
    assert res["acf"].shape == (10, 2)
    np.testing.assert_array_equal(res["lags"], np.arange(1, 11))
    assert res["bound"] == pytest.approx(1.96 / np.sqrt(N), rel=1e-3)
    assert res["white"].tolist() == [True, False]
    assert res["acf"][0, 1] == pytest.approx(0.6, abs=0.1)
    assert res["outside"][1] >= 1


def test_whiteness_false_alarm_rate_is_nominal():
    rng = np.random.default_rng(32)
    trials = 300
    x = rng.normal(size=(400, trials))
    res = innovation_autocorrelation(x, max_lag=10)
    flagged = int(np.count_nonzero(~res["white"]))
    assert binomial_ok(flagged, trials, 0.05)


def test_innovation_mean_detects_a_bias_channel():
    rng = np.random.default_rng(41)
    N = 400
    S_claim = np.array([[1.0, 0.2], [0.2, 0.5]])
    nu = _stream(rng, N, S_claim) + np.array([0.0, 0.3])  # a mis-mounted sensor in channel 1
    r = innovation_mean_test(nu, S_claim)
    assert r["method"] == "claimed"
    np.testing.assert_allclose(r["se"], np.sqrt(np.diag(S_claim) / N))
    assert r["biased"].tolist() == [False, True]
    # per-step S equal to the constant S gives the same answer
    r_steps = innovation_mean_test(nu, np.broadcast_to(S_claim, (N, 2, 2)))
    np.testing.assert_allclose(r_steps["z"], r["z"])


def test_innovation_mean_false_alarm_rate_is_nominal():
    rng = np.random.default_rng(42)
    trials, N = 2000, 50
    nu = rng.normal(size=(trials, N))
    flagged = sum(bool(innovation_mean_test(nu[i], [[1.0]])["biased"][0]) for i in range(trials))
    assert binomial_ok(flagged, trials, 0.05)


# ---------------------------------------------------------------- cross-checks with other libraries
def test_nees_agrees_with_filterpy():
    from filterpy.stats import NEES

    rng = np.random.default_rng(51)
    for n in (1, 2, 4):
        xs = rng.normal(size=(30, n))
        est = xs + rng.normal(scale=0.5, size=(30, n))
        ps = np.stack([random_spd(rng, n) for _ in range(30)])
        np.testing.assert_allclose(nees(xs - est, ps), NEES(xs, est, ps), rtol=1e-9)


def test_nis_agrees_with_a_filterpy_kalman_filter_and_has_measurement_dof():
    """Honest 2-D constant-velocity filter (n=4) with position fixes (m=2): NIS ~ chi2(2), NEES ~ chi2(4)."""
    from filterpy.common import Q_discrete_white_noise
    from filterpy.kalman import KalmanFilter
    from scipy.linalg import block_diag

    rng = np.random.default_rng(52)
    dt, q, r = 1.0, 0.05, 0.5
    kf = KalmanFilter(dim_x=4, dim_z=2)
    F1 = np.array([[1.0, dt], [0.0, 1.0]])
    kf.F = block_diag(F1, F1)
    kf.H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    kf.Q = block_diag(*[Q_discrete_white_noise(2, dt, q)] * 2)
    kf.R = r * np.eye(2)
    kf.P = np.eye(4)
    x = rng.multivariate_normal(np.zeros(4), kf.P)
    w, V = np.linalg.eigh(kf.Q)  # this Q is rank-deficient, so a symmetric square root, not Cholesky
    Lq = V * np.sqrt(np.clip(w, 0.0, None))
    nis_values, nees_values = [], []
    for _ in range(1500):
        x = kf.F @ x + Lq @ rng.normal(size=4)
        z = kf.H @ x + np.sqrt(r) * rng.normal(size=2)
        kf.predict()
        kf.update(z)
        value = nis(kf.y.ravel(), kf.S)  # filterpy keeps column vectors; lessonkit uses rows
        assert value == pytest.approx(kf.mahalanobis**2, rel=1e-9)
        nis_values.append(value)
        nees_values.append(nees(x - kf.x.ravel(), kf.P))
    N = len(nis_values)
    assert consistency_verdict(np.mean(nis_values), dof=2, runs=N, confidence=0.999) == "consistent"
    # NEES along one run is correlated in time (innovations are white, errors are not), so the
    # N-sample band would be too tight; judge the mean of 15 batch means with a t-interval instead
    batch_means = np.asarray(nees_values).reshape(15, -1).mean(axis=1)
    ci = stats.t.interval(0.999, 14, loc=batch_means.mean(), scale=stats.sem(batch_means))
    assert ci[0] < 4.0 < ci[1], (ci, np.mean(nis_values))
    assert not ci[0] < 2.0 < ci[1]  # and it is the state dimension, not the measurement's
    # the classic bug: judging NIS with the state's dimension reads as underconfident
    assert consistency_verdict(np.mean(nis_values), dof=4, runs=N) == "underconfident"


def test_chi2_band_agrees_with_scipy_directly():
    for dof in (1, 2, 3, 6):
        for runs in (1, 7, 100):
            for conf in (0.5, 0.9, 0.95, 0.99):
                a = 1 - conf
                want = stats.chi2.ppf([a / 2, 1 - a / 2], df=runs * dof) / runs
                np.testing.assert_allclose(chi2_band(dof, runs, conf), want, rtol=1e-12)
                # the averaged band is the band of a gamma with shape runs*dof/2 and scale 2/runs
                g = stats.gamma(runs * dof / 2, scale=2 / runs)
                np.testing.assert_allclose(chi2_band(dof, runs, conf), g.ppf([a / 2, 1 - a / 2]), rtol=1e-9)
    assert validation_gate(3, 0.95) == pytest.approx(stats.chi2.ppf(0.95, 3))


def test_adjugate_teaching_version_agrees_with_nees():
    assert nees_2x2_adjugate(E, P_DIAG) == pytest.approx(5.0)
    assert nees_2x2_adjugate(E, P_CORR) == pytest.approx(7.125)
    rng = np.random.default_rng(61)
    for _ in range(50):
        P = random_spd(rng, 2)
        e = rng.normal(size=2)
        assert nees_2x2_adjugate(e, P) == pytest.approx(nees(e, P), rel=1e-9)


def test_autocorrelation_agrees_with_statsmodels():
    from statsmodels.stats.diagnostic import acorr_ljungbox
    from statsmodels.tsa.stattools import acf

    rng = np.random.default_rng(71)
    x = rng.normal(size=(300, 3))
    x[:, 2] = np.convolve(rng.normal(size=302), [1.0, 0.7, 0.3], mode="valid")  # MA(2)
    res = innovation_autocorrelation(x, max_lag=12)
    lb_lags = [12]
    for j in range(3):
        np.testing.assert_allclose(res["acf"][:, j], acf(x[:, j], nlags=12, fft=False)[1:], rtol=1e-10, atol=1e-12)
        lb = acorr_ljungbox(x[:, j], lags=lb_lags)
        assert res["q_stat"][j] == pytest.approx(float(lb["lb_stat"].iloc[0]), rel=1e-10)
        assert res["p_value"][j] == pytest.approx(float(lb["lb_pvalue"].iloc[0]), rel=1e-8, abs=1e-300)
    assert not res["white"][2]


def test_sample_mean_test_agrees_with_scipy_ttest():
    rng = np.random.default_rng(81)
    x = rng.normal(loc=[0.0, 0.2], size=(60, 2))
    r = innovation_mean_test(x)
    assert r["method"] == "sample"
    ref = stats.ttest_1samp(x, 0.0, axis=0)
    np.testing.assert_allclose(r["z"], ref.statistic)
    np.testing.assert_allclose(r["p_value"], ref.pvalue)


def test_docstring_examples_run():
    result = doctest.testmod(consistency, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_public_names_resolve_from_package_root():
    for name in consistency.__all__:
        assert getattr(lessonkit, name) is getattr(consistency, name)


# ---------------------------------------------------------------- bad input
NOT_SYM = np.array([[1.0, 0.5], [0.1, 1.0]])
NOT_PD = np.array([[1.0, 2.0], [2.0, 1.0]])


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: nees([0.3, -0.4, 0.1], P_DIAG), "P"),          # mismatched n
        (lambda: nees(E, np.ones(2)), "P"),                      # not a matrix
        (lambda: nees(E, np.ones((2, 3))), "P"),                 # not square
        (lambda: nees(E, NOT_SYM), "P"),
        (lambda: nees(E, NOT_PD), "P"),
        (lambda: nees(E, np.zeros((2, 2))), "P"),                # singular
        (lambda: nees(E, [[np.nan, 0], [0, 1.0]]), "P"),
        (lambda: nees([np.nan, 0.0], P_DIAG), "e"),
        (lambda: nees([np.inf, 0.0], P_DIAG), "e"),
        (lambda: nees(0.5, [[0.25]]), "e"),                       # scalar: state axis missing
        (lambda: nees(np.zeros((3, 2)), np.stack([P_DIAG] * 4)), "P"),  # batch mismatch
        (lambda: nis([1.0, 2.0], [[1.0]]), "S"),
        (lambda: nis([1.0, np.nan], S), "nu"),
        (lambda: nis(NU[:, None], S), "nu"),                   # a filterpy-style column vector
        (lambda: nis(NU, NOT_SYM), "S"),
        (lambda: nis(NU, NOT_PD), "S"),
        (lambda: nees_2x2_adjugate([1.0, 2.0, 3.0], P_DIAG), "e"),
        (lambda: nees_2x2_adjugate(E, np.eye(3)), "P"),
        (lambda: nees_2x2_adjugate(E, NOT_PD), "P"),
        (lambda: chi2_band(0), "dof"),
        (lambda: chi2_band(2.5), "dof"),
        (lambda: chi2_band("2"), "dof"),
        (lambda: chi2_band(2, runs=0), "runs"),
        (lambda: chi2_band(2, runs=1.5), "runs"),
        (lambda: chi2_band(2, confidence=1.0), "confidence"),
        (lambda: chi2_band(2, confidence=0.0), "confidence"),
        (lambda: chi2_band(2, confidence=np.nan), "confidence"),
        (lambda: bounds_sheet(2, run_counts=[10, 0]), "run_counts"),
        (lambda: bounds_sheet(2, run_counts=[]), "run_counts"),
        (lambda: bounds_sheet(2, run_counts=5), "run_counts"),
        (lambda: bounds_sheet(0), "dof"),
        (lambda: validation_gate(0), "dof"),
        (lambda: validation_gate(2, p=1.5), "p"),
        (lambda: consistency_verdict(-1.0, 2, 10), "average"),
        (lambda: consistency_verdict(np.nan, 2, 10), "average"),
        (lambda: consistency_verdict(2.0, 2, 0), "runs"),
        (lambda: consistency_verdict(2.0, 1.5, 10), "dof"),
        (lambda: NISMonitor(m=0), "m"),
        (lambda: NISMonitor(m=2, window=0), "window"),
        (lambda: NISMonitor(m=2, window=2.5), "window"),
        (lambda: NISMonitor(m=2, confidence=2.0), "confidence"),
        (lambda: NISMonitor(m=2).update([1.0, 2.0, 3.0], S), "nu"),
        (lambda: NISMonitor(m=2).update(NU, np.eye(3)), "S"),
        (lambda: NISMonitor(m=2).update(NU, np.stack([S, S])), "S"),
        (lambda: NISMonitor(m=2).update(NU, NOT_SYM), "S"),
        (lambda: innovation_autocorrelation(np.zeros((10, 2, 2)), 3), "innovations"),
        (lambda: innovation_autocorrelation(np.ones((10, 1)), 3), "innovations"),
        (lambda: innovation_autocorrelation([1.0], 1), "innovations"),
        (lambda: innovation_autocorrelation([1.0, np.nan, 2.0], 1), "innovations"),
        (lambda: innovation_autocorrelation(np.arange(10.0), 0), "max_lag"),
        (lambda: innovation_autocorrelation(np.arange(10.0), 10), "max_lag"),
        (lambda: innovation_autocorrelation(np.arange(10.0), 3, confidence=1.0), "confidence"),
        (lambda: innovation_mean_test(np.ones((10, 2)), np.eye(3)), "S"),
        (lambda: innovation_mean_test(np.ones((10, 2)), np.stack([np.eye(2)] * 9)), "S"),
        (lambda: innovation_mean_test(np.ones((10, 2)), NOT_PD), "S"),
        (lambda: innovation_mean_test(np.ones((10, 2))), "innovations"),   # constant, no S
        (lambda: innovation_mean_test(np.arange(10.0), [[1.0]], confidence=0.0), "confidence"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(name + ":"), str(info.value)


@settings(max_examples=50, deadline=None)
@given(st.one_of(st.integers(-10**6, 0), st.floats(0.01, 50).filter(lambda v: v != int(v))))
def test_dof_must_be_a_positive_integer(dof):
    for call in (lambda: chi2_band(dof), lambda: validation_gate(dof), lambda: NISMonitor(m=dof)):
        with pytest.raises(ValueError, match="^(dof|m):"):
            call()


@settings(max_examples=50, deadline=None)
@given(st.one_of(st.floats(max_value=0.0), st.floats(min_value=1.0), st.just(float("nan"))))
def test_confidence_outside_unit_interval_is_rejected(conf):
    with pytest.raises(ValueError, match="^confidence:"):
        chi2_band(2, runs=10, confidence=conf)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 4), st.floats(0.05, 5.0), st.integers(0, 2**32 - 1))
def test_asymmetric_or_indefinite_covariance_is_rejected(n, delta, seed):
    rng = np.random.default_rng(seed)
    P = random_spd(rng, n)
    asym = P.copy()
    asym[0, 1] += delta
    with pytest.raises(ValueError, match="^P: expected a symmetric"):
        nees(np.ones(n), asym)
    v = rng.normal(size=n)
    v /= np.linalg.norm(v)
    lam_max = np.linalg.eigvalsh(P).max()
    indefinite = P - (lam_max + delta) * np.outer(v, v)  # pushes one direction negative
    with pytest.raises(ValueError, match="^S: expected a positive definite"):
        nis(np.ones(n), indefinite)


def test_time_average_band_pools_runs_and_steps():
    """Chapter 8's white NIS, 50 runs x 350 steps: the time average's band is [1.970, 2.030], far
    narrower than one step's 50-run band [1.48, 2.59]; tau = T reduces it to one step's band."""
    from lessonkit.consistency import time_average_band
    lo, hi = time_average_band(2, runs=50, steps=350)
    assert (round(lo, 3), round(hi, 3)) == (1.970, 2.030)
    np.testing.assert_allclose(time_average_band(2, runs=50, steps=350, tau=350), chi2_band(2, runs=50))
    # a Monte Carlo check of the white case: 2000 campaigns' time averages
    rng = np.random.default_rng(3)
    avgs = rng.chisquare(2, size=(2000, 50 * 350)).mean(axis=1)
    inside = np.mean((avgs >= lo) & (avgs <= hi))
    assert 0.93 < inside < 0.97
    with pytest.raises(ValueError, match="tau"):
        time_average_band(2, 50, 350, tau=0.5)
    with pytest.raises(ValueError, match="steps"):
        time_average_band(2, 50, 0)
