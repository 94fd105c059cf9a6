"""Accuracy of an aligned, associated estimate: ATE and RPE (translation in metres, rotation in degrees),
path length and drift, with evo's definitions (``evo_ape`` / ``evo_rpe``).

* **ATE**: RMSE of the position errors (:func:`lessonkit.trajectory.ate_details`, the estimate being
  aligned already) and of the rotation angles ``|Log(R_true^T R_est)|`` (evo's ``rotation_angle_deg``).
* **RPE** over index pairs ``(i, j)``: the relative poses ``Q_ij = Q_i^-1 Q_j`` of truth and estimate,
  ``E_ij = Q_ij^-1 P_ij``; translation ``|t(E_ij)|`` and rotation angle of ``E_ij`` in degrees, RMSE over the
  pairs. The pairs come from :func:`lessonkit.trajectory.rpe_details` with ``all_pairs=False``, evo's
  default: ``--delta-unit f`` consecutive segments ``(0, d), (d, 2d), ...``; ``--delta-unit m`` evo's
  ``filter_pairs_by_path``: walk the path from pose 0 and keep the index at which the distance since the
  last kept index first reaches ``delta`` metres, then pair consecutive kept indices. Like ``evo_rpe``
  (without ``--pairs_from_reference``) the metres are measured along the (aligned) estimate's path.
* **Drift**: terminal position error / the truth's path length (:func:`lessonkit.trajectory.drift_rate`).
"""
from __future__ import annotations


import numpy as np
from scipy.spatial.transform import Rotation

from ..trajectory import ate_details, drift_rate, path_length, rpe_details
from .track import CheckError

__all__ = ["accuracy", "DELTA_UNITS"]

DELTA_UNITS = {"f": "frames", "m": "m"}


def _poses(p, q):
    P = np.tile(np.eye(4), (len(p), 1, 1))
    if q is not None:
        P[:, :3, :3] = Rotation.from_quat(q).as_matrix()
    P[:, :3, 3] = p
    return P


def _angles_deg(R):
    return np.degrees(np.linalg.norm(Rotation.from_matrix(R).as_rotvec(), axis=1))


def _rmse(x):
    return float(np.sqrt(np.mean(np.square(x))))


def accuracy(truth, est, *, delta=1, delta_unit="f"):
    """ATE, RPE (over ``delta`` frames or metres), path length and drift of an aligned, associated estimate.

    Keys ending in ``_m`` are metres, ``_deg`` degrees (rotation keys only when both tracks have orientations).
    """
    ate = ate_details(truth.p, est.p, align=None)
    has_rot = truth.q is not None and est.q is not None
    Pg, Pe = _poses(truth.p, truth.q), _poses(est.p, est.q)
    if delta_unit not in DELTA_UNITS:
        raise CheckError(f"--delta-unit: expected f (frames) or m (metres), got {delta_unit!r}")
    if delta_unit == "f" and not float(delta).is_integer():
        raise CheckError(f"--delta: expected a whole number of frames with --delta-unit f, got {delta:g}")
    try:
        if delta_unit == "f":
            rel = rpe_details(Pg, Pe, delta=int(delta), unit="frames", all_pairs=False)
            pairs, t_err = rel.pairs, rel.errors
        else:   # evo (pairs_from_reference off) measures the metres along the estimate's own path
            pairs = rpe_details(Pe, Pe, delta=float(delta), unit="m", all_pairs=False).pairs
    except ValueError as exc:
        raise CheckError(f"--delta {delta:g} --delta-unit {delta_unit}: {exc} ({len(truth)} associated poses)") from None
    i, j = pairs[:, 0], pairs[:, 1]
    if delta_unit == "m":
        loc_g = np.einsum("mba,mb->ma", Pg[i, :3, :3], Pg[j, :3, 3] - Pg[i, :3, 3])   # R_i^T (t_j - t_i)
        loc_e = np.einsum("mba,mb->ma", Pe[i, :3, :3], Pe[j, :3, 3] - Pe[i, :3, 3])
        t_err = np.linalg.norm(loc_e - loc_g, axis=1)
    length = path_length(truth.p)
    try:
        drift = drift_rate(truth.p, est.p)
    except ValueError:          # the truth does not move
        drift = float("nan")
    out = {"ate_rmse_m": ate.rmse, "ate_max_m": float(ate.errors.max()), "rpe_rmse_m": _rmse(t_err),
           "rpe_delta": f"{delta:g} " + ("m" if delta_unit == "m" else "frame" if delta == 1 else "frames"),
           "rpe_pairs": int(len(pairs)), "drift_percent": drift, "path_length_m": length,
           "terminal_error_m": float(ate.errors[-1]), "_ate_errors": ate.errors}
    if has_rot:
        Rg, Re = Pg[:, :3, :3], Pe[:, :3, :3]
        ate_rot = _angles_deg(np.einsum("nba,nbc->nac", Rg, Re))               # R_true^T R_est
        rel_g = np.einsum("mba,mbc->mac", Rg[i], Rg[j])
        rel_e = np.einsum("mba,mbc->mac", Re[i], Re[j])
        rpe_rot = _angles_deg(np.einsum("mba,mbc->mac", rel_g, rel_e))        # (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)
        out.update({"ate_rot_rmse_deg": _rmse(ate_rot), "ate_rot_max_deg": float(ate_rot.max()),
                    "rpe_rot_rmse_deg": _rmse(rpe_rot)})
    return out
