"""Chapter 2 widget: probe a claimed covariance with NEES over 50 runs."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure
from scipy import stats

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

#: the lesson's claimed covariance (m^2): sigma_x = 0.3 m, sigma_y = 0.2 m, correlation 1/3
CLAIMED_P0 = [[0.09, 0.02], [0.02, 0.04]]


class NeesProber(LessonWidget):
    """Error dots vs the claimed 1/2/3-sigma ellipses, NEES histogram vs chi-square(2), run-average needle.

    True errors have the claimed variances and correlation ``rho``; the filter claims
    ``P = p_scale * claimed_p0``. With ``p_scale = 1`` and ``rho = 1/3`` the claim is honest; shrinking
    ``p_scale`` pushes the ``runs``-run average NEES above ``chi2.ppf(0.975, 2 runs) / runs`` (2.59 for
    50 runs): overconfident. The front end writes back ``avg_nees``, ``verdict``
    (``consistent``/``overconfident``/``underconfident``), ``nees_values`` and ``outside_3sigma``.

    >>> w = NeesProber(p_scale=0.25)
    >>> w.claimed_p0
    [[0.09, 0.02], [0.02, 0.04]]
    """

    widget_name = "nees_prober"
    _module = "nees_prober.js"
    caption = ("NEES of Monte Carlo runs: error dots against the claimed 1/2/3-sigma ellipses, their histogram "
               "over the chi-square(2) density, and the run average against its band (figure title).")
    alt = ("Left, error dots of the runs inside orange 1, 2 and 3 sigma ellipses; right, a histogram of NEES values "
           "following the chi-square density with two degrees of freedom, the 95% band shaded.")
    probe = ("Claimed P scale", [f"{-1 + 0.04 * i:.2f}" for i in range(50)])

    p_scale = t.Float(1.0, min=0.1, max=10.0, help="claimed P = p_scale * claimed_p0").tag(sync=True, control=True)
    rho = t.Float(1 / 3, min=-0.9, max=0.9, help="true correlation of the x and y errors").tag(sync=True, control=True)
    seed = t.Int(2, min=0, help="random seed of the runs").tag(sync=True, control=True)
    runs = t.Int(50, min=2, max=2000, help="number of Monte Carlo runs").tag(sync=True)
    claimed_p0 = t.List(t.List(t.Float()), default_value=CLAIMED_P0, help="claimed covariance at scale 1 (m^2)").tag(sync=True)
    # written by the front end
    avg_nees = t.Float(None, allow_none=True, help="average NEES over the runs").tag(sync=True)
    verdict = t.Unicode("", help="consistent / overconfident / underconfident").tag(sync=True)
    nees_values = t.List(t.Float(), help="NEES of each run").tag(sync=True)
    outside_3sigma = t.Int(0, help="runs with NEES > 9").tag(sync=True)

    @property
    def nees(self):
        """NEES of each run as a numpy array (shape (runs,)), as computed in the browser."""
        return np.asarray(self.nees_values, dtype=float)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(p_scale=controls["p_scale"], rho=controls["rho"], seed=controls["seed"],
                            runs=controls["runs"])

    def fallback_controls(self):
        """The static figure draws as many runs as the widget (e.g. Chapter 9's 100-run drill)."""
        return {**self.control_values(), "runs": self.runs}


def fallback_png(p_scale=1.0, rho=1 / 3, seed=2, runs=50, claimed_p0=((0.09, 0.02), (0.02, 0.04))) -> bytes:
    """50 error draws vs the claimed 1/2/3-sigma ellipses, and their NEES histogram over chi2(2)."""
    from ..consistency import chi2_band, nees
    from ..plots import covariance_ellipse

    P0 = np.asarray(claimed_p0, float)
    sx, sy = np.sqrt(np.diag(P0))
    Sigma = np.array([[sx**2, rho * sx * sy], [rho * sx * sy, sy**2]])
    e = np.random.default_rng(seed).standard_normal((runs, 2)) @ np.linalg.cholesky(Sigma).T
    P = p_scale * P0
    q = nees(e, P)
    lo1, hi1 = chi2_band(2)
    loN, hiN = chi2_band(2, runs)
    avg = float(np.mean(q))
    verdict = "overconfident" if avg > hiN else "underconfident" if avg < loN else "consistent"
    fig = Figure(figsize=(9, 3.9), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    for k in (1, 2, 3):
        covariance_ellipse(a1, [0, 0], P, n_sigma=k, edgecolor=palette.HONEST, linestyle="--" if k == 3 else "-",
                           label="claimed 1σ/2σ/3σ" if k == 1 else None)
    out = q > 9
    a1.scatter(e[~out, 0], e[~out, 1], s=14, color=palette.TRUTH, label="error of one run")
    a1.scatter(e[out, 0], e[out, 1], s=18, color=palette.ALARM, label=f"outside 3σ ({out.sum()})")
    a1.set_aspect("equal")
    a1.set_xlim(-1.2, 1.2)
    a1.set_ylim(-1.0, 1.0)
    a1.set_xlabel("x error [m]")
    a1.set_ylabel("y error [m]")
    a1.set_title(f"{runs} runs vs the claimed covariance (scale ×{p_scale:g})")
    a1.legend(fontsize="x-small", loc="upper left")
    style_axes(a1)
    a2.axvspan(lo1, hi1, color=palette.BAND, alpha=0.8, label=f"95% band [{lo1:.3f}, {hi1:.2f}]")
    a2.hist(np.minimum(q, 16.5), bins=np.arange(0, 18, 1.0), color=palette.OVERCONFIDENT, alpha=0.55, label="NEES of the runs")
    x = np.linspace(0.02, 16, 300)
    a2.plot(x, stats.chi2.pdf(x, 2) * runs, color=palette.INK, lw=1.8, label="χ²(2) density × runs")
    a2.set_xlabel("NEES (2 states) [-]")
    a2.set_ylabel("runs")
    a2.set_title(f"mean {avg:.2f}, {runs}-run band [{loN:.2f}, {hiN:.2f}]: {verdict}", fontsize="medium")
    a2.legend(fontsize="x-small", loc="upper right", framealpha=0.95)
    style_axes(a2)
    return figure_png(fig)
