"""lessonkit.plots: each figure has labelled axes (with units), a title, a legend, palette colours, and
draws what it claims to (ellipse geometry, which points are flagged, which numbers are printed)."""
from __future__ import annotations

import io
import types

import numpy as np
import pytest
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from scipy import stats

from lessonkit import palette, plots
from lessonkit import trajectory as trj

TEN_RUNS = [0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]


def _colours(ax):
    """Every colour drawn on ``ax`` (lines, collections, patches), as lower-case hex without alpha."""
    found = set()
    for line in ax.lines:
        found.add(to_hex(line.get_color()))
    for coll in ax.collections:
        for rgba in list(coll.get_facecolor()) + list(coll.get_edgecolor()):
            found.add(to_hex(rgba))
    for patch in ax.patches:
        for rgba in (patch.get_facecolor(), patch.get_edgecolor()):
            if rgba[3] > 0:
                found.add(to_hex(rgba))
    return found


def _assert_labelled(ax, *, units=True):
    for text in (ax.get_xlabel(), ax.get_ylabel()):
        assert text.strip(), "axis without a label"
        if units:
            assert "[" in text and "]" in text, f"axis label {text!r} carries no unit"
    assert ax.get_title().strip(), "axes without a title"
    legend = ax.get_legend()
    assert legend is not None and len(legend.get_texts()) > 0, "axes without a legend"


def _renders(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=40)
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"


def _axes():
    fig = Figure()
    return fig, fig.subplots()


# --------------------------------------------------------------------------------------------------
# covariance_ellipse
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, r2", [({"n_sigma": 2.0}, 4.0), ({"prob": 0.95}, stats.chi2.ppf(0.95, 2)), ({}, 1.0)])
def test_ellipse_boundary_is_the_mahalanobis_contour(kwargs, r2):
    mean = np.array([1.0, -2.0])
    cov = np.array([[0.09, 0.02], [0.02, 0.04]])  # the lesson's correlated P
    fig, ax = _axes()
    patch = plots.covariance_ellipse(ax, mean, cov, **kwargs)
    # points on the drawn curve (segment ends and midpoints, not the off-curve Bezier control points)
    unit = [seg(u) for seg, _ in patch.get_path().iter_bezier() for u in (0.0, 0.5)]
    verts = patch.get_patch_transform().transform(np.array(unit))
    d = verts - mean
    m2 = np.einsum("ij,ij->i", d, np.linalg.solve(cov, d.T).T)
    np.testing.assert_allclose(m2, r2, rtol=1e-3)  # the cubic Bezier circle is within 0.03 % of round
    assert to_hex(patch.get_edgecolor()) == palette.HONEST
    # the data limits were updated, so the ellipse is in view
    ax.autoscale_view()
    x0, x1 = ax.get_xlim()
    assert x0 <= verts[:, 0].min() and verts[:, 0].max() <= x1
    _renders(fig)


def test_ellipse_orientation_and_style_overrides():
    fig, ax = _axes()
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    Rm = np.array([[c, -s], [s, c]])
    cov = Rm @ np.diag([4.0, 1.0]) @ Rm.T
    patch = plots.covariance_ellipse(ax, [0, 0], cov, 1, edgecolor=palette.OVERCONFIDENT, label="P")
    assert patch.angle == pytest.approx(30.0)
    assert (patch.width, patch.height) == pytest.approx((4.0, 2.0))
    assert to_hex(patch.get_edgecolor()) == palette.OVERCONFIDENT
    assert patch.get_label() == "P"


def test_ellipse_bad_input():
    fig, ax = _axes()
    with pytest.raises(ValueError, match="^n_sigma:"):
        plots.covariance_ellipse(ax, [0, 0], np.eye(2), 2, prob=0.9)
    with pytest.raises(ValueError, match="^cov:"):
        plots.covariance_ellipse(ax, [0, 0], [[1, 2], [2, 1]])
    with pytest.raises(ValueError, match="^cov:"):
        plots.covariance_ellipse(ax, [0, 0], np.eye(3))
    with pytest.raises(ValueError, match="^mean:"):
        plots.covariance_ellipse(ax, [0, 0, 0], np.eye(2))
    with pytest.raises(ValueError, match="^prob:"):
        plots.covariance_ellipse(ax, [0, 0], np.eye(2), prob=1.0)
    with pytest.raises(ValueError, match="^n_sigma:"):
        plots.covariance_ellipse(ax, [0, 0], np.eye(2), -1)


# --------------------------------------------------------------------------------------------------
# lane_with_band
# --------------------------------------------------------------------------------------------------
def test_lane_flags_exactly_the_points_outside_the_band():
    rng = np.random.default_rng(3)
    t = np.arange(100) * 0.1
    v = rng.chisquare(2, size=100)
    lo, hi = stats.chi2.ppf([0.025, 0.975], 2)
    w = np.convolve(v, np.ones(10) / 10, mode="full")[:100]
    w[:9] = np.nan  # window not yet full
    fig, ax = _axes()
    out = plots.lane_with_band(ax, t, v, lo, hi, windowed=w, ylabel="NIS [-]")
    assert out is ax
    _assert_labelled(ax)
    assert ax.get_ylabel() == "NIS [-]" and ax.get_xlabel() == "time [s]"
    colours = _colours(ax)
    assert {palette.BAND, palette.HONEST, palette.INK} <= colours
    outside = (v < lo) | (v > hi)
    assert outside.any()
    alarm = [c for c in ax.collections if to_hex(c.get_facecolor()[0]) == palette.ALARM]
    assert len(alarm) == 1 and len(alarm[0].get_offsets()) == outside.sum()
    np.testing.assert_allclose(np.asarray(alarm[0].get_offsets())[:, 1], v[outside])
    assert any(f"({outside.sum()}/100)" in t.get_text() for t in ax.get_legend().get_texts())
    _renders(fig)


def test_lane_accepts_time_varying_band_and_rejects_bad_shapes():
    fig, ax = _axes()
    t = np.arange(5.0)
    plots.lane_with_band(ax, t, [1, 2, 3, 4, 5], np.zeros(5), np.full(5, 4.5))
    alarm = [c for c in ax.collections if to_hex(c.get_facecolor()[0]) == palette.ALARM]
    assert len(alarm) == 1 and len(alarm[0].get_offsets()) == 1
    with pytest.raises(ValueError, match="^values:"):
        plots.lane_with_band(ax, t, [1, 2], 0, 1)
    with pytest.raises(ValueError, match="^hi:"):
        plots.lane_with_band(ax, t, np.ones(5), 0, [1, 2])
    with pytest.raises(ValueError, match="^lo:"):
        plots.lane_with_band(ax, t, np.ones(5), 2, 1)
    with pytest.raises(ValueError, match="^windowed:"):
        plots.lane_with_band(ax, t, np.ones(5), 0, 1, windowed=np.ones(4))


# --------------------------------------------------------------------------------------------------
# box_and_ecdf
# --------------------------------------------------------------------------------------------------
def test_box_and_ecdf_the_ten_run_figure():
    fig = plots.box_and_ecdf(TEN_RUNS, fail_threshold=1.0)
    ax_box, ax_cdf = fig.axes
    # the box has no x axis to label; its value axis and everything else must be labelled
    assert ax_box.get_ylabel() == "per-run RMSE [m]"
    assert ax_box.get_title() and ax_box.get_legend() is not None
    _assert_labelled(ax_cdf)
    # the headline numbers of the lesson, computed by lessonkit.metrics, appear in the title
    title = fig.get_suptitle()
    for piece in ("median 0.315 m", "mean 0.692 m", "max 4.10 m", "failures 1/10"):
        assert piece in title
    # the 4.10 m run is off the box's scale: pinned below the top edge and labelled with its value
    top = ax_box.get_ylim()[1]
    assert top < 4.10
    assert any(t.get_text() == "4.10 m" for t in ax_box.texts)
    # the box matches the five-number summary
    box = [p for p in ax_box.patches if to_hex(p.get_edgecolor()) == palette.HONEST]
    assert box, "box patch missing"
    ys = box[0].get_path().vertices[:, 1]
    assert ys.min() == pytest.approx(np.quantile(TEN_RUNS, 0.25)) and ys.max() == pytest.approx(np.quantile(TEN_RUNS, 0.75))
    # ECDF: steps to 1, the failed run red, palette colours
    ecdf_line = [ln for ln in ax_cdf.lines if to_hex(ln.get_color()) == palette.HONEST][0]
    assert np.max(ecdf_line.get_ydata()) == pytest.approx(1.0)
    assert {palette.HONEST, palette.ALARM} <= _colours(ax_cdf)
    assert {palette.HONEST, palette.ALARM, palette.INK} <= _colours(ax_box)
    red = [c for c in ax_cdf.collections if to_hex(c.get_facecolor()[0]) == palette.ALARM]
    assert len(red) == 1 and np.asarray(red[0].get_offsets()).tolist() == [[4.10, 1.0]]
    _renders(fig)


def test_box_and_ecdf_without_outliers_and_bad_input():
    fig = plots.box_and_ecdf(TEN_RUNS[:9], fail_threshold=1.0)
    assert "failures 0/9" in fig.get_suptitle()
    assert not fig.axes[0].texts  # nothing off scale, nothing pinned
    # degenerate data (every run and the threshold at zero) still gives a non-empty value axis
    lo, hi = plots.box_and_ecdf([0.0, 0.0, 0.0], 0.0).axes[0].get_ylim()
    assert hi > lo
    with pytest.raises(ValueError, match="^values:"):
        plots.box_and_ecdf([0.3, np.nan], 1.0)
    with pytest.raises(ValueError, match="^fail_threshold:"):
        plots.box_and_ecdf(TEN_RUNS, None)


# --------------------------------------------------------------------------------------------------
# rmse_band_figure
# --------------------------------------------------------------------------------------------------
def _band(seed=0):
    rng = np.random.default_rng(seed)
    runs = np.abs(rng.normal(size=(30, 40))) + 0.1
    lo, med, hi = np.percentile(runs, [5, 50, 95], axis=0)
    return np.arange(40) * 0.5, runs, lo, med, hi


def test_rmse_band_figure_forms_of_band():
    t, runs, lo, med, hi = _band()
    forms = [
        {"lo": lo, "median": med, "hi": hi},
        types.SimpleNamespace(lo=lo, median=med, hi=hi),
        np.vstack([lo, med, hi]),
    ]
    for band in forms:
        fig = plots.rmse_band_figure(t, band, runs=runs)
        (ax,) = fig.axes
        _assert_labelled(ax)
        assert ax.get_xlabel() == "time [s]" and ax.get_ylabel() == "position error [m]"
        assert {palette.HONEST, palette.MEASUREMENT} <= _colours(ax)
        centre = [ln for ln in ax.lines if to_hex(ln.get_color()) == palette.HONEST]
        assert len(centre) == 1
        np.testing.assert_allclose(centre[0].get_ydata(), med)
        assert sum(to_hex(ln.get_color()) == palette.MEASUREMENT for ln in ax.lines) == runs.shape[0]
    _renders(fig)


def test_rmse_band_figure_bad_input():
    t, runs, lo, med, hi = _band()
    with pytest.raises(ValueError, match="^band:"):
        plots.rmse_band_figure(t, {"lo": lo, "hi": hi})
    with pytest.raises(ValueError, match="^band:"):
        plots.rmse_band_figure(t, {"lo": hi, "median": med, "hi": lo})
    with pytest.raises(ValueError, match="^band:"):
        plots.rmse_band_figure(t[:-1], np.vstack([lo, med, hi]))
    with pytest.raises(ValueError, match="^runs:"):
        plots.rmse_band_figure(t, np.vstack([lo, med, hi]), runs=runs[:, :-1])


# --------------------------------------------------------------------------------------------------
# trajectory_figure
# --------------------------------------------------------------------------------------------------
GT = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], float)
Z = np.array([[0, 0], [1, 0.2], [2, -0.2], [3, 0.2], [4, -0.2]])
D = np.array([[0, 0], [1, 0.1], [2, 0.2], [3, 0.3], [4, 0.4]])


@pytest.mark.parametrize("align", [None, "se", "sim"])
def test_trajectory_figure_draws_truth_and_estimates(align):
    fig = plots.trajectory_figure(GT, [Z, D], ["zigzag", "drift"], align=align)
    (ax,) = fig.axes
    _assert_labelled(ax)
    colours = _colours(ax)
    assert {palette.TRUTH, plots.ESTIMATE_COLOURS[0], plots.ESTIMATE_COLOURS[1]} <= colours
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts[0] == "ground truth"
    for est, name, text in zip((Z, D), ("zigzag", "drift"), texts[1:]):
        assert text.startswith(name)
        assert f"ATE {trj.ate(GT, est, align):.3f} m" in text
        assert f"RPE {trj.rpe(GT, est):.3f} m" in text
    drift_line = [ln for ln in ax.lines if to_hex(ln.get_color()) == plots.ESTIMATE_COLOURS[1]][0]
    np.testing.assert_allclose(drift_line.get_ydata(), trj.ate_details(GT, D, align).aligned[:, 1], atol=1e-12)
    _renders(fig)


def test_trajectory_figure_3d_single_estimate_and_bad_input():
    rng = np.random.default_rng(0)
    gt = np.cumsum(rng.normal(size=(20, 3)), axis=0)
    fig = plots.trajectory_figure(gt, gt + 0.1, show_metrics=False)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert texts == ["ground truth", "estimate 1"]
    with pytest.raises(ValueError, match="^est_list:"):
        plots.trajectory_figure(GT, [])
    with pytest.raises(ValueError, match=r"^est_list\[1\]:"):
        plots.trajectory_figure(GT, [Z, Z[:3]])
    with pytest.raises(ValueError, match="^labels:"):
        plots.trajectory_figure(GT, [Z, D], ["only one"])
    with pytest.raises(ValueError, match="^align:"):
        plots.trajectory_figure(GT, [Z], align="rigid")


def test_docstring_examples_run():
    import doctest

    result = doctest.testmod(plots, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 5 and result.failed == 0
