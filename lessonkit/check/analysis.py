"""The consistency / accuracy analysis behind ``lessonkit check``: errors, NEES blocks, one estimate
against its truth (:func:`analyse_pair`) or against a second estimate (:func:`analyse_against`), NIS.

Steps 1-2 live in :mod:`.association` and :mod:`.alignment`, the statistics of 5-8 in :mod:`.stats`,
the accuracy of 10 in :mod:`.accuracy`. Protocol (every choice below is written into the JSON summary
and the report):

1. **Association**: by default each pose of the shorter track is paired with the nearest stamp of the
   longer one when ``|dt| <= t_max_diff`` (the same rule and tie-break as evo's ``--t_max_diff``);
   unpaired poses are counted. With ``interpolate=True`` (``--interpolate``) the truth is instead
   evaluated at every estimate stamp that lies between two truth stamps each within ``t_max_diff`` of
   it (so the bracketing gap is at most ``2 t_max_diff``): position linearly, orientation by slerp
   (scipy's ``Slerp``); an estimate stamp equal to a truth stamp takes that pose. The position error of
   linear interpolation is at most ``a h^2 / 8`` for a path with acceleration ``a`` and gap ``h``.
2. **Alignment** of the estimate onto the truth: ``none``; ``first`` (the first estimated pose is moved
   onto the first true pose, evo's ``--align_origin``); ``se`` / ``sim`` (Umeyama on the associated
   positions, without / with scale); ``posyaw`` (yaw and translation, 4-DoF least squares). The
   estimate's covariance is rotated with it:
   ``P' = J P J^T``, ``J = blockdiag(s R, R)`` (position block also scaled by ``s``).
3. **Errors**: position ``e_p = p_true - p_est`` (world frame, metres); orientation
   ``e_r = Log(R_true R_est^T)``, a rotation vector about the world axes (rad), the small-angle
   counterpart of the ROS covariance's roll/pitch/yaw block. Planar data (z, roll and pitch zero in
   both tracks) use x, y and yaw only.
4. **NEES** per sample for position (3 DoF, 2 planar), orientation (3 DoF, heading 1 planar) and the
   full pose (6, 3 planar), each ``e^T P^-1 e`` over its own block, on the messages whose covariance
   is initialised over that block (an all-zero or >= 1e5 variance is "unknown": excluded and counted).
5. **One run**: NEES samples of a filter are correlated in time, so the run average is judged against
   ``chi2(n N_eff) / N_eff`` with ``N_eff = N / tau``, ``tau = 1 + 2 sum_k rho_k`` the integrated
   autocorrelation time of the NEES series. tau is not estimated from the NEES series itself (a squared,
   heavy-tailed series whose sample autocorrelations are too noisy on a short run: with Sokal's and
   Geyer's estimates it flagged 7.2 % of 1,200 honest 600-sample verdicts, more on some seed sets) but
   from the whitened errors ``w = L^-1 e`` (``P = L L^T``): for Gaussian errors Isserlis' theorem
   gives ``rho_k = ||Gamma_k||_F^2 / ||Gamma_0||_F^2`` with ``Gamma_k`` the lag-k autocovariance of ``w``,
   and ``Gamma_k`` comes from a vector autoregression of ``w`` fitted by
   Yule-Walker, its order chosen by BIC (:func:`nees_autocorrelation_time`). On honest 600-sample runs of
   the course's filters the test then flagged 3.8 to 6.2 % on three sets of fresh seeds (400 to 600
   verdicts each; ``tests/check`` asserts a Binomial(400, 0.05) tolerance on one of them). The
   windowed averages use the same correction (``W_eff = W / tau``). Each block (position, orientation,
   pose, NIS) is its own 5 % test, so the blocks together flag an honest filter more often (about 10 % of
   honest runs get at least one flag); the *run verdict*, which ``--fail-on`` uses, combines them with
   Holm's correction (:func:`run_verdict`), which keeps an honest log's chance of failing it at 5 %.
6. **Campaign** (R runs of one scenario): the per-time average across runs against
   ``chi2(R n) / R`` (runs are independent), and the grand average against ``chi2(n N_eff) / N_eff``
   with ``N_eff = R T / tau``, tau the larger of the runs' mean tau and the one implied by the spread
   of the run means (``var(run mean) = var(NEES) tau / T``, which independent runs measure without a model).
7. **Coverage**: the fraction of samples inside the 95 % ellipsoid (``NEES <= chi2.ppf(0.95, n)``).
8. **NIS** when innovations ``nu`` and their ``S`` are logged (no truth needed), same statistics, tau
   from the whitened innovations. Only CSV carries them (the estimate's ``nu_*``/``S_*_*`` columns, or a
   separate ``--innovations`` file beside a bag): no ROS pose message has a field for them.
9. **No truth** (``against``): the difference ``d = p_a - p_b`` with covariance ``P_a + P_b``, which
   assumes the two estimators' errors are independent (shared sensors make that covariance too large
   and the verdict lean to underconfident).
10. **Accuracy**: ATE (RMSE of aligned position errors, and of rotation angles in degrees), RPE
    (translation and rotation of the relative poses over ``delta`` frames or metres, evo's
    ``evo_rpe --delta N --delta_unit f|m``) and drift (terminal error / path length), all computed on
    the aligned estimate, the alignment stated.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .accuracy import accuracy
from .alignment import align, alignment_transform, is_planar
from .association import associate, interpolate_truth
from .readers import covariance_validity
from .stats import run_verdict, single_run_stats
from .track import DIMS, CheckError, Track

__all__ = ["errors", "block_dims", "whiten", "nees_blocks", "nis_stats", "PairResult", "analyse_pair",
           "analyse_against", "run_verdict"]


# ------------------------------------------------------------------------------------------------
# 3-4. errors and NEES
# ------------------------------------------------------------------------------------------------
def errors(truth, est):
    """``(e_p (N, 3), e_r (N, 3) or None)``: position and world-frame rotation-vector errors."""
    e_p = truth.p - est.p
    e_r = None
    if truth.q is not None and est.q is not None:
        e_r = (Rotation.from_quat(truth.q) * Rotation.from_quat(est.q).inv()).as_rotvec()
    return e_p, e_r


def block_dims(planar):
    """The dimension indices (ROS order) of the position, orientation and pose blocks."""
    if planar:
        return {"position": [0, 1], "orientation": [5], "pose": [0, 1, 5]}
    return {"position": [0, 1, 2], "orientation": [3, 4, 5], "pose": [0, 1, 2, 3, 4, 5]}


def _contiguous(dims):
    return list(dims) == list(range(dims[0], dims[-1] + 1))


def _block(C, dims):
    """``C[:, dims][:, :, dims]`` of a stack of matrices, a view when ``dims`` is a range."""
    if _contiguous(dims):
        return C[:, dims[0]:dims[-1] + 1, dims[0]:dims[-1] + 1]
    idx = np.asarray(dims)
    return C[:, idx[:, None], idx]


def whiten(v, P):
    """``w = L^-1 v`` with ``P = L L^T`` (Cholesky), batched over rows: ``v`` (N, n), ``P`` (N, n, n).

    ``w^T w = v^T P^-1 v`` is the NEES (or NIS); under an honest ``P`` the rows of ``w`` have identity
    covariance, which is what :func:`nees_autocorrelation_time` models.
    """
    L = np.linalg.cholesky(P)
    n = v.shape[1]
    w = np.empty_like(v, dtype=float)
    for i in range(n):   # forward substitution, vectorised over the rows (n <= 6 here)
        acc = v[:, i] - np.einsum("nj,nj->n", L[:, i, :i], w[:, :i]) if i else v[:, i]
        w[:, i] = acc / L[:, i, i]
    return w


def nees_blocks(e_p, e_r, cov, covered, planar, *, white=None, valid=None):
    """``{block: (nees (M,), dof, rows (M,))}`` for every block whose errors and covariance are available.

    ``valid`` (N, 6) bool: the variances initialised in each message (:func:`.readers.covariance_validity`);
    a block uses the ``rows`` whose dimensions are all initialised (default: every row). When ``white``
    is a dict it receives ``{block: w (M, dof)}``, the whitened errors (see :func:`whiten`).
    """
    out = {}
    if cov is None or covered is None:
        return out
    if valid is None:
        valid = np.ones((len(e_p), 6), dtype=bool)
    e = np.concatenate([e_p, e_r if e_r is not None else np.full_like(e_p, np.nan)], axis=1)
    for name, dims in block_dims(planar).items():
        if not all(covered[d] for d in dims):
            continue
        if e_r is None and any(d >= 3 for d in dims):
            continue
        rows = np.flatnonzero(valid[:, dims].all(axis=1))
        if rows.size < 2:
            continue
        P, v = _block(cov, dims), e[:, dims[0]:dims[-1] + 1] if _contiguous(dims) else e[:, dims]
        if rows.size < len(e):
            P, v = P[rows], v[rows]
        # the covariances were validated (symmetric, positive definite) by readers.check_covariances;
        # e^T P^-1 e = |L^-1 e|^2 (a test checks it equals lessonkit.nees)
        w = whiten(v, P)
        out[name] = (np.einsum("ni,ni->n", w, w), len(dims), rows)
        if white is not None:
            white[name] = w
    return out



def nis_stats(track, *, confidence=0.95, window=None):
    """NIS statistics of a track that logs innovations; None when it does not."""
    if track.nu is None:
        return None
    has = np.all(np.isfinite(track.nu), axis=1)
    bad_s = has & ~np.all(np.isfinite(track.S), axis=(1, 2))
    has &= ~bad_s
    if has.sum() < 2:
        return None
    w = whiten(track.nu[has], track.S[has])
    q = np.einsum("ni,ni->n", w, w)
    st = single_run_stats(q, track.nu.shape[1], confidence=confidence, window=window, white=w)
    st["rows_without_update"] = int(np.count_nonzero(~has) - np.count_nonzero(bad_s))
    st["rows_excluded_nan_S"] = int(np.count_nonzero(bad_s))
    st["_t"] = track.t[has]
    st["_q"] = q
    return st



# ------------------------------------------------------------------------------------------------
# one estimate against truth, or against another estimate
# ------------------------------------------------------------------------------------------------
@dataclass
class PairResult:
    """Everything computed for one estimate against its truth (or a second estimate)."""

    summary: dict
    truth: Track
    est: Track
    e_p: np.ndarray
    e_r: np.ndarray | None
    nees: dict
    planar: bool
    labels: tuple = ("truth", "estimate (aligned)", "error (truth − estimate)", "claimed ±3σ")


def _assoc(truth, est, t_max_diff, tname, ename, interpolate=False):
    if interpolate:
        keep, tr = interpolate_truth(truth, est.t, t_max_diff)
        ie = np.flatnonzero(keep)
        it = ie    # for the messages below: the count of pairs
    else:
        it, ie = associate(truth.t, est.t, t_max_diff)
    if it.size == 0:
        raise CheckError(
            f"no {ename} stamp lies within {t_max_diff} s of a {tname} stamp: {ename} covers "
            f"[{est.t[0]:.3f}, {est.t[-1]:.3f}] s, {tname} [{truth.t[0]:.3f}, {truth.t[-1]:.3f}] s "
            f"(different clocks? raise --t-max-diff or use --t-offset)")
    if it.size < 2:
        raise CheckError(f"only {it.size} {ename} pose lies within {t_max_diff} s of a {tname} stamp; need >= 2")
    info = {"method": "interpolated (linear position, slerp orientation)" if interpolate else "nearest stamp",
            "t_max_diff_s": t_max_diff, f"{ename}_poses": len(est), f"{tname}_poses": len(truth),
            "pairs": int(it.size), f"{ename}_unpaired": int(len(est) - it.size)}
    if interpolate:
        j = np.searchsorted(truth.t, est.t[ie], side="right")
        gap = truth.t[np.minimum(j, len(truth) - 1)] - truth.t[j - 1]
        info["max_truth_gap_s"] = float(np.max(np.where(truth.t[j - 1] == est.t[ie], 0.0, gap)))
        return tr, est.take(ie), info
    info["max_abs_dt_s"] = float(np.max(np.abs(truth.t[it] - est.t[ie])))

    def every(idx, tr):
        return idx.size == len(tr) and idx[0] == 0 and idx[-1] == len(tr) - 1

    # all poses paired in order: no copy needed
    return (truth if every(it, truth) else truth.take(it)), (est if every(ie, est) else est.take(ie)), info


def analyse_pair(truth, est, *, align_mode="se", t_max_diff=0.01, dims="auto", confidence=0.95, window=None,
                 interpolate=False, delta=1, delta_unit="f"):
    """Associate (or interpolate the truth), align, and compute the NEES / accuracy statistics of ``est``
    (RPE over ``delta`` frames, ``delta_unit='f'``, or metres, ``'m'``)."""
    tr, es, assoc = _assoc(truth, est, t_max_diff, "truth", "estimate", interpolate)
    planar = is_planar(tr, es) if dims == "auto" else dims == "2d"
    R, t, s = alignment_transform(tr, es, align_mode, planar)
    al = align(es, R, t, s)
    e_p, e_r = errors(tr, al)
    white = {}
    blocks = nees_blocks(e_p, e_r, al.cov, al.covered, planar, white=white, valid=covariance_validity(al))
    cons = {}
    for name, (q, dof, rows) in blocks.items():
        cons[name] = single_run_stats(q, dof, confidence=confidence, window=window, white=white[name])
        cons[name]["messages_excluded_uninitialised"] = int(len(e_p) - rows.size)
    acc = accuracy(tr, al, delta=delta, delta_unit=delta_unit)
    notes = []
    if not al.has_cov:
        notes.append("The estimate carries no covariance: only the accuracy part (ATE, RPE, drift) is reported; "
                     "no consistency verdict is possible.")
    elif e_r is None and al.covered[3:].any():
        notes.append("Orientation covariance present but the truth has no orientation: orientation NEES skipped.")
    missing = [b for b in block_dims(planar) if b not in blocks]
    if al.has_cov and missing:
        notes.append("Not assessed (no covariance or no orientation for these dimensions): " + ", ".join(missing) + ".")
    summary = {
        "association": assoc,
        "alignment": {"mode": align_mode, "R": R.tolist(), "t_m": t.tolist(), "scale": s,
                      "covariance": "rotated with the estimate: P' = J P J^T, J = blockdiag(s R, R)"},
        "planar": planar,
        "dims": {k: [DIMS[d] for d in v] for k, v in block_dims(planar).items()},
        "accuracy": acc,
        "consistency": cons,
        "notes": notes,
    }
    return PairResult(summary=summary, truth=tr, est=al, e_p=e_p, e_r=e_r,
                      nees={k: v for k, v in blocks.items()}, planar=planar)


def analyse_against(a, b, *, t_max_diff=0.01, dims="auto", confidence=0.95, window=None):
    """Consistency of the difference of two estimators (no truth): ``d = p_a - p_b``, ``P_a + P_b``."""
    ta, tb, assoc = _assoc(b, a, t_max_diff, "other", "estimate")
    if not (ta.has_cov and tb.has_cov):
        raise CheckError("--against needs a covariance on both topics (the difference's covariance is P_a + P_b)")
    planar = is_planar(ta, tb) if dims == "auto" else dims == "2d"
    e_p, e_r = errors(ta, tb)  # ta is the *other* estimate in the truth slot: d = p_other - p_est
    covered = ta.covered & tb.covered
    white = {}
    blocks = nees_blocks(e_p, e_r, ta.cov + tb.cov, covered, planar, white=white,
                         valid=covariance_validity(ta) & covariance_validity(tb))
    cons = {name: single_run_stats(q, dof, confidence=confidence, window=window, white=white[name])
            for name, (q, dof, _) in blocks.items()}
    if not cons:
        raise CheckError("--against: the two topics share no covariance block (position / orientation)")
    diff_rms = float(np.sqrt(np.mean(np.sum(e_p**2, axis=1))))
    summary = {
        "association": assoc,
        "alignment": {"mode": "none", "note": "both estimates are taken to be in the same frame"},
        "planar": planar,
        "dims": {k: [DIMS[d] for d in v] for k, v in block_dims(planar).items()},
        "difference": {"rms_position_difference_m": diff_rms,
                       "assumption": "the two estimators' errors are independent, so Cov(p_a - p_b) = P_a + P_b; "
                                     "shared sensors or a common prior correlate them and make this covariance too "
                                     "large (the verdict then leans to underconfident)"},
        "consistency": cons,
        "notes": ["No truth: this tests whether the two estimators' disagreement is explained by their claimed "
                  "covariances, not whether either is right."],
    }
    shown = tb.take(np.arange(len(tb)))       # the estimate, carrying the difference's covariance for plots
    shown.cov, shown.covered = ta.cov + tb.cov, covered
    return PairResult(summary=summary, truth=ta, est=shown, e_p=e_p, e_r=e_r, nees=blocks, planar=planar,
                      labels=("other estimate", "estimate", "difference (other − estimate)", "±3σ of P_est + P_other"))
