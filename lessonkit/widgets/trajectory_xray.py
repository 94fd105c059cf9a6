"""Chapter 6 widget: the trajectory X-ray (a ground-truth loop, a morphing estimate, ATE and RPE gauges, Umeyama)."""
from __future__ import annotations

import math

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

#: the warehouse loop (the JS reads it from the generated ``static/_constants.js``):
#: a rounded rectangle, straights of ``straight_x`` and ``straight_y`` metres joined by quarter circles
#: of ``radius`` metres, driven anticlockwise from the middle of its southern straight, sampled at
#: ``intervals`` equal steps of arc length (so the last pose is the first: the loop closes).
LOOP = {"straight_x": 14.0, "straight_y": 6.0, "radius": 3.0, "intervals": 60}
#: error sizes at amount = 1: the lesson's zigzag (0.2 m lateral, alternating) and drift (0.1 m north per
#: metre travelled, i.e. 10 % of distance)
ZIGZAG_M = 0.2
DRIFT_PER_M = 0.1
MODES = ("zigzag", "drift", "mixed")
PATHS = ("loop", "straight")
ALIGNMENTS = ("none", "se", "sim")


def _loop_segments():
    """The loop as segments ``(kind, a, b, length)``: lines ``('line', start, heading)`` and anticlockwise
    arcs ``('arc', centre, start angle)``."""
    hx, ly, r = LOOP["straight_x"] / 2, LOOP["straight_y"], LOOP["radius"]
    q = math.pi * r / 2
    return [("line", (0.0, 0.0), 0.0, hx), ("arc", (hx, r), -math.pi / 2, q),
            ("line", (hx + r, r), math.pi / 2, ly), ("arc", (hx, r + ly), 0.0, q),
            ("line", (hx, 2 * r + ly), math.pi, 2 * hx), ("arc", (-hx, r + ly), math.pi / 2, q),
            ("line", (-hx - r, r + ly), 3 * math.pi / 2, ly), ("arc", (-hx, r), math.pi, q),
            ("line", (-hx, 0.0), 0.0, hx)]


def _loop_pose(s):
    """Position (x, y) and heading (rad) at arc length ``s`` (m) along the loop."""
    r = LOOP["radius"]
    segs = _loop_segments()
    for i, (kind, a, b, length) in enumerate(segs):
        if s <= length or i == len(segs) - 1:
            if kind == "line":
                return (a[0] + s * math.cos(b), a[1] + s * math.sin(b)), b
            phi = b + s / r
            return (a[0] + r * math.cos(phi), a[1] + r * math.sin(phi)), phi + math.pi / 2
        s -= length
    raise AssertionError("unreachable")


def ground_truth(path="loop"):
    """Ground-truth poses ``(positions (N, 2), headings (N,), distance travelled (N,))``, metres / rad.

    ``'loop'``: the warehouse loop of :data:`LOOP`. ``'straight'``: the lesson's five poses (0, 0) ... (4, 0).

    >>> g, psi, s = ground_truth("straight")
    >>> g.tolist()[-1], s.tolist()
    ([4.0, 0.0], [0.0, 1.0, 2.0, 3.0, 4.0])
    """
    if path not in PATHS:
        raise ValueError(f"path: expected one of {PATHS}, got {path!r}")
    if path == "straight":
        k = np.arange(5.0)
        return np.column_stack([k, np.zeros(5)]), np.zeros(5), k
    length = sum(seg[3] for seg in _loop_segments())
    s = length * np.arange(LOOP["intervals"] + 1) / LOOP["intervals"]
    poses = [_loop_pose(v) for v in s]
    return np.array([p for p, _ in poses]), np.array([h for _, h in poses]), s


def xray_paths(path="loop", mode="zigzag", amount=1.0):
    """Ground truth and the morphed estimate, both (N, 2) in metres.

    ``est_k = gt_k + z_k n_k + d_k (0, 1)`` with ``n_k`` the truth's left normal at pose k,
    ``z_k = 0.2 a_z (-1)^(k+1)`` for k >= 1 (``z_0 = 0``: jitter that cancels) and ``d_k = 0.1 a_d s_k``
    with ``s_k`` the distance travelled (a bias that accumulates: 10 % of distance at a_d = 1).
    ``mode`` sets ``(a_z, a_d)``: zigzag ``(amount, 0)``, drift ``(0, amount)``, mixed ``(amount, amount)``.
    On the straight path at ``amount=1`` these are the lesson's Z and D.

    >>> gt, est = xray_paths("straight", "zigzag")
    >>> est[:, 1].round(3).tolist()
    [0.0, 0.2, -0.2, 0.2, -0.2]
    >>> xray_paths("straight", "drift")[1][:, 1].round(3).tolist()
    [0.0, 0.1, 0.2, 0.3, 0.4]
    """
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
    if isinstance(amount, bool) or not np.isfinite(amount) or amount < 0:
        raise ValueError(f"amount: expected a finite number >= 0, got {amount!r}")
    gt, psi, s = ground_truth(path)
    az = amount if mode in ("zigzag", "mixed") else 0.0
    ad = amount if mode in ("drift", "mixed") else 0.0
    k = np.arange(len(gt))
    z = np.where(k == 0, 0.0, ZIGZAG_M * az * np.where(k % 2 == 1, 1.0, -1.0))
    normal = np.column_stack([-np.sin(psi), np.cos(psi)])
    est = gt + z[:, None] * normal + (DRIFT_PER_M * ad * s)[:, None] * np.array([0.0, 1.0])
    return gt, est


def xray_metrics(path="loop", mode="zigzag", amount=1.0, align="none", rpe_delta=1):
    """The widget's numbers from :mod:`lessonkit.trajectory`: ATE under every alignment, RPE, drift.

    ``rpe_delta`` is the RPE step in frames, capped at N - 1 (the straight path has five poses).

    >>> m = xray_metrics("straight", "zigzag")
    >>> round(m["ate"], 3), round(m["rpe"], 3), round(m["drift_percent"], 1)
    (0.179, 0.361, 5.0)
    """
    from ..trajectory import ate, ate_details, drift_rate, path_length, rpe

    if align not in ALIGNMENTS:
        raise ValueError(f"align: expected one of {ALIGNMENTS}, got {align!r}")
    gt, est = xray_paths(path, mode, amount)
    key = {"none": None, "se": "se", "sim": "sim"}
    by = {a: ate(gt, est, align=key[a]) for a in ALIGNMENTS}
    d = ate_details(gt, est, align=key[align])
    return {"gt": gt, "est": est, "aligned": d.aligned, "errors": d.errors, "ate": by[align], "ate_by_alignment": by,
            "rpe": rpe(gt, est, min(int(rpe_delta), len(gt) - 1)), "drift_percent": drift_rate(gt, est), "path_length": path_length(gt),
            "rotation_deg": math.degrees(math.atan2(d.R[1, 0], d.R[0, 0])), "translation": d.t.tolist(), "scale": d.s}


class TrajectoryXray(LessonWidget):
    """Morph an odometry estimate of a ground-truth loop and read ATE, RPE and drift off two gauges.

    ``mode`` (``zigzag`` / ``drift`` / ``mixed``) and ``amount`` shape the estimate (see
    :func:`xray_paths`); ``path`` is the warehouse loop or the lesson's straight five poses; ``align``
    is the alignment the ATE uses: ``'none'`` (the estimate starts at the first true pose, as odometry
    does), ``'se'`` (Umeyama rotation + translation) or ``'sim'`` (also scale). The Align button
    animates the Umeyama fit. RPE (over ``rpe_delta`` frames) and drift (terminal error / distance, %) need no
    alignment. The front end writes back ``ate``, ``rpe``, ``drift_percent`` (%), ``alignment``
    (method, rotation_deg, translation, scale), ``ate_by_alignment`` and ``forgiven`` (the fraction of
    the unaligned ATE the alignment removed).

    >>> w = TrajectoryXray(mode="drift", align="se")
    >>> w.mode, w.align, w.path
    ('drift', 'se', 'loop')
    """

    widget_name = "trajectory_xray"
    js_constants = {"LOOP": LOOP, "ZIGZAG_M": ZIGZAG_M, "DRIFT_PER_M": DRIFT_PER_M, "MODES": MODES, "PATHS": PATHS,
                    "ALIGNMENTS": ALIGNMENTS}
    _module = "trajectory_xray.js"
    caption = ("Trajectory X-ray: the teal ground-truth loop and the orange estimate, per-pose ATE and "
               "per-step RPE errors along the run, and the two gauges, for zigzag and drift estimates.")
    alt = ("Two rows. Top, a zigzag estimate hugging the teal loop: the RPE bar is twice the ATE bar. "
           "Bottom, a smoothly drifting estimate that ends metres from its start: the ATE bar is long, the "
           "RPE bar short, and full SE alignment shortens ATE.")
    probe = ("Error size (× lesson)", [f"{0.04 * i:.2f}" for i in range(50)])

    mode = t.Enum(MODES, default_value="zigzag", help="zigzag / drift / mixed").tag(sync=True, control=True)
    path = t.Enum(PATHS, default_value="loop", help="the warehouse loop or the lesson's straight five poses").tag(sync=True, control=True)
    amount = t.Float(1.0, min=0.0, max=2.0, help="error size in units of the lesson's (0.2 m zigzag, 10 % drift)").tag(sync=True, control=True)
    align = t.Enum(ALIGNMENTS, default_value="none", help="ATE alignment: none (first pose), se, sim").tag(sync=True, control=True)
    rpe_delta = t.Int(1, min=1, max=10, help="RPE step in frames (capped at N - 1 poses)").tag(sync=True, control=True)
    # written by the front end
    ate = t.Float(None, allow_none=True, help="ATE under `align` (m)").tag(sync=True)
    rpe = t.Float(None, allow_none=True, help="RPE over rpe_delta frames, no alignment (m)").tag(sync=True)
    drift_percent = t.Float(None, allow_none=True, help="terminal error / distance travelled (%)").tag(sync=True)
    path_length = t.Float(None, allow_none=True, help="distance travelled by the ground truth (m)").tag(sync=True)
    alignment = t.Dict(help="the fitted transform: method, rotation_deg, translation (m), scale").tag(sync=True)
    ate_by_alignment = t.Dict(help="ATE (m) under none / se / sim").tag(sync=True)
    forgiven = t.Float(None, allow_none=True, help="1 - ATE(align) / ATE(none)").tag(sync=True)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(path=controls["path"], amount=controls["amount"], align=controls["align"],
                            rpe_delta=controls.get("rpe_delta", 1))


def fallback_png(path="loop", amount=1.0, align="none", rpe_delta=1) -> bytes:
    """Zigzag (top) and drift (bottom) on the same truth: the map, the errors along the run, the gauges."""
    fig = Figure(figsize=(10.5, 7.6), layout="constrained")
    axs = fig.subplots(2, 3, width_ratios=[1.25, 1.2, 0.7])
    for row, mode in zip(axs, ("zigzag", "drift")):
        m = xray_metrics(path, mode, amount, align, rpe_delta)
        gt, est, al = m["gt"], m["est"], m["aligned"]
        ax = row[0]
        ax.plot(gt[:, 0], gt[:, 1], "-o", ms=3, color=palette.TRUTH, lw=2, label="ground truth")
        ax.plot(al[:, 0], al[:, 1], "-o", ms=2.5, color=palette.HONEST, lw=1.3,
                label="estimate" + ("" if align == "none" else f" ({align.upper()}-aligned)"))
        for g, e in zip(gt, al):
            ax.plot([g[0], e[0]], [g[1], e[1]], color=palette.MEASUREMENT, lw=0.6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set(xlabel="east [m]", ylabel="north [m]", title=f"{mode}: map")
        ax.legend(fontsize="small", loc="best")
        ax = row[1]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(gt, axis=0), axis=1))])
        d = min(int(rpe_delta), len(gt) - 1)
        step_err = np.linalg.norm((est[d:] - est[:-d]) - (gt[d:] - gt[:-d]), axis=1)
        ax.plot(s, m["errors"], "-o", ms=2.5, color=palette.HONEST, label="per-pose error (ATE)")
        ax.plot(s[d:], step_err, "-s", ms=2.5, color=palette.OVERCONFIDENT,
                label="per-step error (RPE)" if d == 1 else f"error over {d} steps (RPE)")
        ax.set(xlabel="distance travelled [m]", ylabel="error [m]", title="errors along the run")
        ax.legend(fontsize="small")
        ax = row[2]
        vals = [m["ate"], m["rpe"]]
        ax.barh([1, 0], vals, color=[palette.HONEST, palette.OVERCONFIDENT])
        for y, v in zip([1, 0], vals):
            ax.text(v, y, f" {v:.3f} m", va="center", fontsize="small")
        ax.set_yticks([1, 0], ["ATE", "RPE"])
        ax.set_xlim(0, max(max(vals) * 1.6, 0.05))
        ax.set(xlabel="error [m]", title=f"drift {m['drift_percent']:.1f} % of distance")
        for a in row:
            style_axes(a)
    fig.suptitle(f"ATE vs RPE on the {path} (alignment: {align})")
    return figure_png(fig)
