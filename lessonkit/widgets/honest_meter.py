"""Chapter 7 widget: animated robot trials, the live Wilson interval, paper mode and a two-robot verdict lamp."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

BATCH = 20
PUBLISH_AT = 0.9
MAX_TRIALS = 1000
#: paper mode gives up after this many batches
MAX_BATCHES = 20000


class HonestMeter(LessonWidget):
    """Trials of a robot with a hidden true success rate, shown with the 95% Wilson interval of the observed rate.

    Trial ``i`` of robot A succeeds when its ``i``-th seeded uniform draw is below ``p_a`` (robot B:
    ``p_b``), so the picture is a function of the traits alone; the Run buttons only animate ``n_a`` /
    ``n_b`` upwards (``animate=False`` or ``speed=0`` jumps straight to the result). "Paper mode"
    (``paper_round`` counts its presses) reruns 20-trial batches of robot A until one reaches 90 %, as
    :func:`lessonkit.trials.winners_curse` simulates, and reports how many honest batches it discarded.
    With ``compare`` on, the verdict lamp lights only when the two Wilson intervals do not overlap.
    "New mystery robot" (``mystery_round``) draws a hidden ``p_a`` in [0.50, 0.95] from the seed and
    starts its trials from zero.

    Outputs written by the front end: ``successes_a``/``successes_b``, ``interval`` (robot A's Wilson
    interval, as :func:`lessonkit.trials.wilson_interval`), ``interval_b``, ``separated``,
    ``discarded``, ``published`` (successes of the published batch) and ``paper_histogram`` (batches by
    success count 0..20).

    >>> m = HonestMeter(n_a=40)
    >>> m.n_a, m.p_a, m.interval   # interval is filled in by the front end once it renders
    (40, 0.75, [])
    """

    widget_name = "honest_meter"
    js_constants = {"BATCH": BATCH, "PUBLISH_AT": PUBLISH_AT, "MAX_BATCHES": MAX_BATCHES}
    _module = "honest_meter.js"
    caption = ("Honest meter: 20 trials of a robot whose true rate is 75 %, the observed rate with its 95% "
               "Wilson interval, and paper mode publishing the first 20-trial batch that reached 90 %.")
    alt = ("Top, a horizontal 0 to 100 percent scale with an orange dot for the observed success rate and a "
           "wide error bar for its Wilson interval, a teal diamond at the true rate; below, a grid of green "
           "ticks and red crosses, one per trial, and a histogram of 20-trial batch results with the "
           "published 90 percent batch in red.")
    probe = ("Robot A trials", [str(v) for v in range(0, 1000, 20)])

    p_a = t.Float(0.75, min=0.0, max=1.0, help="robot A's true success rate (hidden until reveal)").tag(sync=True, control=True)
    n_a = t.Int(20, min=0, max=MAX_TRIALS, help="trials robot A has run").tag(sync=True, control=True)
    compare = t.Bool(False, help="show robot B and the verdict lamp").tag(sync=True, control=True)
    p_b = t.Float(0.85, min=0.0, max=1.0, help="robot B's true success rate").tag(sync=True, control=True)
    n_b = t.Int(20, min=0, max=MAX_TRIALS, help="trials robot B has run").tag(sync=True, control=True)
    reveal = t.Bool(False, help="show the true rates").tag(sync=True, control=True)
    animate = t.Bool(True, help="animate the Run and Paper mode buttons").tag(sync=True, control=True)
    paper_round = t.Int(0, min=0, help="how many times paper mode has been run (0 = not yet)").tag(sync=True, control=True)
    mystery_round = t.Int(0, min=0, help="presses of 'New mystery robot' (each draws a hidden p_a)").tag(sync=True, control=True)
    speed = t.Int(12, min=0, max=2000, help="animated trials per second; 0 = no animation").tag(sync=True)
    seed = t.Int(3, min=0, help="random seed of the trials").tag(sync=True)
    # written by the front end
    successes_a = t.Int(None, allow_none=True, help="robot A's successes").tag(sync=True)
    successes_b = t.Int(None, allow_none=True, help="robot B's successes").tag(sync=True)
    interval = t.List(t.Float(), help="robot A's 95% Wilson interval [lo, hi]").tag(sync=True)
    interval_b = t.List(t.Float(), help="robot B's 95% Wilson interval [lo, hi]").tag(sync=True)
    separated = t.Bool(False, help="compare mode: the two intervals do not overlap").tag(sync=True)
    discarded = t.Int(None, allow_none=True, help="honest batches paper mode threw away").tag(sync=True)
    published = t.Int(None, allow_none=True, help="successes (of 20) in the published batch").tag(sync=True)
    paper_histogram = t.List(t.Int(), help="paper-mode batches by success count 0..20").tag(sync=True)

    @property
    def expected_interval(self):
        """lessonkit's Wilson interval for robot A's current counts (``interval`` must equal it)."""
        from ..trials import wilson_interval
        if self.successes_a is None or self.n_a == 0:
            return None
        return wilson_interval(self.successes_a, self.n_a)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(p_a=controls["p_a"], n_a=controls["n_a"])


def fallback_png(p_a=0.75, n_a=20, seed=3) -> bytes:
    """Observed rate + Wilson interval (lessonkit) for a numpy-simulated robot, and a paper-mode histogram."""
    from scipy import stats

    from ..trials import wilson_interval

    rng = np.random.default_rng(seed)
    k = int(rng.binomial(n_a, p_a)) if n_a else 0
    lo, hi = wilson_interval(k, n_a) if n_a else (0.0, 1.0)
    need = int(np.ceil(PUBLISH_AT * BATCH - 1e-9))
    counts = []
    while len(counts) < MAX_BATCHES:
        counts.append(int(rng.binomial(BATCH, p_a)))
        if counts[-1] >= need:
            break
    fig = Figure(figsize=(9, 4.2), layout="constrained")
    a1, a2 = fig.subplots(1, 2, width_ratios=[1, 1.1])
    a1.errorbar([k / n_a if n_a else 0.5], [0], xerr=[[(k / n_a if n_a else 0.5) - lo], [hi - (k / n_a if n_a else 0.5)]],
                fmt="o", color=palette.HONEST, capsize=6, lw=3, ms=8, label=f"observed {k}/{n_a}, Wilson [{lo:.0%}, {hi:.0%}]")
    a1.plot([p_a], [0.15], "D", color=palette.TRUTH, ms=9, label=f"true rate {p_a:.0%}")
    a1.set_xlim(0, 1)
    a1.set_ylim(-0.35, 0.45)
    a1.set_yticks([])
    a1.set_xlabel("success rate [-]")
    a1.set_title(f"Robot A after {n_a} trials", fontsize="medium")
    a1.legend(fontsize="x-small", loc="upper left")
    hist = np.bincount(counts, minlength=BATCH + 1)
    colours = [palette.MEASUREMENT] * (BATCH + 1)
    a2.bar(np.arange(BATCH + 1), hist, color=colours, width=0.8, label=f"{len(counts) - 1} discarded batches")
    if counts[-1] >= need:
        a2.bar([counts[-1]], [1], bottom=[hist[counts[-1]] - 1], color=palette.ALARM, width=0.8,
               label=f"published: {counts[-1]}/{BATCH}")
    kk = np.arange(BATCH + 1)
    a2.plot(kk, len(counts) * stats.binom.pmf(kk, BATCH, p_a), color=palette.TRUTH, ls="--", label="Binomial(20, p) × batches")
    a2.axvspan(need - 0.5, BATCH + 0.5, color=palette.ALARM, alpha=0.08, lw=0)
    a2.set_xlabel("successes in a 20-trial batch [-]")
    a2.set_ylabel("batches [-]")
    a2.set_title("Paper mode: rerun until one batch reaches 90 %", fontsize="medium")
    a2.legend(fontsize="x-small", loc="upper left")
    for ax in (a1, a2):
        style_axes(ax)
    return figure_png(fig)
