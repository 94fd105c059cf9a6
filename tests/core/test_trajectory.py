"""Chapter 6: Umeyama, ATE, RPE, drift rate and TUM files.

Order as in the lesson: the worked example (zigzag Z and drift D against a straight line), what
alignment does to it, the 1 % drift example, then properties (invariances, exact recovery), then
cross-checks against evo and scipy, then bad inputs.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lessonkit import trajectory as tr
from lessonkit import ate, drift_rate, read_tum, rpe, umeyama, write_tum

GT = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], float)
Z = np.array([[0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])
D = np.array([[0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])


# --------------------------------------------------------------------------------------------------
# the worked example (already aligned: align=None)
# --------------------------------------------------------------------------------------------------
def test_zigzag_small_ate_large_rpe():
    assert ate(GT, Z, align=None) == pytest.approx(0.17889, abs=5e-6)
    assert rpe(GT, Z) == pytest.approx(0.36056, abs=5e-6)
    # step 1: per-pose |y| errors [0, .2, .2, .2, .2]; step 2: step errors in y [.2, -.4, .4, -.4]
    np.testing.assert_allclose(tr.ate_details(GT, Z, align=None).errors, [0, 0.2, 0.2, 0.2, 0.2], atol=1e-12)
    np.testing.assert_allclose(tr.rpe_details(GT, Z).errors, [0.2, 0.4, 0.4, 0.4], atol=1e-12)
    # step 3: RPE is about double ATE
    assert rpe(GT, Z) / ate(GT, Z, align=None) == pytest.approx(2.0, abs=0.02)


def test_drift_small_rpe_growing_ate():
    assert ate(GT, D, align=None) == pytest.approx(0.24495, abs=5e-6)
    assert rpe(GT, D) == pytest.approx(0.1, abs=1e-12)
    assert drift_rate(GT, D) == pytest.approx(10.0, abs=1e-9)
    # ATE grows with trajectory length: the per-pose errors increase monotonically
    errors = tr.ate_details(GT, D, align=None).errors
    assert np.all(np.diff(errors) > 0)
    # step 6: ATE is about 2.4x RPE
    assert ate(GT, D, align=None) / rpe(GT, D) == pytest.approx(2.45, abs=0.01)


def test_the_cross_ranking_by_one_metric_crowns_the_wrong_system():
    assert ate(GT, Z, align=None) < ate(GT, D, align=None)
    assert rpe(GT, Z) > rpe(GT, D)


def test_what_alignment_does_to_the_worked_example():
    for est in (Z, D):
        assert ate(GT, est, "sim") <= ate(GT, est, "se") + 1e-12 <= ate(GT, est, None) + 2e-12
    # Z: its mean error is zero, so the identity is the best *translation* ...
    np.testing.assert_allclose((Z - GT).mean(axis=0), 0, atol=1e-15)
    # ... but a small rotation still helps (Z's x and y are slightly anti-correlated), so with
    # align='se' the ATE drops, only a little
    z_se = ate(GT, Z, "se")
    assert z_se < ate(GT, Z, None)
    assert z_se > 0.9 * ate(GT, Z, None)
    # D is a straight line at the wrong heading: a rotation forgives the heading drift entirely and
    # leaves only the length mismatch (steps of sqrt(1.01) m instead of 1 m), fitted by a shift
    # along the line: residuals (k - 2)(sqrt(1.01) - 1), k = 0..4
    k = np.arange(5.0)
    expected = np.sqrt(np.mean(((k - k.mean()) * (np.sqrt(1.01) - 1)) ** 2))
    assert ate(GT, D, "se") == pytest.approx(expected, rel=1e-9)
    assert ate(GT, D, "se") < 0.05 * ate(GT, D, None)
    # with scale, D is an exact similarity image of the ground truth
    assert ate(GT, D, "sim") == pytest.approx(0.0, abs=1e-12)
    # so after SE alignment the ATE ranking of the two flips: protocol choices change verdicts
    assert ate(GT, D, "se") < ate(GT, Z, "se")


def test_one_percent_drift_over_forty_metres():
    gt = np.column_stack([np.linspace(0, 40, 81), np.zeros(81)])
    est = gt.copy()
    est[:, 1] = np.linspace(0, 0.4, 81)  # 0.4 m lateral error accumulated by the end
    # path length of the truth is 40 m, terminal error 0.4 m -> 1 %
    assert tr.path_length(gt) == pytest.approx(40.0)
    assert drift_rate(gt, est) == pytest.approx(1.0, rel=1e-12)


def test_rpe_over_metres_on_the_worked_example():
    # along a straight line with 1 m steps, delta = 1 m is delta = 1 frame
    assert rpe(GT, Z, 1.0, unit="m") == pytest.approx(rpe(GT, Z, 1, unit="frames"), abs=1e-15)
    # 1.5 m: each pose pairs with the first pose at least 1.5 m further on -> two frames
    d = tr.rpe_details(GT, D, 1.5, unit="m")
    assert d.pairs.tolist() == [[0, 2], [1, 3], [2, 4]]
    assert d.rmse == pytest.approx(0.2, abs=1e-12)  # two steps of 0.1 m bias
    # consecutive, non-overlapping segments
    assert tr.rpe_details(GT, D, 1.5, unit="m", all_pairs=False).pairs.tolist() == [[0, 2], [2, 4]]
    assert tr.rpe_details(GT, D, 2, unit="frames", all_pairs=False).pairs.tolist() == [[0, 2], [2, 4]]


def test_ate_returns_a_plain_float_and_details_agree():
    value = ate(GT, Z)
    assert isinstance(value, float)
    details = tr.ate_details(GT, Z)
    assert float(details) == value
    np.testing.assert_allclose(details.aligned, details.s * Z @ details.R.T + details.t)
    assert np.sqrt(np.mean(details.errors**2)) == pytest.approx(value, rel=1e-15)
    assert isinstance(rpe(GT, Z), float) and isinstance(drift_rate(GT, Z), float)


# --------------------------------------------------------------------------------------------------
# properties (seeded random)
# --------------------------------------------------------------------------------------------------
def _random_rotation(rng, d):
    if d == 2:
        a = rng.uniform(-np.pi, np.pi)
        return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return Rotation.random(random_state=rng).as_matrix()


def _random_walk(rng, n, d):
    return np.cumsum(rng.normal(size=(n, d)), axis=0)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", range(5))
def test_ate_se_invariant_to_rigid_transform_of_estimate(d, seed):
    rng = np.random.default_rng(seed)
    gt = _random_walk(rng, 30, d)
    est = gt + rng.normal(scale=0.3, size=gt.shape)
    R, t = _random_rotation(rng, d), rng.normal(scale=10, size=d)
    moved = est @ R.T + t
    assert ate(gt, moved, "se") == pytest.approx(ate(gt, est, "se"), rel=1e-9, abs=1e-12)
    # but not to a scale change, which only 'sim' forgives
    assert ate(gt, 3.0 * moved, "se") > 1.5 * ate(gt, est, "se")


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", range(5))
def test_ate_sim_invariant_to_similarity_transform_of_estimate(d, seed):
    rng = np.random.default_rng(100 + seed)
    gt = _random_walk(rng, 30, d)
    est = gt + rng.normal(scale=0.3, size=gt.shape)
    R, t, s = _random_rotation(rng, d), rng.normal(scale=10, size=d), rng.uniform(0.2, 5.0)
    moved = s * est @ R.T + t
    assert ate(gt, moved, "sim") == pytest.approx(ate(gt, est, "sim"), rel=1e-9, abs=1e-12)
    assert ate(gt, est, "sim") <= ate(gt, est, "se") + 1e-12 <= ate(gt, est, None) + 2e-12


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", range(5))
def test_rpe_blind_to_global_translation(d, seed):
    rng = np.random.default_rng(200 + seed)
    gt = _random_walk(rng, 40, d)
    est = gt + rng.normal(scale=0.2, size=gt.shape)
    offset = rng.normal(scale=50, size=d)
    for delta in (1, 4):
        assert rpe(gt, est + offset, delta) == pytest.approx(rpe(gt, est, delta), rel=1e-9)
    assert rpe(gt, est + offset, 3.0, unit="m") == pytest.approx(rpe(gt, est, 3.0, unit="m"), rel=1e-9)
    # ATE without alignment is not blind to it
    assert ate(gt, est + offset, None) > ate(gt, est, None) + 1.0


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", range(5))
def test_umeyama_recovers_known_transform_exactly(d, seed):
    rng = np.random.default_rng(300 + seed)
    est = rng.normal(size=(12, d))
    R0, t0, s0 = _random_rotation(rng, d), rng.normal(scale=5, size=d), rng.uniform(0.3, 4.0)
    gt = s0 * est @ R0.T + t0
    R, t, s = umeyama(gt, est, with_scale=True)
    np.testing.assert_allclose(R, R0, atol=1e-10)
    np.testing.assert_allclose(t, t0, atol=1e-9)
    assert s == pytest.approx(s0, rel=1e-10)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    # without scale: s is exactly 1.0 and a rigid image is recovered too
    R, t, s = umeyama(est @ R0.T + t0, est)
    assert s == 1.0
    np.testing.assert_allclose(R, R0, atol=1e-10)
    np.testing.assert_allclose(t, t0, atol=1e-9)


@pytest.mark.parametrize("d", [2, 3])
def test_umeyama_never_returns_a_reflection(d):
    rng = np.random.default_rng(7)
    est = rng.normal(size=(20, d))
    mirror = np.eye(d)
    mirror[0, 0] = -1.0
    gt = est @ mirror.T  # a reflected copy: the best orthogonal map would be the mirror itself
    R, _, _ = umeyama(gt, est)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(d), atol=1e-12)
    # so a mirrored estimate keeps a nonzero ATE
    assert ate(gt, est, "se") > 0.1


def test_inputs_are_not_mutated():
    gt, est = GT.copy(), D.copy()
    gt.flags.writeable = False
    est.flags.writeable = False
    for align in (None, "se", "sim"):
        tr.ate_details(gt, est, align)
    rpe(gt, est, 2)
    rpe(gt, est, 1.5, unit="m")
    umeyama(gt, est, with_scale=True)
    drift_rate(gt, est)
    np.testing.assert_array_equal(gt, GT)
    np.testing.assert_array_equal(est, D)


def test_lists_are_accepted_like_arrays():
    assert ate(GT.tolist(), Z.tolist(), None) == ate(GT, Z, None)


# --------------------------------------------------------------------------------------------------
# cross-checks against evo and scipy
# --------------------------------------------------------------------------------------------------
evo_metrics = pytest.importorskip("evo.core.metrics")
from evo.core import geometry as evo_geometry  # noqa: E402 - after the importorskip that skips without evo
from evo.core.trajectory import PosePath3D  # noqa: E402 - after the importorskip that skips without evo
from evo.tools import file_interface  # noqa: E402 - after the importorskip that skips without evo


def _path(xyz):
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (len(xyz), 1))  # identity, w first (evo's order)
    return PosePath3D(positions_xyz=np.array(xyz, dtype=float), orientations_quat_wxyz=quat)


def _random_pair(seed, n=60):
    rng = np.random.default_rng(seed)
    gt = _random_walk(rng, n, 3)
    # an estimate in its own frame: rotated, shifted, scaled, with drift and noise
    R, t, s = _random_rotation(rng, 3), rng.normal(scale=5, size=3), rng.uniform(0.5, 2.0)
    noisy = gt + np.cumsum(rng.normal(scale=0.05, size=gt.shape), axis=0) + rng.normal(scale=0.1, size=gt.shape)
    return gt, s * noisy @ R.T + t


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("align", ["se", "sim"])
def test_ate_matches_evo_ape(seed, align):
    gt, est = _random_pair(seed)
    ref, traj = _path(gt), _path(est)
    traj = copy.deepcopy(traj)
    traj.align(ref, correct_scale=(align == "sim"))
    ape = evo_metrics.APE(evo_metrics.PoseRelation.translation_part)
    ape.process_data((ref, traj))
    assert ate(gt, est, align) == pytest.approx(ape.get_statistic(evo_metrics.StatisticsType.rmse), rel=1e-9)
    # without alignment too
    ape.process_data((ref, _path(est)))
    assert ate(gt, est, None) == pytest.approx(ape.get_statistic(evo_metrics.StatisticsType.rmse), rel=1e-9)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("delta", [1, 5])
@pytest.mark.parametrize("all_pairs", [False, True])
def test_rpe_frames_matches_evo(seed, delta, all_pairs):
    gt, est = _random_pair(10 + seed)
    metric = evo_metrics.RPE(
        evo_metrics.PoseRelation.translation_part, delta=delta, delta_unit=evo_metrics.Unit.frames,
        all_pairs=all_pairs,
    )
    metric.process_data((_path(gt), _path(est)))
    expected = metric.get_statistic(evo_metrics.StatisticsType.rmse)
    assert rpe(gt, est, delta, all_pairs=all_pairs) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_rpe_metres_consecutive_matches_evo(seed):
    gt, est = _random_pair(20 + seed)
    delta = 0.1 * tr.path_length(gt)
    metric = evo_metrics.RPE(
        evo_metrics.PoseRelation.translation_part, delta=delta, delta_unit=evo_metrics.Unit.meters,
        all_pairs=False, pairs_from_reference=True,
    )
    metric.process_data((_path(gt), _path(est)))
    expected = metric.get_statistic(evo_metrics.StatisticsType.rmse)
    assert rpe(gt, est, delta, unit="m", all_pairs=False) == pytest.approx(expected, rel=1e-9)


def test_rpe_metres_all_pairs_definition():
    # a path with uneven steps: check every pair against the definition directly
    rng = np.random.default_rng(5)
    gt = _random_walk(rng, 50, 2)
    est = gt + rng.normal(scale=0.1, size=gt.shape)
    delta = 4.0
    d = tr.rpe_details(gt, est, delta, unit="m")
    cum = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(gt, axis=0), axis=1))])
    expected_pairs = []
    for i in range(len(gt)):
        later = [j for j in range(i + 1, len(gt)) if cum[j] - cum[i] >= delta]
        if later:
            expected_pairs.append([i, later[0]])
    assert d.pairs.tolist() == expected_pairs


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("with_scale", [False, True])
def test_umeyama_matches_evo_umeyama_alignment(seed, with_scale):
    gt, est = _random_pair(30 + seed)
    # evo works on (d, N) columns and maps its first argument onto its second
    r, t, c = evo_geometry.umeyama_alignment(est.T, gt.T, with_scale)
    R, tt, s = umeyama(gt, est, with_scale=with_scale)
    np.testing.assert_allclose(R, r, atol=1e-9)
    np.testing.assert_allclose(tt, t, atol=1e-8)
    assert s == pytest.approx(c, rel=1e-9)


def test_umeyama_rotation_matches_scipy_align_vectors():
    gt, est = _random_pair(40)
    R, _, _ = umeyama(gt, est)
    rot, _ = Rotation.align_vectors(gt - gt.mean(axis=0), est - est.mean(axis=0))
    np.testing.assert_allclose(R, rot.as_matrix(), atol=1e-9)


def _random_poses(seed, n=40):
    """A random smooth-ish SE(3) trajectory and a noisy estimate of it, as (N, 4, 4) arrays."""
    rng = np.random.default_rng(seed)
    rot = Rotation.from_rotvec(np.cumsum(rng.normal(scale=0.2, size=(n, 3)), axis=0))
    gt = np.tile(np.eye(4), (n, 1, 1))
    gt[:, :3, :3] = rot.as_matrix()
    gt[:, :3, 3] = _random_walk(rng, n, 3)
    est = gt.copy()
    est[:, :3, :3] = (rot * Rotation.from_rotvec(rng.normal(scale=0.02, size=(n, 3)))).as_matrix()
    est[:, :3, 3] += np.cumsum(rng.normal(scale=0.05, size=(n, 3)), axis=0)
    return gt, est


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("delta", [1, 4])
def test_rpe_on_se3_poses_matches_evo_local_frame_increments(seed, delta):
    gt, est = _random_poses(50 + seed)
    metric = evo_metrics.RPE(evo_metrics.PoseRelation.translation_part, delta=delta,
                             delta_unit=evo_metrics.Unit.frames, all_pairs=True)
    metric.process_data((PosePath3D(poses_se3=list(gt)), PosePath3D(poses_se3=list(est))))
    expected = metric.get_statistic(evo_metrics.StatisticsType.rmse)
    assert rpe(gt, est, delta) == pytest.approx(expected, rel=1e-9)
    # the world-frame position-increment RPE is a different number once orientations vary
    assert rpe(gt[:, :3, 3], est[:, :3, 3], delta) != pytest.approx(expected, rel=1e-3)


def test_se3_poses_rpe_blind_to_any_global_rigid_transform_and_ate_uses_positions():
    gt, est = _random_poses(60)
    G = np.eye(4)
    G[:3, :3] = Rotation.from_rotvec([0.3, -1.0, 2.0]).as_matrix()
    G[:3, 3] = [10.0, -4.0, 2.5]
    moved = G @ est  # the estimate expressed in another world frame
    assert rpe(gt, moved, 2) == pytest.approx(rpe(gt, est, 2), rel=1e-9)
    assert ate(gt, moved, "se") == pytest.approx(ate(gt[:, :3, 3], est[:, :3, 3], "se"), rel=1e-9)
    assert drift_rate(gt, est) == pytest.approx(drift_rate(gt[:, :3, 3], est[:, :3, 3]), rel=1e-12)
    # with identity orientations, poses and points agree
    flat = np.tile(np.eye(4), (len(gt), 1, 1))
    flat_est = flat.copy()
    flat[:, :3, 3], flat_est[:, :3, 3] = gt[:, :3, 3], est[:, :3, 3]
    assert rpe(flat, flat_est, 3) == pytest.approx(rpe(gt[:, :3, 3], est[:, :3, 3], 3), rel=1e-12)


def test_tum_poses_pipeline_matches_evo(tmp_path):
    gt, est = _random_poses(70)
    files = []
    for name, P in (("gt", gt), ("est", est)):
        f = tmp_path / f"{name}.txt"
        write_tum(f, np.arange(len(P)) * 0.1, P[:, :3, 3], Rotation.from_matrix(P[:, :3, :3]).as_quat())
        files.append(f)
    ours = [tr.poses_from_tum(*read_tum(f)[1:]) for f in files]
    theirs = [file_interface.read_tum_trajectory_file(str(f)) for f in files]
    metric = evo_metrics.RPE(evo_metrics.PoseRelation.translation_part, delta=1,
                             delta_unit=evo_metrics.Unit.frames)
    metric.process_data(tuple(theirs))
    assert rpe(*ours) == pytest.approx(metric.get_statistic(evo_metrics.StatisticsType.rmse), rel=1e-9)
    np.testing.assert_allclose(ours[0], np.array(theirs[0].poses_se3), atol=1e-12)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda P: rpe(P, P[:, :3, 3]), "est"),
        (lambda P: rpe(P[:, :3, 3], P), "est"),
        (lambda P: rpe(P[:, :3, :], P[:, :3, :]), "gt"),
        (lambda P: rpe(P * np.array([1, 1, 1, 1.0]).reshape(1, 4, 1) * 2, P), "gt"),
        (lambda P: rpe(P, np.where(np.eye(4, dtype=bool), -P, P)), "est"),
        (lambda P: tr.poses_from_tum(P[:, :3, 3], np.ones((len(P), 4))), "quaternions"),
        (lambda P: tr.poses_from_tum(P[:, :3, 3], np.tile([0, 0, 0, 1.0], (3, 1))), "quaternions"),
    ],
)
def test_bad_pose_input_names_the_argument(call, name):
    gt, _ = _random_poses(80, n=6)
    with pytest.raises(ValueError, match=rf"^{name}:"):
        call(gt)


# --------------------------------------------------------------------------------------------------
# TUM files
# --------------------------------------------------------------------------------------------------
def test_tum_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.01, 0.1, size=25)) + 1.7e9
    p = rng.normal(size=(25, 3))
    q = Rotation.random(25, random_state=rng).as_quat()  # scipy's default order is x y z w, like TUM
    f = tmp_path / "traj.txt"
    write_tum(f, t, p, q)
    t2, p2, q2 = read_tum(f)
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_array_equal(p2, p)
    np.testing.assert_array_equal(q2, q)
    # identity orientation when none given; 2-D positions get z = 0
    write_tum(str(f), t[:3], p[:3, :2])
    _, p3, q3 = read_tum(str(f))
    np.testing.assert_array_equal(p3[:, 2], 0.0)
    np.testing.assert_array_equal(q3, np.tile([0, 0, 0, 1.0], (3, 1)))


def test_tum_files_are_compatible_with_evo(tmp_path):
    rng = np.random.default_rng(1)
    t = np.arange(10) * 0.05
    p = rng.normal(size=(10, 3))
    q = Rotation.random(10, random_state=rng).as_quat()
    ours = tmp_path / "ours.txt"
    write_tum(ours, t, p, q)
    traj = file_interface.read_tum_trajectory_file(str(ours))
    np.testing.assert_allclose(traj.timestamps, t)
    np.testing.assert_allclose(traj.positions_xyz, p)
    np.testing.assert_allclose(traj.orientations_quat_wxyz, np.roll(q, 1, axis=1))  # evo puts w first
    # and a file written by evo reads back through ours
    theirs = tmp_path / "theirs.txt"
    file_interface.write_tum_trajectory_file(str(theirs), traj)
    t2, p2, q2 = read_tum(theirs)
    np.testing.assert_allclose(t2, t)
    np.testing.assert_allclose(p2, p)
    np.testing.assert_allclose(q2, q)


def test_read_tum_skips_comments_and_blank_lines(tmp_path):
    f = tmp_path / "c.txt"
    f.write_text("# a comment\n\n0 1 2 3 0 0 0 1\n  # indented comment\n1\t4 5 6 0 0 0 1\n")
    t, p, q = read_tum(f)
    assert t.tolist() == [0.0, 1.0]
    assert p.tolist() == [[1, 2, 3], [4, 5, 6]]
    assert q.shape == (2, 4)


def test_read_tum_names_file_and_line_on_bad_column_count(tmp_path):
    f = tmp_path / "bad.txt"
    f.write_text("# header\n0 1 2 3 0 0 0 1\n1 4 5 6 0 0 1\n")
    with pytest.raises(ValueError, match=r"^path: .*bad\.txt line 3: expected 8 columns.*got 7"):
        read_tum(f)
    f.write_text("0 1 2 3 0 0 0 one\n")
    with pytest.raises(ValueError, match=r"bad\.txt line 1: expected 8 numbers"):
        read_tum(f)
    f.write_text("# only a comment\n")
    with pytest.raises(ValueError, match="no poses"):
        read_tum(f)


def test_write_tum_rejects_bad_input(tmp_path):
    f = tmp_path / "w.txt"
    with pytest.raises(ValueError, match="^positions:"):
        write_tum(f, [0, 1], [[0, 0, 0]])
    with pytest.raises(ValueError, match="^timestamps: expected strictly increasing"):
        write_tum(f, [1, 0], [[0, 0, 0], [1, 1, 1]])
    with pytest.raises(ValueError, match="^quaternions: expected unit"):
        write_tum(f, [0, 1], [[0, 0, 0], [1, 1, 1]], [[0, 0, 0, 2], [0, 0, 0, 1]])
    with pytest.raises(ValueError, match="^quaternions:"):
        write_tum(f, [0, 1], [[0, 0, 0], [1, 1, 1]], [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(ValueError, match="^path:"):
        write_tum(3, [0], [[0, 0, 0]])


# --------------------------------------------------------------------------------------------------
# bad inputs
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ate(GT, Z[:4]), "est"),
        (lambda: rpe(GT, Z[:4]), "est"),
        (lambda: drift_rate(GT, Z[:4]), "est"),
        (lambda: umeyama(GT, Z[:4]), "est"),
        (lambda: ate(np.zeros((5, 4)), np.zeros((5, 4))), "gt"),
        (lambda: ate(np.zeros(5), np.zeros(5)), "gt"),
        (lambda: ate(GT, np.column_stack([Z, np.zeros(5)])), "est"),
        (lambda: ate(GT, np.where(Z == 0.2, np.nan, Z)), "est"),
        (lambda: rpe(np.where(GT == 1, np.inf, GT), Z), "gt"),
        (lambda: rpe(GT, Z, delta=0), "delta"),
        (lambda: rpe(GT, Z, delta=5), "delta"),
        (lambda: rpe(GT, Z, delta=1.5), "delta"),
        (lambda: rpe(GT, Z, delta=0.0, unit="m"), "delta"),
        (lambda: rpe(GT, Z, delta=4.5, unit="m"), "delta"),
        (lambda: rpe(GT, Z, delta="1", unit="m"), "delta"),
        (lambda: rpe(GT, Z, unit="meters"), "unit"),
        (lambda: rpe(GT, Z, unit=None), "unit"),
        (lambda: rpe(GT, Z, all_pairs="yes"), "all_pairs"),
        (lambda: ate(GT, Z, align="SE3"), "align"),
        (lambda: ate(GT, Z, align=True), "align"),
        (lambda: ate(GT, Z, align=["se"]), "align"),
        (lambda: umeyama(GT, Z, with_scale="yes"), "with_scale"),
        (lambda: umeyama(np.ones((5, 2)), Z), "gt"),
        (lambda: umeyama(GT, np.ones((5, 2))), "est"),
        (lambda: ate(GT, np.tile([3.0, 1.0], (5, 1)), "se"), "est"),
        (lambda: umeyama(np.eye(3)[:2], np.eye(3)[:2]), "gt"),
        (lambda: drift_rate(np.ones((5, 2)), Z), "gt"),
        (lambda: rpe(GT[:1], Z[:1]), "gt"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        call()


def test_docstring_examples_run():
    import doctest

    result = doctest.testmod(tr, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 10 and result.failed == 0


def test_quaternion_checks_name_the_argument(tmp_path):
    from lessonkit.trajectory import poses_from_tum

    t, p = [0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    with pytest.raises(ValueError, match=r"^quaternions: expected unit quaternions"):
        write_tum(tmp_path / "x.txt", t, p, [[0, 0, 0, 2.0], [0, 0, 0, 1.0]])
    with pytest.raises(ValueError, match=r"^quaternions: expected 2 rows to match timestamps"):
        write_tum(tmp_path / "x.txt", t, p, [[0, 0, 0, 1.0]])
    with pytest.raises(ValueError, match=r"^quaternions: expected 2 rows to match positions"):
        poses_from_tum(p, [[0, 0, 0, 1.0]])
    with pytest.raises(ValueError, match=r"^quaternions: expected unit quaternions"):
        poses_from_tum(p, [[0, 0, 0, 1.0], [0.5, 0, 0, 0.5]])


# ---------------------------------------------------------------- anchored (first-pose) alignment
def test_first_pose_alignment_reproduces_the_lessons_anchored_numbers_and_the_protocol_flip():
    from lessonkit import ate

    gt = np.array([[0., 0.], [1, 0], [2, 0], [3, 0], [4, 0]])
    Z = gt + [[0, 0], [0, .2], [0, -.2], [0, .2], [0, -.2]]
    D = gt + [[0, 0], [0, .1], [0, .2], [0, .3], [0, .4]]
    assert ate(gt, Z, align="first") == pytest.approx(0.178885, abs=1e-6)
    assert ate(gt, D, align="first") == pytest.approx(0.244949, abs=1e-6)
    assert ate(gt, D, align="se") < ate(gt, Z, align="se") < ate(gt, Z, align="first")   # the ranking flips
    shifted = D + [5.0, -3.0]                      # a start offset is all that 'first' forgives, for points
    assert ate(gt, shifted, align="first") == pytest.approx(ate(gt, D, align="first"), abs=1e-12)


def test_first_pose_alignment_of_se3_poses_matches_evo_align_origin():
    from evo.core.trajectory import PoseTrajectory3D
    from evo.core import lie_algebra as lie
    from lessonkit import ate

    rng = np.random.default_rng(4)
    n = 30
    gt = np.array([lie.se3(lie.so3_exp(rng.normal(0, 0.3, 3)), rng.normal(0, 2, 3)) for _ in range(n)])
    offset = lie.se3(lie.so3_exp([0.1, -0.2, 0.3]), [1.0, -2.0, 0.5])
    est = np.array([offset @ p for p in gt])
    est[:, :3, 3] += rng.normal(0, 0.05, (n, 3))
    ref = PoseTrajectory3D(poses_se3=list(gt), timestamps=np.arange(n, dtype=float))
    moved = PoseTrajectory3D(poses_se3=list(est), timestamps=np.arange(n, dtype=float))
    moved.align_origin(ref)
    evo_rmse = np.sqrt(np.mean(np.sum((moved.positions_xyz - ref.positions_xyz) ** 2, axis=1)))
    assert ate(gt, est, align="first") == pytest.approx(evo_rmse, rel=1e-9)
