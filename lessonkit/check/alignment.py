"""Alignment of an associated estimate onto its truth, and the covariance rotated with it.

Modes: ``none``; ``first`` (the first estimated pose moved onto the first true pose, evo's
``--align_origin``); ``se`` / ``sim`` (Umeyama on the associated positions without / with scale,
:func:`lessonkit.trajectory.umeyama`); ``posyaw`` (4 degrees of freedom: a rotation about the vertical
axis and a translation, least squares, the alignment of visual-inertial odometry whose roll and pitch
gravity makes observable: ov_eval's ``posyaw``). The estimate's covariance is rotated with it:
``P' = J P J^T``, ``J = blockdiag(s R, R)``.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..trajectory import umeyama
from .track import CheckError

__all__ = ["ALIGN_MODES", "is_planar", "alignment_transform", "posyaw_transform", "align"]

ALIGN_MODES = ("none", "first", "se", "sim", "posyaw")


def posyaw_transform(gt, est):
    """``(R (3, 3), t (3,), 1.0)``: the yaw rotation ``R = Rz(theta)`` and translation minimising
    ``sum_i || gt_i - (R est_i + t) ||^2`` over ``theta`` and ``t`` (4-DoF least squares).

    Closed form: with both point sets centred, the sum is smallest at
    ``theta = atan2(sum(g_y e_x - g_x e_y), sum(g_x e_x + g_y e_y))``, and ``t = mean(gt) - R mean(est)``.
    A test checks it against a numerical least-squares solution.
    """
    g, e = np.asarray(gt, float), np.asarray(est, float)
    if g.shape != e.shape or g.ndim != 2 or g.shape[1] != 3 or len(g) < 2:
        raise CheckError(f"--align posyaw: needs at least 2 associated 3-D positions, got {len(g)}")
    gc, ec = g - g.mean(axis=0), e - e.mean(axis=0)
    a = float(np.sum(gc[:, 0] * ec[:, 0] + gc[:, 1] * ec[:, 1]))
    b = float(np.sum(gc[:, 1] * ec[:, 0] - gc[:, 0] * ec[:, 1]))
    if math.hypot(a, b) == 0.0:
        raise CheckError("--align posyaw: the associated positions do not spread in the horizontal plane; "
                         "the yaw is undetermined")
    th = math.atan2(b, a)
    R = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0], [0.0, 0.0, 1.0]])
    return R, g.mean(axis=0) - R @ e.mean(axis=0), 1.0


def is_planar(*tracks, tol=1e-9):
    """True when z, roll and pitch are zero (within ``tol``) in every track: the data live in the plane."""
    for tr in tracks:
        if np.any(np.abs(tr.p[:, 2]) > tol):
            return False
        if tr.q is not None and np.any(np.abs(tr.q[:, :2]) > tol):
            return False
    return True


def alignment_transform(truth, est, mode, planar=False):
    """``(R (3, 3), t (3,), s)`` that maps the associated estimate onto the truth for ``mode``."""
    if mode == "none":
        return np.eye(3), np.zeros(3), 1.0
    if mode == "first":
        if truth.q is not None and est.q is not None:
            R = (Rotation.from_quat(truth.q[0]) * Rotation.from_quat(est.q[0]).inv()).as_matrix()
        else:
            R = np.eye(3)
        return R, truth.p[0] - R @ est.p[0], 1.0
    if mode not in ALIGN_MODES:
        raise CheckError(f"--align: expected one of {', '.join(ALIGN_MODES)}, got {mode!r}")
    if mode == "posyaw":
        return posyaw_transform(truth.p, est.p)
    if len(truth) < 3:
        raise CheckError(f"--align {mode}: needs at least 3 associated poses, got {len(truth)}")
    d = 2 if planar else 3
    try:
        R2, t2, s = umeyama(truth.p[:, :d], est.p[:, :d], with_scale=(mode == "sim"))
    except ValueError as exc:
        raise CheckError(f"--align {mode}: {exc}") from None
    R, t = np.eye(3), np.zeros(3)
    R[:d, :d], t[:d] = R2, t2
    return R, t, float(s)


def align(est, R, t, s):
    """The estimate moved by ``p -> s R p + t``, orientation ``R R_est`` and covariance ``J P J^T``."""
    out = replace(est, exclusions=dict(est.exclusions))   # new arrays below; the others are shared, not copied
    if s == 1.0 and np.array_equal(R, np.eye(3)) and not np.any(t):
        return out
    out.p = s * est.p @ R.T + t
    if est.q is not None:
        out.q = (Rotation.from_matrix(R) * Rotation.from_quat(est.q)).as_quat()
    if est.cov is not None:
        J = np.zeros((6, 6))
        J[:3, :3], J[3:, 3:] = s * R, R
        out.cov = J @ est.cov @ J.T
    return out
