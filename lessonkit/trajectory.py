"""Chapter 6: trajectory metrics for odometry and SLAM.

An odometry or SLAM system reports its trajectory in a frame of its own choosing (arbitrary origin and
heading, and for a monocular camera an arbitrary scale). Before positions can be compared, that frame
has to be related to the ground truth's; after that, two numbers answer two different questions:

* **ATE** (absolute trajectory error): RMSE of the per-pose position differences once the estimate has
  been overlaid on the ground truth by the best single rigid (``'se'``) or similarity (``'sim'``)
  transform. It grades the trajectory as a shape in the world, so accumulated drift shows up here.
* **RPE** (relative pose error): RMSE of the difference between estimated and true motion increments
  over a fixed step (``delta`` frames, or ``delta`` metres of travel). A global offset cancels in the
  differencing, so no alignment is needed; it grades local motion quality (jitter).
* **Drift rate**: terminal position error as a percentage of the distance travelled.

Conventions: points are rows, ``(N, d)`` with ``d`` in {2, 3}, in metres. Inputs are never modified.
Everything here is translation-only. Given points, RPE compares position increments in the world frame.
:func:`ate`, :func:`rpe` and :func:`drift_rate` also accept full SE(3) poses ``(N, 4, 4)`` (see
:func:`poses_from_tum`); then RPE takes each increment in the local frame of its earlier pose,
``inv(P_i) P_j``, exactly like evo's ``RPE(PoseRelation.translation_part)``, and ATE / drift use the
poses' positions. Rotational errors (evo's ``rotation_part``/``angle_deg``) are not implemented.

TUM trajectory files (``timestamp tx ty tz qx qy qz qw`` per line, ``#`` comments) are read and written
by :func:`read_tum` and :func:`write_tum`.
"""
from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass

import numpy as np

from ._validate import (as_array, as_points, check_alignment, check_count,
                        check_positive, check_same_shape)

__all__ = [
    "umeyama",
    "ate",
    "ate_details",
    "ATEDetails",
    "rpe",
    "rpe_details",
    "RPEDetails",
    "drift_rate",
    "path_length",
    "read_tum",
    "write_tum",
    "poses_from_tum",
]

_UNITS = ("frames", "m")


# --------------------------------------------------------------------------------------------------
# validation helpers (private)
# --------------------------------------------------------------------------------------------------
def _track(x, name, *, min_points=1):
    """Positions (N, d) and rotations ((N, 3, 3) or None) from points (N, d) or SE(3) poses (N, 4, 4)."""
    a = as_array(x, name, min_ndim=2)
    if a.ndim == 2:
        return as_points(a, name, min_points=min_points), None
    if a.ndim != 3 or a.shape[1:] != (4, 4):
        raise ValueError(f"{name}: expected points (N, 2) or (N, 3), or SE(3) poses (N, 4, 4), got shape {a.shape}")
    if a.shape[0] < min_points:
        raise ValueError(f"{name}: expected at least {min_points} poses, got {a.shape[0]}")
    if np.max(np.abs(a[:, 3, :] - [0.0, 0.0, 0.0, 1.0])) > 1e-9:
        raise ValueError(f"{name}: expected homogeneous poses whose last row is [0, 0, 0, 1]")
    R = a[:, :3, :3]
    ortho = np.max(np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)))
    if ortho > 1e-6 or np.any(np.linalg.det(R) <= 0):
        raise ValueError(f"{name}: expected rotation blocks (R^T R = I, det R = +1), got max |R^T R - I| = {ortho:.3g}")
    return a[:, :3, 3].copy(), R.copy()


def _pair_tracks(gt, est, *, min_points=1):
    g, Rg = _track(gt, "gt", min_points=min_points)
    e, Re = _track(est, "est")
    if (Rg is None) != (Re is None):
        raise ValueError(f"est: expected the same kind of input as gt (both points or both (N, 4, 4) poses), "
                         f"got {'poses' if Re is not None else 'points'} for est and "
                         f"{'poses' if Rg is not None else 'points'} for gt")
    check_same_shape(g, e, "gt", "est")
    return g, e, Rg, Re


def _check_spread(a, name):
    """Reject point sets whose points all coincide (no rotation or scale can be fitted)."""
    centred = a - a.mean(axis=0)
    spread = math.sqrt(float(np.mean(np.sum(centred**2, axis=1))))
    scale = max(1.0, float(np.max(np.abs(a))))
    if spread <= 1e-12 * scale:
        raise ValueError(f"{name}: all points coincide (RMS spread {spread:.3g} m); alignment needs points that are spread out")


# --------------------------------------------------------------------------------------------------
# alignment
# --------------------------------------------------------------------------------------------------
def umeyama(gt, est, with_scale=False):
    """Least-squares rigid or similarity transform that overlays ``est`` on ``gt`` (Umeyama 1991).

    Finds rotation ``R`` (d, d), translation ``t`` (d,) and scale ``s`` minimising
    ``sum_i || gt_i - (s R est_i + t) ||^2``:

    1. centre both sets: ``G = gt - mean(gt)``, ``E = est - mean(est)``;
    2. cross-covariance ``Sigma = G^T E / N`` and its SVD ``Sigma = U diag(D) V^T``;
    3. ``S = I``, except ``S[-1, -1] = -1`` when ``det(U) det(V) < 0`` (this forbids reflections, so
       ``det R = +1`` always);
    4. ``R = U S V^T``; ``s = trace(diag(D) S) / var(est)`` with ``var(est) = sum |E_i|^2 / N`` when
       ``with_scale`` else ``1.0``; ``t = mean(gt) - s R mean(est)``.

    Parameters
    ----------
    gt, est : array_like, shape (N, d), d in {2, 3}, metres
        Corresponding points (rows), N >= d. Neither set may have all its points coincide.
    with_scale : bool
        False for SE(d) (stereo, lidar, wheel odometry); True for Sim(d) (monocular).

    Returns
    -------
    R : ndarray (d, d), proper rotation. t : ndarray (d,), metres. s : float (1.0 without scale).
    Apply it as ``s * est @ R.T + t``. When the cross-covariance has rank below d - 1 (e.g. both sets
    collinear in 3-D) the rotation about the common line is not unique; one valid minimiser is returned,
    and the aligned residuals (hence the ATE) are the same for every minimiser.

    Example
    -------
    >>> est = np.array([[0., 0.], [1., 0.], [0., 2.]])
    >>> R90 = np.array([[0., -1.], [1., 0.]])
    >>> R, t, s = umeyama(est @ R90.T + [5., 1.], est)
    >>> np.allclose(R, R90), np.allclose(t, [5., 1.]), s
    (True, True, 1.0)
    """
    if not isinstance(with_scale, (bool, np.bool_)):
        raise ValueError(f"with_scale: expected True or False, got {with_scale!r}")
    g = as_points(gt, "gt")
    e = as_points(est, "est")
    check_same_shape(g, e, "gt", "est")
    n, d = g.shape
    if n < d:
        raise ValueError(f"gt: expected at least {d} points to align {d}-D trajectories, got {n}")
    _check_spread(g, "gt")
    _check_spread(e, "est")
    mu_g, mu_e = g.mean(axis=0), e.mean(axis=0)
    G, E = g - mu_g, e - mu_e
    sigma = G.T @ E / n
    U, D, Vt = np.linalg.svd(sigma)
    S = np.ones(d)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0.0:
        S[-1] = -1.0
    R = (U * S) @ Vt
    if with_scale:
        var_e = float(np.sum(E**2)) / n
        s = float(np.dot(D, S)) / var_e
    else:
        s = 1.0
    t = mu_g - s * (R @ mu_e)
    return R, t, s


# --------------------------------------------------------------------------------------------------
# ATE
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ATEDetails:
    """Everything behind one ATE number.

    rmse: float, metres. errors: (N,) per-pose position error norms after alignment, metres.
    aligned: (N, d) the aligned estimate ``s * est @ R.T + t``. R (d, d), t (d,), s: the transform
    (identity, zero, 1.0 when ``align`` is None). align: the alignment used.
    """

    rmse: float
    errors: np.ndarray
    aligned: np.ndarray
    R: np.ndarray
    t: np.ndarray
    s: float
    align: str | None

    def __float__(self):
        return self.rmse


def ate_details(gt, est, align="se"):
    """ATE with its per-pose errors and the alignment transform; see :func:`ate`.

    Example
    -------
    >>> gt = np.array([[0., 0.], [1., 0.], [2., 0.]])
    >>> d = ate_details(gt, gt + [0., 0.3], align=None)
    >>> round(d.rmse, 3), d.errors.round(3).tolist()
    (0.3, [0.3, 0.3, 0.3])
    """
    align = check_alignment(align)
    g, e, Rg, Re = _pair_tracks(gt, est)
    d = g.shape[1]
    if align is None:
        R, t, s = np.eye(d), np.zeros(d), 1.0
        aligned = e.copy()
    elif align == "first":
        # anchored: the transform that puts the first estimated pose on the first true pose (for points,
        # a translation; for SE(3) poses, also the rotation), as evo's --align_origin
        R = np.eye(d) if Rg is None else Rg[0] @ Re[0].T
        t, s = g[0] - R @ e[0], 1.0
        aligned = e @ R.T + t
    else:
        R, t, s = umeyama(g, e, with_scale=(align == "sim"))
        aligned = s * (e @ R.T) + t
    errors = np.linalg.norm(aligned - g, axis=1)
    rmse = float(np.sqrt(np.mean(errors**2)))
    return ATEDetails(rmse=rmse, errors=errors, aligned=aligned, R=R, t=t, s=s, align=align)


def ate(gt, est, align="se"):
    """Absolute trajectory error: RMSE of per-pose position differences after alignment, in metres.

    ``ATE = sqrt( (1/N) sum_i || gt_i - (s R est_i + t) ||^2 )`` where (R, t, s) is

    * ``align=None``: the identity (the estimate is already in the ground truth's frame);
    * ``align='first'``: anchored at the first pose (the transform that puts the first estimated pose on
      the first true one; a translation for points), as evo's ``--align_origin``;
    * ``align='se'``: the least-squares rigid transform, :func:`umeyama` without scale;
    * ``align='sim'``: the least-squares similarity transform (rotation, translation and scale).

    Least-squares alignment forgives any error that a single global transform explains, so
    ``ATE(sim) <= ATE(se) <= ATE(None)`` and ``ATE(se) <= ATE('first')`` always. The protocol changes
    the ranking: the lesson's zigzag Z and drift D (anchored: 0.179 m and 0.245 m) swap places under
    ``'se'``, which rotates D's constant heading error away (about 0.007 m) and leaves Z at about 0.170 m.

    Parameters: gt, est (N, d) with d in {2, 3}, metres; with alignment N >= d. SE(3) poses (N, 4, 4)
    are accepted too (only their positions enter, as evo's ``APE(translation_part)``). Returns a float.
    Use :func:`ate_details` for the per-pose errors, the aligned estimate and the transform.

    Examples
    --------
    The lesson's zigzag Z and drift D, anchored at the first pose and fully aligned:

    >>> gt = np.array([[0., 0.], [1, 0], [2, 0], [3, 0], [4, 0]])
    >>> Z = np.array([[0., 0.], [1, .2], [2, -.2], [3, .2], [4, -.2]])
    >>> D = np.array([[0., 0.], [1, .1], [2, .2], [3, .3], [4, .4]])
    >>> round(ate(gt, Z, align="first"), 5), round(ate(gt, D, align="first"), 5)
    (0.17889, 0.24495)
    >>> round(ate(gt, Z, align="se"), 3), round(ate(gt, D, align="se"), 4)
    (0.17, 0.0071)
    """
    return ate_details(gt, est, align=align).rmse


# --------------------------------------------------------------------------------------------------
# RPE
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RPEDetails:
    """Everything behind one RPE number.

    rmse: float, metres. pairs: (M, 2) int index pairs (i, j), i < j. errors: (M,) norms of
    ``(est_j - est_i) - (gt_j - gt_i)``, metres. delta, unit: the step used.
    """

    rmse: float
    pairs: np.ndarray
    errors: np.ndarray
    delta: float
    unit: str

    def __float__(self):
        return self.rmse


def path_length(points):
    """Length of the polyline through ``points`` (N, d): ``sum_i ||p_{i+1} - p_i||``, metres.

    >>> path_length([[0., 0.], [3., 4.], [3., 5.]])
    6.0
    """
    p = as_points(points, "points")
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


def _pairs_frames(n, delta, all_pairs):
    if all_pairs:
        i = np.arange(n - delta)
    else:
        i = np.arange(0, n - delta, delta)
    return np.column_stack([i, i + delta])


def _pairs_metres(g, delta, all_pairs):
    steps = np.linalg.norm(np.diff(g, axis=0), axis=1)
    if all_pairs:
        cum = np.concatenate([[0.0], np.cumsum(steps)])
        n = len(cum)
        rows = []
        for i, j in enumerate(np.searchsorted(cum, cum + delta, side="left")):
            # searchsorted compares cum[j] with cum[i] + delta; the definition is cum[j] - cum[i] >= delta,
            # so step over the rounding-error cases by hand
            j = max(int(j), i + 1)
            while j - 1 > i and cum[j - 1] - cum[i] >= delta:
                j -= 1
            while j < n and cum[j] - cum[i] < delta:
                j += 1
            if j < n:
                rows.append((i, j))
        return np.array(rows, dtype=int).reshape(-1, 2)
    # consecutive, non-overlapping segments: restart the odometer at each accepted pose (as evo does)
    ids, travelled = [0], 0.0
    for k, step in enumerate(steps, start=1):
        travelled += float(step)
        if travelled >= delta:
            ids.append(k)
            travelled = 0.0
    ids = np.asarray(ids, dtype=int)
    return np.column_stack([ids[:-1], ids[1:]])


def rpe_details(gt, est, delta=1, unit="frames", *, all_pairs=True):
    """RPE with its index pairs and per-pair errors; see :func:`rpe`.

    >>> gt = np.array([[0., 0.], [1, 0], [2, 0], [3, 0], [4, 0]])
    >>> D = np.array([[0., 0.], [1, .1], [2, .2], [3, .3], [4, .4]])
    >>> d = rpe_details(gt, D)
    >>> d.pairs.tolist()[:2], d.errors.round(3).tolist()
    ([[0, 1], [1, 2]], [0.1, 0.1, 0.1, 0.1])
    """
    if not (isinstance(unit, str) and unit in _UNITS):
        raise ValueError(f"unit: expected 'frames' or 'm', got {unit!r}")
    if not isinstance(all_pairs, (bool, np.bool_)):
        raise ValueError(f"all_pairs: expected True or False, got {all_pairs!r}")
    g, e, Rg, Re = _pair_tracks(gt, est, min_points=2)
    n = g.shape[0]
    if unit == "frames":
        delta = check_count(delta, "delta", minimum=1, maximum=n - 1)
        pairs = _pairs_frames(n, delta, bool(all_pairs))
    else:
        if isinstance(delta, bool) or not isinstance(delta, numbers.Real):
            raise ValueError(f"delta: expected a distance in metres, got {delta!r}")
        delta = check_positive(delta, "delta")
        length = path_length(g)
        if delta > length:
            raise ValueError(f"delta: expected at most the ground truth's path length {length:.6g} m, got {delta:.6g} m")
        pairs = _pairs_metres(g, delta, bool(all_pairs))
        if len(pairs) == 0:  # pragma: no cover - delta <= length guarantees the pair (0, last)
            raise ValueError(f"delta: no pair of poses is {delta:.6g} m apart along the ground truth")
    i, j = pairs[:, 0], pairs[:, 1]
    if Rg is None:
        diff = (e[j] - e[i]) - (g[j] - g[i])
    else:  # increments in the local frame of pose i: R_i^T (t_j - t_i)
        local_e = np.einsum("mba,mb->ma", Re[i], e[j] - e[i])
        local_g = np.einsum("mba,mb->ma", Rg[i], g[j] - g[i])
        diff = local_e - local_g
    errors = np.linalg.norm(diff, axis=1)
    rmse = float(np.sqrt(np.mean(errors**2)))
    return RPEDetails(rmse=rmse, pairs=pairs, errors=errors, delta=delta, unit=unit)


def rpe(gt, est, delta=1, unit="frames", *, all_pairs=True):
    """Relative pose error (translation only): RMSE of motion-increment differences, in metres.

    ``RPE = sqrt( (1/M) sum_(i,j) || (est_j - est_i) - (gt_j - gt_i) ||^2 )`` over M index pairs:

    * ``unit='frames'``: pairs (i, i + delta), delta an integer with 1 <= delta < N;
    * ``unit='m'``: delta is a distance in metres along the ground truth's path; each pose i is paired
      with the first later pose j whose path distance from i is at least delta (poses near the end
      with no such partner are dropped).

    ``all_pairs=True`` (default) uses every starting pose i. ``all_pairs=False`` uses consecutive,
    non-overlapping segments (0, delta), (delta, 2 delta), ... (for metres: restart the odometer at each
    accepted pose), which is evo's default; both agree for ``delta=1`` frames.

    No alignment is applied: a global translation cancels in the differences. With points this is the
    translation-only RPE on world-frame position increments, which a global *rotation* of the estimate
    does change (express the estimate in the ground truth's orientation first). With SE(3) poses
    (N, 4, 4) each increment is taken in the local frame of its earlier pose, ``R_i^T (t_j - t_i)``, the
    translation part of ``inv(P_i) P_j``, so any global rigid transform cancels (evo's
    ``RPE(PoseRelation.translation_part)``).

    Parameters: gt, est (N, d) with d in {2, 3} or (N, 4, 4), metres, N >= 2. Returns a float.

    Examples
    --------
    The lesson's drift, a constant 0.1 m per-step bias:

    >>> gt = np.array([[0., 0.], [1, 0], [2, 0], [3, 0], [4, 0]])
    >>> D = np.array([[0., 0.], [1, .1], [2, .2], [3, .3], [4, .4]])
    >>> round(rpe(gt, D), 5)
    0.1
    """
    return rpe_details(gt, est, delta=delta, unit=unit, all_pairs=all_pairs).rmse


# --------------------------------------------------------------------------------------------------
# drift
# --------------------------------------------------------------------------------------------------
def drift_rate(gt, est):
    """Terminal position error as a percentage of the distance travelled.

    ``drift = || est_N - gt_N || / L * 100`` with ``L = sum_i || gt_{i+1} - gt_i ||`` the ground
    truth's path length. No alignment is applied (the estimate is assumed to start in the ground
    truth's frame, as odometry does). gt, est: (N, d) with d in {2, 3} or SE(3) poses (N, 4, 4), metres,
    N >= 2. Returns percent.

    Example: 0.4 m of terminal error after a 40 m run is 1 %.

    >>> gt = np.column_stack([np.linspace(0., 40., 41), np.zeros(41)])
    >>> est = gt.copy(); est[-1, 1] = 0.4
    >>> round(drift_rate(gt, est), 6)
    1.0
    """
    g, e, _, _ = _pair_tracks(gt, est, min_points=2)
    length = path_length(g)
    if length <= 0.0:
        raise ValueError("gt: expected a trajectory that moves (path length 0 m)")
    return float(np.linalg.norm(e[-1] - g[-1]) / length * 100.0)


# --------------------------------------------------------------------------------------------------
# TUM files
# --------------------------------------------------------------------------------------------------
def read_tum(path):
    """Read a TUM trajectory file: one pose per line, ``timestamp tx ty tz qx qy qz qw``.

    Blank lines and lines starting with ``#`` are skipped; fields are separated by whitespace.

    Returns ``(timestamps (N,) s, positions (N, 3) m, quaternions (N, 4))``, quaternions in the file's
    order ``qx qy qz qw`` (note: evo and scipy's ``as_quat(scalar_first=True)`` put w first).
    Raises ValueError naming the file and line when a line does not hold 8 finite numbers, or when
    the file holds no poses.

    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "t.txt"
    >>> _ = f.write_text("# t x y z qx qy qz qw\\n0.0 1 2 3 0 0 0 1\\n")
    >>> t, p, q = read_tum(f)
    >>> t.tolist(), p.tolist(), q.tolist()
    ([0.0], [[1.0, 2.0, 3.0]], [[0.0, 0.0, 0.0, 1.0]])
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path: expected a file path, got {type(path).__name__}")
    rows = []
    with open(path, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = text.split()
            if len(fields) != 8:
                raise ValueError(
                    f"path: {os.fspath(path)} line {lineno}: expected 8 columns "
                    f"(timestamp tx ty tz qx qy qz qw), got {len(fields)}"
                )
            try:
                values = [float(v) for v in fields]
            except ValueError:
                raise ValueError(f"path: {os.fspath(path)} line {lineno}: expected 8 numbers, got {text!r}") from None
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"path: {os.fspath(path)} line {lineno}: expected finite numbers, got {text!r}")
            rows.append(values)
    if not rows:
        raise ValueError(f"path: {os.fspath(path)} holds no poses (only comments or blank lines)")
    mat = np.array(rows, dtype=float)
    return mat[:, 0].copy(), mat[:, 1:4].copy(), mat[:, 4:8].copy()


def write_tum(path, timestamps, positions, quaternions=None):
    """Write a TUM trajectory file (``timestamp tx ty tz qx qy qz qw``, space separated).

    timestamps: (N,) seconds, strictly increasing. positions: (N, 3) metres (or (N, 2), written with
    z = 0). quaternions: (N, 4) unit quaternions in TUM order ``qx qy qz qw``; None writes the identity
    orientation (0 0 0 1). Values are written as Python's shortest round-trip repr, so :func:`read_tum` gives
    back exactly the same floats. evo's ``file_interface.read_tum_trajectory_file`` reads the result.

    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.txt")
    >>> write_tum(f, [0.0, 0.1], [[0., 0., 0.], [1., 0., 0.]])
    >>> read_tum(f)[1].tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path: expected a file path, got {type(path).__name__}")
    t = as_array(timestamps, "timestamps", ndim=1)
    p = as_points(positions, "positions")
    if p.shape[0] != t.shape[0]:
        raise ValueError(f"positions: expected {t.shape[0]} rows to match timestamps, got {p.shape[0]}")
    if p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(len(p))])
    if np.any(np.diff(t) <= 0):
        raise ValueError("timestamps: expected strictly increasing times")
    if quaternions is None:
        q = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
    else:
        q = _unit_quaternions(quaternions, t.shape[0], "timestamps")
    mat = np.column_stack([t, p, q])
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# timestamp tx ty tz qx qy qz qw\n")
        for row in mat:
            fh.write(" ".join(repr(float(v)) for v in row) + "\n")


def _unit_quaternions(quaternions, rows, against):
    """Validate (rows, 4) unit quaternions (TUM ``qx qy qz qw`` order), one per row of ``against``."""
    q = as_array(quaternions, "quaternions", ndim=2, last_dim=4)
    if q.shape[0] != rows:
        raise ValueError(f"quaternions: expected {rows} rows to match {against}, got {q.shape[0]}")
    norms = np.linalg.norm(q, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        raise ValueError(f"quaternions: expected unit quaternions, got norms from {norms.min():.6g} to {norms.max():.6g}")
    return q


def poses_from_tum(positions, quaternions):
    """SE(3) poses (N, 4, 4) from TUM positions (N, 3) and unit quaternions (N, 4) in ``qx qy qz qw`` order.

    ``P_i = [[R(q_i), t_i], [0, 0, 0, 1]]`` with ``R(q)`` from :class:`scipy.spatial.transform.Rotation`
    (whose default quaternion order is TUM's). Use it to feed :func:`read_tum` output to :func:`rpe`.

    >>> P = poses_from_tum([[1., 2., 3.]], [[0., 0., 0., 1.]])
    >>> P.shape, P[0, :3, 3].tolist(), bool(np.allclose(P[0, :3, :3], np.eye(3)))
    ((1, 4, 4), [1.0, 2.0, 3.0], True)
    """
    from scipy.spatial.transform import Rotation

    p = as_array(positions, "positions", ndim=2, last_dim=3)
    q = _unit_quaternions(quaternions, p.shape[0], "positions")
    poses = np.tile(np.eye(4), (p.shape[0], 1, 1))
    poses[:, :3, :3] = Rotation.from_quat(q).as_matrix()
    poses[:, :3, 3] = p
    return poses
