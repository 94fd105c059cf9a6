"""Models, truth generators, fault injection and single filter runs (the course's simulation bench).

Conventions used everywhere in lessonkit:

* State ordering ``[x, vx, y, vy]`` (position in metres, velocity in m/s): each axis is a
  position-velocity block, which is filterpy's ``order_by_dim=True`` layout.
* Rows are time: a trajectory is ``(T, n)``, a batch of runs ``(M, T, n)``; measurements ``(T, m)``.
* Time step ``k`` means the state at ``t = k * dt``; row 0 of a trajectory is the initial state.
* A filter run is *update-then-predict*: the filter's ``(x0, P0)`` is its prior for the state at the
  time of the first measurement; at every step it updates with ``z_k`` (unless missing or gated),
  records the posterior, then predicts to step ``k + 1``.
* Errors are ``truth - estimate`` (as in :func:`lessonkit.error_signal`).

The filter itself is filterpy's :class:`~filterpy.kalman.KalmanFilter`; this module adds nothing inside
the filter, only the logging a consistency evaluation needs (innovation, its covariance, NIS).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ._batched import truth_time_major
from ._validate import (as_array, check_count, check_covariance, check_model, check_positive,
                        check_probability, psd_factor)

#: names of the constant-velocity state's entries, in lessonkit's order (one position-velocity block per
#: axis). The widgets' JS core orders the same state ``x, y, vx, vy`` (its ``STATE_ORDER``); convert
#: only with :func:`to_js_order` / :func:`from_js_order`.
STATE_ORDER = ("x", "vx", "y", "vy")
#: indices of the position entries ``(x, y)`` in :data:`STATE_ORDER`
POSITION_AXES = (STATE_ORDER.index("x"), STATE_ORDER.index("y"))
#: indices of the velocity entries ``(vx, vy)`` in :data:`STATE_ORDER`
VELOCITY_AXES = (STATE_ORDER.index("vx"), STATE_ORDER.index("vy"))
#: the JS core's order of the same state (mirrors ``STATE_ORDER`` in ``widgets/static/lessonkit_core.js``)
JS_STATE_ORDER = ("x", "y", "vx", "vy")
_TO_JS = [STATE_ORDER.index(name) for name in JS_STATE_ORDER]
_FROM_JS = [JS_STATE_ORDER.index(name) for name in STATE_ORDER]


def to_js_order(a, axis=-1):
    """Reorder a state vector (or a covariance, with ``axis=(-2, -1)``) from :data:`STATE_ORDER` to the JS core's.

    >>> to_js_order([1, 2, 3, 4])      # [x, vx, y, vy] -> [x, y, vx, vy]
    array([1, 3, 2, 4])
    """
    return _permute(a, _TO_JS, axis)


def from_js_order(a, axis=-1):
    """Inverse of :func:`to_js_order`.

    >>> from_js_order([1, 3, 2, 4])
    array([1, 2, 3, 4])
    """
    return _permute(a, _FROM_JS, axis)


def _permute(a, order, axis):
    a = np.asarray(a)
    for ax in (axis if isinstance(axis, tuple) else (axis,)):
        if a.ndim == 0 or a.shape[ax] != len(order):
            raise ValueError(f"a: expected length {len(order)} along axis {ax} (a constant-velocity state), "
                             f"got shape {a.shape}")
        a = np.take(a, order, axis=ax)
    return a


__all__ = [
    "STATE_ORDER",
    "POSITION_AXES",
    "VELOCITY_AXES",
    "to_js_order",
    "from_js_order",
    "CVModel",
    "FilterRun",
    "constant_velocity",
    "simulate_truth",
    "simulate_measurements",
    "maneuvering_truth",
    "inject_fault",
    "run_filter",
    "CVScenario",
    "cv_scenario",
    "RangeBearingScenario",
    "range_bearing_scenario",
    "range_bearing",
    "range_bearing_jacobian",
    "DEFAULT_DT",
    "DEFAULT_Q",
    "DEFAULT_R",
]

DEFAULT_DT = 1.0   # s
DEFAULT_Q = 0.1    # m^2/s^3, white-noise-acceleration spectral density per axis
DEFAULT_R = 1.0    # m^2, position measurement variance per axis


def _rng(rng, name="rng"):
    if isinstance(rng, np.random.Generator):
        return rng
    raise ValueError(f"{name}: expected a numpy.random.Generator (e.g. np.random.default_rng(0)), "
                     f"got {type(rng).__name__}")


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


# --------------------------------------------------------------------------------------------------
# Truth and measurements
# --------------------------------------------------------------------------------------------------
def simulate_truth(model, steps, rng, x0=None, *, runs=None):
    """Sample a true trajectory of the linear model: ``x_0 = x0``, ``x_k = F x_{k-1} + w_k``, ``w_k ~ N(0, Q)``.

    Parameters
    ----------
    model : CVModel (or any object with ``F``, ``Q``)
    steps : int >= 1, number of states T (row 0 is ``x0``).
    rng : numpy.random.Generator
    x0 : array_like, shape (n,) or (runs, n), optional. Default ``[0, 1, 0, 1]`` for the CV model
        (origin, 1 m/s along each axis), zeros otherwise.
    runs : int, optional. When given, simulate ``runs`` independent trajectories at once.

    Returns
    -------
    ndarray, shape (T, n), or (runs, T, n) when ``runs`` is given. Units of the state.

    Random draws: one ``rng.standard_normal((T - 1, n, runs))`` call (time-major; ``(T - 1, n)`` without
    ``runs``), scaled by a factor of Q, so the same generator state gives the same trajectories and a
    one-run batch equals the single-run call.

    Examples
    --------
    >>> truth = simulate_truth(constant_velocity(q=0.0), 3, np.random.default_rng(0))
    >>> truth.tolist()   # no process noise: straight line at 1 m/s per axis
    [[0.0, 1.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0], [2.0, 1.0, 2.0, 1.0]]
    """
    F = as_array(getattr(model, "F", None), "model.F", ndim=2)
    G = psd_factor(getattr(model, "Q", None), "model.Q")
    n = F.shape[0]
    T = check_count(steps, "steps", minimum=1)
    rng = _rng(rng)
    M = None if runs is None else check_count(runs, "runs", minimum=1)
    if x0 is None:
        x0 = np.array([0.0, 1.0, 0.0, 1.0]) if n == 4 else np.zeros(n)
    x0 = as_array(x0, "x0", last_dim=n)
    if M is None and x0.ndim != 1:
        raise ValueError(f"x0: expected shape ({n},) for a single run, got {x0.shape}")
    if M is not None and x0.shape not in ((n,), (M, n)):
        raise ValueError(f"x0: expected shape ({n},) or ({M}, {n}), got {x0.shape}")
    starts = np.broadcast_to(x0, (1 if M is None else M, n)).T          # (n, runs)
    out = truth_time_major(F, G, T, rng, starts)            # (T, n, runs)
    if M is None:
        return out[:, :, 0].copy()
    return np.ascontiguousarray(out.transpose(2, 0, 1))


def simulate_measurements(truth, H, R, rng):
    """Noisy measurements of a trajectory: ``z_k = H x_k + v_k``, ``v_k ~ N(0, R)``.

    Parameters
    ----------
    truth : array_like, shape (..., T, n)
    H : array_like, shape (m, n)
    R : array_like, shape (m, m), symmetric positive definite (measurement units squared)
    rng : numpy.random.Generator; one ``standard_normal(truth.shape[:-1] + (m,))`` draw.

    Returns
    -------
    ndarray, shape (..., T, m)

    Examples
    --------
    >>> model = constant_velocity(r=1e-12)
    >>> z = simulate_measurements([[3.0, 1.0, 4.0, 1.0]], model.H, model.R, np.random.default_rng(1))
    >>> z.round(3).tolist()
    [[3.0, 4.0]]
    """
    X = as_array(truth, "truth", min_ndim=2)
    Hm = as_array(H, "H", ndim=2, last_dim=X.shape[-1])
    Rm, L = check_covariance(R, "R", n=Hm.shape[0])
    if Rm.ndim != 2:
        raise ValueError(f"R: expected one (m, m) matrix, got shape {Rm.shape}")
    rng = _rng(rng)
    v = rng.standard_normal(X.shape[:-1] + (Hm.shape[0],)) @ L.T
    return X @ Hm.T + v


def _ct_step(omega, dt):
    """Exact coordinated-turn transition for ``[x, vx, y, vy]`` at turn rate ``omega`` (rad/s)."""
    if abs(omega) < 1e-12:
        return np.array([[1, dt, 0, 0], [0, 1, 0, 0], [0, 0, 1, dt], [0, 0, 0, 1]], dtype=float)
    s, c = np.sin(omega * dt), np.cos(omega * dt)
    return np.array([
        [1, s / omega, 0, -(1 - c) / omega],
        [0, c, 0, -s],
        [0, (1 - c) / omega, 1, s / omega],
        [0, s, 0, c],
    ])


def maneuvering_truth(steps, dt=DEFAULT_DT, rng=None, turns=None, *, speed=10.0, x0=None, q=0.0, runs=None):
    """A maneuvering target: straight legs joined by coordinated (constant-rate) turns.

    The velocity vector keeps its length through a turn and rotates by ``omega * dt`` per step; the
    position integrates the turning velocity exactly (the coordinated-turn model)::

        [x, y]' = [x, y] + (1/omega) [[sin wT, -(1 - cos wT)], [1 - cos wT, sin wT]] [vx, vy]
        [vx, vy]' = Rot(omega dt) [vx, vy]

    Parameters
    ----------
    steps : int >= 1, number of states (row 0 is the initial state).
    dt : float > 0, s.
    rng : numpy.random.Generator, optional. Needed when ``turns`` is None (a random schedule), when
        ``x0`` is None (random initial heading), or when ``q > 0``.
    turns : sequence of ``(start_step, n_steps, omega_rad_per_s)``, optional. Explicit schedule: the
        transitions ``k -> k + 1`` for ``start_step <= k < start_step + n_steps`` turn; others are straight. None draws a random schedule from ``rng``: straight legs of
        10-30 steps alternating with turns of 5-15 steps at ``|omega|`` in [0.05, 0.2] rad/s, either side.
    speed : float > 0, m/s, used for the default initial state.
    x0 : array_like (4,), optional. Default: origin, heading uniform on [0, 2 pi), at ``speed``.
    q : float >= 0, m^2/s^3: optional white-noise-acceleration jitter added on top (CV-model Q).
    runs : int, optional. Simulate a batch, vectorised over runs: each run draws its own random schedule
        (when ``turns`` is None) and heading (when ``x0`` is None); ``x0`` may then be (4,) or (runs, 4).

    Returns
    -------
    ndarray, shape (steps, 4), or (runs, steps, 4) with ``runs``; state ``[x, vx, y, vy]``.

    Examples
    --------
    >>> path = maneuvering_truth(5, 1.0, turns=[(1, 2, np.pi / 2)], x0=[0, 1, 0, 0])
    >>> path[:, [1, 3]].round(6).tolist()   # east; quarter turns on steps 1->2 and 2->3; then west
    [[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [-1.0, 0.0]]
    """
    T = check_count(steps, "steps", minimum=1)
    dt = check_positive(dt, "dt")
    speed = check_positive(speed, "speed")
    q = check_positive(q, "q", allow_zero=True)
    need_rng = turns is None or x0 is None or q > 0
    if need_rng:
        rng = _rng(rng)
    if runs is not None:
        return _maneuvering_batch(T, dt, rng, turns, speed, x0, q, check_count(runs, "runs", minimum=1))
    omega = _turn_schedule(T, rng if turns is None else None, turns)   # rate on step k -> k + 1
    if x0 is None:
        heading = rng.uniform(0.0, 2.0 * np.pi)
        x = np.array([0.0, speed * np.cos(heading), 0.0, speed * np.sin(heading)])
    else:
        x = as_array(x0, "x0", ndim=1, last_dim=4).copy()
    G = None
    if q > 0:
        G = np.linalg.cholesky(constant_velocity(dt, q, 1.0).Q)
    out = np.empty((T, 4))
    out[0] = x
    for k in range(1, T):
        x = _ct_step(omega[k - 1], dt) @ x
        if G is not None:
            x = x + G @ rng.standard_normal(4)
        out[k] = x
    return out


def _turn_schedule(T, rng, turns):
    """omega (T,): the turn rate on each transition k -> k + 1 (random when ``turns`` is None)."""
    omega = np.zeros(T)
    if turns is None:
        k = 0
        while k < T:
            k += int(rng.integers(10, 31))
            length = int(rng.integers(5, 16))
            rate = rng.uniform(0.05, 0.2) * rng.choice([-1.0, 1.0])
            omega[k:k + length] = rate
            k += length
        return omega
    for i, turn in enumerate(turns):
        try:
            start, length, rate = turn
        except (TypeError, ValueError):
            raise ValueError(f"turns: expected (start_step, n_steps, omega) triples, item {i} is {turn!r}") from None
        start = check_count(start, f"turns[{i}] start", minimum=0)
        length = check_count(length, f"turns[{i}] n_steps", minimum=0)
        if not np.isfinite(rate):
            raise ValueError(f"turns[{i}] omega: expected a finite turn rate, got {rate!r}")
        omega[start:start + length] = float(rate)
    return omega


def _maneuvering_batch(T, dt, rng, turns, speed, x0, q, M):
    """maneuvering_truth for M runs at once: the coordinated-turn step written out elementwise."""
    if turns is None or x0 is None or q > 0:
        rng = _rng(rng)
    if turns is None:
        omega = np.stack([_turn_schedule(T, rng, None) for _ in range(M)])      # (M, T)
    else:
        omega = np.broadcast_to(_turn_schedule(T, None, turns), (M, T))
    if x0 is None:
        heading = rng.uniform(0.0, 2.0 * np.pi, size=M)
        X = np.stack([np.zeros(M), speed * np.cos(heading), np.zeros(M), speed * np.sin(heading)])
    else:
        x0 = as_array(x0, "x0", last_dim=4)
        if x0.shape not in ((4,), (M, 4)):
            raise ValueError(f"x0: expected shape (4,) or ({M}, 4), got {x0.shape}")
        X = np.array(np.broadcast_to(x0, (M, 4)).T)                              # (4, M)
    G = np.linalg.cholesky(constant_velocity(dt, q, 1.0).Q) if q > 0 else None
    out = np.empty((T, 4, M))
    out[0] = X
    for k in range(1, T):
        w = omega[:, k - 1]
        straight = np.abs(w) < 1e-12
        safe = np.where(straight, 1.0, w)
        s, c = np.sin(w * dt), np.cos(w * dt)
        a = np.where(straight, dt, s / safe)          # sin(wT)/w  -> dt
        b = np.where(straight, 0.0, (1.0 - c) / safe)  # (1 - cos wT)/w -> 0
        s, c = np.where(straight, 0.0, s), np.where(straight, 1.0, c)
        px, vx, py, vy = out[k - 1]
        nxt = out[k]
        nxt[0] = px + a * vx - b * vy
        nxt[1] = c * vx - s * vy
        nxt[2] = py + b * vx + a * vy
        nxt[3] = s * vx + c * vy
        if G is not None:
            nxt += G @ rng.standard_normal((4, M))
    return np.ascontiguousarray(out.transpose(2, 0, 1))


# --------------------------------------------------------------------------------------------------
# Faults
# --------------------------------------------------------------------------------------------------
FAULT_KINDS = ("bias", "noise_scale", "dropout")


def inject_fault(measurements, kind, start, stop=None, *, bias=None, scale=None, R=None, rate=1.0,
                 rng=None):
    """Return a copy of a measurement stream with a fault over steps ``start <= k < stop``.

    The time axis is the second-to-last one, so a single stream ``(T, m)`` and a batch of runs
    ``(M, T, m)`` both work. The input is never modified.

    kind
        ``'bias'``: add ``bias`` (scalar or (m,), measurement units) to every affected row, e.g. a
        lidar mounted 2 cm off. ``'noise_scale'``: the sensor becomes noisier, its noise standard
        deviation multiplied by ``scale >= 1``; done by adding independent ``N(0, (scale^2 - 1) R)``
        noise, so it needs the nominal ``R`` and ``rng``. ``'dropout'``: the affected rows become NaN
        (a filter must skip them: predict only); with ``rate < 1`` each row (each run's row in a batch)
        drops independently with probability ``rate`` (needs ``rng``).

    Parameters
    ----------
    measurements : array_like, shape (..., T, m); may already contain NaN rows.
    start : int in [0, T]
        First faulty step.
    stop : int in [start, T] or None
        One past the last faulty step (None: to the end).

    Examples
    --------
    >>> z = np.zeros((4, 2))
    >>> inject_fault(z, "bias", 2, bias=[0.5, 0.0]).tolist()
    [[0.0, 0.0], [0.0, 0.0], [0.5, 0.0], [0.5, 0.0]]
    >>> np.isnan(inject_fault(z, "dropout", 1, 3)[:, 0]).tolist()
    [False, True, True, False]
    """
    Z = as_array(measurements, "measurements", min_ndim=2, finite=False)
    if np.any(np.isinf(Z)):
        raise ValueError("measurements: expected finite values or NaN (missing), found inf")
    if kind not in FAULT_KINDS:
        raise ValueError(f"kind: expected one of {FAULT_KINDS}, got {kind!r}")
    T, m = Z.shape[-2], Z.shape[-1]
    k0 = check_count(start, "start", minimum=0, maximum=T)
    k1 = T if stop is None else check_count(stop, "stop", minimum=k0, maximum=T)
    out = Z.copy()
    seg = out[..., k0:k1, :]
    if kind == "bias":
        if bias is None:
            raise ValueError("bias: expected a scalar or (m,) offset for kind='bias'")
        b = as_array(bias, "bias")
        if b.ndim > 1 or (b.ndim == 1 and b.shape[0] != m):
            raise ValueError(f"bias: expected a scalar or shape ({m},), got {b.shape}")
        seg += b
    elif kind == "noise_scale":
        if scale is None:
            raise ValueError("scale: expected a factor >= 1 on the noise standard deviation")
        s = check_positive(scale, "scale")
        if s < 1.0:
            raise ValueError(f"scale: expected a factor >= 1 (noise can only be added), got {s}")
        if R is None:
            raise ValueError("R: kind='noise_scale' needs the nominal measurement covariance R")
        Rm, L = check_covariance(R, "R", n=m)
        rng = _rng(rng)
        seg += np.sqrt(s * s - 1.0) * (rng.standard_normal(seg.shape) @ L.T)
    else:
        p = check_probability(rate, "rate", open_low=True, open_high=False)
        if p == 1.0:
            seg[...] = np.nan
        else:
            rng = _rng(rng)
            drop = rng.random(seg.shape[:-1]) < p
            seg[drop] = np.nan
    return out


# --------------------------------------------------------------------------------------------------
# One filter run on filterpy
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FilterRun:
    """The log of one Kalman filter run (T steps).

    estimates (T, n) posterior means; P (T, n, n) posterior covariances; innovations (T, m)
    ``y = z - H x_prior`` (NaN where the measurement was missing); S (T, m, m) innovation covariances
    ``H P_prior H^T + R``; nis (T,) ``y^T S^-1 y`` (NaN where missing); accepted (T,) bool, True when the
    update was applied (present and, with a gate, inside it).
    """

    estimates: np.ndarray
    P: np.ndarray
    innovations: np.ndarray
    S: np.ndarray
    nis: np.ndarray
    accepted: np.ndarray

    def errors(self, truth):
        """``truth - estimates``, shape (T, n)."""
        X = as_array(truth, "truth", ndim=2)
        if X.shape != self.estimates.shape:
            raise ValueError(f"truth: expected shape {self.estimates.shape}, got {X.shape}")
        return X - self.estimates

    def nees(self, truth):
        """Per-step NEES ``e_k^T P_k^-1 e_k`` (T,), with ``e = truth - estimate``, via filterpy.stats.NEES."""
        from filterpy.stats import NEES
        X = as_array(truth, "truth", ndim=2)
        if X.shape != self.estimates.shape:
            raise ValueError(f"truth: expected shape {self.estimates.shape}, got {X.shape}")
        return np.asarray(NEES(X, self.estimates, self.P), dtype=float)


def run_filter(model, measurements, x0, P0, Q=None, R=None, gate=None):
    """Run filterpy's KalmanFilter over one measurement stream, logging what a consistency check needs.

    Each step ``k`` (update-then-predict): if ``z_k`` is present (no NaN), compute the innovation
    ``y = z_k - H x`` and ``S = H P H^T + R``; with a ``gate`` reject the measurement when
    ``NIS = y^T S^-1 y > chi2.ppf(gate, m)``; otherwise ``kf.update(z_k)`` (filterpy's Joseph-form
    update; ``kf.y``/``kf.S`` are logged). A missing or rejected measurement leaves the prior in place
    (predict only). The posterior is logged, then ``kf.predict()``.

    Parameters
    ----------
    model : CVModel (or object with F, H, Q, R): the filter's model.
    measurements : array_like, shape (T, m); NaN rows are missing.
    x0 : array_like, shape (n,)
        Prior mean for step 0.
    P0 : array_like, shape (n, n)
        Prior covariance, symmetric positive definite.
    Q, R : optional overrides of the model's noise (what the filter *assumes*).
    gate : probability in (0, 1) or None.

    Returns
    -------
    FilterRun

    Examples
    --------
    >>> model = constant_velocity()
    >>> rng = np.random.default_rng(0)
    >>> truth = simulate_truth(model, 50, rng)
    >>> z = simulate_measurements(truth, model.H, model.R, rng)
    >>> run = run_filter(model, z, truth[0], np.eye(4))
    >>> run.estimates.shape, run.S.shape, bool(np.all(run.accepted))
    ((50, 4), (50, 2, 2), True)
    """
    from filterpy.kalman import KalmanFilter

    F, H, Qm, Rm = check_model(model)
    n, m = F.shape[0], H.shape[0]
    if Q is not None:
        Qm = as_array(Q, "Q", ndim=2)
    if R is not None:
        Rm = as_array(R, "R", ndim=2)
    Qm = check_covariance(Qm, "Q", n=n)[0] if np.any(Qm) else as_array(Qm, "Q", ndim=2)
    Rm = check_covariance(Rm, "R", n=m)[0]
    Z = as_array(measurements, "measurements", ndim=2, last_dim=m, finite=False)
    if np.any(np.isinf(Z)):
        raise ValueError("measurements: expected finite values or NaN (missing), found inf")
    x0 = as_array(x0, "x0", ndim=1, last_dim=n)
    P0 = check_covariance(P0, "P0", n=n)[0]
    threshold = None
    if gate is not None:
        threshold = stats.chi2.ppf(check_probability(gate, "gate"), m)

    kf = KalmanFilter(dim_x=n, dim_z=m)
    kf.F, kf.H, kf.Q, kf.R = F.copy(), H.copy(), Qm.copy(), Rm.copy()
    kf.x, kf.P = x0.copy(), P0.copy()
    T = Z.shape[0]
    est, P = np.empty((T, n)), np.empty((T, n, n))
    inn, S = np.full((T, m), np.nan), np.empty((T, m, m))
    nis, acc = np.full(T, np.nan), np.zeros(T, dtype=bool)
    for k in range(T):
        z = Z[k]
        Sk = H @ kf.P @ H.T + Rm
        S[k] = Sk
        if np.all(np.isfinite(z)):
            y = z - H @ kf.x
            q = float(y @ np.linalg.solve(Sk, y))
            inn[k], nis[k] = y, q
            if threshold is None or q <= threshold:
                kf.update(z)
                inn[k], S[k] = kf.y, kf.S
                acc[k] = True
        est[k], P[k] = kf.x, kf.P
        kf.predict()
    return FilterRun(estimates=est, P=P, innovations=inn, S=S, nis=nis, accepted=acc)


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
