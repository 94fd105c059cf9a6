"""Ready scenarios for :func:`lessonkit.run_filter_campaign`: a CV target, and range + bearing."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import as_array, check_count, check_covariance, check_positive, psd_factor
from .models import DEFAULT_DT, DEFAULT_Q, DEFAULT_R, CVModel, constant_velocity
from .state import POSITION_AXES

# --------------------------------------------------------------------------------------------------
# Ready scenarios for lessonkit.run_filter_campaign (any filter)
# --------------------------------------------------------------------------------------------------
def _cv_truth(scenario, rng):
    """One constant-velocity truth (steps, 4): ``x_0 ~ N(x0, P0)``, then ``x_{k+1} = F x_k + w_k``."""
    L0, LQ = np.linalg.cholesky(scenario.P0), psd_factor(scenario.model.Q, "Q")
    x = scenario.x0 + L0 @ rng.standard_normal(4)
    truth = np.empty((scenario.steps, 4))
    for k in range(scenario.steps):
        truth[k] = x
        x = scenario.model.F @ x + LQ @ rng.standard_normal(4)
    return truth


@dataclass(frozen=True)
class CVScenario:
    """One run of the constant-velocity target with position measurements: ``scenario(rng) -> (truth, z)``.

    The truth starts at ``x_0 ~ N(x0, P0)`` (the *true* initial uncertainty, which an honest filter's
    ``P0`` then claims), moves by ``x_{k+1} = F x_k + w``, ``w ~ N(0, Q)``, and is measured at every step
    ``z_k = H x_k + v``, ``v ~ N(0, R)``. Shapes: truth (steps, 4) in :data:`STATE_ORDER`, z (steps, 2).
    ``make_kalman_filter()`` builds the matching filterpy ``KalmanFilter`` (honest unless ``q``/``r``
    say otherwise), prior ``(x0, P0)``.
    """

    steps: int
    model: CVModel
    x0: np.ndarray
    P0: np.ndarray

    def __call__(self, rng):
        truth = _cv_truth(self, rng)
        z = truth @ self.model.H.T + rng.standard_normal((self.steps, 2)) @ np.linalg.cholesky(self.model.R).T
        return truth, z

    def make_kalman_filter(self, q=None, r=None):
        """A filterpy ``KalmanFilter`` for this scenario; ``q``, ``r`` override its assumed noise."""
        from filterpy.kalman import KalmanFilter

        m = self.model if q is None and r is None else constant_velocity(
            self.model.dt, self.model.q if q is None else q, self.model.r if r is None else r)
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.F, kf.H, kf.Q, kf.R = np.array(m.F), np.array(m.H), np.array(m.Q), np.array(m.R)
        kf.x, kf.P = self.x0.copy(), self.P0.copy()
        return kf


def cv_scenario(steps, *, dt=DEFAULT_DT, q=DEFAULT_Q, r=DEFAULT_R, x0=None, P0=None):
    """The course's constant-velocity target as a campaign scenario (see :class:`CVScenario`).

    Parameters
    ----------
    steps : int >= 1
        Time steps T per run.
    dt : float > 0
        Time step (s).
    q : float >= 0
        True white-acceleration intensity (m^2/s^3).
    r : float > 0
        True measurement noise variance per axis (m^2).
    x0 : array_like, shape (4,), optional
        Mean initial state (default ``[0, 1, 0, 1]``).
    P0 : array_like, shape (4, 4), optional
        True initial uncertainty, SPD (default ``diag(4, 1, 4, 1)``).

    Returns
    -------
    CVScenario

    Examples
    --------
    >>> scen = cv_scenario(steps=5)
    >>> truth, z = scen(np.random.default_rng(0))
    >>> truth.shape, z.shape
    ((5, 4), (5, 2))
    """
    steps = check_count(steps, "steps", minimum=1)
    x0 = np.array([0.0, 1.0, 0.0, 1.0]) if x0 is None else as_array(x0, "x0", ndim=1, last_dim=4)
    P0 = np.diag([4.0, 1.0, 4.0, 1.0]) if P0 is None else check_covariance(P0, "P0", n=4)[0]
    return CVScenario(steps=steps, model=constant_velocity(dt, q, r), x0=x0, P0=P0)


def range_bearing(x, sensor=(0.0, 0.0)):
    """Range (m) and bearing (rad, from the x axis) of the state ``x`` (:data:`STATE_ORDER`) from ``sensor``."""
    x = np.asarray(x, dtype=float).reshape(-1)
    dx, dy = x[POSITION_AXES[0]] - sensor[0], x[POSITION_AXES[1]] - sensor[1]
    return np.array([math.hypot(dx, dy), math.atan2(dy, dx)])


def range_bearing_jacobian(x, sensor=(0.0, 0.0)):
    """Jacobian (2, 4) of :func:`range_bearing` at ``x``."""
    x = np.asarray(x, dtype=float).reshape(-1)
    dx, dy = x[POSITION_AXES[0]] - sensor[0], x[POSITION_AXES[1]] - sensor[1]
    r2 = dx * dx + dy * dy
    r = math.sqrt(r2)
    J = np.zeros((2, 4))
    J[0, POSITION_AXES[0]], J[0, POSITION_AXES[1]] = dx / r, dy / r
    J[1, POSITION_AXES[0]], J[1, POSITION_AXES[1]] = -dy / r2, dx / r2
    return J


@dataclass(frozen=True)
class RangeBearingScenario:
    """A constant-velocity target seen by a range + bearing sensor: ``scenario(rng) -> (truth, z)``.

    Truth as :class:`CVScenario`; measurements ``z_k = (|p_k - s|, atan2(p_k - s)) + v``,
    ``v ~ N(0, diag(sigma_range^2, sigma_bearing^2))``. ``make_ekf()`` / ``make_ukf()`` build filterpy's
    EKF / UKF for it; an EKF campaign passes ``update_kwargs=scenario.ekf_hooks()`` (its Jacobian and
    measurement function). The bearing innovation is not wrapped: keep the target away from the
    +-pi line of the sensor (the defaults do).
    """

    steps: int
    model: CVModel
    x0: np.ndarray
    P0: np.ndarray
    sensor: tuple
    sigma_range: float
    sigma_bearing: float

    @property
    def R(self):
        """Measurement noise covariance (2, 2): range m^2, bearing rad^2."""
        return np.diag([self.sigma_range**2, self.sigma_bearing**2])

    def __call__(self, rng):
        truth = _cv_truth(self, rng)
        z = np.array([range_bearing(t, self.sensor) for t in truth])
        z += rng.standard_normal((self.steps, 2)) * [self.sigma_range, self.sigma_bearing]
        return truth, z

    def ekf_hooks(self):
        """``update_kwargs`` for filterpy's ``ExtendedKalmanFilter.update``: ``HJacobian`` and ``Hx``."""
        s = tuple(self.sensor)
        return {"HJacobian": lambda x: range_bearing_jacobian(x, s), "Hx": lambda x: range_bearing(x, s)}

    def make_ekf(self):
        """filterpy ``ExtendedKalmanFilter`` with this scenario's model and prior ``(x0, P0)``."""
        from filterpy.kalman import ExtendedKalmanFilter

        f = ExtendedKalmanFilter(dim_x=4, dim_z=2)
        f.F, f.Q, f.R = np.array(self.model.F), np.array(self.model.Q), self.R
        f.x, f.P = self.x0.reshape(4, 1).copy(), self.P0.copy()
        return f

    def make_ukf(self, alpha=0.5, beta=2.0, kappa=-1.0):
        """filterpy ``UnscentedKalmanFilter`` (Merwe sigma points) with the same model and prior."""
        from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

        F, s = np.array(self.model.F), tuple(self.sensor)
        pts = MerweScaledSigmaPoints(4, alpha=alpha, beta=beta, kappa=kappa)
        f = UnscentedKalmanFilter(dim_x=4, dim_z=2, dt=self.model.dt, fx=lambda x, dt: F @ x,
                                  hx=lambda x: range_bearing(x, s), points=pts)
        f.Q, f.R = np.array(self.model.Q), self.R
        f.x, f.P = self.x0.copy(), self.P0.copy()
        return f


def range_bearing_scenario(steps, *, dt=1.0, q=0.01, sigma_range=2.0, sigma_bearing=0.05, sensor=(0.0, 0.0),
                           x0=(-150.0, 5.0, 150.0, 0.0), P0=None):
    """Chapter 4's range-bearing tracking problem as a campaign scenario (:class:`RangeBearingScenario`).

    Parameters
    ----------
    steps : int >= 1
        Time steps T per run.
    dt : float > 0
        Time step (s).
    q : float > 0
        White-acceleration intensity (m^2/s^3).
    sigma_range : float > 0
        Range noise standard deviation (m).
    sigma_bearing : float > 0
        Bearing noise standard deviation (rad).
    sensor : array_like, shape (2,)
        Sensor position (m).
    x0 : array_like, shape (4,)
        Mean initial state (default: 212 m from the sensor at 5 m/s).
    P0 : array_like, shape (4, 4), optional
        True initial uncertainty (default ``diag(30^2, 0.3^2, 30^2, 0.3^2)``).

    Returns
    -------
    RangeBearingScenario

    Examples
    --------
    >>> scen = range_bearing_scenario(steps=3)
    >>> truth, z = scen(np.random.default_rng(0))
    >>> z.shape, bool(z[0, 0] > 150)
    ((3, 2), True)
    """
    steps = check_count(steps, "steps", minimum=1)
    x0 = as_array(x0, "x0", ndim=1, last_dim=4)
    P0 = np.diag([30.0**2, 0.3**2, 30.0**2, 0.3**2]) if P0 is None else check_covariance(P0, "P0", n=4)[0]
    s = as_array(sensor, "sensor", ndim=1, last_dim=2)
    return RangeBearingScenario(steps=steps, model=constant_velocity(dt, q), x0=x0, P0=P0,
                                sensor=(float(s[0]), float(s[1])),
                                sigma_range=check_positive(sigma_range, "sigma_range"),
                                sigma_bearing=check_positive(sigma_bearing, "sigma_bearing"))
