"""The batched linear Kalman filter: one filter over M measurement streams at once (all runs step together).

Two passes, chosen per call: when the covariance recursion ``P -> S -> K -> P`` never looks at the data
(no gate, every run missing the same steps), :func:`_shared_gain_pass` computes it once and runs only the
state recursion per run; otherwise :func:`_per_run_pass` keeps a covariance per run. Arrays are time-major
``(T, ..., M)`` inside, run-major views outside. Conventions follow :mod:`lessonkit.sim`.
"""
from __future__ import annotations

import numpy as np
from scipy import stats

from ._batched import chol, chol_whitened_norm2, expand, fsub, whitened_norm2
from ._validate import as_array, check_covariance, check_noise, check_probability
from .campaign_stats import CampaignResult

__all__ = ["batch_filter"]


def batch_filter(measurements, F, H, Q, R, x0, P0, gate=None, truth=None):
    """Run one linear Kalman filter over M measurement streams at once (all runs step together).

    Same algorithm and conventions as :func:`lessonkit.sim.run_filter` (filterpy), vectorised over runs.
    Per step k, for every run: ``y = z_k - H x``, ``S = H P H^T + R``, ``NIS = y^T S^-1 y`` (Cholesky
    whitening ``u = L^-1 y``, ``S = L L^T``); when ``z_k`` is present and (with a gate) ``NIS <=
    chi2.ppf(gate, m)``: ``x += K y``, ``P -= K S K^T`` with ``K = P H^T S^-1``; log the posterior;
    then ``x = F x``, ``P = F P F^T + Q``. NEES (with ``truth``) is ``e^T P^-1 e`` by Cholesky whitening.

    Without a gate, and when every run misses the same steps, the covariance recursion is data-free:
    ``P_k, S_k, K_k`` are computed once and broadcast over runs (``shared_covariance=True``; once the
    recursion reaches its floating-point fixed point the remaining steps reuse it, which is exact).
    Otherwise each run keeps its own P, updated batched.

    Internally arrays are time-major, ``(T, n, M)``, so each step works on contiguous blocks; the
    result's (M, T, ...) arrays are transposed views of them.

    Parameters
    ----------
    measurements : array_like, shape (M, T, m)
        One stream per run; NaN rows are missing measurements.
    F : array_like, shape (n, n)
        State transition.
    H : array_like, shape (m, n)
        Measurement matrix.
    Q : array_like, shape (n, n)
        Assumed process noise covariance, symmetric positive semi-definite.
    R : array_like, shape (m, m)
        Assumed measurement noise covariance, symmetric positive definite.
    x0 : array_like, shape (M, n) or (n,)
        Initial prior means.
    P0 : array_like, shape (n, n)
        Prior covariance, symmetric positive definite.
    gate : float in (0, 1) or None
        Validation-gate probability: reject a measurement whose NIS exceeds ``chi2.ppf(gate, m)``.
    truth : array_like, shape (M, T, n), optional
        When given, errors and NEES are filled in.

    Returns
    -------
    CampaignResult (truth/errors/nees are None without ``truth``).

    Examples
    --------
    >>> from lessonkit import sim
    >>> model = sim.constant_velocity()
    >>> z = np.zeros((3, 10, 2))
    >>> out = batch_filter(z, model.F, model.H, model.Q, model.R, np.zeros(4), np.eye(4))
    >>> out.shared_covariance, out.P.shape, out.nis.shape
    (True, (3, 10, 4, 4), (3, 10))
    """
    Z = as_array(measurements, "measurements", ndim=3, finite=False)
    M, T, m = Z.shape
    X = None
    if truth is not None:
        X = as_array(truth, "truth", ndim=3)
        n = np.shape(F)[0] if np.ndim(F) == 2 else None
        if X.shape[:2] != (M, T) or (n is not None and X.shape[2] != n):
            raise ValueError(f"truth: expected shape ({M}, {T}, n), got {X.shape}")
        X = np.ascontiguousarray(X.transpose(1, 2, 0))
    x0 = as_array(x0, "x0", min_ndim=1)
    x0_tm = x0[:, None] if x0.ndim == 1 else x0.T
    return _filter_time_major(np.ascontiguousarray(Z.transpose(1, 2, 0)), F, H, Q, R, x0_tm, P0,
                              gate, X)


def _filter_time_major(Z, F, H, Q, R, x0, P0, gate, X):
    """batch_filter on time-major arrays: Z (T, m, M), x0 (n, M) or (n, 1), X (T, n, M) or None."""
    finite = np.isfinite(Z)
    all_finite = bool(finite.all())
    if not all_finite and np.any(np.isinf(Z)):
        raise ValueError("measurements: expected finite values or NaN (missing), found inf")
    T, m, M = Z.shape
    F = as_array(F, "F", ndim=2)
    n = F.shape[0]
    if F.shape != (n, n):
        raise ValueError(f"F: expected a square matrix, got shape {F.shape}")
    H = as_array(H, "H", ndim=2)
    if H.shape != (m, n):
        raise ValueError(f"H: expected shape ({m}, {n}), got {H.shape}")
    Q = check_noise(Q, "Q", n, allow_zero=True)
    R = check_noise(R, "R", m, allow_zero=False)
    P0 = check_covariance(P0, "P0", n=n)[0]
    if P0.ndim != 2:
        raise ValueError(f"P0: expected one ({n}, {n}) matrix, got shape {P0.shape}")
    if x0.shape not in ((n, 1), (n, M)):
        raise ValueError(f"x0: expected shape ({n},) or ({M}, {n}), got {x0.T.shape}")
    threshold = None
    if gate is not None:
        threshold = float(stats.chi2.ppf(check_probability(gate, "gate"), m))

    present = np.ones((T, M), dtype=bool) if all_finite else np.all(finite, axis=1)    # (T, M)
    shared = threshold is None and bool(np.all(present == present[:, :1]))
    x = np.array(np.broadcast_to(x0, (n, M)), dtype=float)
    if shared:
        est, inn, nis, P_tm, S_tm, acc = _shared_gain_pass(Z, F, H, Q, R, x, P0, present[:, 0])
    else:
        est, inn, nis, P_tm, S_tm, acc = _per_run_pass(Z, F, H, Q, R, x, P0, present, threshold)

    errors_tm = nees = None
    if X is not None:
        errors_tm = X - est
        if shared:
            nees = whitened_norm2(expand(chol(P_tm, "P", axis=1), 1), errors_tm)
        else:
            nees = chol_whitened_norm2(P_tm, errors_tm, "P")
    if shared:
        P_out = np.broadcast_to(P_tm[None], (M, T, n, n))
        S_out = np.broadcast_to(S_tm[None], (M, T, m, m))
    else:
        P_out, S_out = P_tm.transpose(3, 0, 1, 2), S_tm.transpose(3, 0, 1, 2)

    def run_major(a):
        return None if a is None else a.transpose(2, 0, 1)

    return CampaignResult(truth=run_major(X), estimates=run_major(est), measurements=run_major(Z),
                          errors=run_major(errors_tm), P=P_out, nees=None if nees is None else nees.T,
                          innovations=run_major(inn), S=S_out, nis=nis.T, accepted=acc.T,
                          shared_covariance=shared,
                          config={"F": F, "H": H, "Q_filter": Q, "R_filter": R, "P0": P0, "gate": gate})


def _shared_gain_pass(Z, F, H, Q, R, x, P0, use):
    """The data-free case (no gate, every run misses the same steps): ``P_k, S_k, K_k`` once for all runs.

    Z (T, m, M) time-major measurements, x (n, M) prior means, use (T,) steps with a measurement.
    Returns ``est (T, n, M), inn (T, m, M), nis (T, M), P (T, n, n), S (T, m, m), accepted (T, M)``.
    """
    T, m, M = Z.shape
    n = F.shape[0]
    est = np.empty((T, n, M))
    inn = np.empty((T, m, M))
    Pseq, Sseq = np.empty((T, n, n)), np.empty((T, m, m))
    K = np.zeros((T, n, m))
    P = P0.copy()
    Ht = H.T
    k = 0
    while k < T:
        HP = H @ P
        S = HP @ Ht + R
        Sseq[k] = S
        Pk = P
        if use[k]:
            Kt = np.linalg.solve(S, HP)                           # K^T = S^-1 H P
            K[k] = Kt.T
            Pk = P - HP.T @ Kt                                    # P - K S K^T
            Pk = 0.5 * (Pk + Pk.T)
        Pseq[k] = Pk
        P_next = F @ Pk @ F.T + Q
        if k + 1 < T and use[k] and np.array_equal(P_next, P) and np.all(use[k + 1:]):
            # the deterministic recursion reached its fixed point: the rest repeats step k exactly
            Pseq[k + 1:], Sseq[k + 1:], K[k + 1:] = Pk, S, K[k]
            break
        P = P_next
        k += 1
    # The state recursion, with the data-free gains known in advance. The posterior
    #     x_k = x_k^- + K_k (z_k - H x_k^-),   x_k^- = F x_{k-1}   (x_0^- = x0)
    # is x_k = F x_{k-1} + (K_k z_k - C_k x_{k-1}) with C_k = K_k H F. The input term K_k z_k is
    # one batched product over all steps, written straight into the estimates buffer; the
    # sequential part is one small product [C_k; F] x_{k-1} and two adds per step. The
    # correction is formed first and the prediction F x_{k-1} added last, as in the innovation
    # form (folding it into one matrix (I - K H) F would round a coefficient of size ~1 that then
    # multiplies the full state every step). A missing step has K_k = 0: C_k = 0, no input.
    # The innovations are then z_k - (H F) x_{k-1} for every step at once.
    HF = H @ F
    CF = np.concatenate([K @ HF, np.broadcast_to(F, (T, n, n))], axis=1)    # (T, 2n, n)
    if use.all():
        np.matmul(K, Z, out=est)
    else:
        est[use] = K[use] @ Z[use]
        est[~use] = 0.0
    est[0] -= K[0] @ (H @ x)
    est[0] += x
    pred = np.empty((2 * n, M))
    for k in range(1, T):
        np.matmul(CF[k], est[k - 1], out=pred)
        est[k] -= pred[:n]
        est[k] += pred[n:]
    inn[0] = H @ x
    if T > 1:
        np.matmul(HF, est[:-1], out=inn[1:])
    np.subtract(Z, inn, out=inn)
    nis = whitened_norm2(expand(chol(Sseq, "S", axis=1), 1), inn)       # (T, M); NaN where missing
    acc = np.broadcast_to(use[:, None], (T, M)).copy()
    return est, inn, nis, Pseq, Sseq, acc


def _per_run_pass(Z, F, H, Q, R, x, P0, present, threshold):
    """Each run carries its own P (a gate, or runs missing different steps), all updated batched.

    Z (T, m, M), x (n, M) prior means (updated in place), present (T, M), threshold: NIS gate or None.
    Returns ``est (T, n, M), inn (T, m, M), nis (T, M), P (T, n, n, M), S (T, m, m, M), accepted (T, M)``.
    """
    T, m, M = Z.shape
    n = F.shape[0]
    est = np.empty((T, n, M))
    inn = np.empty((T, m, M))
    P = np.array(np.broadcast_to(P0[:, :, None], (n, n, M)))    # prior of the current step
    buf = np.empty((n, n, M))
    P_tm, S_tm = np.empty((T, n, n, M)), np.empty((T, m, m, M))
    nis = np.empty((T, M))
    acc = np.empty((T, M), dtype=bool)
    Rb, Qb = R[:, :, None], Q[:, :, None]
    for k in range(T):
        PHt = np.matmul(H, P)                                     # (n, m, M): (P H^T)[i, a]
        S = S_tm[k]
        np.matmul(H, PHt.reshape(n, m * M), out=S.reshape(m, m * M))
        S += Rb                                                   # H P H^T + R
        y = inn[k]
        np.subtract(Z[k], H @ x, out=y)
        L = chol(S, "S", axis=0)
        u = fsub(L, list(y))
        q = nis[k]
        np.multiply(u[0], u[0], out=q)
        for ua in u[1:]:
            q += ua * ua
        ok = present[k] if threshold is None else present[k] & (q <= threshold)
        acc[k] = ok
        every = bool(ok.all())
        okf = None if every else ok.astype(float)
        W = fsub(L, [PHt[:, a, :] for a in range(m)])           # rows of L^-1 H P, each (n, M)
        xk, Pk = est[k], P_tm[k]                                  # posterior written in place
        for a in range(m):
            if every:
                Wa, ua = W[a], u[a]
            else:                                                 # rejected/missing: no update
                Wa, ua = W[a] * okf, np.where(ok, u[a], 0.0)
            dx = Wa * ua                                          # K y = sum_a W_a u_a
            dP = Wa[:, None, :] * Wa[None, :, :]                  # K S K^T = sum_a W_a W_a^T
            if a == 0:
                np.add(x, dx, out=xk)
                np.subtract(P, dP, out=Pk)
            else:
                xk += dx
                Pk -= dP
        np.matmul(F, xk, out=x)
        np.matmul(F, Pk, out=buf)                                 # (P F^T) stacked by rows
        np.matmul(F, buf.reshape(n, n * M), out=P.reshape(n, n * M))
        P += Qb                                                   # F P F^T + Q
    nis[~present] = np.nan
    return est, inn, nis, P_tm, S_tm, acc
