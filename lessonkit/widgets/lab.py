"""Chapter 8 widget: the consistency lab (a CV tracker with four noise dials, NEES/NIS lanes, regime badge)."""
from __future__ import annotations

import numpy as np
import traitlets as t

from ._base import LessonWidget
from . import fallback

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
    _module = "lab.js"
    caption = ("Consistency lab: the 2-D track with its 95% ellipse, and NEES and NIS lanes against their "
               "chi-square bands, for the honest tuning.")
    alt = ("Top, a wandering target's truth in teal, grey measurements and an orange estimate with a 95% "
           "ellipse; below, NEES and NIS values over 400 steps scattered inside grey chi-square bands.")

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

    @property
    def nees(self):
        """NEES per step as computed by the front end, shape ``(steps,)`` (empty before the first render)."""
        return np.asarray(self.nees_series, dtype=float)

    @property
    def nis(self):
        """NIS per step as computed by the front end, shape ``(steps,)``."""
        return np.asarray(self.nis_series, dtype=float)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback.lab_png(**{k: controls[k] for k in ("r_true", "q_true", "r_f", "q_f")})
