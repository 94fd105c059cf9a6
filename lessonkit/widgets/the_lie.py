"""Chapter 0 widget: two filters with identical errors, one honest (A) and one overconfident (B)."""
from __future__ import annotations

import traitlets as t

from ._base import LessonWidget
from . import fallback


class TheLie(LessonWidget):
    """Truth + two filter tracks with the same per-axis RMSE; B's claimed sigma is a slider.

    Each filter claims covariance ``sigma^2 I`` (per axis, metres). The counters report the fraction of
    steps whose truth is inside the claimed 95% ellipse, ``|e|^2 / sigma^2 <= chi2.ppf(0.95, 2) = 5.99``:
    about 95% for A (claims 0.5 m, errors 0.5 m), a few percent for B (claims 0.05 m) until the slider
    heals the lie. Outputs (``contain_a``, ``contain_b``, ``rmse_a``, ``rmse_b``) are written back by
    the front end.

    >>> w = TheLie(sigma_b=0.3)
    >>> w.sigma_b, w.widget_name
    (0.3, 'the_lie')
    """

    widget_name = "the_lie"
    _module = "the_lie.js"
    caption = ("Same RMSE, different claims: filter A's 95% ellipses hold the truth about 95% of the "
               "time, filter B's (ten times too small) almost never.")
    alt = ("A figure-eight truth trajectory in teal with two noisy filter tracks; orange 95% circles "
           "around filter A's estimates contain the truth, tiny purple circles around filter B's do not.")

    sigma_b = t.Float(0.05, min=0.01, max=1.0, help="filter B's claimed sigma per axis (m)").tag(sync=True, control=True)
    show_ellipses = t.Bool(False, help="draw the 95% ellipses").tag(sync=True, control=True)
    sigma_a = t.Float(0.5, min=0.01, max=2.0, help="filter A's claimed sigma per axis (m)").tag(sync=True)
    sigma_true = t.Float(0.5, min=0.01, max=2.0, help="actual per-axis RMSE of both filters (m)").tag(sync=True)
    seed = t.Int(7, min=0, help="random seed of the error draws").tag(sync=True)
    steps = t.Int(200, min=10, max=5000, help="number of time steps").tag(sync=True)
    # written by the front end
    contain_a = t.Float(None, allow_none=True, help="fraction of steps with truth inside A's 95% ellipse").tag(sync=True)
    contain_b = t.Float(None, allow_none=True, help="fraction of steps with truth inside B's 95% ellipse").tag(sync=True)
    rmse_a = t.Float(None, allow_none=True, help="filter A's per-axis RMSE (m)").tag(sync=True)
    rmse_b = t.Float(None, allow_none=True, help="filter B's per-axis RMSE (m)").tag(sync=True)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback.the_lie_png(sigma_b=controls["sigma_b"])
