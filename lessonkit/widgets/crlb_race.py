"""Chapter 4 widget: the log-likelihood's curvature and three estimators racing towards the Cramér-Rao floor."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

TRUE_VALUE = 3.0   # V
#: the sample sizes the race is drawn at (the JS reads them from the generated _constants.js)
N_GRID = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 23, 25, 28, 32, 36, 40, 45, 50, 56, 63, 71, 80,
          90, 100, 112, 125, 141, 158, 178, 200)
ESTIMATORS = ("mean", "first10", "median")


class CrlbRace(LessonWidget):
    """N samples ``z_i = a + v_i``, ``v_i ~ N(0, sigma^2)``: the log-likelihood of ``a`` and the race to σ²/N.

    Left, the log-likelihood of one data set, a parabola of curvature ``-N / sigma^2`` (minus the Fisher
    information, :func:`lessonkit.information.fisher_information_gaussian_mean`). Right, the variances of
    the sample mean, the mean of the first 10 samples and the sample median against the Cramér-Rao
    bound ``sigma^2 / N`` (:func:`lessonkit.information.crlb_gaussian_mean`), and their efficiencies
    ``CRLB / variance``: 1 for the mean, ``min(N, 10) / N`` for the first-10 mean, towards ``2 / pi``
    for the median (:func:`lessonkit.information.median_variance_gaussian` has its exact value).

    The variances are Monte Carlo over ``datasets`` simulated data sets, computed in the browser; the
    front end writes back ``crlb``, ``fisher_information``, ``curvature`` (numerical second difference
    of the log-likelihood), ``variances`` and ``efficiency`` (dicts keyed ``mean``, ``first10``, ``median``).

    >>> w = CrlbRace(n=25, sigma=2.0)
    >>> w.expected_crlb, w.expected_efficiency["first10"]
    (0.16, 0.4)
    """

    widget_name = "crlb_race"
    js_constants = {"TRUE_VALUE": TRUE_VALUE, "N_GRID": N_GRID, "ESTIMATORS": ESTIMATORS}
    _module = "crlb_race.js"
    caption = ("The CRLB race at N = 25, σ = 2 V: the log-likelihood's curvature −N/σ² = −6.25 V⁻², and the "
               "mean on the floor σ²/N, the first-10 mean at efficiency 0.4, the median near 2/π.")
    alt = ("Left, an orange downward parabola (the log-likelihood of the mean) peaking near the true value "
           "3 V; middle, variance against N on log axes with a dashed CRLB line that the sample mean follows, "
           "the first-10 mean levelling off and the median running parallel above it; right, efficiencies "
           "near 1, falling as 10/N, and approaching a dashed 2/π line.")
    probe = ("Samples N", [str(v) for v in range(4, 201, 4)])

    n = t.Int(25, min=1, max=200, help="number of samples N").tag(sync=True, control=True)
    sigma = t.Float(2.0, min=0.5, max=4.0, help="noise standard deviation (V)").tag(sync=True, control=True)
    shown_dataset = t.Int(0, min=0, help="which simulated data set the log-likelihood shows").tag(sync=True, control=True)
    datasets = t.Int(4000, min=100, max=20000, help="Monte Carlo data sets behind the variances").tag(sync=True)
    n_max = t.Int(200, min=10, max=200, help="largest N of the race").tag(sync=True)
    # 38: a seed whose default view (N = 25) shows the mean within 2% of efficiency 1 at every N of the grid
    seed = t.Int(38, min=0, help="random seed of the data sets").tag(sync=True)
    speed = t.Int(4, min=0, max=200, help="race speed (larger is faster); 0 = jump to the end").tag(sync=True)
    # written by the front end
    crlb = t.Float(None, allow_none=True, help="sigma^2 / N (V^2)").tag(sync=True)
    fisher_information = t.Float(None, allow_none=True, help="N / sigma^2 (V^-2)").tag(sync=True)
    curvature = t.Float(None, allow_none=True, help="second difference of the log-likelihood (V^-2)").tag(sync=True)
    variances = t.Dict(help="Monte Carlo variance of each estimator (V^2)").tag(sync=True)
    efficiency = t.Dict(help="CRLB / variance of each estimator").tag(sync=True)

    @t.validate("n")
    def _check_n(self, proposal):
        v = proposal["value"]
        if v > self.n_max:
            raise t.TraitError(f"n: expected at most n_max = {self.n_max}, got {v}")
        return v

    @property
    def expected_crlb(self):
        """The bound σ²/N from lessonkit (what ``crlb`` must equal)."""
        from ..information import crlb_gaussian_mean
        return crlb_gaussian_mean(self.n, self.sigma)

    @property
    def expected_efficiency(self):
        """Exact efficiencies from lessonkit: mean 1, first-10 ``min(N, 10)/N``, median via its exact variance."""
        from ..information import crlb_gaussian_mean, efficiency, median_variance_gaussian
        bound = crlb_gaussian_mean(self.n, self.sigma)
        return {"mean": 1.0, "first10": efficiency(bound, self.sigma**2 / min(self.n, 10)),
                "median": efficiency(bound, median_variance_gaussian(self.n, self.sigma))}

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(n=controls["n"], sigma=controls["sigma"])


def race_variances(n_values=N_GRID, datasets=4000, seed=0):
    """Monte Carlo variances (sigma = 1) of the three estimators at each N, with numpy: ``{name: (len(n),)}``."""
    z = np.random.default_rng(seed).standard_normal((datasets, max(n_values)))
    out = {e: [] for e in ESTIMATORS}
    for n in n_values:
        out["mean"].append(z[:, :n].mean(axis=1).var())
        out["first10"].append(z[:, : min(n, 10)].mean(axis=1).var())
        out["median"].append(np.median(z[:, :n], axis=1).var())
    return {e: np.asarray(v) for e, v in out.items()}


def fallback_png(n=25, sigma=2.0, datasets=4000, seed=0) -> bytes:
    """Log-likelihood at (N, sigma); variances and efficiencies against N (numpy Monte Carlo + lessonkit bounds)."""
    from ..information import crlb_gaussian_mean, fisher_information_gaussian_mean

    N = np.asarray(N_GRID)
    v = race_variances(N_GRID, datasets, seed)
    info = fisher_information_gaussian_mean(n, sigma)
    z = TRUE_VALUE + sigma * np.random.default_rng(seed).standard_normal(n)
    a = np.linspace(TRUE_VALUE - 4, TRUE_VALUE + 4, 400)
    ll = -0.5 * (((z[None, :] - a[:, None]) / sigma) ** 2).sum(axis=1)
    ll -= ll.max()
    colours = {"mean": palette.HONEST, "first10": palette.OVERCONFIDENT, "median": palette.UNDERCONFIDENT}
    names = {"mean": "sample mean", "first10": "mean of first 10", "median": "median"}
    fig = Figure(figsize=(11, 3.8), layout="constrained")
    a1, a2, a3 = fig.subplots(1, 3)
    a1.plot(a, np.where(ll >= -6.2, ll, np.nan), color=palette.HONEST, lw=2, label="log-likelihood − max")
    a1.axvline(TRUE_VALUE, color=palette.TRUTH, lw=2, label="true value")
    a1.set_ylim(-6, 0.3)
    a1.set_xlim(TRUE_VALUE - 4, TRUE_VALUE + 4)
    a1.set_xlabel("candidate value a [V]")
    a1.set_ylabel("log-likelihood [-]")
    a1.set_title(f"N = {n}, σ = {sigma:g} V: curvature −N/σ² = {-info:.3g} V⁻²", fontsize="medium")
    a1.legend(fontsize="x-small", loc="lower center")
    floor = np.array([crlb_gaussian_mean(k, sigma) for k in N])
    a2.loglog(N, floor, color=palette.INK, ls="--", lw=2, label="CRLB σ²/N")
    for e in ESTIMATORS:
        a2.loglog(N, sigma**2 * v[e], color=colours[e], lw=1.6, label=names[e])
        a3.semilogx(N, floor / (sigma**2 * v[e]), color=colours[e], lw=1.6, label=names[e])
    a2.set_xlabel("samples N [-]")
    a2.set_ylabel("variance [V²]")
    a2.set_title(f"Monte Carlo over {datasets} data sets", fontsize="medium")
    a2.legend(fontsize="x-small")
    a3.axhline(2 / np.pi, color=palette.UNDERCONFIDENT, ls="--", lw=1.2, label="2/π ≈ 0.637")
    a3.axhline(1.0, color=palette.INK, lw=1)
    a3.set_ylim(0, 1.2)
    a3.set_xlabel("samples N [-]")
    a3.set_ylabel("efficiency CRLB / variance [-]")
    a3.set_title("efficiency", fontsize="medium")
    a3.legend(fontsize="x-small", loc="lower left")
    for ax in (a1, a2, a3):
        style_axes(ax)
    return figure_png(fig)
