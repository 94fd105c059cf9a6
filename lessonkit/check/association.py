"""Association of two tracks' stamps: nearest stamp within a tolerance (evo's rule) or interpolation.

:func:`associate` pairs each stamp of the shorter list with the nearest one of the longer list when
``|dt| <= t_max_diff`` (evo's ``matching_time_indices``, ties to the earlier stamp). :func:`interpolate_truth`
evaluates the truth at the estimate's stamps instead, between two truth stamps each within
``t_max_diff`` (position linearly, orientation by slerp).
"""
from __future__ import annotations

import math

import numpy as np

from .track import CheckError, Track

__all__ = ["associate", "interpolate_truth"]


def _check_t_max_diff(t_max_diff):
    if not (isinstance(t_max_diff, (int, float)) and math.isfinite(t_max_diff) and t_max_diff >= 0):
        raise CheckError(f"--t-max-diff: expected a time >= 0 in seconds, got {t_max_diff!r}")


def associate(t_a, t_b, t_max_diff=0.01):
    """Indices ``(ia, ib)`` pairing stamps of ``t_a`` and ``t_b`` (both sorted, seconds).

    The shorter list is matched into the longer one by nearest stamp, kept when ``|dt| <= t_max_diff``;
    on a tie the earlier stamp wins. This is evo's ``matching_time_indices`` rule, vectorised.
    """
    _check_t_max_diff(t_max_diff)
    swap = len(t_b) < len(t_a)
    s, long_ = (t_b, t_a) if swap else (t_a, t_b)
    j = np.searchsorted(long_, s, side="right")
    j = np.minimum(j, len(long_) - 1)
    ub = long_[j] - s
    lb = np.where(j > 0, s - long_[np.maximum(j - 1, 0)], np.inf)
    inside = (s >= long_[0] - t_max_diff) & (s <= long_[-1] + t_max_diff)
    pick_ub = (ub <= t_max_diff) & (ub < lb)
    pick_lb = ~pick_ub & (lb <= t_max_diff) & (lb <= ub)
    keep = inside & (pick_ub | pick_lb)
    js = np.where(pick_ub, j, j - 1)[keep]
    ks = np.flatnonzero(keep)
    return (js, ks) if swap else (ks, js)


def interpolate_truth(truth, t, t_max_diff=0.01):
    """``(keep, poses)``: the truth evaluated at the stamps ``t[keep]`` (a Track with ``t[keep]``).

    A stamp is kept when it lies in ``[t_i, t_{i+1}]`` of two consecutive truth stamps that are both
    within ``t_max_diff`` of it (an exact match needs only itself). Position: linear interpolation;
    orientation (when the truth has one): spherical linear interpolation (``scipy...Slerp``).
    """
    from scipy.spatial.transform import Rotation, Slerp

    _check_t_max_diff(t_max_diff)
    tt = truth.t
    t = np.asarray(t, dtype=float)
    j = np.searchsorted(tt, t, side="right")           # tt[j-1] <= t < tt[j]
    exact = (j > 0) & (tt[np.maximum(j - 1, 0)] == t)
    inner = (j > 0) & (j < tt.size)
    lo = tt[np.clip(j - 1, 0, tt.size - 1)]
    hi = tt[np.clip(j, 0, tt.size - 1)]
    keep = exact | (inner & (t - lo <= t_max_diff) & (hi - t <= t_max_diff))
    tk = t[keep]
    p = np.column_stack([np.interp(tk, tt, truth.p[:, d]) for d in range(3)])
    q = None
    if truth.q is not None:
        q = Slerp(tt, Rotation.from_quat(truth.q))(np.clip(tk, tt[0], tt[-1])).as_quat()
        ex = exact[keep]
        q[ex] = truth.q[j[keep][ex] - 1]               # exact stamps: the logged quaternion itself
    out = Track(t=tk.copy(), p=p, q=q, source=truth.source, kind=truth.kind, exclusions=dict(truth.exclusions),
                meta=dict(truth.meta))
    return keep, out
