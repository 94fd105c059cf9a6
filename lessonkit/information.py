"""Chapter 4: how good could any estimator be? Fisher information and the Cramer-Rao bound.

Static problems
    :func:`fisher_information_gaussian_mean`, :func:`crlb_gaussian_mean` - N samples of a constant
    in Gaussian noise; :func:`efficiency` - bound / achieved variance; :func:`median_variance_gaussian`
    - the exact variance of the sample median (any n), for the "median is ~64 % efficient" comparison;
    :func:`fused_information` - what k correlated sensors of one quantity are really worth.

Dynamic problems
    :func:`posterior_crlb` - the recursive posterior CRLB of Tichavsky, Muravchik and Nehorai (1998)
    for linear-Gaussian dynamics and any measurement whose expected information is supplied;
    :func:`range_bearing_information` - that expected information for a range + bearing sensor;
    :func:`ekf_vs_pcrlb` - a batched EKF campaign on a constant-velocity target against the bound.

Conventions: information matrices are inverse covariances (units^-2); bounds are covariances
(units^2). The dynamic part follows :mod:`lessonkit.sim`: state ``[x, vx, y, vy]`` (m, m/s), rows are
time, a measurement at every step, update-then-predict, errors ``truth - estimate``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import integrate, special, stats

from ._records import Record
from ._validate import as_array, check_count, check_covariance, check_positive, check_psd
from .metrics import wrap_angle
from .sim import POSITION_AXES

__all__ = [
    "fisher_information_gaussian_mean",
    "crlb_gaussian_mean",
    "efficiency",
    "median_variance_gaussian",
    "fused_information",
    "posterior_crlb",
    "range_bearing_information",
    "ekf_vs_pcrlb",
    "EkfVsBound",
]


# --------------------------------------------------------------------------------------------------
# static problems
# --------------------------------------------------------------------------------------------------

def fisher_information_gaussian_mean(n, sigma):
    """Fisher information about a constant ``a`` from ``n`` samples ``z_i = a + v_i``, v ~ N(0, sigma^2).

    Each sample's log-likelihood has curvature ``1 / sigma^2`` and independent samples add::

        I = n / sigma^2            (units of 1 / sigma^2)

    Examples
    --------
    >>> fisher_information_gaussian_mean(25, 2.0)
    6.25
    """
    n = check_count(n, "n", minimum=1)
    sigma = check_positive(sigma, "sigma")
    return n / sigma**2


def crlb_gaussian_mean(n, sigma):
    """Cramer-Rao lower bound on the variance of any unbiased estimate of a Gaussian mean.

    ``CRLB = 1 / I = sigma^2 / n`` in units of ``sigma^2`` (e.g. V^2 for sigma in volts). The sample
    mean attains it; halving ``sigma`` quarters it.

    Examples
    --------
    >>> crlb_gaussian_mean(25, 2.0)          # a standard deviation floor of 0.4 V
    0.16
    >>> crlb_gaussian_mean(25, 1.0)
    0.04
    """
    n = check_count(n, "n", minimum=1)
    sigma = check_positive(sigma, "sigma")
    return sigma**2 / n


def efficiency(crlb, variance):
    """Efficiency of an unbiased estimator: ``crlb / variance``, in (0, 1] up to sampling noise.

    1.0 means the estimator extracts all the information the data hold; 0.4 means it behaves as if
    it had 40 % of the data. Both arguments are variances in the same units.

    Examples
    --------
    >>> efficiency(0.16, 0.16), round(efficiency(0.16, 0.4), 12)   # mean of 25 vs mean of the first 10
    (1.0, 0.4)
    """
    crlb = check_positive(crlb, "crlb")
    variance = check_positive(variance, "variance")
    return crlb / variance


def median_variance_gaussian(n, sigma=1.0):
    """Exact variance of the sample median of ``n`` iid N(mu, sigma^2) samples (units of sigma^2).

    Odd n: the median is the order statistic ``X_(m)``, ``m = (n + 1) / 2``, and
    ``U = Phi((X_(m) - mu) / sigma)`` is Beta(m, n - m + 1) distributed, so::

        Var(median) = sigma^2 * E[ Phi^-1(U)^2 ]                       (one-dimensional quadrature)

    Even n = 2m: the median is ``(X_(m) + X_(m+1)) / 2``; with ``u < v`` the uniforms of the two
    middle order statistics, whose joint density is ``n! / ((m-1)!)^2 u^(m-1) (1 - v)^(m-1)``::

        Var(median) = sigma^2 * E[ ((Phi^-1(u) + Phi^-1(v)) / 2)^2 ]    (two-dimensional quadrature)

    As n grows, ``Var -> pi sigma^2 / (2 n)``, i.e. efficiency 2/pi = 0.637; at small n the median
    does a little better (efficiency 0.648 at n = 25). n = 1 and n = 2 give the mean's variance.

    Examples
    --------
    >>> round(crlb_gaussian_mean(25, 2.0) / median_variance_gaussian(25, 2.0), 3)
    0.648
    >>> round(median_variance_gaussian(2, 2.0), 6)      # the median of two samples is their mean
    2.0
    """
    n = check_count(n, "n", minimum=1)
    sigma = check_positive(sigma, "sigma")
    if n % 2 == 1:
        m = (n + 1) // 2
        second_moment = stats.beta(m, n - m + 1).expect(lambda u: special.ndtri(u) ** 2)
    else:
        m = n // 2
        log_c = special.gammaln(n + 1) - 2.0 * special.gammaln(m)

        def integrand(v, u):  # dblquad order: inner variable v in (u, 1), outer u in (0, 1)
            weight = np.exp(log_c + (m - 1) * (np.log(u) + np.log1p(-v)))
            return weight * (0.5 * (special.ndtri(u) + special.ndtri(v))) ** 2

        second_moment, _ = integrate.dblquad(integrand, 0.0, 1.0, lambda u: u, 1.0, epsabs=1e-12, epsrel=1e-10)
    return float(sigma**2 * second_moment)


def fused_information(sigmas, rho=0.0):
    """Fisher information about one scalar observed once by each of k Gaussian sensors.

    Sensor i reports ``z_i = a + v_i`` with ``v ~ N(0, Sigma)``, ``Sigma = D C D``,
    ``D = diag(sigmas)`` and correlation matrix ``C``. The information is::

        I = 1^T Sigma^-1 1                 (computed with a Cholesky solve, no inverse)

    so the best fused variance is ``1 / I``. Independent sensors add (``sum 1 / sigma_i^2``);
    correlated ones add less, and as ``rho -> 1`` identical sensors are worth one sensor.

    Parameters
    ----------
    sigmas : array_like, shape (k,), > 0
        Noise standard deviation of each sensor (units of ``a``).
    rho : float or array_like (k, k)
        A scalar is a common (equi-)correlation, which must lie in (-1/(k-1), 1) for Sigma to be
        positive definite; a matrix is the full correlation matrix (unit diagonal, symmetric,
        positive definite).

    Returns
    -------
    float, units of 1 / a^2.

    Examples
    --------
    >>> fused_information([2.0, 2.0])                  # two independent receivers: variance 2.0
    0.5
    >>> round(fused_information([2.0, 2.0], 0.8), 4)   # shared multipath: barely above one (0.25)
    0.2778
    """
    s = as_array(sigmas, "sigmas", ndim=1)
    if np.any(s <= 0):
        raise ValueError(f"sigmas: expected standard deviations > 0, got minimum {s.min():g}")
    k = s.size
    r = as_array(rho, "rho")
    if r.ndim == 0:
        lower = -1.0 / (k - 1) if k > 1 else -np.inf
        if not (lower < float(r) < 1.0):
            raise ValueError(f"rho: expected a common correlation in ({lower:.4g}, 1) for {k} sensors, got {float(r)}")
        C = np.full((k, k), float(r))
        np.fill_diagonal(C, 1.0)
    else:
        if r.shape != (k, k):
            raise ValueError(f"rho: expected a scalar or a ({k}, {k}) correlation matrix, got shape {r.shape}")
        if not np.allclose(np.diag(r), 1.0, rtol=0, atol=1e-12):
            raise ValueError("rho: expected a correlation matrix with unit diagonal")
        if np.any(np.abs(r) > 1):
            raise ValueError("rho: expected correlations in [-1, 1]")
        C = r
    Sigma = C * np.outer(s, s)
    _, L = check_covariance(Sigma, "rho")  # not positive definite -> the correlations are to blame
    w = np.linalg.solve(L, np.ones(k))     # L^-1 1, so that I = |L^-1 1|^2 = 1^T Sigma^-1 1
    return float(w @ w)


# --------------------------------------------------------------------------------------------------
# dynamic problems: posterior CRLB
# --------------------------------------------------------------------------------------------------

def posterior_crlb(F, Q, P0, measurement_information):
    """Recursive posterior Cramer-Rao bound for ``x_{k+1} = F x_k + w_k``, ``w ~ N(0, Q)``.

    Tichavsky, Muravchik & Nehorai (1998), additive Gaussian process noise. With a measurement at
    every step k = 0..T-1 (lessonkit's update-then-predict convention: ``P0`` is the prior for the
    state at the time of the first measurement), in information form::

        J_0     = P0^-1 + Jz_0
        J_{k+1} = (Q + F J_k^-1 F^T)^-1 + Jz_{k+1},      Jz_k = E[ H_k^T R^-1 H_k ]

    where ``H_k`` is the measurement Jacobian at the TRUE state and the expectation runs over the
    truth distribution (in practice a Monte Carlo average over simulated truths). The bound on the
    error covariance of any estimator of ``x_k`` given ``z_0..z_k`` is ``B_k = J_k^-1``. It is
    propagated in covariance form without an explicit inverse::

        M_0 = P0,   M_{k+1} = F B_k F^T + Q
        B_k = (M_k^-1 + Jz_k)^-1 = solve(I + M_k Jz_k, M_k)

    For a linear measurement (``Jz = H^T R^-1 H``) this is exactly the Kalman filter's posterior
    covariance: the Kalman filter attains the bound.

    Parameters
    ----------
    F : (n, n) transition matrix.
    Q : (n, n) process noise covariance (positive semi-definite).
    P0 : (n, n) prior covariance of the state at step 0 (positive definite).
    measurement_information : (T, n, n)
        Expected measurement information ``Jz_k`` for k = 0..T-1 (positive semi-definite; a zero
        matrix means no measurement at that step).

    Returns
    -------
    ndarray (T, n, n): the bounds ``B_0, ..., B_{T-1}`` on the posterior covariance (units^2).

    Examples
    --------
    >>> F = np.array([[1.0]]); Q = np.array([[0.5]]); P0 = np.array([[4.0]])
    >>> Jz = np.full((3, 1, 1), 1.0)     # scalar KF with H = 1, R = 1: 4 / 5, then 1.3 / 2.3, ...
    >>> np.round(posterior_crlb(F, Q, P0, Jz)[:, 0, 0], 4)
    array([0.8   , 0.5652, 0.5158])
    """
    F = as_array(F, "F", ndim=2)
    n = F.shape[0]
    if F.shape != (n, n):
        raise ValueError(f"F: expected a square matrix, got shape {F.shape}")
    Q = check_psd(Q, "Q", n)
    if Q.ndim != 2:
        raise ValueError(f"Q: expected a single ({n}, {n}) matrix, got shape {Q.shape}")
    P0, _ = check_covariance(P0, "P0", n=n)
    if P0.ndim != 2:
        raise ValueError(f"P0: expected a single ({n}, {n}) matrix, got shape {P0.shape}")
    Jz = check_psd(measurement_information, "measurement_information", n)
    if Jz.ndim != 3:
        raise ValueError(f"measurement_information: expected shape (T, {n}, {n}), got {Jz.shape}")
    out = np.empty(Jz.shape)
    eye = np.eye(n)
    M = P0
    for k, J in enumerate(Jz):
        B = np.linalg.solve(eye + M @ J, M)
        B = 0.5 * (B + B.T)
        out[k] = B
        M = F @ B @ F.T + Q
    return out


def range_bearing_information(positions, sigma_range, sigma_bearing, sensor=(0.0, 0.0)):
    """Fisher information about a 2-D position from one range + bearing measurement.

    With ``d = p - sensor``, ``r = |d|``, the unit line-of-sight ``u = d / r`` and its perpendicular
    ``t = (-d_y, d_x) / r``, the Jacobian of ``h(p) = (r, atan2(d_y, d_x))`` gives::

        H^T R^-1 H = u u^T / sigma_range^2 + t t^T / (r sigma_bearing)^2

    range pins the along-line direction, bearing the cross-range one (worse with distance).

    Parameters
    ----------
    positions : array_like (..., 2), ``(x, y)`` in m. Must not coincide with the sensor.
    sigma_range : float > 0, m.
    sigma_bearing : float > 0, rad.
    sensor : (2,) sensor position, m.

    Returns
    -------
    ndarray (..., 2, 2), 1/m^2, over ``(x, y)``.

    Examples
    --------
    >>> np.round(range_bearing_information([100.0, 0.0], 1.0, 0.01), 6)
    array([[1., 0.],
           [0., 1.]])
    """
    p = as_array(positions, "positions", min_ndim=1, last_dim=2)
    s = as_array(sensor, "sensor", ndim=1, last_dim=2)
    sigma_range = check_positive(sigma_range, "sigma_range")
    sigma_bearing = check_positive(sigma_bearing, "sigma_bearing")
    d = p - s
    r = np.hypot(d[..., 0], d[..., 1])
    if np.any(r == 0):
        raise ValueError("positions: expected every position away from the sensor (bearing undefined at r = 0)")
    u = d / r[..., None]
    t = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    return (u[..., :, None] * u[..., None, :]) / sigma_range**2 + (t[..., :, None] * t[..., None, :]) / (
        (r * sigma_bearing) ** 2
    )[..., None, None]


_POS = list(POSITION_AXES)  # position entries of lessonkit.sim's state order


def _range_bearing_ekf(z, x0, P0, F, Q, R, sensor):
    """EKF over many runs at once, update-then-predict, state [x, vx, y, vy].

    z (T, runs, 2) range/bearing. Returns posterior estimates (T, runs, 4) and covariances
    (T, runs, 4, 4); row k is the estimate after z_k, and (x0, P0) is the prior for step 0.
    """
    T, runs = z.shape[:2]
    xh = np.broadcast_to(x0, (runs, 4)).copy()
    P = np.broadcast_to(P0, (runs, 4, 4)).copy()
    est = np.empty((T, runs, 4))
    covs = np.empty((T, runs, 4, 4))
    eye = np.eye(4)
    for k in range(T):
        dx, dy = xh[:, 0] - sensor[0], xh[:, 2] - sensor[1]
        r2 = dx**2 + dy**2
        r = np.sqrt(r2)
        H = np.zeros((runs, 2, 4))
        H[:, 0, 0], H[:, 0, 2] = dx / r, dy / r
        H[:, 1, 0], H[:, 1, 2] = -dy / r2, dx / r2
        innov = z[k] - np.stack([r, np.arctan2(dy, dx)], axis=-1)
        innov[:, 1] = wrap_angle(innov[:, 1])
        HP = H @ P
        S = HP @ np.swapaxes(H, 1, 2) + R
        K = np.swapaxes(np.linalg.solve(S, HP), 1, 2)          # P H^T S^-1 (S symmetric)
        xh = xh + (K @ innov[..., None])[..., 0]
        A = eye - K @ H
        P = A @ P @ np.swapaxes(A, 1, 2) + K @ R @ np.swapaxes(K, 1, 2)   # Joseph form
        P = 0.5 * (P + np.swapaxes(P, 1, 2))
        est[k], covs[k] = xh, P
        xh = xh @ F.T
        P = F @ P @ F.T + Q
    return est, covs


@dataclass(frozen=True, eq=False)
class EkfVsBound(Record):
    """:func:`ekf_vs_pcrlb`'s result (see there for each field)."""

    time: np.ndarray
    rmse_position: np.ndarray
    pcrlb_position: np.ndarray
    ekf_position_sd: np.ndarray
    nees: np.ndarray
    bound: np.ndarray
    runs: int
    seed: object


def ekf_vs_pcrlb(runs=500, steps=60, seed=0, *, dt=1.0, q=0.01, sigma_range=2.0, sigma_bearing=0.05,
                 sensor=(0.0, 0.0), x0=(-150.0, 5.0, 150.0, 0.0), P0=None):
    """Monte Carlo campaign: an EKF tracking a constant-velocity target by range + bearing, vs the PCRLB.

    State ``[x, vx, y, vy]`` (m, m/s) and the constant-velocity model of
    :func:`lessonkit.sim.constant_velocity` (white-acceleration spectral density ``q``, m^2/s^3).
    Every run draws its own truth ``x_0 ~ N(x0, P0)``, ``x_{k+1} = F x_k + w``, ``w ~ N(0, Q)``, and
    measurements ``z_k = (|p_k - s|, atan2(p_k - s)) + v``, ``v ~ N(0, diag(sigma_range^2,
    sigma_bearing^2))`` at every step k = 0..steps-1. All runs are filtered at once (numpy over the
    run axis) by an EKF whose prior for step 0 is ``(x0, P0)`` (update-then-predict, as in
    :func:`lessonkit.sim.run_filter`). The bound is :func:`posterior_crlb` with ``Jz_k`` the average
    of :func:`range_bearing_information` over the same simulated truths at step k.

    Defaults: a target starting 212 m from the sensor at 5 m/s and passing it at about 150 m, 2 m
    range and 0.05 rad (2.9 deg) bearing noise, a 30 m (1-sigma per axis) initial position error,
    ``P0 = diag(30^2, 0.3^2, 30^2, 0.3^2)``. The large initial error makes the first linearisations
    poor: the EKF sits 40-55 % above the bound and is overconfident (NEES about 6-8 instead of 4) for
    the first few steps, then settles about 25 % above it; the early velocity errors it locked in
    with too much confidence persist, because a nearly-constant-velocity filter has a long memory. In a
    near-linear setting (small initial error, far target) the EKF meets the bound. Keep the truths
    well away from the sensor: the bearing information grows like 1/r^2, so a few Monte Carlo truths
    passing close to it dominate the average information and make the (unconditional) bound dip.

    The RMSE can never be below the bound except by Monte Carlo noise (relative standard error of
    the RMSE ~ 1 / (2 sqrt(runs)) per step for two roughly equal position axes).

    Parameters
    ----------
    runs : int >= 2
        Monte Carlo runs.
    steps : int >= 1
        Time steps T (measurements).
    seed : int or numpy Generator
        Seed of the campaign's random draws.
    dt : float
        Time step (s).
    q : float
        White-acceleration intensity (m^2/s^3).
    sigma_range : float
        Range noise standard deviation (m).
    sigma_bearing : float
        Bearing noise standard deviation (rad).
    sensor : array_like, shape (2,)
        Sensor position (m).
    x0 : array_like, shape (4,)
        Initial mean state.
    P0 : array_like, shape (4, 4), or None
        Initial covariance.

    Returns
    -------
    EkfVsBound with
        ``time`` (T,) s;
        ``rmse_position`` (T,) m: sqrt(mean over runs of ``|p_hat - p|^2``);
        ``pcrlb_position`` (T,) m: sqrt(trace of the position block of the bound);
        ``ekf_position_sd`` (T,) m: sqrt(mean over runs of trace of the EKF's position P);
        ``nees`` (T,): average NEES over runs (4 DOF when consistent);
        ``bound`` (T, 4, 4): the full PCRLB; ``runs``, ``seed``.

    Examples
    --------
    >>> out = ekf_vs_pcrlb(runs=200, steps=20, seed=1)
    >>> bool(np.all(out.rmse_position >= 0.8 * out.pcrlb_position))
    True
    """
    from .sim import constant_velocity  # the course's one CV model (imported here: sim is heavier)

    runs = check_count(runs, "runs", minimum=2)
    steps = check_count(steps, "steps", minimum=1)
    dt = check_positive(dt, "dt")
    q = check_positive(q, "q")
    sigma_range = check_positive(sigma_range, "sigma_range")
    sigma_bearing = check_positive(sigma_bearing, "sigma_bearing")
    s = as_array(sensor, "sensor", ndim=1, last_dim=2)
    m0 = as_array(x0, "x0", ndim=1, last_dim=4)
    if P0 is None:
        P0 = np.diag([30.0**2, 0.3**2, 30.0**2, 0.3**2])
    P0, L0 = check_covariance(P0, "P0", n=4)
    model = constant_velocity(dt, q)
    F, Q = np.array(model.F), np.array(model.Q)
    R = np.diag([sigma_range**2, sigma_bearing**2])
    rng = np.random.default_rng(seed)
    LQ = np.linalg.cholesky(Q)
    LR = np.linalg.cholesky(R)

    # truth and measurements, all runs at once: truth (T, runs, 4), z (T, runs, 2)
    truth = np.empty((steps, runs, 4))
    truth[0] = m0 + rng.standard_normal((runs, 4)) @ L0.T
    for k in range(1, steps):
        truth[k] = truth[k - 1] @ F.T + rng.standard_normal((runs, 4)) @ LQ.T
    pos = truth[..., _POS]
    d = pos - s
    z = np.stack([np.hypot(d[..., 0], d[..., 1]), np.arctan2(d[..., 1], d[..., 0])], axis=-1)
    z = z + rng.standard_normal(z.shape) @ LR.T

    est, covs = _range_bearing_ekf(z, m0, P0, F, Q, R, s)

    err = truth - est  # lessonkit's sign convention: truth - estimate
    rmse = np.sqrt(np.mean(np.sum(err[..., _POS] ** 2, axis=-1), axis=1))
    chol = np.linalg.cholesky(covs)
    w = np.linalg.solve(chol, err[..., None])[..., 0]
    nees = np.mean(np.sum(w**2, axis=-1), axis=1)
    pos_cov = covs[..., _POS, :][..., :, _POS]
    ekf_sd = np.sqrt(np.mean(np.trace(pos_cov, axis1=-2, axis2=-1), axis=1))

    # expected measurement information over the simulated truths, embedded in the 4-state
    Jpos = range_bearing_information(pos, sigma_range, sigma_bearing, s).mean(axis=1)
    Jz = np.zeros((steps, 4, 4))
    Jz[:, _POS[0], _POS[0]] = Jpos[:, 0, 0]
    Jz[:, _POS[0], _POS[1]] = Jpos[:, 0, 1]
    Jz[:, _POS[1], _POS[0]] = Jpos[:, 1, 0]
    Jz[:, _POS[1], _POS[1]] = Jpos[:, 1, 1]
    bound = posterior_crlb(F, Q, P0, Jz)
    bound_pos = bound[:, _POS, :][:, :, _POS]
    return EkfVsBound(time=dt * np.arange(steps), rmse_position=rmse,
                      pcrlb_position=np.sqrt(np.trace(bound_pos, axis1=-2, axis2=-1)), ekf_position_sd=ekf_sd,
                      nees=nees, bound=bound, runs=runs, seed=seed)
