"""Chapter 8 widget: the consistency lab (a CV tracker with four noise dials, NEES/NIS lanes, regime badge)."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

_Q_TRUE, _R_TRUE = 1.0, 1.0

#: the seed lesson's four Chapter 8 experiments (plus the honest tuning), as dial settings.
#: R in m^2 (measurement noise variance per axis), Q in m^2/s^3 (white-acceleration intensity).
PRESETS = {
    "honest": {"label": "Honest tuning", "dials": {"r_true": _R_TRUE, "q_true": _Q_TRUE, "r_f": _R_TRUE, "q_f": _Q_TRUE}},
    "overconfident_r": {"label": "Exp. 1: R_f well below R_true",
                        "dials": {"r_true": 4.0, "q_true": _Q_TRUE, "r_f": 0.4, "q_f": _Q_TRUE}},
    "underconfident_r": {"label": "Exp. 2: R_f above R_true",
                         "dials": {"r_true": _R_TRUE, "q_true": _Q_TRUE, "r_f": 10.0, "q_f": _Q_TRUE}},
    "q_near_zero": {"label": "Exp. 3: Q_f near zero on manoeuvres",
                    "dials": {"r_true": _R_TRUE, "q_true": _Q_TRUE, "r_f": _R_TRUE, "q_f": _Q_TRUE / 100}},
    "both_scaled": {"label": "Exp. 4: R_f and Q_f both x10",
                    "dials": {"r_true": _R_TRUE, "q_true": _Q_TRUE, "r_f": 10 * _R_TRUE, "q_f": 10 * _Q_TRUE}},
}

_R_RANGE = {"min": 0.01, "max": 100.0}
#: the target's initial state (m, m/s: at the origin, 4 m/s east, 1.5 m/s north) and the filter's initial
#: error variances, by state name (the JS builds its vectors from these in JS_STATE_ORDER)
INITIAL_STATE = {"x": 0.0, "y": 0.0, "vx": 4.0, "vy": 1.5}
INITIAL_VARIANCE = {"x": 4.0, "y": 4.0, "vx": 1.0, "vy": 1.0}
_Q_RANGE = {"min": 1e-4, "max": 100.0}


class Lab(LessonWidget):
    """A 2-D constant-velocity Kalman tracker whose assumed noise (``r_f``, ``q_f``) can differ from the world's.

    Model: state ``[x, y, vx, vy]`` (m, m/s), ``dt`` seconds; truth driven by white acceleration of
    intensity ``q_true`` (m^2/s^3, the target's manoeuvres), position measurements with variance
    ``r_true`` (m^2) per axis; the filter assumes ``r_f`` and ``q_f``. Each dial move recomputes the
    ``steps``-step track in the browser: NEES ``e^T P^-1 e`` (4 dof) and NIS ``y^T S^-1 y`` (2 dof) per
    step, windowed averages over ``window`` steps, chi-square bands, alarm lamps and the regime badge
    (``HONEST``, ``OVERCONFIDENT``, ``UNDERCONFIDENT``, ``COMPENSATING``). The front end writes the
    series back: ``lab.nees`` and ``lab.nis`` are numpy arrays of shape ``(steps,)``.

    >>> lab = Lab()
    >>> lab.apply_preset("overconfident_r")
    >>> lab.r_f < lab.r_true, lab.preset
    (True, 'overconfident_r')
    """

    widget_name = "lab"
    js_constants = {"INITIAL_STATE": INITIAL_STATE, "INITIAL_VARIANCE": INITIAL_VARIANCE}
    _module = "lab.js"
    caption = ("Consistency lab: the 2-D track with its 95% ellipse, and NEES and NIS lanes against their "
               "chi-square bands, for the honest tuning.")
    alt = ("Top, a wandering target's truth in teal, grey measurements and an orange estimate with a 95% "
           "ellipse; below, NEES and NIS values over 400 steps scattered inside grey chi-square bands.")
    probe = ("R true (m²)", [f"{-1.5 + 0.06 * i:.2f}" for i in range(50)])

    r_true = t.Float(_R_TRUE, help="true measurement noise variance per axis (m^2)", **_R_RANGE).tag(sync=True, control=True)
    q_true = t.Float(_Q_TRUE, help="true process noise intensity (m^2/s^3)", **_Q_RANGE).tag(sync=True, control=True)
    r_f = t.Float(_R_TRUE, help="the filter's assumed measurement variance (m^2)", **_R_RANGE).tag(sync=True, control=True)
    q_f = t.Float(_Q_TRUE, help="the filter's assumed process noise intensity (m^2/s^3)", **_Q_RANGE).tag(sync=True, control=True)
    hide_truth = t.Bool(False, help="deployment mode: blank the NEES lane and the truth").tag(sync=True, control=True)
    preset = t.Unicode("honest", help="name of the last preset applied, or 'custom'").tag(sync=True, control=True)
    seed = t.Int(11, min=0, help="random seed of the noise draws").tag(sync=True)
    steps = t.Int(400, min=20, max=5000, help="number of time steps").tag(sync=True)
    dt = t.Float(0.1, min=1e-3, max=10.0, help="time step (s)").tag(sync=True)
    window = t.Int(20, min=2, max=500, help="window of the moving averages (steps)").tag(sync=True)
    presets = t.Dict(PRESETS, help="preset name -> {label, dials}").tag(sync=True)
    # written by the front end
    nees_series = t.List(t.Float(), help="NEES per step (4 dof)").tag(sync=True)
    nis_series = t.List(t.Float(), help="NIS per step (2 dof)").tag(sync=True)
    avg_nees = t.Float(None, allow_none=True, help="run-average NEES").tag(sync=True)
    avg_nis = t.Float(None, allow_none=True, help="run-average NIS").tag(sync=True)
    regime = t.Unicode("", help="HONEST / OVERCONFIDENT / UNDERCONFIDENT / COMPENSATING").tag(sync=True)
    rmse = t.Float(None, allow_none=True, help="per-axis position RMSE of the filter (m)").tag(sync=True)
    rmse_honest = t.Float(None, allow_none=True, help="same for the honestly tuned filter (m)").tag(sync=True)

    @t.validate("preset")
    def _check_preset(self, proposal):
        name = proposal["value"]
        if name != "custom" and name not in self.presets:
            raise t.TraitError(f"preset: expected 'custom' or one of {sorted(self.presets)}, got {name!r}")
        return name

    def apply_preset(self, name):
        """Set the four dials to one of :data:`PRESETS` (one sync message)."""
        if name not in self.presets:
            raise ValueError(f"name: expected one of {sorted(self.presets)}, got {name!r}")
        with self.hold_sync():
            for k, v in self.presets[name]["dials"].items():
                setattr(self, k, v)
            self.preset = name

    def _run(self) -> dict:
        """:func:`browser_run` at the current dials (cached per setting): the front end's own numbers."""
        keys = ("r_true", "q_true", "r_f", "q_f", "steps", "dt", "seed")
        return _cached_run(tuple((k, getattr(self, k)) for k in keys))

    @property
    def nees(self):
        """NEES per step at the current dials, shape ``(steps,)``: the numbers the front end computes and
        writes to ``nees_series``, computed here by :func:`browser_run` so they are ready before (and
        without) a browser render, e.g. in the cell that creates the widget."""
        return self._run()["nees"].copy()

    @property
    def nis(self):
        """NIS per step at the current dials, shape ``(steps,)`` (as :attr:`nees`)."""
        return self._run()["nis"].copy()

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(**{k: controls[k] for k in ("r_true", "q_true", "r_f", "q_f")})


@lru_cache(maxsize=16)
def _cached_run(params: tuple) -> dict:
    return browser_run(**dict(params))


def browser_run(r_true=1.0, q_true=1.0, r_f=1.0, q_f=1.0, steps=400, dt=0.1, seed=11) -> dict:
    """The Python twin of ``labNoise`` + ``labTruth`` + ``labFilter`` in ``static/lab.js``: the same draws
    (:class:`~lessonkit.widgets._jsrng.JsRng`, the core's ``makeRng``) in the same order and layout
    (``sim.JS_STATE_ORDER``), a linear Kalman filter in numpy. Returns ``{"nees", "nis"}`` arrays of shape
    ``(steps,)``, equal to the browser's to rounding (tests/widgets/test_widgets.py runs both).

    >>> run = browser_run(steps=50)
    >>> run["nees"].shape, bool(run["nis"].min() > 0)
    ((50,), True)
    """
    from .. import sim
    from ._jsrng import JsRng

    order = sim.JS_STATE_ORDER
    rng = JsRng(seed)
    z0 = rng.normals(len(order))
    w = np.array([rng.normals(len(order)) for _ in range(steps)])
    v = np.array([rng.normals(2) for _ in range(steps)])

    def model(q):
        cv = sim.constant_velocity(dt=dt, q=q, r=1.0)
        F, Q = (sim.to_js_order(m, axis=(-2, -1)) for m in (cv.F, cv.Q))
        return F, Q, sim.to_js_order(cv.H, axis=-1)

    def by_name(**vals):
        return np.array([vals[n] for n in order], dtype=float)

    X0, P0 = by_name(**INITIAL_STATE), np.diag(by_name(**INITIAL_VARIANCE))
    F, Q, H = model(q_true)
    L = np.linalg.cholesky(Q) if q_true > 0 else None
    truth, x = np.empty((steps, len(order))), X0.copy()
    for k in range(steps):
        if k > 0:
            x = F @ x + (L @ w[k] if L is not None else 0.0)
        truth[k] = x
    meas = truth @ H.T + np.sqrt(r_true) * v
    F, Q, H = model(q_f)
    R = r_f * np.eye(2)
    x, P = X0 + np.linalg.cholesky(P0) @ z0, P0.copy()
    nees_, nis_ = np.empty(steps), np.empty(steps)
    for k in range(steps):
        if k > 0:
            x, P = F @ x, F @ P @ F.T + Q
        y = meas[k] - H @ x
        S = H @ P @ H.T + R
        K = np.linalg.solve(S, H @ P).T
        x = x + K @ y
        P = P - K @ S @ K.T
        P = 0.5 * (P + P.T)
        e = truth[k] - x
        nis_[k] = y @ np.linalg.solve(S, y)
        nees_[k] = e @ np.linalg.solve(P, e)
    return {"nees": nees_, "nis": nis_}


def fallback_png(r_true=1.0, q_true=1.0, r_f=1.0, q_f=1.0, steps=400, window=20, seed=11, dt=0.1) -> bytes:
    """The lab's honest scene with lessonkit.sim (filterpy): track + 95% ellipse, NEES and NIS lanes."""
    from .. import sim
    from ..consistency import chi2_band, nees
    from ..plots import covariance_ellipse, lane_with_band

    rng = np.random.default_rng(seed)
    world = sim.constant_velocity(dt=dt, q=q_true, r=r_true)
    truth = sim.simulate_truth(world, steps, rng, x0=[INITIAL_STATE[n] for n in sim.STATE_ORDER])
    z = sim.simulate_measurements(truth, world.H, world.R, rng)
    P0 = np.diag([INITIAL_VARIANCE[n] for n in sim.STATE_ORDER])
    x0 = truth[0] + np.linalg.cholesky(P0) @ rng.standard_normal(4)
    filt = world.with_noise(q=q_f, r=r_f)
    run = sim.run_filter(filt, z, x0, P0)
    q_nees = nees(truth - run.estimates, run.P)
    kern = np.ones(window) / window
    fig = Figure(figsize=(9, 8), layout="constrained")
    top, ax_e, ax_s = fig.subfigures(3, 1, height_ratios=[1.5, 1, 1])
    ax_e, ax_s = ax_e.subplots(), ax_s.subplots()
    pos = list(sim.POSITION_AXES)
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
        style_axes(ax)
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
    return figure_png(fig)
