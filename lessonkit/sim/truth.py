"""Truth trajectories and measurements: the model's own motion, and a manoeuvring target."""
from __future__ import annotations

import numpy as np

from .._batched import truth_time_major
from .._validate import as_array, check_count, check_covariance, check_positive, check_rng, psd_factor
from .models import DEFAULT_DT, constant_velocity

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
    rng = check_rng(rng)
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
    rng = check_rng(rng)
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
        transitions ``k -> k + 1`` for ``start_step <= k < start_step + n_steps`` turn; others are straight.
        None draws a random schedule from ``rng``: straight legs of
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
        rng = check_rng(rng)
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
        rng = check_rng(rng)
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
