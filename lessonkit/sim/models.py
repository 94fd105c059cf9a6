"""The constant-velocity model (the course's one linear-Gaussian motion and sensor model)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import check_positive

DEFAULT_DT = 1.0   # s
DEFAULT_Q = 0.1    # m^2/s^3, white-noise-acceleration spectral density per axis
DEFAULT_R = 1.0    # m^2, position measurement variance per axis


# --------------------------------------------------------------------------------------------------
# The constant-velocity model
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CVModel:
    """A linear-Gaussian 2-D constant-velocity model ``x_{k+1} = F x_k + w``, ``z_k = H x_k + v``.

    Attributes: ``dt`` (s), ``q`` (m^2/s^3), ``r`` (m^2) and the matrices ``F`` (4x4), ``H`` (2x4),
    ``Q`` (4x4, ``w ~ N(0, Q)``), ``R`` (2x2, ``v ~ N(0, R)``). Build it with :func:`constant_velocity`.
    """

    dt: float
    q: float
    r: float
    F: np.ndarray = field(repr=False)
    H: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)

    @property
    def n(self):
        """State dimension (4)."""
        return self.F.shape[0]

    @property
    def m(self):
        """Measurement dimension (2)."""
        return self.H.shape[0]

    def with_noise(self, q=None, r=None):
        """The same geometry with another process (``q``) and/or measurement (``r``) noise level.

        >>> honest = constant_velocity(q=0.1, r=1.0)
        >>> honest.with_noise(r=0.1).R.tolist()   # a filter that trusts the sensor 10x too much
        [[0.1, 0.0], [0.0, 0.1]]
        """
        return constant_velocity(self.dt, self.q if q is None else q, self.r if r is None else r)


def constant_velocity(dt=DEFAULT_DT, q=DEFAULT_Q, r=DEFAULT_R):
    """2-D constant-velocity target with position measurements.

    State ``[x, vx, y, vy]``; per axis ``F_axis = [[1, dt], [0, 1]]``. Process noise is the
    continuous white-noise-acceleration model discretised exactly over ``dt`` with spectral density
    ``q`` (m^2/s^3)::

        Q_axis = q * [[dt^3/3, dt^2/2],
                      [dt^2/2, dt    ]]

    (filterpy's ``Q_continuous_white_noise(dim=2, dt, q, block_size=2)``). Measurements are the two
    positions, ``H = [[1,0,0,0],[0,0,1,0]]``, with ``R = r * I_2`` (``r`` in m^2).

    Parameters
    ----------
    dt : float > 0
        Time step (s).
    q : float >= 0
        White-acceleration intensity (m^2/s^3).
    r : float > 0
        Measurement noise variance per axis (m^2).

    Returns
    -------
    CVModel

    Examples
    --------
    >>> model = constant_velocity(dt=1.0, q=0.1, r=1.0)
    >>> model.F.shape, model.H.shape, model.Q[0, :2].round(4).tolist(), model.R.tolist()
    ((4, 4), (2, 4), [0.0333, 0.05], [[1.0, 0.0], [0.0, 1.0]])
    """
    dt = check_positive(dt, "dt")
    q = check_positive(q, "q", allow_zero=True)
    r = check_positive(r, "r")
    Fa = np.array([[1.0, dt], [0.0, 1.0]])
    Qa = q * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
    Z = np.zeros((2, 2))
    F = np.block([[Fa, Z], [Z, Fa]])
    Q = np.block([[Qa, Z], [Z, Qa]])
    H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    R = r * np.eye(2)
    for a in (F, Q, H, R):
        a.setflags(write=False)
    return CVModel(dt=dt, q=q, r=r, F=F, H=H, Q=Q, R=R)
