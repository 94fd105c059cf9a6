"""Chapter 1 widget: the anatomy of one run's error signal, and what each scalar summary keeps of it."""
from __future__ import annotations

import math

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ..metrics import error_over_time, mae, rmse, terminal_error, time_outside_envelope
from ._base import LessonWidget, figure_png, style_axes
from ._jsrng import JsRng

#: regime name -> label of the selector (the order of the selector)
REGIMES = {
    "steady": "Steady",
    "turns": "Spikes in turns",
    "drift": "Slow drift",
    "transient": "Transient, reconverges",
}
#: the circuit (m, m, m/s): two straights joined by two half-circle turns, driven counter-clockwise
TRACK = {"straight": 60.0, "radius": 20.0, "speed": 10.0}


def _stadium(s):
    """Pose on the circuit at arc length ``s`` (m): ``(x, y, heading, in_turn, phase)``; mirrors ``stadium``."""
    L, R = TRACK["straight"], TRACK["radius"]
    per = 2 * L + 2 * math.pi * R
    u = math.fmod(math.fmod(s, per) + per, per)
    if u < L:
        return u, 0.0, 0.0, 0, 0.0
    u -= L
    if u < math.pi * R:
        f = u / R
        return L + R * math.sin(f), R - R * math.cos(f), f, 1, f / math.pi
    u -= math.pi * R
    if u < L:
        return L - u, 2 * R, math.pi, 0, 0.0
    u -= L
    f = u / R
    return -R * math.sin(f), R + R * math.cos(f), math.pi + f, 1, f / math.pi


def _smoothstep(x):
    c = min(1.0, max(0.0, x))
    return c * c * (3 - 2 * c)


def _regime_error(regime, tau, in_turn, phase):
    """Structured error [along-track, left] (m) of a regime; mirrors ``regimeError`` in anatomy.js."""
    if regime == "turns":
        u = phase / 0.12
        return (0.0, -1.8 * u * math.exp(1 - u)) if in_turn else (0.0, 0.0)
    if regime == "drift":
        return 2.4 * tau, 0.6 * tau
    if regime == "transient":
        g = _smoothstep((tau - 0.15) / 0.1) * (1 - _smoothstep((tau - 0.5) / 0.25))
        return 2.2 * g, 0.8 * g * math.sin(6 * math.pi * tau)
    return 0.0, 0.0


def scenario(regime="transient", seed=6, steps=300, dt=0.1, sigma=0.22, rho=0.9):
    """The run the widget shows, computed in Python with the same draws as the browser.

    A vehicle drives the :data:`TRACK` circuit at 10 m/s; the error ``e_t = truth_t - est_t`` is AR(1)
    noise per axis (``n_t = rho n_{t-1} + sqrt(1 - rho^2) sigma w_t``, ``w`` from the widgets' seeded
    generator, :class:`~lessonkit.widgets._jsrng.JsRng`) plus the regime's structured part, rotated from
    the vehicle frame to east/north.

    Returns
    -------
    dict with ``truth``, ``est`` (arrays (steps, 2), m), ``t`` (s) and ``in_turn`` (bool, (steps,)).

    >>> run = scenario("steady", steps=5)
    >>> run["truth"].shape, run["truth"][1].tolist()
    ((5, 2), [1.0, 0.0])
    """
    if regime not in REGIMES:
        raise ValueError(f"regime: expected one of {list(REGIMES)}, got {regime!r}")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 2:
        raise ValueError(f"steps: expected an integer >= 2, got {steps!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: expected a time step > 0 (s), got {dt!r}")
    if not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma: expected a noise standard deviation >= 0 (m), got {sigma!r}")
    if not (isinstance(rho, (int, float)) and 0 <= rho < 1):
        raise ValueError(f"rho: expected an AR(1) coefficient in [0, 1), got {rho!r}")
    rng, k = JsRng(seed), math.sqrt(1 - rho * rho)
    truth, est, turn = np.zeros((steps, 2)), np.zeros((steps, 2)), np.zeros(steps, bool)
    n0, n1 = sigma * rng.normal(), sigma * rng.normal()
    for i in range(steps):
        if i > 0:
            n0 = rho * n0 + k * sigma * rng.normal()
            n1 = rho * n1 + k * sigma * rng.normal()
        x, y, hd, in_turn, phase = _stadium(TRACK["speed"] * i * dt)
        bl, bt = _regime_error(regime, i / (steps - 1), in_turn, phase)
        c, s = math.cos(hd), math.sin(hd)
        ex, ey = n0 + c * bl - s * bt, n1 + s * bl + c * bt
        truth[i] = x, y
        est[i] = x - ex, y - ey
        turn[i] = bool(in_turn)
    return {"truth": truth, "est": est, "t": np.arange(steps) * dt, "in_turn": turn}


def summary(truth, est, envelope):
    """The widget's readouts from lessonkit.metrics: RMSE, MAE, terminal, max (m), time outside (fraction)
    and the margin ``envelope - max`` (m; negative when the worst moment breaks out of the envelope)."""
    norms = error_over_time(truth, est)
    return {"rmse": rmse(truth, est), "mae": mae(truth, est), "terminal": terminal_error(truth, est),
            "max": float(norms.max()), "time_outside": time_outside_envelope(truth, est, envelope),
            "margin": float(envelope - norms.max())}


class Anatomy(LessonWidget):
    """One run's error over time on a circuit with straights and turns, under four error regimes.

    Controls: ``regime`` (``steady``, ``turns``, ``drift``, ``transient``) and the safety ``envelope``
    (m). The front end draws the circuit (truth, estimate, a vehicle you can drive with the time slider
    or Play) and ``||e_t||`` with the RMSE, MAE and terminal-error lines and the envelope, and writes back
    ``rmse``, ``mae``, ``terminal``, ``max_error`` (m), ``time_outside`` (fraction of steps with
    ``||e_t|| > envelope``), ``margin`` (``envelope - max_error``, m) and ``error_norm`` (the curve). :meth:`reference` computes the same numbers in
    Python with :mod:`lessonkit.metrics` (no browser needed).

    >>> w = Anatomy(regime="transient")
    >>> ref = w.reference()
    >>> ref["terminal"] < ref["rmse"] / 4 and ref["time_outside"] > 0.3
    True
    """

    widget_name = "anatomy"
    js_constants = {"REGIMES": REGIMES, "TRACK": TRACK}
    _module = "anatomy.js"
    caption = ("Anatomy of an error signal: the error norm over one run on a circuit, with its RMSE, MAE and "
               "terminal-error lines and a safety envelope, for four regimes (steady, turn spikes, drift, "
               "a transient that reconverges).")
    alt = ("Top, a stadium-shaped circuit in teal with the orange estimate beside it; below, four small plots "
           "of the error norm over the run with dashed RMSE and MAE lines, a dotted terminal-error line "
           "and a red envelope line; in the transient plot the terminal line sits far below the hump.")
    probe = ("Safety envelope (m)", [f"{0.2 + 0.055 * i:.2f}" for i in range(50)])

    regime = t.Enum(list(REGIMES), default_value="steady", help="error regime of the run").tag(sync=True, control=True)
    envelope = t.Float(1.0, min=0.2, max=3.0, help="safety envelope on the error norm (m)").tag(sync=True, control=True)
    seed = t.Int(6, min=0, help="random seed of the noise draws").tag(sync=True)
    steps = t.Int(300, min=20, max=3000, help="number of time steps").tag(sync=True)
    dt = t.Float(0.1, min=0.01, max=1.0, help="time step (s)").tag(sync=True)
    # written by the front end
    rmse = t.Float(None, allow_none=True, help="RMSE of the position error, sqrt(mean ||e||^2) (m)").tag(sync=True)
    mae = t.Float(None, allow_none=True, help="mean error norm, mean ||e|| (m)").tag(sync=True)
    terminal = t.Float(None, allow_none=True, help="error norm at the last step (m)").tag(sync=True)
    max_error = t.Float(None, allow_none=True, help="largest error norm of the run (m)").tag(sync=True)
    time_outside = t.Float(None, allow_none=True, help="fraction of steps with ||e|| > envelope").tag(sync=True)
    margin = t.Float(None, allow_none=True, help="envelope - max ||e|| (m): room left by the worst moment").tag(sync=True)
    error_norm = t.List(t.Float(), help="||e_t|| per step (m)").tag(sync=True)

    @property
    def errors(self):
        """The error-over-time curve from the front end as a numpy array, shape ``(steps,)`` (m)."""
        return np.asarray(self.error_norm, dtype=float)

    def run(self):
        """This widget's run (truth, estimate, time, turn flags) computed in Python: :func:`scenario`."""
        return scenario(self.regime, seed=self.seed, steps=self.steps, dt=self.dt)

    def reference(self):
        """The readouts the front end shows, computed by lessonkit.metrics on :meth:`run`."""
        r = self.run()
        return summary(r["truth"], r["est"], self.envelope)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(regime=controls["regime"], envelope=controls["envelope"])


def fallback_png(regime="steady", envelope=1.0, seed=6, steps=300, dt=0.1) -> bytes:
    """The circuit with the chosen regime's estimate, and the error curves of all four regimes."""
    runs = {name: scenario(name, seed=seed, steps=steps, dt=dt) for name in REGIMES}
    fig = Figure(figsize=(9, 8.2), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1, 1.7])
    ax = top.subplots()
    sel = runs[regime]
    ax.plot(sel["truth"][:, 0], sel["truth"][:, 1], color=palette.TRUTH, lw=2.2, label="truth")
    ax.plot(sel["est"][:, 0], sel["est"][:, 1], color=palette.HONEST, lw=1.2, label=f"estimate ({REGIMES[regime].lower()})")
    out = error_over_time(sel["truth"], sel["est"]) > envelope
    ax.scatter(sel["est"][out, 0], sel["est"][out, 1], s=6, color=palette.ALARM, zorder=3, label="outside the envelope")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("The circuit: two straights and two turns at 10 m/s")
    ax.legend(fontsize="small", loc="center", frameon=False)
    style_axes(ax)
    for a, (name, r) in zip(bottom.subplots(2, 2, sharex=True, sharey=True).ravel(), runs.items()):
        norms = error_over_time(r["truth"], r["est"])
        s = summary(r["truth"], r["est"], envelope)
        for i0, i1 in _spans(r["in_turn"]):
            a.axvspan(r["t"][i0], r["t"][i1 - 1], color=palette.BAND, alpha=0.5, lw=0)
        a.plot(r["t"], norms, color=palette.HONEST, lw=1.4, label="‖e‖")
        a.axhline(s["rmse"], color=palette.INK, ls="--", lw=1.2, label=f"RMSE {s['rmse']:.2f} m")
        a.axhline(s["mae"], color=palette.UNDERCONFIDENT, ls=(0, (3, 3)), lw=1.2, label=f"MAE {s['mae']:.2f} m")
        a.axhline(s["terminal"], color=palette.OVERCONFIDENT, ls=":", lw=1.8, label=f"terminal {s['terminal']:.2f} m")
        a.axhline(envelope, color=palette.ALARM, lw=1.2)
        a.set_title(f"{REGIMES[name]}: {100 * s['time_outside']:.0f}% outside {envelope:g} m", fontsize="medium",
                    fontweight="bold" if name == regime else "normal")
        a.legend(fontsize="x-small", loc="upper left", framealpha=0.9)
        style_axes(a)
    for a in bottom.axes[2:]:
        a.set_xlabel("time [s]")
    for a in bottom.axes[::2]:
        a.set_ylabel("error norm [m]")
    return figure_png(fig)


def _spans(flags):
    """[i0, i1) index ranges where ``flags`` is true."""
    f = np.concatenate([[False], np.asarray(flags, bool), [False]])
    d = np.flatnonzero(np.diff(f.astype(int)))
    return list(zip(d[::2], d[1::2]))
