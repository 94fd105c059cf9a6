"""Chapter 3 widget: a windowed-NIS health monitor on a streaming two-sensor channel, with faults to inject."""
from __future__ import annotations

import numpy as np
import traitlets as t
from matplotlib.figure import Figure

from .. import palette
from ._base import LessonWidget, figure_png, style_axes

#: the channel's model (the JS reads it from the generated static/_constants.js): dt (s), q (m^2/s^3), the two sensors'
#: variances (m^2), the initial covariance and the vehicle's initial speed (m/s)
MODEL = {"dt": 1.0, "q": 0.01, "rA": 1.0, "rB": 1.0, "P0": [[4.0, 0.0], [0.0, 1.0]], "v0": 1.0}
JAM_RAMP = 100
WEAVE_PERIOD = 40.0
#: each fault's selector label and the trait (with its slider step) that sets its size; the order of the selector
FAULT_CONTROLS = {
    "none": {"label": "none (honest stream)", "trait": None, "step": None},
    "bias": {"label": "bias on GPS", "trait": "bias_m", "step": 0.1},
    "noise": {"label": "GPS noise-scale jump", "trait": "noise_factor", "step": 0.1},
    "jamming": {"label": "GPS jamming (noise ramps up)", "trait": "jam_factor", "step": 0.1},
    "dropout": {"label": "dropout (fixes lost)", "trait": "dropout_fraction", "step": 0.01},
    "manoeuvre": {"label": "unmodelled manoeuvre", "trait": "weave_accel", "step": 0.01},
}
FAULTS = tuple(FAULT_CONTROLS)


class NisMonitor(LessonWidget):
    """Streaming NIS monitor: per-step NIS, the K-step windowed mean against ``chi2_band(2, K)``, a latching alarm.

    One vehicle coordinate (constant-velocity model, ``MODEL``) is measured each step by two sensors, a
    "GPS" (A) and a "lidar map match" (B), so the NIS has m = 2 degrees of freedom. From ``fault_step`` on,
    the chosen ``fault`` hits the GPS (``bias`` of ``bias_m`` metres, a noise-scale jump ``noise_factor``,
    ``jamming``: the noise ramping to ``jam_factor`` over ``JAM_RAMP`` steps, ``dropout``: each fix lost
    with probability ``dropout_fraction``) or the vehicle (``manoeuvre``: an unmodelled weave of
    ``weave_accel`` m/s^2). The alarm rule is :class:`lessonkit.consistency.NISMonitor`'s: only once the
    buffer holds ``window`` values, and then whenever their mean leaves the band.

    Outputs written by the front end: ``nis`` (numpy, NaN where a fix was lost), ``windowed``,
    ``alarm_step`` (first alarm at or after the fault, or None), ``latency`` (``alarm_step - fault_step``),
    ``false_alarms`` (alarm onsets before the fault), ``false_alarm_rate`` (onsets per 1000 steps of a
    20000-step honest stream at this window), ``acf`` / ``acf_bound`` (whiteness of the GPS innovations
    over the last ``window`` updates) and ``trade`` (``[window, latency, false-alarm rate]`` rows).

    >>> w = NisMonitor(fault="noise", noise_factor=3.0, window=50)
    >>> w.fault, w.window, w.latency is None
    ('noise', 50, True)
    """

    widget_name = "nis_monitor"
    js_constants = {"MODEL": MODEL, "JAM_RAMP": JAM_RAMP, "WEAVE_PERIOD": WEAVE_PERIOD, "FAULTS": FAULT_CONTROLS}
    _module = "nis_monitor.js"
    caption = ("NIS monitor: a 2 m bias on the GPS from step 300; the 100-step windowed NIS leaves its band "
               "[1.63, 2.41] and the latching alarm fires soon after.")
    alt = ("Four panels over 600 steps: the GPS and lidar innovations, which separate after the fault line; "
           "per-step NIS dots on a log scale with their band; the windowed NIS line rising out of its grey "
           "band with a red alarm mark; and the window-length trade of latency against false alarms.")
    probe = ("Window length K", [str(min(200, 5 + 4 * i)) for i in range(50)])

    fault = t.Enum(FAULTS, default_value="bias", help="which fault to inject").tag(sync=True, control=True)
    fault_step = t.Int(300, min=0, help="step at which the fault starts").tag(sync=True, control=True)
    bias_m = t.Float(2.0, min=0.0, max=6.0, help="GPS bias (m) for fault='bias'").tag(sync=True, control=True)
    noise_factor = t.Float(3.0, min=1.0, max=6.0, help="GPS noise sigma multiplier for fault='noise'").tag(sync=True, control=True)
    jam_factor = t.Float(4.0, min=1.0, max=10.0, help="final GPS sigma multiplier for fault='jamming'").tag(sync=True, control=True)
    dropout_fraction = t.Float(0.6, min=0.0, max=1.0, help="probability a fix is lost for fault='dropout'").tag(sync=True, control=True)
    weave_accel = t.Float(0.3, min=0.0, max=1.0, help="amplitude (m/s^2) of the weave for fault='manoeuvre'").tag(sync=True, control=True)
    window = t.Int(100, min=5, max=200, help="window length K of the monitor (measurements)").tag(sync=True, control=True)
    cursor = t.Int(600, min=1, help="steps of the stream shown (the Play button sweeps it)").tag(sync=True, control=True)
    speed = t.Int(4, min=0, max=600, help="steps per animation frame when playing; 0 = jump to the end").tag(sync=True)
    steps = t.Int(600, min=50, max=5000, help="length of the stream (steps of dt = 1 s)").tag(sync=True)
    seed = t.Int(5, min=0, help="random seed of the stream").tag(sync=True)
    # written by the front end
    nis_series = t.List(t.Float(allow_none=True), help="NIS per step (None where the fix was lost)").tag(sync=True)
    windowed_series = t.List(t.Float(allow_none=True), help="windowed NIS per step").tag(sync=True)
    alarm_step = t.Int(None, allow_none=True, help="first alarm at or after the fault").tag(sync=True)
    latency = t.Int(None, allow_none=True, help="alarm_step - fault_step (steps)").tag(sync=True)
    false_alarms = t.Int(0, help="alarm onsets before the fault").tag(sync=True)
    false_alarm_rate = t.Float(None, allow_none=True, help="alarm onsets per 1000 honest steps at this window").tag(sync=True)
    acf = t.List(t.Float(), help="autocorrelation of the recent GPS innovations, lags 1..").tag(sync=True)
    acf_bound = t.Float(None, allow_none=True, help="white-noise bound 1.96 / sqrt(K)").tag(sync=True)
    trade = t.List(t.List(t.Float(allow_none=True)), help="[window, latency, false-alarm rate] rows").tag(sync=True)

    @t.validate("fault_step")
    def _check_fault_step(self, proposal):
        v = proposal["value"]
        if v >= self.steps:
            raise t.TraitError(f"fault_step: expected a step in [0, {self.steps - 1}], got {v}")
        return v

    @t.validate("cursor")
    def _check_cursor(self, proposal):
        v = proposal["value"]
        if v > self.steps:
            raise t.TraitError(f"cursor: expected at most steps = {self.steps}, got {v}")
        return v

    @property
    def nis(self):
        """NIS per step as computed by the front end, shape ``(steps,)``; NaN where the fix was lost."""
        return np.array([np.nan if v is None else v for v in self.nis_series], dtype=float)

    @property
    def windowed(self):
        """Windowed NIS per step, shape ``(steps,)`` (NaN before the first measurement)."""
        return np.array([np.nan if v is None else v for v in self.windowed_series], dtype=float)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback_png(**{k: controls[k] for k in ("fault", "fault_step", "bias_m", "noise_factor", "jam_factor",
                                                        "dropout_fraction", "weave_accel", "window")})


def simulate_channel(fault="bias", fault_step=300, bias_m=2.0, noise_factor=3.0, jam_factor=4.0, dropout_fraction=0.6,
                     weave_accel=0.3, steps=600, seed=5):
    """The widget's stream drawn with numpy and filtered by :func:`lessonkit.sim.run_filter` (filterpy).

    Returns ``(truth (T, 2), measurements (T, 2) with NaN rows for lost fixes, x0 (2,), FilterRun)``, with
    ``x0`` the filter's initial estimate (truth plus an error drawn from ``P0``).
    """
    from types import SimpleNamespace

    from .. import sim

    if fault not in FAULTS:
        raise ValueError(f"fault: expected one of {FAULTS}, got {fault!r}")
    rng = np.random.default_rng(seed)
    dt, q = MODEL["dt"], MODEL["q"]
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    L = np.linalg.cholesky(Q)
    x = np.array([0.0, MODEL["v0"]])
    truth = np.empty((steps, 2))
    for k in range(steps):
        if k > 0:
            a = weave_accel * np.sin(2 * np.pi * (k - fault_step) / WEAVE_PERIOD) if fault == "manoeuvre" and k > fault_step else 0.0
            x = F @ x + np.array([0.5 * dt * dt, dt]) * a + L @ rng.standard_normal(2)
        truth[k] = x
    scale = np.ones(steps)
    after = np.arange(steps) >= fault_step
    if fault == "noise":
        scale[after] = noise_factor
    elif fault == "jamming":
        ramp = np.minimum(1.0, (np.arange(steps) - fault_step + 1) / JAM_RAMP)
        scale[after] = 1 + (jam_factor - 1) * ramp[after]
    v = rng.standard_normal((steps, 2))
    z = np.column_stack([truth[:, 0] + scale * np.sqrt(MODEL["rA"]) * v[:, 0], truth[:, 0] + np.sqrt(MODEL["rB"]) * v[:, 1]])
    if fault == "bias":
        z[after, 0] += bias_m
    if fault == "dropout":
        z[after & (rng.random(steps) < dropout_fraction)] = np.nan
    model = SimpleNamespace(F=F, H=np.array([[1.0, 0.0], [1.0, 0.0]]), Q=Q, R=np.diag([MODEL["rA"], MODEL["rB"]]))
    P0 = np.asarray(MODEL["P0"])
    x0 = truth[0] + np.linalg.cholesky(P0) @ rng.standard_normal(2)
    return truth, z, x0, sim.run_filter(model, z, x0, P0)


def monitor_alarms(nis, window):
    """Run :class:`lessonkit.consistency.NISMonitor` (m = 2) over a NIS series (NaN = no update).

    Returns ``(windowed (T,), alarm (T,) bool)``; outputs hold where the monitor was not updated.
    """
    from ..consistency import NISMonitor

    mon = NISMonitor(m=2, window=window)
    win, alarm = np.full(len(nis), np.nan), np.zeros(len(nis), dtype=bool)
    last = (np.nan, False)
    for k, v in enumerate(nis):
        if np.isfinite(v):
            # NISMonitor takes (nu, S); a scalar NIS value is the squared length of (sqrt(v), 0) under I
            r = mon.update([np.sqrt(v), 0.0], np.eye(2))
            last = (r["windowed"], r["alarm"])
        win[k], alarm[k] = last
    return win, alarm


def fallback_png(fault="bias", fault_step=300, bias_m=2.0, noise_factor=3.0, jam_factor=4.0, dropout_fraction=0.6,
                 weave_accel=0.3, window=100, steps=600, seed=5) -> bytes:
    """Innovations, per-step NIS and the windowed NIS with its band and the first alarm (numpy + filterpy)."""
    from ..consistency import chi2_band

    truth, z, _x0, run = simulate_channel(fault, fault_step, bias_m, noise_factor, jam_factor, dropout_fraction,
                                     weave_accel, steps, seed)
    win, alarm = monitor_alarms(run.nis, window)
    after = np.flatnonzero(alarm[fault_step:]) if fault != "none" else np.array([], int)
    first = int(fault_step + after[0]) if after.size else None
    lo1, hi1 = chi2_band(2)
    lo, hi = chi2_band(2, window)
    k = np.arange(steps)
    fig = Figure(figsize=(9, 7.2), layout="constrained")
    a1, a2, a3 = fig.subplots(3, 1, sharex=True)
    for ax in (a1, a2, a3):
        if fault != "none":
            ax.axvspan(fault_step, steps, color=palette.ALARM, alpha=0.08, lw=0)
            ax.axvline(fault_step, color=palette.ALARM, ls="--", lw=1)
        style_axes(ax)
    a1.scatter(k, run.innovations[:, 1], s=3, color=palette.MEASUREMENT, label="lidar innovation")
    a1.scatter(k, run.innovations[:, 0], s=3, color=palette.HONEST, label="GPS innovation")
    a1.set_ylim(-8, 8)
    a1.set_ylabel("innovation [m]")
    a1.set_title(f"Measurement channel, fault: {fault} from step {fault_step}", fontsize="medium")
    a1.legend(fontsize="x-small", loc="upper left", ncol=2)
    a2.axhspan(lo1, hi1, color=palette.BAND, alpha=0.8, label=f"single-step band [{lo1:.3f}, {hi1:.2f}]")
    a2.scatter(k, np.clip(run.nis, 0.011, 95), s=3, color=palette.MEASUREMENT, label="NIS (2 dof)")
    a2.set_yscale("log")
    a2.set_ylim(0.01, 100)
    a2.set_ylabel("NIS [-]")
    a2.legend(fontsize="x-small", loc="upper left")
    a3.axhspan(lo, hi, color=palette.BAND, alpha=0.9, label=f"band of a {window}-value mean [{lo:.2f}, {hi:.2f}]")
    a3.plot(k, win, color=palette.INK, lw=1.6, label=f"mean of the last {window} NIS")
    if first is not None:
        a3.axvline(first, color=palette.ALARM, lw=2.2, label=f"alarm at step {first} (latency {first - fault_step})")
    a3.set_ylim(0, max(6.0, 1.15 * float(np.nanmax(win))))
    a3.set_ylabel("windowed NIS [-]")
    a3.set_xlabel("step (dt = 1 s) [-]")
    a3.legend(fontsize="x-small", loc="upper left")
    return figure_png(fig)
