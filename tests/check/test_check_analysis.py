"""Analysis: association and accuracy agree with evo; NEES blocks, time correlation and verdicts behave."""
import copy

import numpy as np
import pytest
from scipy import stats
from scipy.spatial.transform import Rotation

from lessonkit.check import analysis as A
from lessonkit.check import association as As
from lessonkit.check import stats as St
from lessonkit.check.readers import CheckError, clean, read_track
from lessonkit.check.synth import simulated_logs
from lessonkit.check.track import Track

evo = pytest.importorskip("evo")
from evo.core import metrics, sync  # noqa: E402 - after the importorskip that skips without evo
from evo.core.metrics import PoseRelation, Unit  # noqa: E402 - after the importorskip that skips without evo
from evo.tools import file_interface  # noqa: E402 - after the importorskip that skips without evo


# ---------------------------------------------------------------- association
@pytest.mark.parametrize("seed", range(5))
def test_association_matches_evo(seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 10, 300))
    b = np.unique(np.round(np.sort(rng.uniform(-1, 11, 500)), 3))
    for tmax in (0.0, 0.005, 0.01, 0.05):
        ia, ib = As.associate(a, b, tmax)
        # evo iterates over the shorter list (here a)
        ea, eb = sync.matching_time_indices(a, b, tmax)
        assert ia.tolist() == ea and ib.tolist() == eb


def test_association_with_the_longer_list_first():
    a = np.arange(0, 10, 0.01)
    b = np.arange(0.003, 10, 0.1)
    ia, ib = As.associate(a, b, 0.01)
    eb, ea = sync.matching_time_indices(b, a, 0.01)
    assert ia.tolist() == ea and ib.tolist() == eb and len(ib) == len(b)


# ---------------------------------------------------------------- accuracy against evo on the same files
def _evo_pair(gt_file, est_file, align, tmax=0.01):
    ref = file_interface.read_tum_trajectory_file(str(gt_file))
    est = file_interface.read_tum_trajectory_file(str(est_file))
    ref, est = sync.associate_trajectories(ref, est, max_diff=tmax)
    est = copy.deepcopy(est)
    if align in ("se", "sim"):
        est.align(ref, correct_scale=(align == "sim"))
    elif align == "first":
        est.align_origin(ref)
    ape = metrics.APE(PoseRelation.translation_part)
    ape.process_data((ref, est))
    rpe = metrics.RPE(PoseRelation.translation_part, delta=1, delta_unit=Unit.frames, all_pairs=False)
    rpe.process_data((ref, est))
    return ape.get_statistic(metrics.StatisticsType.rmse), rpe.get_statistic(metrics.StatisticsType.rmse)


@pytest.mark.parametrize("align", ["none", "first", "se", "sim"])
def test_ate_and_rpe_agree_with_evo_on_the_same_files(tmp_path, align):
    T, E = simulated_logs("r_small", seed=2)
    # put the estimate in another frame (and scale) so that alignment has work to do
    R = Rotation.from_euler("z", 0.7)
    E.p = 1.3 * R.apply(E.p) + [4.0, -2.0, 0.0]
    E.q = (R * Rotation.from_quat(E.q)).as_quat()
    E.t = E.t + 0.004                     # stamps off by 4 ms: association has work to do too
    from lessonkit.check.synth import write_tum
    write_tum(tmp_path / "gt.tum", T)
    write_tum(tmp_path / "est.tum", E)
    truth = clean(read_track(tmp_path / "gt.tum"), "truth")
    est = clean(read_track(tmp_path / "est.tum"), "estimate")
    res = A.analyse_pair(truth, est, align_mode=align)
    ate, rpe = _evo_pair(tmp_path / "gt.tum", tmp_path / "est.tum", align)
    assert res.summary["accuracy"]["ate_rmse_m"] == pytest.approx(ate, abs=1e-6)
    assert res.summary["accuracy"]["rpe_rmse_m"] == pytest.approx(rpe, abs=1e-6)
    if align == "sim":
        assert res.summary["alignment"]["scale"] == pytest.approx(1 / 1.3, rel=1e-3)


# ---------------------------------------------------------------- covariance rotated with the estimate
def test_nees_is_invariant_when_the_estimate_lives_in_a_rotated_frame():
    T, E = simulated_logs("honest", seed=3)
    base = A.analyse_pair(T, E, align_mode="se")
    R = Rotation.from_euler("z", -1.1)
    Rm = R.inv().as_matrix()
    E2 = E.take(np.arange(len(E)))
    E2.p = R.inv().apply(E.p) + [10.0, 3.0, 0.0]
    E2.q = (R.inv() * Rotation.from_quat(E.q)).as_quat()
    J = np.zeros((6, 6))
    J[:3, :3] = J[3:, 3:] = Rm
    E2.cov = J @ E.cov @ J.T           # the covariance expressed in the rotated frame
    moved = A.analyse_pair(T, E2, align_mode="se")
    for block in ("position", "orientation", "pose"):
        np.testing.assert_allclose(moved.nees[block][0], base.nees[block][0], rtol=1e-6, atol=1e-9)


def test_planar_blocks_have_the_right_dof():
    T, E = simulated_logs("honest", seed=3)
    res = A.analyse_pair(T, E)
    assert res.planar
    assert {b: v[1] for b, v in res.nees.items()} == {"position": 2, "orientation": 1, "pose": 3}
    forced = A.analyse_pair(T, E, dims="3d")
    assert {b: v[1] for b, v in forced.nees.items()} == {"position": 3, "orientation": 3, "pose": 6}


def test_nees_block_equals_the_library_nees():
    from lessonkit import nees
    T, E = simulated_logs("honest", seed=4)
    res = A.analyse_pair(T, E, align_mode="none")
    e = T.p[:, :2] - E.p[:, :2]
    np.testing.assert_allclose(res.nees["position"][0], nees(e, E.cov[:, :2, :2]), rtol=1e-12)


# ---------------------------------------------------------------- time correlation
@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_integrated_autocorrelation_time_of_an_ar1(phi):
    rng = np.random.default_rng(1)
    n = 200_000
    w = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = w[0]
    for k in range(1, n):
        x[k] = phi * x[k - 1] + w[k]
    assert St.integrated_autocorrelation_time(x) == pytest.approx((1 + phi) / (1 - phi), rel=0.08)


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_nees_autocorrelation_time_of_an_ar1_error(phi):
    """w an AR(1) with coefficient phi: q = w^2 has rho_k = phi^(2k), so tau = (1 + phi^2) / (1 - phi^2)."""
    rng = np.random.default_rng(2)
    n = 100_000
    e = rng.standard_normal(n) * np.sqrt(1 - phi**2)
    w = np.empty(n)
    w[0] = rng.standard_normal()
    for k in range(1, n):
        w[k] = phi * w[k - 1] + e[k]
    tau, order = St.nees_autocorrelation_time(w)
    assert tau == pytest.approx((1 + phi**2) / (1 - phi**2), rel=0.05)
    assert order == (0 if phi == 0 else 1)
    # the same answer, within the same tolerance, from the sample autocorrelation of q = w^2 (long series)
    assert St.integrated_autocorrelation_time(w**2) == pytest.approx((1 + phi**2) / (1 - phi**2), rel=0.1)


def test_nees_autocorrelation_time_of_a_two_dimensional_var1():
    """w_t = Phi w_{t-1} + e_t: Gamma_k = Phi^k Gamma_0, tau = 1 + 2 sum ||Phi^k Gamma_0||_F^2 / ||Gamma_0||_F^2."""
    from scipy.linalg import solve_discrete_lyapunov
    Phi = np.array([[0.8, 0.15], [-0.1, 0.5]])
    rng = np.random.default_rng(3)
    n = 100_000
    w = np.zeros((n, 2))
    e = rng.standard_normal((n, 2))
    for k in range(1, n):
        w[k] = Phi @ w[k - 1] + e[k]
    G0 = solve_discrete_lyapunov(Phi, np.eye(2))
    expected = 1 + 2 * sum(np.sum((np.linalg.matrix_power(Phi, k) @ G0) ** 2) for k in range(1, 200)) / np.sum(G0**2)
    assert St.nees_autocorrelation_time(w)[0] == pytest.approx(expected, rel=0.05)


def _flags(honesty, seeds, blocks=("position", "orientation"), steps=600, nis=None, runs=None):
    out = {b: [] for b in blocks}
    for seed in seeds:
        T, E = simulated_logs(honesty, seed=seed, steps=steps)
        cons = A.analyse_pair(T, E, align_mode="none").summary["consistency"]
        for b in blocks:
            out[b].append(cons[b])
        st_nis = A.nis_stats(E)
        if nis is not None:
            nis.append(st_nis)
        if runs is not None:  # every block of the run, as the command line judges it
            runs.append(A.run_verdict({**cons, "NIS": st_nis}))
    return out


def test_the_p_value_and_the_band_give_the_same_verdict():
    rng = np.random.default_rng(7)
    for _ in range(300):
        dof, n_eff = int(rng.integers(1, 7)), float(rng.uniform(1, 400))
        band = St._band(dof, n_eff, 0.95)
        mean = float(rng.uniform(0.3 * band[0], 1.5 * band[1]))
        outside = St._verdict(mean, band) != "consistent"
        assert (St._p_value(mean, dof, n_eff) < 0.05) == outside, (dof, n_eff, mean, band)


def test_run_verdict_holm():
    v = {"position": {"verdict": "overconfident", "p_value": 0.03},
         "orientation": {"verdict": "consistent", "p_value": 0.6},
         "pose": {"verdict": "consistent", "p_value": 0.2}}
    rv = A.run_verdict(v)          # 0.03 * 3 > 0.05: one marginal block is not enough against three tests
    assert rv["verdict"] == "consistent" and rv["tests"] == 3 and rv["rejected"] == []
    v["position"]["p_value"] = 0.001
    assert A.run_verdict(v)["verdict"] == "overconfident"
    v["orientation"] = {"verdict": "underconfident", "p_value": 0.004}
    rv = A.run_verdict(v)
    assert rv["verdict"] == "inconsistent" and set(rv["rejected"]) == {"position", "orientation"}
    assert A.run_verdict({"consistency": {"verdict": "not assessed"}})["verdict"] == "not assessed"


@pytest.mark.calibration
def test_the_single_run_verdict_flags_about_5_percent_of_honest_runs():
    """100 honest 600-sample runs (seeds not used anywhere else), position and heading blocks: 200 verdicts of
    a 95 % test. The count flagged must lie in the central 99.9 % of Binomial(200, 0.05) (2 to 21: a test
    flagging 11 % or more of honest verdicts, or under 1 %, fails), and the runs' 100 NIS verdicts in that of
    Binomial(100, 0.05); the band for independent samples, on the same runs, rejects a large share of the
    NEES verdicts. The README's figures (200 runs, 400 verdicts) are printed by benchmarks/calibration.py,
    on these seeds and the next 100."""
    nis, runs = [], []
    flags = _flags("honest", range(20_000, 20_100), blocks=("position", "orientation", "pose"), nis=nis, runs=runs)
    # the run verdict (Holm across position, orientation, pose and NIS) fails an honest log at most 5 %
    # of the time; any single block's flag, uncorrected, does so far more often
    run_flagged = sum(rv["verdict"] != "consistent" for rv in runs)
    any_flag = sum(any(flags[b][i]["verdict"] != "consistent" for b in flags) or nis[i]["verdict"] != "consistent"
                   for i in range(len(runs)))
    assert run_flagged <= stats.binom.ppf(0.9995, len(runs), 0.05), f"{run_flagged} of {len(runs)} honest runs failed"
    assert any_flag > run_flagged
    flags.pop("pose")
    sts = [st for b in flags for st in flags[b]]
    flagged = sum(st["verdict"] != "consistent" for st in sts)
    lo, hi = stats.binom.ppf([0.0005, 0.9995], len(sts), 0.05)
    assert lo <= flagged <= hi, f"{flagged} of {len(sts)} honest verdicts flagged (expected about {0.05 * len(sts):.0f})"
    # NIS of the same runs (innovations of an optimal filter are white: tau near 1)
    nis_flagged = sum(st["verdict"] != "consistent" for st in nis)
    lo_n, hi_n = stats.binom.ppf([0.0005, 0.9995], len(nis), 0.05)
    assert lo_n <= nis_flagged <= hi_n, f"{nis_flagged} of {len(nis)} honest NIS verdicts flagged"
    assert all("VAR(" in st["tau_method"] for st in sts)
    naive = sum(st["verdict_if_independent"] != "consistent" for st in sts) / len(sts)
    assert naive >= 0.3


@pytest.mark.parametrize("honesty, block, verdict", [("r_small", "position", "overconfident"),
                                                      ("r_large", "position", "underconfident"),
                                                      ("heading_bias", "orientation", "overconfident")])
@pytest.mark.calibration
def test_the_single_run_verdict_still_catches_dishonest_runs(honesty, block, verdict):
    """Every one of 15 dishonest runs is caught, block and run verdict: were the test's power under 82 %,
    15 catches out of 15 would happen less than 5 % of the time (0.82 ** 15 = 0.05)."""
    runs = []
    flags = _flags(honesty, range(20_500, 20_515), blocks=(block,), runs=runs)
    got = [st["verdict"] for st in flags[block]]
    assert got.count(verdict) == len(got)
    assert all(rv["verdict"] in (verdict, "inconsistent") and block in rv["rejected"] for rv in runs)


def test_nis_tau_uses_the_whitened_innovations(logs):
    st = A.nis_stats(logs["honest"][1])
    assert "VAR(" in st["tau_method"] and st["tau"] >= 1


# ---------------------------------------------------------------- verdicts of the four honesty cases
EXPECTED = {
    "honest": {"position": "consistent", "orientation": "consistent", "pose": "consistent", "nis": "consistent"},
    "r_small": {"position": "overconfident", "orientation": "consistent", "pose": "overconfident", "nis": "overconfident"},
    "r_large": {"position": "underconfident", "orientation": "consistent", "pose": "underconfident", "nis": "underconfident"},
    "heading_bias": {"position": "consistent", "orientation": "overconfident", "pose": "overconfident", "nis": "consistent"},
}


@pytest.mark.parametrize("honesty", list(EXPECTED))
def test_verdicts_of_runs_with_known_honesty(logs, honesty):
    T, E = logs[honesty]
    res = A.analyse_pair(T, E)
    got = {b: st["verdict"] for b, st in res.summary["consistency"].items()}
    got["nis"] = A.nis_stats(E)["verdict"]
    assert got == EXPECTED[honesty]


def test_coverage_of_an_honest_filter_is_near_95_percent(logs):
    T, E = logs["honest"]
    st = A.analyse_pair(T, E).summary["consistency"]["position"]
    lo, hi = st["coverage95_interval"]
    assert lo <= 0.95 <= hi


def test_campaign_average_against_chi2_band():
    rng_runs = [simulated_logs("honest", seed=s) for s in range(20)]
    Q = np.stack([A.analyse_pair(T, E).nees["position"][0] for T, E in rng_runs])
    st = St.across_runs_stats(Q, 2, [5.0] * 20)
    assert st["band_per_time"] == pytest.approx(list(__import__("lessonkit").chi2_band(2, runs=20)))
    assert st["fraction_inside_band"] > 0.85 and st["verdict"] == "consistent"
    over = np.stack([A.analyse_pair(T, E).nees["position"][0] for T, E in
                     (simulated_logs("r_small", seed=s) for s in range(20))])
    assert St.across_runs_stats(over, 2, [5.0] * 20)["verdict"] == "overconfident"


def test_against_two_independent_estimators():
    a = simulated_logs("honest", seed=4, truth_seed=9)[1]
    b = simulated_logs("honest", seed=5, truth_seed=9)[1]
    res = A.analyse_against(a, b)
    assert res.summary["consistency"]["position"]["verdict"] == "consistent"
    assert "independent" in res.summary["difference"]["assumption"]
    a2 = simulated_logs("r_small", seed=4, truth_seed=9)[1]
    b2 = simulated_logs("r_small", seed=5, truth_seed=9)[1]
    assert A.analyse_against(a2, b2).summary["consistency"]["position"]["verdict"] == "overconfident"


def test_empty_overlap_is_an_error_that_gives_both_time_ranges():
    T, E = simulated_logs("honest", seed=1)
    E.t = E.t + 500.0
    with pytest.raises(CheckError, match=r"no estimate stamp lies within 0.01 s.*\[1500.000, 1559.900\].*\[1000.000, 1059.900\]"):
        A.analyse_pair(T, E)


def test_unpaired_poses_are_counted():
    T, E = simulated_logs("honest", seed=1)
    keep = np.ones(len(T), bool)
    keep[100:150] = False
    res = A.analyse_pair(T.take(keep), E)
    assert res.summary["association"]["estimate_unpaired"] == 50
    assert res.summary["association"]["pairs"] == len(E) - 50


def test_ate_agrees_with_evo_reading_the_same_bag(logdir):
    from rosbags.rosbag2 import Reader

    from lessonkit.check.readers import read_bag_tracks
    bag = logdir / "r_small-mcap"
    with Reader(bag) as reader:
        ref = file_interface.read_bag_trajectory(reader, "/truth")
        est = file_interface.read_bag_trajectory(reader, "/odom")
    ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    est.align(ref, correct_scale=False)
    ape = metrics.APE(PoseRelation.translation_part)
    ape.process_data((ref, est))
    got = read_bag_tracks(bag, ["/odom", "/truth"])
    res = A.analyse_pair(clean(got["/truth"], "truth"), clean(got["/odom"], "estimate"), align_mode="se")
    assert res.summary["accuracy"]["ate_rmse_m"] == pytest.approx(ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)


# ---------------------------------------------------------------- interpolation of the truth
def _circle(t, r=5.0, w=0.8):
    """A known trajectory: a circle of radius r at angular rate w, heading along the tangent."""
    p = np.column_stack([r * np.cos(w * t), r * np.sin(w * t), 0.1 * t])
    q = Rotation.from_euler("z", (w * t + np.pi / 2)[:, None]).as_quat()
    return p, q


def test_interpolated_truth_matches_a_known_trajectory_within_the_linear_bound():
    r, w, h = 5.0, 0.8, 0.02                       # truth at 50 Hz
    tt = np.arange(0, 20, h)
    p, q = _circle(tt, r, w)
    truth = Track(t=tt, p=p, q=q)
    te = np.arange(0.007, 20, 0.033)               # estimate stamps between the truth's
    keep, got = As.interpolate_truth(truth, te, t_max_diff=0.02)
    assert keep[:-1].all()                          # every stamp inside the truth's span is bracketed
    p_true, q_true = _circle(te[keep], r, w)
    bound = r * w**2 * h**2 / 8                     # |error| of linear interpolation <= a h^2 / 8
    assert np.max(np.linalg.norm(got.p - p_true, axis=1)) <= bound * 1.0001
    assert np.max(np.linalg.norm(got.p - p_true, axis=1)) > bound / 4   # not trivially zero
    ang = (Rotation.from_quat(got.q) * Rotation.from_quat(q_true).inv()).magnitude()
    assert np.max(ang) < 1e-9                        # slerp is exact for a constant-rate rotation
    # nearest-stamp association on the same data errs by up to w r h / 2 in position
    it, ie = As.associate(tt, te, 0.02)
    assert np.max(np.linalg.norm(p[it] - _circle(te[ie], r, w)[0], axis=1)) > 10 * bound


def test_interpolation_needs_both_neighbours_within_t_max_diff():
    tt = np.array([0.0, 0.1, 0.2, 0.5, 0.6])
    truth = Track(t=tt, p=np.column_stack([tt, 0 * tt, 0 * tt]), q=np.tile([0, 0, 0, 1.0], (5, 1)))
    te = np.array([-0.01, 0.05, 0.1, 0.3, 0.55, 0.61])
    keep, got = As.interpolate_truth(truth, te, t_max_diff=0.06)
    assert keep.tolist() == [False, True, True, False, True, False]   # 0.3: the gap 0.2-0.5 is too wide
    np.testing.assert_allclose(got.p[:, 0], [0.05, 0.1, 0.55])


def test_analyse_pair_with_interpolation_reports_the_method_and_gap():
    T, E = simulated_logs("honest", seed=6)
    E.t = E.t + 0.03                                # estimate stamps between truth stamps (10 Hz truth)
    near = A.analyse_pair(T, E, align_mode="none", t_max_diff=0.05)
    interp = A.analyse_pair(T, E, align_mode="none", t_max_diff=0.075, interpolate=True)
    assert interp.summary["association"]["method"].startswith("interpolated")
    assert interp.summary["association"]["max_truth_gap_s"] == pytest.approx(0.1)
    assert interp.summary["association"]["pairs"] == len(E) - 1          # the last stamp is past the truth
    assert near.summary["association"]["method"] == "nearest stamp"
