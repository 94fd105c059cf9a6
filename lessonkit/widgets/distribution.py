"""Chapter 1 widget: ten runs (or N) of per-run RMSE as a box plot and an ECDF; which summary one failure moves."""
from __future__ import annotations

import math

import numpy as np
import traitlets as t

from ..metrics import aggregate_runs, five_number_summary
from ._base import LessonWidget, figure_png

#: the lesson's ten logged missions: per-run RMSE (m), nine clean runs and one divergence
LESSON_RUNS = [0.30, 0.32, 0.28, 0.35, 0.31, 0.29, 0.33, 0.30, 0.34, 4.10]


def runs_with_worst(runs, worst=None):
    """The runs with the largest one replaced by ``worst`` (m); ``None`` keeps them as they are.

    ``runs``: at least 3 finite values >= 0 (m); ``worst``: ``None`` or a finite value >= 0 (m).
    """
    from .._validate import as_array

    v = as_array(runs, "runs", ndim=1).copy()
    if v.size < 3 or np.any(v < 0):
        raise ValueError(f"runs: expected at least 3 per-run values >= 0 (m), got {v.tolist()}")
    if worst is not None:
        if isinstance(worst, bool) or not isinstance(worst, (int, float, np.floating, np.integer)) \
                or not math.isfinite(worst) or worst < 0:
            raise ValueError(f"worst: expected None or a finite value >= 0 (m), got {worst!r}")
        v[int(np.argmax(v))] = worst
    return v


def distribution_reference(runs, worst=None, drop_failed=False):
    """The widget's numbers from lessonkit.metrics: what the front end shows for these controls.

    Failed runs are those strictly above the upper fence ``Q3 + 1.5 IQR`` of all runs
    (:func:`lessonkit.metrics.five_number_summary`, numpy's linear quartiles); ``drop_failed`` removes
    them. Returns the five-number summary of the runs shown (``q1``, ``median``, ``q3``, ``iqr``,
    ``fence`` = its upper fence, ``outliers``), their ``mean``, and the mean and median of all runs and
    of the passing runs (``mean_all``, ``median_all``, ``mean_passing``, ``median_passing``).

    >>> r = distribution_reference(LESSON_RUNS)
    >>> round(r["mean_all"], 3), round(r["mean_passing"], 3), r["median_all"], round(r["median_passing"], 3)
    (0.692, 0.313, 0.315, 0.31)
    """
    data = runs_with_worst(runs, worst)
    allsum = five_number_summary(data)
    failed = data > allsum["upper_fence"]
    kept = data[~failed] if drop_failed else data
    shown = five_number_summary(kept)
    agg = aggregate_runs(data, allsum["upper_fence"])  # the same "strictly above" rule
    return {
        "mean": float(np.mean(kept)), "median": shown["median"], "q1": shown["q1"], "q3": shown["q3"],
        "iqr": shown["iqr"], "fence": shown["upper_fence"], "outliers": shown["outliers"].tolist(),
        "n_shown": int(kept.size), "failed_runs": data[failed].tolist(),
        "mean_all": agg["mean"], "median_all": agg["median"],
        "mean_passing": agg["mean_passing"], "median_passing": agg["median_passing"],
    }


class Distribution(LessonWidget):
    """Per-run RMSE of N runs: box plot (five-number summary, fence, outlier dot), ECDF, mean vs median.

    Controls: ``drop_failed`` (remove the runs beyond the upper fence of all runs) and ``worst_rmse``
    (m; the value of the largest run, ``None`` = as in ``runs``). Data: ``runs`` (m, at least 3, default
    the lesson's ten). The front end writes back the summary of the runs shown (``mean``, ``median``,
    ``q1``, ``q3``, ``iqr``, ``fence``, ``outliers``, ``n_shown``), ``failed_runs``, and the mean and
    median of all runs and of the passing ones; :meth:`reference` computes the same in Python.

    >>> w = Distribution()
    >>> round(w.reference()["mean_all"], 3), w.reference()["median_all"]
    (0.692, 0.315)
    >>> w.drop_failed = True
    >>> round(w.reference()["mean"], 3), round(w.reference()["median"], 3)
    (0.313, 0.31)
    """

    widget_name = "distribution"
    _module = "distribution.js"
    caption = ("Per-run RMSE across runs: a box plot with its 1.5 IQR fence and the failed run pinned off scale "
               "as an outlier, and the ECDF with its long flat plateau; the failure drags the mean, not the median.")
    alt = ("Left, a narrow horizontal box of the clean runs with a dashed fence line beside it; the failed run "
           "and the mean it drags are pinned at the right edge with their true values. Right, a step curve that "
           "rises almost vertically through the clean runs, stays flat, then takes a last step at the failure.")
    probe = ("Worst run's RMSE (m)", [f"{0.3 + 0.15 * i:.2f}" for i in range(50)])

    drop_failed = t.Bool(False, help="remove the runs beyond the upper fence of all runs").tag(sync=True, control=True)
    worst_rmse = t.Float(None, allow_none=True, min=0.2, max=8.0,
                         help="RMSE given to the largest run (m); None keeps the data").tag(sync=True, control=True)
    runs = t.List(t.Float(), default_value=LESSON_RUNS, help="per-run RMSE (m), at least 3 runs").tag(sync=True)
    # written by the front end
    mean = t.Float(None, allow_none=True, help="mean of the runs shown (m)").tag(sync=True)
    median = t.Float(None, allow_none=True, help="median of the runs shown (m)").tag(sync=True)
    q1 = t.Float(None, allow_none=True, help="first quartile of the runs shown (m, numpy linear)").tag(sync=True)
    q3 = t.Float(None, allow_none=True, help="third quartile of the runs shown (m)").tag(sync=True)
    iqr = t.Float(None, allow_none=True, help="Q3 - Q1 (m)").tag(sync=True)
    fence = t.Float(None, allow_none=True, help="upper fence Q3 + 1.5 IQR of the runs shown (m)").tag(sync=True)
    outliers = t.List(t.Float(), help="runs shown beyond a fence (m, sorted)").tag(sync=True)
    n_shown = t.Int(None, allow_none=True, help="number of runs shown").tag(sync=True)
    failed_runs = t.List(t.Float(), help="runs beyond the upper fence of all runs (m)").tag(sync=True)
    mean_all = t.Float(None, allow_none=True, help="mean of all runs (m)").tag(sync=True)
    median_all = t.Float(None, allow_none=True, help="median of all runs (m)").tag(sync=True)
    mean_passing = t.Float(None, allow_none=True, help="mean without the failed runs (m)").tag(sync=True)
    median_passing = t.Float(None, allow_none=True, help="median without the failed runs (m)").tag(sync=True)

    @t.validate("runs")
    def _check_runs(self, proposal):
        v = proposal["value"]
        if len(v) < 3:
            raise t.TraitError(f"runs: expected at least 3 per-run values, got {len(v)}")
        if not all(math.isfinite(x) and x >= 0 for x in v):
            raise t.TraitError(f"runs: expected finite values >= 0 (m), got {v!r}")
        return v

    def reference(self):
        """The numbers the front end shows, from lessonkit.metrics (:func:`distribution_reference`)."""
        return distribution_reference(self.runs, self.worst_rmse, self.drop_failed)

    def fallback_controls(self):
        return {**self.control_values(), "runs": tuple(self.runs)}

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(runs=list(controls.get("runs", LESSON_RUNS)), worst=controls.get("worst_rmse"),
                            drop_failed=controls.get("drop_failed", False))


def fallback_png(runs=LESSON_RUNS, worst=None, drop_failed=False) -> bytes:
    """Horizontal box plot on the bulk's scale (off-scale values pinned at the right edge with their true
    values), and the ECDF on the full range; mean and median marked in both."""
    from matplotlib.figure import Figure

    from .. import palette
    from ..metrics import ecdf
    from ._base import style_axes

    data = runs_with_worst(runs, worst)
    ref = distribution_reference(runs, worst, drop_failed)
    allsum = five_number_summary(data)
    failed = data > allsum["upper_fence"]
    kept = data[~failed] if drop_failed else data
    s = five_number_summary(kept)
    fig = Figure(figsize=(9.5, 3.6), layout="constrained")
    ax, ax2 = fig.subplots(1, 2, width_ratios=[1, 1.1])
    top_bulk = max(allsum["upper_fence"], allsum["whisker_high"])
    span = top_bulk - allsum["min"] or 1.0
    lo, hi = allsum["min"] - 0.12 * span, top_bulk + 0.3 * span
    ax.bxp([{"med": s["median"], "q1": s["q1"], "q3": s["q3"], "whislo": s["whisker_low"], "whishi": s["whisker_high"],
             "fliers": [], "label": ""}], orientation="horizontal", widths=0.5, patch_artist=True,
           boxprops={"facecolor": palette.HONEST, "alpha": 0.3, "edgecolor": palette.INK},
           medianprops={"color": palette.HONEST, "linewidth": 3})
    ok = ~failed
    ax.scatter(data[ok], np.full(ok.sum(), 0.62), s=16, color=palette.TRUTH, zorder=3, label="one run")
    ax.axvline(allsum["upper_fence"], color=palette.MEASUREMENT, ls="--", lw=1.2,
               label=f"fence Q3 + 1.5 IQR = {allsum['upper_fence']:.4f} m")
    for v in data[failed]:
        pin = hi - 0.04 * span
        ax.scatter([min(v, pin)], [0.62], marker=">" if v > hi else "o", s=50, zorder=4,
                   color=palette.ALARM if not drop_failed else "white", edgecolor=palette.ALARM)
        ax.annotate(f"{v:.2f} m" + (" (removed)" if drop_failed else " (failed run)"), (min(v, pin), 0.62),
                    xytext=(-4, 8), textcoords="offset points", ha="right", color=palette.ALARM, fontsize="small")
    m = ref["mean"]
    ax.scatter([min(m, hi - 0.04 * span)], [1.42], marker="D" if m <= hi else ">", s=40, color=palette.OVERCONFIDENT,
               zorder=4, label=f"mean {m:.3f} m" + (" (off scale)" if m > hi else ""))
    ax.set_xlim(lo, hi)
    ax.set_ylim(0.4, 1.6)
    ax.set_yticks([])
    ax.set_xlabel("per-run RMSE [m]")
    ax.set_title(f"{kept.size} runs: median {s['median']:.3f} m, Q1 {s['q1']:.4f}, Q3 {s['q3']:.4f}", fontsize="medium")
    ax.legend(fontsize="x-small", loc="upper left", framealpha=0.9)
    style_axes(ax)
    xs, F = ecdf(data)
    if drop_failed:
        ax2.step(np.r_[0, xs, xs[-1] * 1.05], np.r_[0, F, 1], where="post", color=palette.MEASUREMENT, ls="--",
                 lw=1.2, label="all runs")
    xk, Fk = ecdf(kept)
    ax2.step(np.r_[0, xk, data.max() * 1.05], np.r_[0, Fk, 1], where="post", color=palette.TRUTH, lw=2,
             label="runs shown")
    ax2.scatter(xk, Fk, s=14, color=[palette.ALARM if v > allsum["upper_fence"] else palette.TRUTH for v in xk], zorder=3)
    ax2.axvline(ref["median"], color=palette.HONEST, lw=1.6, label=f"median {ref['median']:.3f} m")
    ax2.axvline(m, color=palette.OVERCONFIDENT, ls="--", lw=1.6, label=f"mean {m:.3f} m")
    ax2.set_xlim(0, data.max() * 1.05)
    ax2.set_ylim(0, 1.05)
    ax2.set_xlabel("per-run RMSE [m]")
    ax2.set_ylabel("fraction of runs ≤ x [-]")
    ax2.set_title("Empirical CDF: the tail is the flat plateau", fontsize="medium")
    ax2.legend(fontsize="x-small", loc="center right", framealpha=0.9)
    style_axes(ax2)
    return figure_png(fig)
