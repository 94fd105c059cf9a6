"""`lessonkit check` as a CI gate (issue 23): exit codes, damaged input of every format, the fail-safe gate,
what was read, uninitialised covariances, and the metrics users of evo expect (checked against evo)."""
import json
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lessonkit.check.cli import main
from lessonkit.check.synth import simulated_logs, write_bag, write_csv, write_tum
from lessonkit.check.track import Track


def _run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def _one_line(err):
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    return len(lines) == 1 and "Traceback" not in err


def _kitti(path, track):
    R = Rotation.from_quat(track.q).as_matrix()
    M = np.concatenate([R, track.p[:, :, None]], axis=2).reshape(len(track), 12)
    np.savetxt(path, M, fmt="%.17g")


def _euroc(path, track):
    cols = np.column_stack([np.round(track.t * 1e9), track.p, track.q[:, [3, 0, 1, 2]], np.zeros((len(track), 9))])
    np.savetxt(path, cols, delimiter=",", fmt=["%d"] + ["%.17g"] * 16,
               header="timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
                      "q_RS_z [],v_x,v_y,v_z,bw_x,bw_y,bw_z,ba_x,ba_y,ba_z", comments="#")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """Every supported format of one small honest run: ``{format: (estimate path, argv tail)}``."""
    d = tmp_path_factory.mktemp("fuzz")
    T, E = simulated_logs("honest", seed=5, steps=80)
    write_csv(d / "e.csv", E)
    write_tum(d / "e.tum", E)
    write_tum(d / "g.tum", T)
    _kitti(d / "e.kitti", E)
    _kitti(d / "g.kitti", T)
    _euroc(d / "g.euroc.csv", T)
    write_bag(d / "r1.bag", {"/odom": (E, "odometry"), "/gt": (T, "pose")}, "ros1")
    write_bag(d / "r2", {"/odom": (E, "odometry"), "/gt": (T, "pose")}, "ros2")
    write_bag(d / "m", {"/odom": (E, "odometry"), "/gt": (T, "pose")}, "mcap")
    bag = ["--est", "/odom", "--truth", "/gt"]
    return {"csv": (d / "e.csv", ["--truth", str(d / "g.tum")]),
            "tum": (d / "e.tum", ["--truth", str(d / "g.tum")]),
            "kitti": (d / "e.kitti", ["--truth", str(d / "g.kitti")]),
            "euroc": (d / "e.tum", ["--truth", str(d / "g.euroc.csv")]),
            "ros1": (d / "r1.bag", bag), "db3": (d / "r2" / "r2.db3", bag), "mcap": (d / "m" / "m.mcap", bag)}


def _damaged(src, kind, k, rng):
    data = bytearray(src.read_bytes())
    if kind == "random":
        return rng.integers(0, 256, size=len(data), dtype=np.uint8).tobytes()
    if kind == "truncate":
        return bytes(data[: int(len(data) * (0.2 + 0.3 * k))])
    for pos in rng.integers(0, len(data), size=8):       # flips: 8 random bytes overwritten
        data[pos] = int(rng.integers(0, 256))
    return bytes(data)


@pytest.mark.parametrize("fmt", ["csv", "tum", "kitti", "euroc", "ros1", "db3", "mcap"])
def test_damaged_files_of_every_format_never_crash(small, tmp_path, capsys, fmt):
    """Random bytes, truncations and byte flips of each format: exit 0, 1 or 2 with one line on stderr
    (2 names the damaged file); never an internal error (3) or a traceback."""
    src, tail = small[fmt]
    target_is_truth = fmt == "euroc"
    victim = tail[1] if target_is_truth else str(src)
    rng = np.random.default_rng(abs(hash(fmt)) % 2**32)
    seen = set()
    for kind, k in [("random", 0), ("truncate", 0), ("truncate", 1), ("truncate", 2)] + [("flip", i) for i in range(5)]:
        bad = tmp_path / (f"{kind}{k}" + "".join(victim.rsplit("/", 1)[-1].partition(".")[1:]))
        bad.write_bytes(_damaged(type(src)(victim), kind, k, rng))
        est = str(src) if target_is_truth else str(bad)
        argv = ["check", est] + (["--truth", str(bad)] if target_is_truth else tail)
        if fmt in ("kitti",):
            argv += ["--format", "kitti"]
        rc, _, err = _run(argv + ["--quiet"], capsys)
        seen.add(rc)
        assert rc in (0, 1, 2), (kind, k, rc, err)
        if rc == 2:
            assert _one_line(err) and err.startswith("lessonkit check: error:"), (kind, k, err)
            assert bad.name in err or "truth" in err or "estimate" in err, (kind, k, err)
        else:
            assert "Traceback" not in err
    assert 2 in seen


def test_random_bytes_and_an_overwritten_mcap_exit_2_with_one_line(tmp_path, capsys):
    junk = tmp_path / "est.csv"
    junk.write_bytes(np.random.default_rng(1).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    T, E = simulated_logs("honest", seed=2)
    write_tum(tmp_path / "g.tum", T)
    rc, _, err = _run(["check", str(junk), "--truth", str(tmp_path / "g.tum")], capsys)
    assert rc == 2 and _one_line(err) and str(junk) in err
    write_bag(tmp_path / "b", {"/odom": (E, "odometry"), "/gt": (T, "pose")}, "mcap")
    f = tmp_path / "b" / "b.mcap"
    data = bytearray(f.read_bytes())
    assert len(data) > 100_008
    data[100_000:100_008] = b"\xff" * 8
    f.write_bytes(bytes(data))
    rc, _, err = _run(["check", str(f), "--est", "/odom", "--truth", "/gt", "--fail-on", "overconfident"], capsys)
    assert rc in (0, 2) and "Traceback" not in err
    if rc == 2:
        assert _one_line(err) and str(f) in err


def test_an_internal_error_is_exit_3_and_debug_shows_the_traceback(small, capsys, monkeypatch):
    from lessonkit.check import run

    def boom(args):
        raise ZeroDivisionError("planted")

    monkeypatch.setattr(run, "run_check", boom)
    src, tail = small["csv"]
    rc, _, err = _run(["check", str(src)] + tail, capsys)
    assert rc == 3 and _one_line(err) and "internal error: ZeroDivisionError: planted" in err
    rc, _, err = _run(["check", str(src)] + tail + ["--debug"], capsys)
    assert rc == 3 and "Traceback" in err


def test_help_and_version_and_exit_codes_documented(capsys):
    from lessonkit.__main__ import main as top

    assert top(["--version"]) == 0 and re.fullmatch(r"lessonkit \d+\.\d+\.\d+\S*\n", capsys.readouterr().out)
    assert top(["--help"]) == 0 and "check" in capsys.readouterr().out
    assert top(["nope"]) == 2
    assert top(["check", "--help"]) == 0
    text = capsys.readouterr().out
    for code in ("0", "1", "2", "3"):
        assert re.search(rf"^\s+{code}\s+\S", text, re.M), code
    assert "--min-paired" in text and "--allow-unassessed" in text and "posyaw" in text
    assert main(["--no-such-flag"]) == 2


def test_a_gate_that_assessed_nothing_fails(small, capsys):
    src, tail = small["tum"]          # no covariance: nothing to assess
    rc, _, err = _run(["check", str(src)] + tail + ["--fail-on", "overconfident"], capsys)
    assert rc == 1 and "nothing assessed" in err
    assert _run(["check", str(src)] + tail + ["--fail-on", "overconfident", "--allow-unassessed"], capsys)[0] == 0
    csv, _ = small["csv"]
    rc, _, err = _run(["check", str(csv), "--fail-on", "overconfident"], capsys)     # CSV with NIS only, no truth
    assert rc == 0                    # NIS was assessed
    assert _run(["check", str(csv)], capsys)[0] == 0                                   # no gate, no failure


def test_too_few_pairs_fail_the_gate_with_the_count(tmp_path, capsys):
    T, E = simulated_logs("honest", seed=3)
    write_csv(tmp_path / "e.csv", E)
    write_tum(tmp_path / "g.tum", T.take(np.arange(180)))      # truth covers 30 % of the estimate
    argv = ["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum"), "--fail-on", "overconfident"]
    rc, _, err = _run(argv, capsys)
    assert rc == 1 and "paired 30% of the estimate e.csv (180 of 600 poses) < --min-paired 50%" in err
    assert _run(argv + ["--min-paired", "0.25"], capsys)[0] == 0
    rc, out, _ = _run(argv[:4], capsys)                        # no gate: a warning, not a failure
    assert rc == 0 and "warning: only 180 of the estimate's 600 poses (30%) were paired" in out


def test_leading_zero_covariances_are_skipped_and_an_honest_bag_passes(tmp_path, capsys):
    T, E = simulated_logs("honest", seed=11)
    E.cov = E.cov.copy()
    E.cov[:3] = 0.0                     # three uninitialised messages
    write_bag(tmp_path / "b.bag", {"/odom": (E, "odometry"), "/gt": (T, "pose")}, "ros1")
    js = tmp_path / "s.json"
    rc, out, err = _run(["check", str(tmp_path / "b.bag"), "--est", "/odom", "--truth", "/gt", "--json", str(js),
                         "--fail-on", "inconsistent"], capsys)
    assert rc == 0, err
    s = json.loads(js.read_text())
    est = next(r for r in s["read"] if r["role"] == "estimate")
    assert est["uninitialised_covariance"] == 3 and est["read"] == 600 and est["paired"] == 600
    assert s["consistency"]["position"]["samples"] == 597
    assert "3 with an uninitialised covariance" in out
    # the same rule for a CSV: a variance >= 1e5 means unknown; the whole dimension unknown: not covered
    E.cov[:3] = np.eye(6) * 1e6
    write_csv(tmp_path / "e.csv", E)
    write_tum(tmp_path / "g.tum", T)
    rc, _, _ = _run(["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum"), "--json", str(js)], capsys)
    s = json.loads(js.read_text())
    assert rc == 0 and s["consistency"]["position"]["samples"] == 597
    # --skip-first drops the warm-up entirely
    rc, _, _ = _run(["check", str(tmp_path / "e.csv"), "--truth", str(tmp_path / "g.tum"), "--json", str(js),
                     "--skip-first", "0.5"], capsys)
    s = json.loads(js.read_text())
    est = next(r for r in s["read"] if r["role"] == "estimate")
    assert est["dropped"] == {"skip-first": 5} and s["consistency"]["position"]["samples"] == 595


def test_terminal_json_and_report_name_topics_frames_and_warn_on_a_frame_mismatch(tmp_path, capsys):
    T, E = simulated_logs("r_small", seed=4)
    write_bag(tmp_path / "f", {"/amcl_pose": (E, "pose_cov"), "/odom": (T, "odometry")}, "mcap",
              frames={"/amcl_pose": "map", "/odom": "odom"})
    js, out = tmp_path / "f.json", tmp_path / "f.html"
    rc, stdout, _ = _run(["check", str(tmp_path / "f"), "--est", "/amcl_pose", "--truth", "/odom", "--json", str(js),
                          "--out", str(out)], capsys)
    assert rc == 0
    assert "/amcl_pose" in stdout and "geometry_msgs/msg/PoseWithCovarianceStamped" in stdout and "frame map" in stdout
    assert "frame odom" in stdout and "warning: estimate in map, truth in odom" in stdout
    s = json.loads(js.read_text())
    assert s["read"][0]["topic"] == "/amcl_pose" and s["read"][0]["frame_id"] == ["map"]
    assert s["read"][1]["frame_id"] == ["odom"] and "align them with --align se or posyaw" in s["warnings"][0]
    page = out.read_text()
    assert "What was read" in page and "/amcl_pose" in page and "estimate in map, truth in odom" in page
    rc, stdout, _ = _run(["check", str(tmp_path / "f"), "--est", "/amcl_pose", "--truth", "/odom", "--align", "se"],
                         capsys)
    assert "warning" not in stdout


def test_errors_name_the_file_line_and_the_bags_message_index(tmp_path, capsys):
    rows = ["# a log", "t,x,y,cov_x_x,cov_y_y", "", "# warm-up"] + [f"{k * 0.1},0,0,1,1" for k in range(30)]
    rows[24] = "2.0,0,zero,1,1"                                  # file line 25
    (tmp_path / "e.csv").write_text("\n".join(rows) + "\n")
    rc, _, err = _run(["check", str(tmp_path / "e.csv")], capsys)
    assert rc == 2 and "line 25" in err and "'zero' is not a number" in err
    rows[24] = "0.5,0,0,1,1"                                     # stamps go backwards at line 25
    (tmp_path / "e.csv").write_text("\n".join(rows) + "\n")
    rc, _, err = _run(["check", str(tmp_path / "e.csv")], capsys)
    assert rc == 2 and "backwards at line 25" in err
    T, E = simulated_logs("honest", seed=1, steps=40)
    E.cov = E.cov.copy()
    E.cov[17, 0, 1] = E.cov[17, 1, 0] = 1.0                      # not positive definite
    write_bag(tmp_path / "b.bag", {"/odom": (E, "odometry")}, "ros1")
    rc, _, err = _run(["check", str(tmp_path / "b.bag"), "--est", "/odom"], capsys)
    assert rc == 2 and "message 17" in err and "not positive definite" in err


def test_two_estimates_give_one_comparison(tmp_path, capsys):
    T, A = simulated_logs("honest", seed=21, truth_seed=5)
    _, B = simulated_logs("r_small", seed=22, truth_seed=5)
    write_bag(tmp_path / "two.bag", {"/ekf": (A, "odometry"), "/ukf": (B, "odometry"), "/gt": (T, "pose")}, "ros1")
    js, out = tmp_path / "c.json", tmp_path / "c.html"
    rc, stdout, err = _run(["check", str(tmp_path / "two.bag"), "--est", "/ekf", "--est", "/ukf", "--truth", "/gt",
                            "--json", str(js), "--out", str(out), "--fail-on", "overconfident"], capsys)
    s = json.loads(js.read_text())
    assert [e["label"] for e in s["estimates"]] == ["/ekf", "/ukf"]
    assert [r["verdict"] for r in s["comparison"]] == ["consistent", "overconfident"]
    assert rc == 1 and "/ukf: overconfident" in err and "comparison" in stdout
    assert "Comparison" in out.read_text()
    # several files against one truth
    write_csv(tmp_path / "a.csv", A)
    write_csv(tmp_path / "b.csv", B)
    write_tum(tmp_path / "g.tum", T)
    rc, _, _ = _run(["check", str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "--truth", str(tmp_path / "g.tum"),
                     "--json", str(js)], capsys)
    assert rc == 0 and [e["label"] for e in json.loads(js.read_text())["estimates"]] == ["a.csv", "b.csv"]


# ------------------------------------------------------------------------------------------------
# metrics against evo
# ------------------------------------------------------------------------------------------------
def _three_d(seed=0, n=400):
    """A 3-D truth and a drifting, noisy estimate with full orientation."""
    rng = np.random.default_rng(seed)
    s = np.arange(n) * 0.1
    p = np.column_stack([5 * np.sin(s / 6), 3 * np.sin(s / 4), 0.5 * np.sin(s / 3)])
    q = Rotation.from_euler("zyx", np.column_stack([s / 5, 0.1 * np.sin(s), 0.05 * np.cos(s / 2)])).as_quat()
    T = Track(t=1000 + s, p=p, q=q)
    noise = Rotation.from_rotvec(0.01 * rng.standard_normal((n, 3)))
    E = Track(t=1000 + s, p=p + 0.05 * rng.standard_normal((n, 3)) + np.outer(s, [0.01, -0.005, 0.002]),
              q=(noise * Rotation.from_quat(q)).as_quat())
    return T, E


def _evo(T, E):
    from evo.core import sync
    from evo.core.trajectory import PoseTrajectory3D

    def traj(tr):
        return PoseTrajectory3D(positions_xyz=tr.p, orientations_quat_wxyz=tr.q[:, [3, 0, 1, 2]], timestamps=tr.t)
    return sync.associate_trajectories(traj(T), traj(E), max_diff=0.01)


@pytest.mark.parametrize("align", ["none", "se"])
def test_rotation_ate_and_rpe_over_frames_and_metres_equal_evo(tmp_path, capsys, align):
    import copy

    from evo.core import metrics
    from evo.core.metrics import PoseRelation, Unit

    T, E = _three_d()
    write_tum(tmp_path / "g.tum", T)
    write_tum(tmp_path / "e.tum", E)
    ref, est = _evo(T, E)
    if align == "se":
        est = copy.deepcopy(est)
        est.align(ref, correct_scale=False)
    ape_rot = metrics.APE(PoseRelation.rotation_angle_deg)
    ape_rot.process_data((ref, est))
    ape_t = metrics.APE(PoseRelation.translation_part)
    ape_t.process_data((ref, est))
    for delta, unit, evo_unit in ((1, "f", Unit.frames), (5, "f", Unit.frames), (1, "m", Unit.meters)):
        js = tmp_path / "a.json"
        rc, _, _ = _run(["check", str(tmp_path / "e.tum"), "--truth", str(tmp_path / "g.tum"), "--align", align,
                         "--delta", str(delta), "--delta-unit", unit, "--json", str(js)], capsys)
        acc = json.loads(js.read_text())["accuracy"]
        assert rc == 0
        assert acc["ate_rmse_m"] == pytest.approx(ape_t.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)
        assert acc["ate_rot_rmse_deg"] == pytest.approx(ape_rot.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)
        for rel, key in ((PoseRelation.translation_part, "rpe_rmse_m"), (PoseRelation.rotation_angle_deg,
                                                                        "rpe_rot_rmse_deg")):
            rpe = metrics.RPE(rel, delta=delta, delta_unit=evo_unit, all_pairs=False)
            rpe.process_data((ref, est))
            assert acc[key] == pytest.approx(rpe.get_statistic(metrics.StatisticsType.rmse), abs=1e-6), (delta, unit, key)


def test_kitti_ate_and_euroc_truth_equal_evo(tmp_path, capsys):
    from evo.core import metrics
    from evo.core.metrics import PoseRelation
    from evo.tools import file_interface

    T, E = _three_d(seed=3, n=300)
    _kitti(tmp_path / "g.txt", T)
    _kitti(tmp_path / "e.txt", E)
    js = tmp_path / "k.json"
    rc, _, _ = _run(["check", str(tmp_path / "e.txt"), "--truth", str(tmp_path / "g.txt"), "--format", "kitti",
                     "--align", "se", "--json", str(js)], capsys)
    assert rc == 0
    got = json.loads(js.read_text())["accuracy"]
    ref = file_interface.read_kitti_poses_file(str(tmp_path / "g.txt"))
    est = file_interface.read_kitti_poses_file(str(tmp_path / "e.txt"))
    est.align(ref, correct_scale=False)
    for rel, key in ((PoseRelation.translation_part, "ate_rmse_m"), (PoseRelation.rotation_angle_deg, "ate_rot_rmse_deg")):
        ape = metrics.APE(rel)
        ape.process_data((ref, est))
        assert got[key] == pytest.approx(ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)
    # auto-detected KITTI too (12 columns)
    assert _run(["check", str(tmp_path / "e.txt"), "--truth", str(tmp_path / "g.txt")], capsys)[0] == 0
    # EuRoC ground truth read as evo reads it
    _euroc(tmp_path / "data.csv", T)
    write_tum(tmp_path / "e.tum", E)
    rc, _, _ = _run(["check", str(tmp_path / "e.tum"), "--truth", str(tmp_path / "data.csv"), "--json", str(js)], capsys)
    assert rc == 0
    ref = file_interface.read_euroc_csv_trajectory(str(tmp_path / "data.csv"))
    est = file_interface.read_tum_trajectory_file(str(tmp_path / "e.tum"))
    from evo.core import sync
    ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    ape = metrics.APE(PoseRelation.translation_part)
    ape.process_data((ref, est))
    assert json.loads(js.read_text())["accuracy"]["ate_rmse_m"] == pytest.approx(
        ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)


def test_posyaw_alignment_equals_a_four_dof_least_squares(tmp_path, capsys):
    from scipy.optimize import least_squares

    from lessonkit.check.alignment import posyaw_transform

    T, E = _three_d(seed=7)
    th, shift = 0.7, np.array([3.0, -2.0, 0.4])
    Rz = Rotation.from_euler("z", th)
    E.p = Rz.apply(E.p) + shift
    E.q = (Rz * Rotation.from_quat(E.q)).as_quat()

    def resid(x):
        R = Rotation.from_euler("z", x[0]).as_matrix()
        return (T.p - (E.p @ R.T + x[1:])).ravel()

    sol = least_squares(resid, np.zeros(4), xtol=1e-15, ftol=1e-15, gtol=1e-15)
    R, t, s = posyaw_transform(T.p, E.p)
    np.testing.assert_allclose(R, Rotation.from_euler("z", sol.x[0]).as_matrix(), atol=1e-9)
    np.testing.assert_allclose(t, sol.x[1:], atol=1e-9)
    write_tum(tmp_path / "g.tum", T)
    write_tum(tmp_path / "e.tum", E)
    js = tmp_path / "p.json"
    assert _run(["check", str(tmp_path / "e.tum"), "--truth", str(tmp_path / "g.tum"), "--align", "posyaw",
                 "--json", str(js)], capsys)[0] == 0
    ate = json.loads(js.read_text())["accuracy"]["ate_rmse_m"]
    assert ate == pytest.approx(float(np.sqrt(np.mean(np.sum(resid(sol.x).reshape(-1, 3) ** 2, axis=1)))), abs=1e-6)


def test_holm_equals_statsmodels_on_random_p_values():
    """48 random draws with ties, and p-values of 0 and 1, for k = 1 to 20 tests.

    statsmodels' Holm branch calls ``gc.collect()`` on every call, which walks every object of the test
    process (about half a second each in a full run); the objects alive before the loop are frozen
    (``gc.freeze``: left out of collections, not freed) while it runs, so each call walks only its own."""
    import gc

    from statsmodels.stats.multitest import multipletests

    from lessonkit.check.stats import holm

    rng = np.random.default_rng(0)
    gc.freeze()
    try:
        for k in (1, 2, 3, 4, 7, 20):
            draws = []
            for _ in range(8):
                p = rng.uniform(0, 1, k) ** rng.uniform(0.5, 4)
                p[rng.uniform(size=k) < 0.1] = p[0]                      # ties
                draws.append(p)
            for p in draws + [np.zeros(k), np.ones(k), np.linspace(0, 1, k)]:
                reject, adjusted, _, _ = multipletests(p, alpha=0.05, method="holm")
                mine_r, mine_a = holm(p, 0.05)
                np.testing.assert_array_equal(mine_r, reject)
                np.testing.assert_allclose(mine_a, adjusted, rtol=1e-12)
    finally:
        gc.unfreeze()
    with pytest.raises(ValueError, match="p_values"):
        holm([0.1, 1.5])
