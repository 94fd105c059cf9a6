"""run_filter_campaign: any filter, local processes or a Dask cluster, in memory or streamed."""
from __future__ import annotations

import os
import signal
import socket
import time

import numpy as np
import pytest

import lessonkit as lk
from lessonkit import sim
from lessonkit.campaign import HarnessOptions, StreamedCampaign, paired_filter_campaigns, run_filter_campaign

CV = sim.cv_scenario(steps=25, dt=1.0, q=0.1, r=1.0)
RB = sim.range_bearing_scenario(steps=30)


@pytest.fixture(scope="module")
def kf_campaign():
    return run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11)


# ---------------------------------------------------------------- the worked case: filterpy's KalmanFilter
def test_filterpy_kalman_filter_reproduces_the_batched_filter(kf_campaign):
    """Same truth and measurements through lessonkit's batched filter (run_campaign's engine): same NEES/NIS."""
    m = CV.model
    ref = lk.batch_filter(kf_campaign.measurements, m.F, m.H, m.Q, m.R, CV.x0, CV.P0, truth=kf_campaign.truth)
    np.testing.assert_allclose(kf_campaign.nees, ref.nees, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(kf_campaign.nis, ref.nis, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(kf_campaign.estimates, ref.estimates, rtol=1e-9, atol=1e-9)
    assert kf_campaign.nees.shape == (60, 25) and kf_campaign.innovations.shape == (60, 25, 2)


def test_result_is_a_campaign_result_the_chapter_tools_accept(kf_campaign):
    assert isinstance(kf_campaign, lk.CampaignResult)
    assert kf_campaign.verdict("nees") == "consistent" and kf_campaign.verdict("nis") == "consistent"
    band = kf_campaign.rmse_band(axes=sim.POSITION_AXES)
    assert band.median.shape == (25,)
    assert kf_campaign.config["runs"] == 60 and kf_campaign.config["seed"] == 11


@pytest.mark.calibration
def test_the_truth_starts_from_the_true_initial_uncertainty():
    """Initial truths scatter as N(x0, P0): the honest filter's P0 claims exactly that spread.

    A run's first truth is the first draw of its generator, whatever the number of steps (the scenario
    draws x_0 before anything else), so the 2000 starts are those of CV's campaign with one step per
    run instead of 25: the same numbers for a twenty-fifth of the filtering (checked on 20 runs)."""
    one = sim.cv_scenario(steps=1, dt=1.0, q=0.1, r=1.0)
    assert np.array_equal(one.x0, CV.x0) and np.array_equal(one.P0, CV.P0)
    res = run_filter_campaign(one.make_kalman_filter, one, runs=2000, seed=5)
    start = res.truth[:, 0]
    full = run_filter_campaign(CV.make_kalman_filter, CV, runs=20, seed=5)
    np.testing.assert_array_equal(full.truth[:, 0], start[:20])
    np.testing.assert_allclose(start.mean(axis=0), CV.x0, atol=0.15)
    np.testing.assert_allclose(np.cov(start.T), CV.P0, atol=0.35)


# ---------------------------------------------------------------- seeds, workers, chunks
def test_results_do_not_depend_on_the_number_of_processes(kf_campaign):
    two = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, jobs=2)
    for key in ("truth", "measurements", "estimates", "P", "nees", "nis"):
        np.testing.assert_array_equal(getattr(two, key), getattr(kf_campaign, key), err_msg=key)


def test_each_run_has_its_own_seed_whatever_the_chunking(kf_campaign):
    small = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, options=HarnessOptions(chunk_size=7))
    np.testing.assert_array_equal(small.nees, kf_campaign.nees)
    other = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=12)
    assert not np.array_equal(other.truth, kf_campaign.truth)


def test_paired_filters_see_identical_draws_and_the_overconfident_one_is_caught():
    out = paired_filter_campaigns({"honest": CV.make_kalman_filter, "trusting": lambda: CV.make_kalman_filter(r=0.1)},
                                  CV, runs=80, seed=3)
    assert np.array_equal(out["honest"].truth, out["trusting"].truth)
    assert np.array_equal(out["honest"].measurements, out["trusting"].measurements)
    assert out["honest"].verdict("nees") == "consistent" and out["trusting"].verdict("nees") == "overconfident"
    a = run_filter_campaign(CV.make_kalman_filter, CV, 80, 3)
    b = run_filter_campaign(lambda: CV.make_kalman_filter(r=0.1), CV, 80, 3)
    np.testing.assert_array_equal(a.nees, out["honest"].nees)
    np.testing.assert_array_equal(b.nees, out["trusting"].nees)


# ---------------------------------------------------------------- other filters
def test_ekf_on_the_range_bearing_scenario_end_to_end():
    res = run_filter_campaign(RB.make_ekf, RB, runs=80, seed=4, options=HarnessOptions(update_kwargs=RB.ekf_hooks()))
    assert res.nees.shape == (80, 30) and np.all(np.isfinite(res.nees)) and np.all(np.isfinite(res.nis))
    assert 2.0 < res.nees.mean() < 8.0            # four states; the early linearisation pushes it up a little
    with pytest.raises(ValueError, match="update_kwargs: filterpy's ExtendedKalmanFilter"):
        run_filter_campaign(RB.make_ekf, RB, runs=2, seed=0)


def test_ukf_campaign_end_to_end_agrees_with_the_ekf_on_the_same_draws():
    out = paired_filter_campaigns({"ekf": RB.make_ekf, "ukf": RB.make_ukf}, RB, runs=60, seed=4,
                                  options=HarnessOptions(update_kwargs={"ekf": RB.ekf_hooks()}))
    ekf, ukf = out["ekf"], out["ukf"]
    assert np.array_equal(ekf.truth, ukf.truth)
    assert ukf.verdict("nis") == "consistent"
    e_rmse = np.sqrt(np.mean(np.sum(ekf.errors[:, -1][:, list(sim.POSITION_AXES)] ** 2, axis=-1)))
    u_rmse = np.sqrt(np.mean(np.sum(ukf.errors[:, -1][:, list(sim.POSITION_AXES)] ** 2, axis=-1)))
    assert 0.5 < u_rmse / e_rmse < 2.0


class PlainFilter:
    """A filter of the reader's own: a scalar-gain position smoother with an honest-looking P, no innovations."""

    def __init__(self):
        self.x = CV.x0.copy()
        self.P = CV.P0.copy()

    def predict(self):
        self.x = CV.model.F @ self.x
        self.P = CV.model.F @ self.P @ CV.model.F.T + CV.model.Q

    def update(self, z):
        H, R = CV.model.H, CV.model.R
        K = self.P @ H.T @ np.linalg.inv(H @ self.P @ H.T + R)
        self.x = self.x + K @ (z - H @ self.x)
        self.P = (np.eye(4) - K @ H) @ self.P


def test_any_object_with_predict_update_x_and_P_works():
    res = run_filter_campaign(PlainFilter, CV, runs=40, seed=2)
    assert res.nis is None and res.innovations is None          # it exposes no innovations
    assert res.verdict("nees") == "consistent"
    s = res.summary()
    assert s.nis is None and s.nis_verdict is None and s.nees_verdict == res.verdict("nees")
    with pytest.raises(ValueError, match="^statistic: 'nis' needs a filter that exposes"):
        res.verdict("nis")


# ---------------------------------------------------------------- streaming
def test_streamed_summaries_equal_the_in_memory_ones(kf_campaign):
    s = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, stream=True,
                            options=HarnessOptions(rmse_axes=sim.POSITION_AXES))
    assert isinstance(s, StreamedCampaign) and s.runs == 60 and s.n == 4 and s.m == 2
    r = kf_campaign
    np.testing.assert_allclose(s.nees_mean, r.nees.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(s.nis_mean, r.nis.mean(axis=0), rtol=1e-12)
    pos = list(sim.POSITION_AXES)
    np.testing.assert_allclose(s.rmse, np.sqrt(np.mean(np.sum(r.errors[..., pos] ** 2, axis=-1), axis=0)), rtol=1e-12)
    np.testing.assert_allclose(s.rmse_per_axis, np.sqrt(np.mean(r.errors**2, axis=0)), rtol=1e-12)
    for t in (0, 12, 24):
        np.testing.assert_allclose(s.empirical_covariance[t], np.cov(r.errors[:, t].T), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(s.predicted_covariance[t], r.P[:, t].mean(axis=0), rtol=1e-12)
    from scipy import stats
    np.testing.assert_allclose(s.nees_coverage, np.mean(r.nees <= stats.chi2.ppf(0.95, 4), axis=0))
    assert s.nees_hist.sum(axis=1).tolist() == [60] * 25
    assert s.band("nees") == pytest.approx(lk.chi2_band(4, runs=60))


def test_streamed_sums_do_not_depend_on_the_number_of_processes():
    one = run_filter_campaign(CV.make_kalman_filter, CV, runs=90, seed=8, stream=True)
    two = run_filter_campaign(CV.make_kalman_filter, CV, runs=90, seed=8, stream=True, jobs=2)
    np.testing.assert_array_equal(one.nees_mean, two.nees_mean)
    np.testing.assert_array_equal(one.empirical_covariance, two.empirical_covariance)


# ---------------------------------------------------------------- bad input
def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("kwargs, error, match", [
    ({"scenario": 3}, ValueError, "scenario: expected a callable"),
    ({"scenario": lambda rng: np.zeros((3, 4))}, ValueError, r"scenario: expected scenario\(rng\) to return"),
    ({"scenario": lambda rng: (np.zeros((3, 4)), np.zeros((4, 2)))}, ValueError, "scenario: truth has 3 steps"),
    ({"make_filter": lambda: object()}, ValueError, r"make_filter: the filter must have a predict\(\)"),
    ({"make_filter": 5}, ValueError, "make_filter: expected a callable"),
    ({"runs": 0}, ValueError, "runs: expected an integer >= 1"),
    ({"jobs": 0}, ValueError, "jobs: expected an integer >= 1"),
    ({"options": {"chunk_size": 2}}, ValueError, "options: expected a lessonkit.HarnessOptions"),
    ({"stream": "yes"}, ValueError, "stream: expected True or False"),
    ({"client": 42}, ValueError, "client: expected a distributed.Client"),
    ({"jobs": 2, "client": "tcp://127.0.0.1:1"}, ValueError, "jobs: pass either jobs"),
    ({"options": HarnessOptions(rmse_axes=(7,)), "stream": True}, ValueError, r"rmse_axes: expected indices in \[0, 4\)"),
])
def test_bad_input_names_the_argument(kwargs, error, match):
    args = {"make_filter": CV.make_kalman_filter, "scenario": CV, "runs": 4, "seed": 0}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        run_filter_campaign(**args)


def test_a_closed_scheduler_port_gives_a_clear_error():
    address = f"tcp://127.0.0.1:{_free_port()}"          # nothing listens there
    with pytest.raises(ConnectionError, match="client: cannot reach a Dask scheduler at 'tcp://127.0.0.1:"):
        run_filter_campaign(CV.make_kalman_filter, CV, runs=4, seed=0, client=address)


# ---------------------------------------------------------------- Dask
@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    # the scheduler's HTTP server on a free loopback port, not 8787 (see tests/grading/test_cluster.py)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                       dashboard_address="127.0.0.1:0", processes=True, silence_logs=50)
    assert cluster.dashboard_link.startswith("http://127.0.0.1:"), cluster.dashboard_link
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_dask_cluster_gives_the_numbers_of_local_processes(dask_cluster, kf_campaign):
    res = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, client=dask_cluster)
    np.testing.assert_array_equal(res.nees, kf_campaign.nees)
    np.testing.assert_array_equal(res.nis, kf_campaign.nis)
    addr = dask_cluster.scheduler.address
    by_address = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, client=addr, stream=True)
    np.testing.assert_allclose(by_address.nees_mean, kf_campaign.nees.mean(axis=0), rtol=1e-12)


class SlowScenario:
    """The CV scenario, slowed so that a worker can be killed while chunks are running."""

    def __call__(self, rng):
        time.sleep(0.025)
        return CV(rng)


def test_a_worker_killed_mid_campaign_costs_only_its_chunk(dask_cluster):
    scen = SlowScenario()
    # the slowed scenario only sleeps before CV's draws: the reference needs no sleep
    ref = run_filter_campaign(CV.make_kalman_filter, CV, runs=160, seed=21, options=HarnessOptions(chunk_size=4))
    pids = dask_cluster.run(os.getpid)
    import threading

    def kill_one():
        time.sleep(0.6)
        os.kill(next(iter(pids.values())), signal.SIGKILL)

    killer = threading.Thread(target=kill_one)
    killer.start()
    t0 = time.monotonic()
    res = run_filter_campaign(CV.make_kalman_filter, scen, runs=160, seed=21, client=dask_cluster,
                              options=HarnessOptions(chunk_size=4))
    killer.join()
    assert time.monotonic() - t0 > 0.6, "the campaign finished before the worker was killed"
    np.testing.assert_array_equal(res.nees, ref.nees)             # every run is there, computed once more
    assert set(dask_cluster.run(os.getpid).values()) != set(pids.values())   # one worker really died


def test_results_are_folded_in_chunk_order_whatever_order_they_arrive_in():
    from lessonkit.harness import _InOrder

    seen = []
    order = _InOrder(seen.append, None)
    for i in (2, 0, 3, 1, 4):
        order.put(i, f"chunk {i}")
    assert seen == [f"chunk {i}" for i in range(5)] and order.early == {}


def test_run_r_is_child_r_of_the_campaign_seed():
    """Seeds are built per run in the worker (no list of children is held) and equal SeedSequence.spawn's."""
    res = run_filter_campaign(CV.make_kalman_filter, CV, runs=5, seed=9)
    child = np.random.SeedSequence(9).spawn(5)[3]
    truth, z = CV(np.random.default_rng(child))
    np.testing.assert_array_equal(res.truth[3], truth)
    np.testing.assert_array_equal(res.measurements[3], z)


# ---------------------------------------------------------------- a filter that breaks down (issue 23)
class BreaksAt:
    """The CV Kalman filter of the tests, whose state goes bad from one step on in one run."""

    runs_built = 0

    def __init__(self, step, how, run=1):
        self.step, self.how, self.k = step, how, 0
        self.kf = CV.make_kalman_filter()
        self.bad = BreaksAt.runs_built % 1000 == run
        BreaksAt.runs_built += 1

    @property
    def x(self):
        return self.kf.x

    @property
    def P(self):
        P = self.kf.P
        if self.bad and self.k >= self.step:
            if self.how == "nan":
                P = np.full_like(P, np.nan)
            elif self.how == "indefinite":
                P = P.copy()
                P[0, 0] = -P[0, 0]
            elif self.how == "asymmetric":
                P = P.copy()
                P[0, 1] += 5.0
        return P

    def predict(self):
        self.kf.predict()

    def update(self, z):
        self.kf.update(z)
        self.k += 1


@pytest.mark.parametrize("how, what", [
    ("nan", "covariance P turned non-finite"),
    ("indefinite", "covariance P is not positive definite"),
    ("asymmetric", "covariance P is not symmetric"),
])
def test_a_breaking_filter_is_named_by_run_and_step(how, what):
    """Before: a NaN P at step 40 gave NaN NEES for the rest of the run and verdict('nees') said consistent;
    an indefinite P raised a bare LinAlgError. Now the campaign stops and says where."""
    BreaksAt.runs_built = 0
    make = lambda: BreaksAt(step=12, how=how, run=3)          # noqa: E731 - the 4th filter built is run 2 (run 0 is probed first)
    with pytest.raises(ValueError, match=rf"^make_filter: run 2, step 11: the filter's {what}"):
        run_filter_campaign(make, CV, runs=6, seed=0)


class NaNState:
    def __init__(self):
        self.x, self.P = CV.x0.copy(), CV.P0.copy()

    def predict(self):
        self.x = self.x * np.nan

    def update(self, z):
        pass


def test_a_nan_state_is_named_too_and_streaming_stops_the_same_way():
    with pytest.raises(ValueError, match=r"^make_filter: run 0, step 1: the filter's state x turned non-finite"):
        run_filter_campaign(NaNState, CV, runs=3, seed=0)
    with pytest.raises(ValueError, match=r"^make_filter: run 0, step 1: the filter's state x"):
        run_filter_campaign(NaNState, CV, runs=3, seed=0, stream=True)


class SingularUpdate(PlainFilter):
    def update(self, z):
        raise np.linalg.LinAlgError("Singular matrix")


def test_a_linalg_error_inside_the_filter_names_run_and_step():
    with pytest.raises(ValueError, match=r"^make_filter: run 0, step 0: the filter's update failed \(Singular matrix\)"):
        run_filter_campaign(SingularUpdate, CV, runs=2, seed=0)


# ---------------------------------------------------------------- streamed verdicts equal the in-memory ones
def test_streamed_verdict_equals_the_in_memory_verdict(kf_campaign):
    s = run_filter_campaign(CV.make_kalman_filter, CV, runs=60, seed=11, stream=True,
                            options=HarnessOptions(chunk_size=7))
    r = kf_campaign
    for stat in ("nees", "nis"):
        for start in (0, 5):
            assert s.verdict(stat, start=start) == r.verdict(stat, start=start)
            assert s.time_averaged(stat, start) == pytest.approx(r.time_averaged(stat, start), rel=1e-12)
            assert s.integrated_autocorrelation(stat, start) == pytest.approx(
                r.integrated_autocorrelation(stat, start), rel=1e-9)
            np.testing.assert_allclose(s.time_average_band(stat, start=start), r.time_average_band(stat, start=start),
                                       rtol=1e-9)
            np.testing.assert_array_equal(s.verdict(stat, start=start, per_step=True),
                                          r.verdict(stat, start=start, per_step=True))
    over = paired_filter_campaigns({"trusting": lambda: CV.make_kalman_filter(r=0.1)}, CV, 60, 11, stream=True)
    assert over["trusting"].verdict("nees") == "overconfident"


def test_streamed_verdict_with_missing_measurements_and_without_innovations():
    def gappy(rng):
        truth, z = CV(rng)
        z = z.copy()
        z[rng.random(len(z)) < 0.3] = np.nan
        return truth, z

    r = run_filter_campaign(CV.make_kalman_filter, gappy, runs=40, seed=3)
    s = run_filter_campaign(CV.make_kalman_filter, gappy, runs=40, seed=3, stream=True)
    assert s.verdict("nis") == r.verdict("nis")
    np.testing.assert_allclose(s.time_average_band("nis"), r.time_average_band("nis"), rtol=1e-9)
    np.testing.assert_array_equal(s.verdict("nis", per_step=True), r.verdict("nis", per_step=True))
    plain = run_filter_campaign(PlainFilter, CV, runs=10, seed=2, stream=True)
    assert plain.verdict("nees") in ("consistent", "overconfident", "underconfident")
    with pytest.raises(ValueError, match="^statistic: 'nis' needs a filter that exposes"):
        plain.verdict("nis")


# ---------------------------------------------------------------- the engineer's install: numpy + scipy only
BLOCKED = ("filterpy", "statsmodels", "matplotlib", "cloudpickle", "dask", "distributed", "tqdm", "pandas",
           "IPython", "ipywidgets", "anywidget", "myst_nb", "rosbags")


def test_a_campaign_runs_with_numpy_and_scipy_only():
    """``import lessonkit``, run_campaign and run_filter_campaign with a plain object filter (also with
    two processes, through the standard pickle) import none of the course, cluster or check packages."""
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent(f"""
        import sys
        BLOCKED = {BLOCKED!r}

        class Blocker:
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in BLOCKED:
                    raise ImportError(f"blocked for this test: {{name}}")
                return None

        sys.meta_path.insert(0, Blocker())
        import numpy as np
        import lessonkit as lk
        from tests.core.lean_filter import LeanFilter, lean_scenario

        res = lk.run_campaign(20, 15, 1)
        assert res.verdict("nees") in ("consistent", "overconfident", "underconfident")
        a = lk.run_filter_campaign(LeanFilter, lean_scenario, 6, 1)
        b = lk.run_filter_campaign(LeanFilter, lean_scenario, 6, 1, jobs=2)
        assert np.array_equal(a.nees, b.nees)
        s = lk.run_filter_campaign(LeanFilter, lean_scenario, 6, 1, stream=True)
        assert s.verdict("nees") == a.verdict("nees")
        try:
            lk.run_filter_campaign(LeanFilter, lambda rng: lean_scenario(rng), 4, 1, jobs=2)
        except ValueError as exc:
            assert "pip install 'lessonkit[cluster]'" in str(exc), exc
        else:
            raise AssertionError("a lambda cannot go through the standard pickle")
        loaded = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
        print("LOADED", loaded)
    """)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "LOADED []" in out.stdout, out.stdout
