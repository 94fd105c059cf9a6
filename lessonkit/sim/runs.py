"""One filter run on filterpy, with the logging a consistency evaluation needs (innovation, S, NIS)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .._validate import as_array, check_covariance, check_model, check_probability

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
    >>> from lessonkit.sim import constant_velocity, simulate_measurements, simulate_truth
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
