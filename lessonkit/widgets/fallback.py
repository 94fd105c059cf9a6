"""Static fallback figures of the widgets (PNG bytes), for readers without JavaScript.

Each function draws, with matplotlib and the course palette, a representative state of its widget
computed in Python (numpy / lessonkit / filterpy). The random draws come from numpy, not from the
widget's in-browser generator, so the picture shows the same scenario, not the identical sample.
"""
from __future__ import annotations

import io

import numpy as np
from matplotlib.figure import Figure
from scipy import stats

from .. import palette

_DPI = 80


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    return buf.getvalue()


def _style(ax):
    ax.grid(True, color=palette.BAND, linewidth=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def the_lie_png(sigma_b=0.05, sigma_a=0.5, sigma_true=0.5, steps=200, seed=7) -> bytes:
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
    _style(ax)
    return _png(fig)


def nees_prober_png(p_scale=1.0, rho=1 / 3, seed=2, runs=50, claimed_p0=((0.09, 0.02), (0.02, 0.04))) -> bytes:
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
    _style(a1)
    a2.axvspan(lo1, hi1, color=palette.BAND, alpha=0.8, label=f"95% band [{lo1:.3f}, {hi1:.2f}]")
    a2.hist(np.minimum(q, 16.5), bins=np.arange(0, 18, 1.0), color=palette.OVERCONFIDENT, alpha=0.55, label="NEES of the runs")
    x = np.linspace(0.02, 16, 300)
    a2.plot(x, stats.chi2.pdf(x, 2) * runs, color=palette.INK, lw=1.8, label="χ²(2) density × runs")
    a2.set_xlabel("NEES (2 states) [-]")
    a2.set_ylabel("runs")
    a2.set_title(f"mean {avg:.2f}, {runs}-run band [{loN:.2f}, {hiN:.2f}]: {verdict}", fontsize="medium")
    a2.legend(fontsize="x-small")
    _style(a2)
    return _png(fig)


def lab_png(r_true=1.0, q_true=1.0, r_f=1.0, q_f=1.0, steps=400, window=20, seed=11, dt=0.1) -> bytes:
    """The lab's honest scene with lessonkit.sim (filterpy): track + 95% ellipse, NEES and NIS lanes."""
    from .. import sim
    from ..consistency import chi2_band, nees
    from ..plots import covariance_ellipse, lane_with_band

    rng = np.random.default_rng(seed)
    world = sim.constant_velocity(dt=dt, q=q_true, r=r_true)
    truth = sim.simulate_truth(world, steps, rng, x0=[0.0, 4.0, 0.0, 1.5])       # [x, vx, y, vy]
    z = sim.simulate_measurements(truth, world.H, world.R, rng)
    P0 = np.diag([4.0, 1.0, 4.0, 1.0])
    x0 = truth[0] + np.linalg.cholesky(P0) @ rng.standard_normal(4)
    filt = world.with_noise(q=q_f, r=r_f)
    run = sim.run_filter(filt, z, x0, P0)
    q_nees = nees(truth - run.estimates, run.P)
    kern = np.ones(window) / window
    fig = Figure(figsize=(9, 8), layout="constrained")
    top, ax_e, ax_s = fig.subfigures(3, 1, height_ratios=[1.5, 1, 1])
    ax_e, ax_s = ax_e.subplots(), ax_s.subplots()
    pos = [0, 2]
    zoom = 30
    for ax, start, title in zip(top.subplots(1, 2), (0, steps - zoom),
                                (f"whole run ({steps} steps)", f"last {zoom} steps, 95% ellipse every 2nd step")):
        sl = slice(start, steps)
        ax.scatter(z[sl, 0], z[sl, 1], s=4 if start else 2, color=palette.MEASUREMENT, label="measurements")
        ax.plot(truth[sl, 0], truth[sl, 2], color=palette.TRUTH, lw=2, label="truth")
        ax.plot(run.estimates[sl, 0], run.estimates[sl, 2], color=palette.HONEST, lw=1.3, label="estimate")
        if start:
            for i in range(start, steps, 2):
                covariance_ellipse(ax, run.estimates[i, pos], run.P[i][np.ix_(pos, pos)], prob=0.95,
                                   edgecolor=palette.HONEST, linewidth=0.8, label="95% ellipse" if i == start else None)
            ax.legend(fontsize="x-small", loc="best")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.set_title(title, fontsize="medium")
        _style(ax)
    top.suptitle(f"CV tracker: R_true={r_true:g}, Q_true={q_true:g}, R_f={r_f:g}, Q_f={q_f:g}")
    t = np.arange(steps)
    for ax, vals, dof, name in ((ax_e, q_nees, 4, "NEES"), (ax_s, run.nis, 2, "NIS")):
        lo, hi = chi2_band(dof)
        win = np.convolve(vals, kern)[:steps] / np.minimum(np.arange(1, steps + 1), window) * window
        lane_with_band(ax, t, vals, lo, hi, windowed=win, ylabel=f"{name} [-]", xlabel="step [-]",
                       color=palette.MEASUREMENT, title=f"{name} ({dof} dof), per step and {window}-step average")
        ax.set_yscale("log")
        ax.set_ylim(1e-3, 1e3)
        ax.legend(loc="lower right", fontsize="x-small", ncol=4, framealpha=0.9)
    return _png(fig)
