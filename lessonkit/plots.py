"""Matplotlib figures for the book, one function per figure, all in the course palette.

Two kinds of function live here:

* **axes helpers** draw onto an ``Axes`` you pass in and return what they drew
  (:func:`covariance_ellipse` returns the patch, :func:`lane_with_band` the axes);
* **figure functions** build and return a whole :class:`matplotlib.figure.Figure`
  (:func:`box_and_ecdf`, :func:`rmse_band_figure`, :func:`trajectory_figure`).

Figures are created with ``matplotlib.figure.Figure`` rather than ``pyplot``, so nothing here touches
pyplot's global state or needs a GUI backend: they work under ``Agg``, in tests, in the book build and
in JupyterLab (a returned Figure displays itself, once). Save with ``fig.savefig(path)``.

Conventions for anyone adding a figure: colours come from :mod:`lessonkit.palette` (truth teal, honest
orange, overconfident purple, band grey, alarm red); every axis is labelled with its unit in brackets;
every figure has a title and a legend; inputs are validated with :mod:`lessonkit._validate`.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse
from scipy import stats

from . import palette
from ._validate import as_array, as_points, check_alignment, check_covariance, check_positive, check_probability

__all__ = [
    "covariance_ellipse",
    "lane_with_band",
    "box_and_ecdf",
    "rmse_band_figure",
    "trajectory_figure",
    "rmse_vs_bound_figure",
    "ESTIMATE_COLOURS",
]

#: colours for successive estimates in a figure that shows several
ESTIMATE_COLOURS = (palette.HONEST, palette.OVERCONFIDENT, palette.UNDERCONFIDENT, palette.MEASUREMENT)


def _new_figure(ncols=1, *, width=6.4, height=4.0, **kw):
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(1, ncols, **kw)
    return fig, axes


def _style(ax):
    ax.grid(True, color=palette.BAND, linewidth=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    for side in ("left", "bottom"):
        ax.spines[side].set_color(palette.INK)
    ax.tick_params(colors=palette.INK)


# --------------------------------------------------------------------------------------------------
# axes helpers
# --------------------------------------------------------------------------------------------------
def covariance_ellipse(ax, mean, cov, n_sigma=None, *, prob=None, **kw):
    """Draw the 2-D covariance ellipse ``{x : (x - mean)^T cov^-1 (x - mean) = r^2}`` on ``ax``.

    The radius ``r`` is ``n_sigma`` (a Mahalanobis distance), or ``sqrt(chi2.ppf(prob, 2))`` for the
    ellipse that holds probability ``prob`` of a Gaussian (``prob=0.95`` gives r = 2.448). Give one of
    them; with neither, the 1-sigma ellipse is drawn. Axes lengths come from ``eigh(cov)``: semi-axes
    ``r sqrt(lambda_k)`` along the eigenvectors, tilted by the angle of the major eigenvector.

    Parameters
    ----------
    ax : matplotlib Axes
    mean : array_like (2,), same units as the axes (e.g. metres)
    cov : array_like (2, 2), symmetric positive definite, units squared
    n_sigma : float > 0, optional
        Size as a number of standard deviations (the Mahalanobis radius).
    prob : float in (0, 1), optional
        Size as the probability mass inside (chi-square(2) quantile); give n_sigma or prob.
    **kw : passed to :class:`matplotlib.patches.Ellipse` (default: honest orange outline, no fill).

    Returns
    -------
    matplotlib.patches.Ellipse
        The ellipse added to ``ax``.

    Examples
    --------
    >>> fig = Figure(); ax = fig.subplots()
    >>> e = covariance_ellipse(ax, [0, 0], [[4.0, 0.0], [0.0, 1.0]], n_sigma=2)
    >>> e.width, e.height, e.angle
    (8.0, 4.0, 0.0)
    """
    m = as_array(mean, "mean", ndim=1, last_dim=2)
    P, _ = check_covariance(cov, "cov", n=2)
    if P.ndim != 2:
        raise ValueError(f"cov: expected one 2x2 matrix, got shape {P.shape}")
    if n_sigma is not None and prob is not None:
        raise ValueError("n_sigma: give either n_sigma or prob, not both")
    if prob is not None:
        r = float(np.sqrt(stats.chi2.ppf(check_probability(prob, "prob"), 2)))
    elif n_sigma is not None:
        r = check_positive(n_sigma, "n_sigma")
    else:
        r = 1.0
    w, V = np.linalg.eigh(P)  # ascending eigenvalues; V[:, 1] is the major axis
    angle = float(np.degrees(np.arctan2(V[1, 1], V[0, 1])))
    angle = (angle + 90.0) % 180.0 - 90.0  # an axis has no direction: report it in [-90, 90)
    style = {"edgecolor": palette.HONEST, "facecolor": "none", "linewidth": 1.5}
    style.update(kw)
    patch = Ellipse(
        xy=(float(m[0]), float(m[1])), width=2 * r * float(np.sqrt(w[1])), height=2 * r * float(np.sqrt(w[0])),
        angle=angle, **style,
    )
    ax.add_patch(patch)
    ax.update_datalim(patch.get_patch_transform().transform(patch.get_path().vertices))
    ax.autoscale_view()
    return patch


def lane_with_band(
    ax, t, values, lo, hi, windowed=None, *, ylabel="NEES [-]", xlabel="time [s]", label=None,
    color=palette.HONEST, band_label=None, windowed_label="windowed average", title=None,
):
    """One NEES/NIS lane: per-step statistics as dots over a shaded chi-square acceptance band.

    Dots inside ``[lo, hi]`` are drawn in ``color``; dots outside in alarm red. An optional windowed
    average (e.g. from :class:`lessonkit.NISMonitor`) is drawn as a line in ink.

    Parameters
    ----------
    ax : matplotlib Axes
    t : array_like (T,), seconds (or steps: pass ``xlabel="step [-]"``)
    values : array_like (T,), the per-step statistic (dimensionless)
    lo, hi : float or array_like (T,), the band edges, e.g. ``lessonkit.chi2_band(dof)``
    windowed : array_like (T,), optional; NaN allowed where the window is not yet full

    Returns ``ax``; its title, labels and legend are set.

    Examples
    --------
    >>> fig = Figure(); ax = fig.subplots()
    >>> _ = lane_with_band(ax, [0, 1, 2], [1.0, 9.0, 2.0], 0.0506, 7.378)
    >>> ax.get_ylabel()
    'NEES [-]'
    """
    tt = as_array(t, "t", ndim=1)
    v = as_array(values, "values", ndim=1)
    if v.shape != tt.shape:
        raise ValueError(f"values: expected shape {tt.shape} to match t, got {v.shape}")
    edges = []
    for name, b in (("lo", lo), ("hi", hi)):
        a = as_array(b, name)
        if a.ndim == 0:
            a = np.full(tt.shape, float(a))
        elif a.shape != tt.shape:
            raise ValueError(f"{name}: expected a scalar or shape {tt.shape} to match t, got {a.shape}")
        edges.append(a)
    lo_a, hi_a = edges
    if np.any(lo_a > hi_a):
        raise ValueError("lo: expected lo <= hi everywhere")
    ax.fill_between(tt, lo_a, hi_a, color=palette.BAND, alpha=0.8, linewidth=0,
                    label=band_label or "95% chi-square band")
    ax.plot(tt, lo_a, color=palette.INK, linewidth=0.6, alpha=0.6)
    ax.plot(tt, hi_a, color=palette.INK, linewidth=0.6, alpha=0.6)
    outside = (v < lo_a) | (v > hi_a)
    ax.scatter(tt[~outside], v[~outside], s=12, color=color, label=label or "per-step value", zorder=3)
    if np.any(outside):
        ax.scatter(tt[outside], v[outside], s=16, color=palette.ALARM, zorder=4,
                   label=f"outside band ({int(outside.sum())}/{v.size})")
    if windowed is not None:
        w = as_array(windowed, "windowed", ndim=1, finite=False)
        if w.shape != tt.shape:
            raise ValueError(f"windowed: expected shape {tt.shape} to match t, got {w.shape}")
        if np.any(np.isinf(w)):
            raise ValueError("windowed: expected finite values or NaN, found inf")
        ax.plot(tt, w, color=palette.INK, linewidth=1.8, label=windowed_label, zorder=5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title or f"{ylabel.split(' [')[0]} against its acceptance band")
    _style(ax)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.9)
    return ax


# --------------------------------------------------------------------------------------------------
# figure functions
# --------------------------------------------------------------------------------------------------
def box_and_ecdf(values, fail_threshold, *, unit="m", quantity="per-run RMSE", title=None):
    """Chapter 1's ten-run figure: a box plot and the empirical CDF of one metric across runs.

    Left: the five-number summary (:func:`lessonkit.five_number_summary`: quartile box, median, whiskers
    to the last points inside Tukey's 1.5 IQR fences) with the mean as a dashed line. The value axis
    stops just above the whiskers and the fail threshold, so a catastrophic run (e.g. 4.10 m among
    0.3 m runs) is pinned at the top edge as a labelled triangle showing its true value. Right: the
    ECDF, "what fraction of runs came in under x", on the full range, so the tail shows as a plateau.
    Failed runs (strictly above ``fail_threshold``) are red in both panels.

    Parameters
    ----------
    values : array_like (M,), one value per run, in ``unit``
    fail_threshold : float, same unit
    unit, quantity : strings for the axis labels

    Returns a Figure with two axes.

    Examples
    --------
    >>> fig = box_and_ecdf([0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10], 1.0)
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['', 'per-run RMSE [m]']
    """
    from .metrics import aggregate_runs, five_number_summary  # lazy: keeps `import plots` light

    v = as_array(values, "values", ndim=1)
    if isinstance(fail_threshold, bool) or not np.isscalar(fail_threshold) or not np.isfinite(fail_threshold):
        raise ValueError(f"fail_threshold: expected a finite real number, got {fail_threshold!r}")
    thr = float(fail_threshold)
    summ = five_number_summary(v)
    agg = aggregate_runs(v, thr)
    failed = v > thr
    label = f"{quantity} [{unit}]"

    fig, (ax_box, ax_cdf) = _new_figure(2, width=9.0, height=4.0)
    # -- box --------------------------------------------------------------------------------------
    stats_ = [{
        "med": summ["median"], "q1": summ["q1"], "q3": summ["q3"],
        "whislo": summ["whisker_low"], "whishi": summ["whisker_high"], "fliers": [], "label": "",
    }]
    ax_box.bxp(stats_, widths=0.45, patch_artist=True,
               boxprops={"facecolor": palette.HONEST, "alpha": 0.35, "edgecolor": palette.HONEST},
               medianprops={"color": palette.INK, "linewidth": 2},
               whiskerprops={"color": palette.HONEST}, capprops={"color": palette.HONEST})
    span = max(summ["whisker_high"], thr) - min(summ["whisker_low"], 0.0)
    span = span if span > 0 else 1.0  # every value and the threshold at zero: still draw a readable axis
    top = max(summ["whisker_high"], thr) + 0.15 * span
    ok = ~failed
    jitter = 1.0 + np.linspace(-0.12, 0.12, v.size)
    in_scale = v <= top
    ax_box.scatter(jitter[ok & in_scale], v[ok & in_scale], s=14, color=palette.HONEST, zorder=3, label="runs")
    if np.any(failed & in_scale):
        ax_box.scatter(jitter[failed & in_scale], v[failed & in_scale], s=22, color=palette.ALARM, zorder=4)
    off = ~in_scale
    if np.any(off):
        pin = top - 0.03 * span
        ax_box.scatter(jitter[off], np.full(off.sum(), pin), marker="^", s=60, zorder=5,
                       color=[palette.ALARM if f else palette.HONEST for f in failed[off]],
                       label="off-scale run (true value)")
        for x, val in zip(jitter[off], v[off]):
            ax_box.annotate(f"{val:.2f} {unit}", (x, pin), xytext=(8, -4), textcoords="offset points",
                            color=palette.ALARM, fontsize="small")
    ax_box.axhline(agg["mean"], color=palette.INK, linestyle="--", linewidth=1,
                   label=f"mean {agg['mean']:.3f} {unit}")
    ax_box.plot([], [], color=palette.INK, linewidth=2, label=f"median {agg['median']:.3f} {unit}")
    ax_box.axhline(thr, color=palette.ALARM, linestyle=":", linewidth=1.2, label=f"fail threshold {thr:g} {unit}")
    ax_box.set_ylim(min(summ["whisker_low"], 0.0), top)
    ax_box.set_ylabel(label)
    ax_box.set_xticks([])
    ax_box.set_title("Five-number summary")
    _style(ax_box)
    ax_box.legend(loc="upper left", fontsize="small", framealpha=0.9)
    # -- ECDF -------------------------------------------------------------------------------------
    ax_cdf.ecdf(v, color=palette.HONEST, linewidth=1.8, label="ECDF of runs")
    xs = np.sort(v)
    F = np.arange(1, v.size + 1) / v.size
    bad = xs > thr
    ax_cdf.scatter(xs[~bad], F[~bad], s=14, color=palette.HONEST, zorder=3)
    if np.any(bad):
        ax_cdf.scatter(xs[bad], F[bad], s=22, color=palette.ALARM, zorder=4,
                       label=f"failed runs ({agg['failures']}/{agg['runs']})")
    ax_cdf.axvline(thr, color=palette.ALARM, linestyle=":", linewidth=1.2, label=f"fail threshold {thr:g} {unit}")
    ax_cdf.set_xlabel(label)
    ax_cdf.set_ylabel("fraction of runs at or below [-]")
    ax_cdf.set_ylim(0, 1.05)
    ax_cdf.set_title("Empirical CDF")
    _style(ax_cdf)
    ax_cdf.legend(loc="lower right", fontsize="small", framealpha=0.9)
    fig.suptitle(title or (f"{agg['runs']} runs: median {agg['median']:.3f} {unit}, mean {agg['mean']:.3f} {unit}, "
                           f"max {agg['max']:.2f} {unit}, failures {agg['failures']}/{agg['runs']}"))
    return fig


def _band_parts(band, T):
    """(lo, centre, hi) arrays of shape (T,) from a mapping, an object with attributes, or a (3, T) array."""
    keys = (("lo", "low", "lower"), ("median", "mid", "centre", "center", "rmse"), ("hi", "high", "upper"))
    if isinstance(band, (list, tuple, np.ndarray)):
        a = as_array(band, "band", ndim=2)
        if a.shape[0] != 3:
            raise ValueError(f"band: expected a (3, T) array of lo, centre, hi rows, got shape {a.shape}")
        parts = list(a)
    else:
        if isinstance(band, Mapping):
            found = [[band[k] for k in alts if k in band] for alts in keys]
        else:
            found = [[getattr(band, k) for k in alts if hasattr(band, k)] for alts in keys]
        if not all(found):
            raise ValueError("band: expected keys or attributes lo, median and hi (or a (3, T) array of lo, centre, hi)")
        parts = [f[0] for f in found]
    out = []
    for p in parts:
        arr = as_array(p, "band", ndim=1)
        if arr.shape != (T,):
            raise ValueError(f"band: expected lo, centre and hi each of shape ({T},) to match t, got {arr.shape}")
        out.append(arr)
    lo, mid, hi = out
    if np.any(lo > mid) or np.any(mid > hi):
        raise ValueError("band: expected lo <= centre <= hi at every time")
    return lo, mid, hi


def rmse_band_figure(t, band, *, runs=None, unit="m", band_label="5th-95th percentile",
                     centre_label="median", quantity="position error", title=None, color=palette.HONEST):
    """Chapter 5's campaign figure: a percentile band of per-run error over time.

    Parameters
    ----------
    t : array_like (T,), seconds
    band : the band to draw: a mapping or object with ``lo``, ``median`` (or ``mid``/``rmse``) and ``hi``
        arrays (T,), or a (3, T) array with rows lo, centre, hi; in ``unit``
    runs : array_like (M, T), optional, the individual runs drawn as faint spaghetti behind the band
    unit, quantity, band_label, centre_label : strings for labels and legend

    Returns a Figure with one axes.

    Examples
    --------
    >>> t = np.arange(5.0); runs = np.abs(np.random.default_rng(0).normal(size=(20, 5)))
    >>> lo, med, hi = np.percentile(runs, [5, 50, 95], axis=0)
    >>> fig = rmse_band_figure(t, {"lo": lo, "median": med, "hi": hi}, runs=runs)
    >>> fig.axes[0].get_xlabel()
    'time [s]'
    """
    tt = as_array(t, "t", ndim=1)
    lo, mid, hi = _band_parts(band, tt.size)
    fig, ax = _new_figure(1)
    if runs is not None:
        r = as_array(runs, "runs", ndim=2)
        if r.shape[1] != tt.size:
            raise ValueError(f"runs: expected shape (M, {tt.size}) to match t, got {r.shape}")
        for k, row in enumerate(r):
            ax.plot(tt, row, color=palette.MEASUREMENT, linewidth=0.4, alpha=0.25,
                    label=f"individual runs ({r.shape[0]})" if k == 0 else None)
    ax.fill_between(tt, lo, hi, color=color, alpha=0.3, linewidth=0, label=band_label, zorder=2)
    ax.plot(tt, mid, color=color, linewidth=2, label=centre_label, zorder=3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{quantity} [{unit}]")
    ax.set_title(title or f"{quantity.capitalize()} across the campaign")
    _style(ax)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.9)
    return fig


def trajectory_figure(gt, est_list, labels=None, *, align=None, show_metrics=True, title=None):
    """Chapter 6's figure: ground truth and one or more estimated trajectories, seen from above.

    Parameters
    ----------
    gt : array_like (N, d), d in {2, 3}, metres; 3-D trajectories are drawn as their x-y projection
    est_list : one (N, d) array, or a list of them (same shape as gt)
    labels : list of str, one per estimate (default "estimate 1", ...)
    align : None, 'se' or 'sim': overlay each estimate on gt with :func:`lessonkit.trajectory.umeyama`
        before drawing (None draws them as given)
    show_metrics : append ATE (with the same alignment) and per-frame RPE to each legend entry

    Returns
    -------
    Figure
        One axes, equal aspect. Truth is teal; estimates take
        :data:`ESTIMATE_COLOURS` in turn. Circles mark the start, crosses the end.

    Examples
    --------
    >>> gt = np.array([[0., 0.], [1, 0], [2, 0], [3, 0], [4, 0]])
    >>> fig = trajectory_figure(gt, [gt + [0, 0.1]], ["shifted"])
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('x [m]', 'y [m]')
    """
    from . import trajectory as trj  # lazy

    g = as_points(gt, "gt", min_points=2)
    if isinstance(est_list, np.ndarray) and est_list.ndim == 2:
        est_list = [est_list]
    if not isinstance(est_list, (list, tuple)) or len(est_list) == 0:
        raise ValueError("est_list: expected a non-empty list of (N, d) arrays")
    ests = []
    for k, e in enumerate(est_list):
        a = as_points(e, f"est_list[{k}]")
        if a.shape != g.shape:
            raise ValueError(f"est_list[{k}]: expected the same shape as gt {g.shape}, got {a.shape}")
        ests.append(a)
    if labels is None:
        labels = [f"estimate {k + 1}" for k in range(len(ests))]
    if not isinstance(labels, (list, tuple)) or len(labels) != len(ests) or not all(isinstance(s, str) for s in labels):
        raise ValueError(f"labels: expected {len(ests)} strings, one per estimate, got {labels!r}")
    check_alignment(align)

    fig, ax = _new_figure(1, width=6.4, height=5.0)
    ax.plot(g[:, 0], g[:, 1], color=palette.TRUTH, linewidth=2.2, label="ground truth", zorder=3)
    ax.scatter(g[0, 0], g[0, 1], marker="o", s=40, color=palette.TRUTH, zorder=4)
    ax.scatter(g[-1, 0], g[-1, 1], marker="x", s=50, color=palette.TRUTH, zorder=4)
    for k, (e, name) in enumerate(zip(ests, labels)):
        colour = ESTIMATE_COLOURS[k % len(ESTIMATE_COLOURS)]
        details = trj.ate_details(g, e, align=align)
        shown = details.aligned
        if show_metrics:
            rpe1 = trj.rpe(g, e)
            name = f"{name} (ATE {details.rmse:.3f} m, RPE {rpe1:.3f} m)"
        ax.plot(shown[:, 0], shown[:, 1], color=colour, linewidth=1.6, label=name, zorder=2)
        ax.scatter(shown[0, 0], shown[0, 1], marker="o", s=30, color=colour, zorder=4)
        ax.scatter(shown[-1, 0], shown[-1, 1], marker="x", s=40, color=colour, zorder=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    how = {None: "as estimated", "se": "after SE alignment", "sim": "after Sim alignment (with scale)"}[align]
    ax.set_title(title or f"Trajectories {how}")
    _style(ax)
    ax.legend(loc="best", fontsize="small", framealpha=0.9)
    return fig


def rmse_vs_bound_figure(t, rmse, bound_sd, claimed_sd=None, *, runs=None, unit="m",
                         quantity="position error", title=None):
    """Chapter 4's figure: a filter's Monte Carlo RMSE against the square root of the Cramer-Rao bound.

    Draws ``rmse`` (the filter's actual error, e.g. from a campaign), ``bound_sd`` (sqrt of the trace of
    the posterior CRLB over the same components, e.g. ``lessonkit.information.ekf_vs_pcrlb``'s
    ``pcrlb_position``) and, optionally, the filter's own claimed standard deviation, on a log axis;
    the band between RMSE and bound, where RMSE is above it, is shaded: the algorithm's inefficiency.
    Efficiency in variance at time k is ``(bound_sd_k / rmse_k)^2``.

    Parameters
    ----------
    t : array_like (T,), seconds
    rmse, bound_sd : array_like (T,), > 0, in ``unit``
    claimed_sd : array_like (T,), > 0, optional, in ``unit``
    runs : int, optional, number of Monte Carlo runs behind ``rmse`` (for the legend)

    Returns a Figure with one axes.

    Examples
    --------
    >>> fig = rmse_vs_bound_figure([0, 1, 2], [3.0, 2.0, 1.5], [2.0, 1.5, 1.2], runs=100)
    >>> fig.axes[0].get_yscale(), fig.axes[0].get_xlabel()
    ('log', 'time [s]')
    """
    tt = as_array(t, "t", ndim=1)
    series = {}
    for name, values in (("rmse", rmse), ("bound_sd", bound_sd), ("claimed_sd", claimed_sd)):
        if values is None:
            continue
        a = as_array(values, name, ndim=1)
        if a.shape != tt.shape:
            raise ValueError(f"{name}: expected shape {tt.shape} to match t, got {a.shape}")
        if np.any(a <= 0):
            raise ValueError(f"{name}: expected values > 0 (they are drawn on a log axis)")
        series[name] = a
    if runs is not None and (isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1):
        raise ValueError(f"runs: expected a positive integer, got {runs!r}")
    r, b = series["rmse"], series["bound_sd"]
    fig, ax = _new_figure(1, width=9.0, height=4.2)
    ax.plot(tt, r, color=palette.HONEST, linewidth=2,
            label="filter RMSE" + (f" over {runs} runs" if runs else ""))
    if "claimed_sd" in series:
        ax.plot(tt, series["claimed_sd"], color=palette.HONEST, linestyle="--", linewidth=1.2,
                label="filter's claimed sd, sqrt(trace P)")
    ax.plot(tt, b, color=palette.TRUTH, linewidth=2, label="sqrt(posterior CRLB)")
    ax.fill_between(tt, b, r, where=r >= b, color=palette.HONEST, alpha=0.15, linewidth=0,
                    label="gap: the algorithm's inefficiency")
    ax.set_yscale("log")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{quantity} [{unit}]")
    ax.set_title(title or "Filter against the information floor")
    _style(ax)
    ax.grid(True, which="both", color=palette.BAND, linewidth=0.6)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.9)
    return fig
