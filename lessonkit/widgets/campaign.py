"""Chapter 5 widget: a Monte Carlo campaign built run by run (bands, consistency overlay, CIs, paired seeds)."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette, sim
from ._base import LessonWidget, figure_png, style_axes

#: the widget's scenario (its JS reads it from the generated ``static/_constants.js``, ``js_constants``):
#: dt (s), q (m^2/s^3, the filter's assumed white-acceleration intensity) and r (m^2 per axis, its assumed
#: measurement variance) are lessonkit.sim's defaults; steps, qB (filter B's assumed q = 2 q), x0 and p0
#: (diagonal of the initial-error covariance) in the JS core's layout ``sim.JS_STATE_ORDER``.
SCENARIO = {"dt": sim.DEFAULT_DT, "q": sim.DEFAULT_Q, "r": sim.DEFAULT_R, "steps": 40, "qB": 2 * sim.DEFAULT_Q,
            "x0": [dict(x=0, y=0, vx=1, vy=1)[n] for n in sim.JS_STATE_ORDER],
            "p0": [dict(x=4, y=4, vx=1, vy=1)[n] for n in sim.JS_STATE_ORDER]}
MAX_RUNS = 400


class Campaign(LessonWidget):
    """Append Monte Carlo runs and watch single runs turn into evidence.

    World: a 2-D constant-velocity target whose process and measurement noise are ``mismatch`` times
    what filter A assumes (``mismatch = 1`` is honest; above 1 the world is noisier than the filter
    believes). Each of the ``runs`` runs has its own seed stream; filter A and filter B (which assumes
    2x the process noise) see the same runs when seeds are paired, and independent runs otherwise.

    The front end writes back, at timestep ``step``: ``variance_ratio`` (empirical / predicted position
    variance, [east, north]; 4 means the actual sigma is twice the claimed one) with ``ratio_band`` (its
    95% range for an honest filter and M runs) and ``verdict``; over the whole campaign: ``rmse`` and
    ``rmse_ci`` (m, from the per-run MSEs, :func:`lessonkit.campaign.mse_confidence_interval`), and the
    95% CI of filter B's minus filter A's per-run MSE (m^2) with paired seeds (``paired_ci``) and with
    independent ones (``unpaired_ci``), as :func:`lessonkit.campaign.paired_difference` computes them.

    >>> w = Campaign(runs=50, mismatch=4.0)
    >>> w.runs, w.mismatch, w.paired
    (50, 4.0, False)
    """

    widget_name = "campaign"
    js_constants = {"SCENARIO": SCENARIO}
    _module = "campaign.js"
    caption = ("A 50-run campaign: the 5-95% error band over time, the error cloud against the predicted "
               "and empirical 95% ellipses, the RMSE interval narrowing with M, and paired vs independent seeds.")
    alt = ("Four panels: an orange median error curve with a shaded 5 to 95 percent band over 40 seconds; "
           "a cloud of error dots with a dashed predicted ellipse and a solid teal empirical ellipse; an "
           "RMSE confidence band narrowing as runs accumulate; and two confidence bars for the difference "
           "of two filters, the paired one much shorter than the independent one.")
    probe = ("Runs M", [str(2 + 8 * i) for i in range(50)])

    runs = t.Int(4, min=2, max=MAX_RUNS, help="number of Monte Carlo runs M").tag(sync=True, control=True)
    step = t.Int(30, min=0, help="timestep of the consistency overlay (s, = step index at dt = 1 s)").tag(sync=True, control=True)
    mismatch = t.Float(1.0, min=0.1, max=10.0, help="world noise / filter's assumed noise (variance factor)").tag(sync=True, control=True)
    paired = t.Bool(False, help="give filter B the same seeds as filter A").tag(sync=True, control=True)
    seed = t.Int(5, min=0, help="campaign seed (run i draws from its own stream of it)").tag(sync=True)
    steps = t.Int(SCENARIO["steps"], help="time steps per run (fixed)", read_only=True).tag(sync=True)
    # written by the front end
    variance_ratio = t.List(t.Float(), help="empirical / predicted variance at `step`, [east, north]").tag(sync=True)
    mean_ratio = t.Float(None, allow_none=True, help="mean of the two axes' variance ratios: what ratio_band judges").tag(sync=True)
    ratio_band = t.List(t.Float(), help="95% band of the mean ratio for an honest filter and M runs").tag(sync=True)
    verdict = t.Unicode("", help="consistent / overconfident / underconfident (mean variance ratio vs its band)").tag(sync=True)
    band_shown = t.Bool(False, help="the error plot shows the median and 5-95% band (M > 10)").tag(sync=True)
    rmse = t.Float(None, allow_none=True, help="campaign RMSE of filter A, per axis (m)").tag(sync=True)
    rmse_ci = t.List(t.Float(), help="95% CI of the RMSE (m)").tag(sync=True)
    mse = t.Float(None, allow_none=True, help="campaign MSE of filter A, per axis (m^2)").tag(sync=True)
    mse_ci = t.List(t.Float(), help="95% CI of the MSE (m^2)").tag(sync=True)
    mean_difference = t.Float(None, allow_none=True, help="mean per-run MSE of B minus A, paired seeds (m^2)").tag(sync=True)
    paired_ci = t.List(t.Float(), help="95% CI of MSE_B - MSE_A with paired seeds (m^2)").tag(sync=True)
    unpaired_ci = t.List(t.Float(), help="95% CI of MSE_B - MSE_A from independent campaigns (m^2)").tag(sync=True)
    variance_reduction = t.Float(None, allow_none=True, help="Var(unpaired difference) / Var(paired difference)").tag(sync=True)

    @t.validate("step")
    def _check_step(self, proposal):
        k = proposal["value"]
        if not 0 <= k < self.steps:
            raise t.TraitError(f"step: expected an integer in [0, {self.steps - 1}], got {k}")
        return k

    def fallback_controls(self):
        """The controls plus the seed (the static figure draws its campaign from it)."""
        return {**self.control_values(), "seed": self.seed}

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(runs=max(int(controls["runs"]), 50), step=int(controls["step"]),
                            mismatch=float(controls["mismatch"]), seed=int(controls.get("seed", 5)))


def python_scenario(mismatch=1.0):
    """The widget's scenario as a :class:`lessonkit.World` for :func:`lessonkit.campaign.paired_campaigns`.

    World noise is ``mismatch`` times the filter's assumption; states in lessonkit's order.

    >>> w = python_scenario(4.0)
    >>> w.model.q, w.model.r, w.x0.tolist()
    (0.4, 4.0, [0.0, 1.0, 0.0, 1.0])
    """
    from ..campaign import World

    s = SCENARIO
    return World(sim.constant_velocity(s["dt"], mismatch * s["q"], mismatch * s["r"]),
                 x0=sim.from_js_order(np.asarray(s["x0"], float)),
                 P0=np.diag(sim.from_js_order(np.asarray(s["p0"], float))))


def filters():
    """Filter A (assumes the scenario's q and r) and filter B (assumes qB), as ``paired_campaigns`` beliefs."""
    from ..campaign import Belief

    s = SCENARIO
    return {"A": Belief.from_model(sim.constant_velocity(s["dt"], s["q"], s["r"])),
            "B": Belief.from_model(sim.constant_velocity(s["dt"], s["qB"], s["r"]))}


def per_run_mse(result):
    """Per-run position MSE (per axis, over all steps), shape (M,), m^2."""

    e = result.errors[..., list(sim.POSITION_AXES)]
    return np.einsum("mtj,mtj->m", e, e) / (2 * e.shape[1])


def fallback_png(runs=50, step=30, mismatch=1.0, seed=5) -> bytes:
    """The widget's four panels drawn with lessonkit.campaign (its own simulation, same scenario)."""
    from ..campaign import mse_confidence_interval, paired_campaigns, paired_difference
    from ..consistency import chi2_band
    from ..plots import covariance_ellipse

    T = SCENARIO["steps"]
    world = python_scenario(mismatch)
    res = paired_campaigns(runs, T, seed, filters(), world)
    indep = paired_campaigns(runs, T, seed + 1, {"B": filters()["B"]}, world)["B"]
    A, B = res["A"], res["B"]
    pos = sim.POSITION_AXES
    band = A.rmse_band(axes=pos)
    ov = A.overlay(step)
    ratio_band = chi2_band(1, runs=2 * (runs - 1))
    mean_ratio = float(np.mean(ov["ratio"]))
    verdict = ("overconfident" if mean_ratio > ratio_band[1] else
               "underconfident" if mean_ratio < ratio_band[0] else "consistent")
    colour = {"overconfident": palette.OVERCONFIDENT, "underconfident": palette.UNDERCONFIDENT}.get(verdict, palette.HONEST)
    a, b, b2 = per_run_mse(A), per_run_mse(B), per_run_mse(indep)

    fig = Figure(figsize=(10, 7.6), layout="constrained")
    (ax1, ax2), (ax3, ax4) = fig.subplots(2, 2)
    tt = np.arange(T) * SCENARIO["dt"]
    ax1.fill_between(tt, band.lo, band.hi, color=palette.HONEST, alpha=0.25, label="5–95% of runs")
    ax1.plot(tt, band.median, color=palette.HONEST, lw=2.2, label="median")
    ax1.axvline(step, color=palette.INK, ls="--", lw=1)
    ax1.set(xlabel="time [s]", ylabel="position error [m]", title=f"{runs} runs: |error| over time")
    ax1.legend(fontsize="small")

    E = ov["errors"]
    ax2.scatter(E[:, 0], E[:, 1], s=10, color=palette.INK, alpha=0.6, label="error of one run")
    covariance_ellipse(ax2, [0, 0], ov["predicted"], prob=0.95, edgecolor=colour, linestyle="--", linewidth=2,
                       label="filter's predicted 95%")
    covariance_ellipse(ax2, [0, 0], ov["empirical"], prob=0.95, edgecolor=palette.TRUTH, linewidth=2,
                       label="empirical 95%")
    ax2.set_aspect("equal", adjustable="datalim")
    r = ov["ratio"]
    ax2.set(xlabel="east error [m]", ylabel="north error [m]",
            title=f"t = {step} s: variance ratio {r[0]:.2f} / {r[1]:.2f} ({verdict})")
    ax2.legend(fontsize="small", loc="upper right")

    ms = np.arange(2, runs + 1)
    ci = [mse_confidence_interval(a[:m]) for m in ms]
    ax3.fill_between(ms, [c["rmse_ci"][0] for c in ci], [c["rmse_ci"][1] for c in ci], color=palette.HONEST,
                     alpha=0.22, label="95% CI")
    ax3.plot(ms, [c["rmse"] for c in ci], color=palette.HONEST, lw=2, label="RMSE of the first M runs")
    ax3.set(xlabel="runs M", ylabel="RMSE [m]", title="the RMSE interval narrows as 1/√M")
    ax3.legend(fontsize="small")

    pd, ud = paired_difference(b, a), paired_difference(b2, a)
    rows = [("independent seeds", ud["ci_unpaired"], palette.MEASUREMENT), ("paired seeds", pd["ci"], palette.HONEST)]
    for i, (name, (lo, hi), col) in enumerate(rows):
        ax4.plot([lo, hi], [i, i], color=col, lw=8, solid_capstyle="butt")
        ax4.plot([(lo + hi) / 2], [i], "o", color=palette.INK)
        ax4.text(lo, i + 0.18, f"{name}: [{lo:.3f}, {hi:.3f}] m²", fontsize="small")
    ax4.axvline(0, color=palette.INK, lw=1)
    ax4.set_ylim(-0.6, 1.7)
    ax4.set_yticks([])
    ax4.set(xlabel="MSE of filter B − filter A [m²]", title="comparing two filters: 95% CI of the difference")
    for ax in (ax1, ax2, ax3, ax4):
        style_axes(ax)
    fig.suptitle(f"Monte Carlo campaign, world noise ×{mismatch:g} the filter's assumption")
    return figure_png(fig)
