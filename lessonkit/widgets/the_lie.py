"""Chapter 0 widget: two filters with identical errors, one honest (A) and one overconfident (B)."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure
from scipy import stats

from .. import palette
from ._base import LessonWidget, figure_png, style_axes


class TheLie(LessonWidget):
    """Truth + two filter tracks with the same per-axis RMSE; B's claimed sigma is a slider.

    Each filter claims covariance ``sigma^2 I`` (per axis, metres). The counters report the fraction of
    steps whose truth is inside the claimed 95% ellipse, ``|e|^2 / sigma^2 <= chi2.ppf(0.95, 2) = 5.99``:
    about 95% for A (claims 0.5 m, errors 0.5 m), a few percent for B (claims 0.05 m) until the slider
    heals the lie. Outputs (``contain_a``, ``contain_b``, ``rmse_a``, ``rmse_b``) are written back by
    the front end.

    >>> w = TheLie(sigma_b=0.3)
    >>> w.sigma_b, w.widget_name
    (0.3, 'the_lie')
    """

    widget_name = "the_lie"
    _module = "the_lie.js"
    caption = ("Same RMSE, different claims: filter A's 95% ellipses hold the truth about 95% of the "
               "time, filter B's (ten times too small) almost never.")
    alt = ("A figure-eight truth trajectory in teal with two noisy filter tracks; orange 95% circles "
           "around filter A's estimates contain the truth, tiny purple circles around filter B's do not.")
    probe = ("Filter B claimed σ (m)", [f"{0.02 + 0.019 * i:.2f}" for i in range(50)])

    sigma_b = t.Float(0.05, min=0.01, max=1.0, help="filter B's claimed sigma per axis (m)").tag(sync=True, control=True)
    show_ellipses = t.Bool(False, help="draw the 95% ellipses").tag(sync=True, control=True)
    sigma_a = t.Float(0.5, min=0.01, max=2.0, help="filter A's claimed sigma per axis (m)").tag(sync=True)
    sigma_true = t.Float(0.5, min=0.01, max=2.0, help="actual per-axis RMSE of both filters (m)").tag(sync=True)
    seed = t.Int(7, min=0, help="random seed of the error draws").tag(sync=True)
    steps = t.Int(200, min=10, max=5000, help="number of time steps").tag(sync=True)
    # written by the front end
    contain_a = t.Float(None, allow_none=True, help="fraction of steps with truth inside A's 95% ellipse").tag(sync=True)
    contain_b = t.Float(None, allow_none=True, help="fraction of steps with truth inside B's 95% ellipse").tag(sync=True)
    rmse_a = t.Float(None, allow_none=True, help="filter A's per-axis RMSE (m)").tag(sync=True)
    rmse_b = t.Float(None, allow_none=True, help="filter B's per-axis RMSE (m)").tag(sync=True)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(sigma_b=controls["sigma_b"])


def fallback_png(sigma_b=0.05, sigma_a=0.5, sigma_true=0.5, steps=200, seed=7) -> bytes:
    """Figure-eight truth, two tracks with per-axis RMSE exactly ``sigma_true``, 95% circles every 4th step.

    Containment (in the title): fraction of steps with ``|e|^2 / sigma^2 <= chi2.ppf(0.95, 2)``.
    """
    from ..plots import covariance_ellipse

    rng = np.random.default_rng(seed)
    s = 2 * np.pi * np.arange(steps) / steps
    truth = np.column_stack([20 * np.sin(s), 8 * np.sin(2 * s)])
    errs = []
    for _ in range(2):
        e = rng.standard_normal((steps, 2))
        errs.append(e * sigma_true / np.sqrt(np.mean(e**2)))
    k2 = stats.chi2.ppf(0.95, 2)
    contain = [np.mean(np.sum(e**2, 1) / sig**2 <= k2) for e, sig in zip(errs, (sigma_a, sigma_b))]
    fig = Figure(figsize=(8.5, 4.2), layout="constrained")
    ax = fig.subplots()
    colours = (palette.HONEST, palette.OVERCONFIDENT)
    for e, sig, col, name, c in zip(errs, (sigma_a, sigma_b), colours, "AB", contain):
        est = truth + e
        ax.plot(est[:, 0], est[:, 1], color=col, lw=1.1,
                label=f"filter {name}: claims σ = {sig:.2f} m, RMSE {np.sqrt(np.mean(e**2)):.2f} m, "
                      f"truth inside 95% ellipse {100 * c:.0f}%")
        for i in range(0, steps, 4):
            covariance_ellipse(ax, est[i], sig**2 * np.eye(2), prob=0.95, edgecolor=col, linewidth=0.7)
    ax.plot(truth[:, 0], truth[:, 1], color=palette.TRUTH, lw=2.2, label="truth")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Same RMSE, different claims (95% ellipses every 4th step)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), fontsize="small", ncol=1, frameon=False)
    style_axes(ax)
    return figure_png(fig)
