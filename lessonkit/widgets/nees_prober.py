"""Chapter 2 widget: probe a claimed covariance with NEES over 50 runs."""
from __future__ import annotations

import numpy as np
import traitlets as t

from ._base import LessonWidget
from . import fallback

#: the lesson's claimed covariance (m^2): sigma_x = 0.3 m, sigma_y = 0.2 m, correlation 1/3
CLAIMED_P0 = [[0.09, 0.02], [0.02, 0.04]]


class NeesProber(LessonWidget):
    """Error dots vs the claimed 1/2/3-sigma ellipses, NEES histogram vs chi-square(2), run-average needle.

    True errors have the claimed variances and correlation ``rho``; the filter claims
    ``P = p_scale * claimed_p0``. With ``p_scale = 1`` and ``rho = 1/3`` the claim is honest; shrinking
    ``p_scale`` pushes the ``runs``-run average NEES above ``chi2.ppf(0.975, 2 runs) / runs`` (2.59 for
    50 runs): overconfident. The front end writes back ``avg_nees``, ``verdict``
    (``consistent``/``overconfident``/``underconfident``), ``nees_values`` and ``outside_3sigma``.

    >>> w = NeesProber(p_scale=0.25)
    >>> w.claimed_p0
    [[0.09, 0.02], [0.02, 0.04]]
    """

    widget_name = "nees_prober"
    _module = "nees_prober.js"
    caption = ("NEES of 50 runs: error dots against the claimed 1/2/3-sigma ellipses, their histogram over "
               "the chi-square(2) density, and the 50-run average against its band [1.48, 2.59].")
    alt = ("Left, 50 error dots inside orange 1, 2 and 3 sigma ellipses; right, a histogram of NEES values "
           "following the chi-square density with two degrees of freedom, the 95% band shaded.")

    p_scale = t.Float(1.0, min=0.1, max=10.0, help="claimed P = p_scale * claimed_p0").tag(sync=True, control=True)
    rho = t.Float(1 / 3, min=-0.9, max=0.9, help="true correlation of the x and y errors").tag(sync=True, control=True)
    seed = t.Int(2, min=0, help="random seed of the runs").tag(sync=True, control=True)
    runs = t.Int(50, min=2, max=2000, help="number of Monte Carlo runs").tag(sync=True)
    claimed_p0 = t.List(t.List(t.Float()), default_value=CLAIMED_P0, help="claimed covariance at scale 1 (m^2)").tag(sync=True)
    # written by the front end
    avg_nees = t.Float(None, allow_none=True, help="average NEES over the runs").tag(sync=True)
    verdict = t.Unicode("", help="consistent / overconfident / underconfident").tag(sync=True)
    nees_values = t.List(t.Float(), help="NEES of each run").tag(sync=True)
    outside_3sigma = t.Int(0, help="runs with NEES > 9").tag(sync=True)

    @property
    def nees(self):
        """NEES of each run as a numpy array (shape (runs,)), as computed in the browser."""
        return np.asarray(self.nees_values, dtype=float)

    @classmethod
    def _render_fallback(cls, controls):
        return fallback.nees_prober_png(p_scale=controls["p_scale"], rho=controls["rho"], seed=controls["seed"])
