"""Chapter 5: Monte Carlo campaigns, batched over runs, and the statistics that turn them into evidence.

A campaign fixes the scenario, randomises what nature randomises (process noise, measurement noise,
initial errors), runs M independent trials and keeps the full traces: errors (M, T, n), covariances
(M, T, n, n), NEES (M, T), innovations (M, T, m), S (M, T, m, m), NIS (M, T).

Batched: all M runs advance together one time step at a time (numpy over the run axis). The key fact
that makes an ungated linear Kalman filter cheap to evaluate in bulk: its covariance recursion
``P -> S -> K -> P`` never looks at the data, so ``P_k``, ``S_k`` and ``K_k`` are the same for every run.
They are computed once for the whole campaign and broadcast (read-only ``np.broadcast_to`` views, so a
1000-run campaign stores one covariance sequence, not a thousand). With a validation gate (or with
dropouts that differ between runs) a run's covariance depends on which of *its* measurements were
accepted, so each run carries its own ``P`` (M, n, n), updated batched.

Conventions follow :mod:`lessonkit.sim`: state ``[x, vx, y, vy]``, errors ``truth - estimate``,
update-then-predict steps, row 0 = the initial state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ._validate import as_array, check_count, check_covariance, check_positive, check_probability
from . import sim

__all__ = [
    "CampaignResult",
    "RmseBand",
    "run_campaign",
    "paired_campaigns",
    "batch_filter",
    "rmse_band",
    "empirical_covariance",
    "mse_confidence_interval",
    "runs_for_ci_width",
    "paired_difference",
    "paired_variance",
    "variance_ratio",
]


# --------------------------------------------------------------------------------------------------
# Small batched Cholesky helpers (private). Matrices here are 2x2 or 4x4 over thousands of runs: an
# elementwise Cholesky over the batch is several times faster than a LAPACK call per matrix.
# --------------------------------------------------------------------------------------------------
def _chol(A, name="matrix", axis=0):
    """Lower Cholesky factor of a batch of matrices as nested lists ``L[i][j]`` (j <= i) of arrays.

    The matrix occupies axes ``axis, axis + 1`` of ``A`` (e.g. (k, k, M) with axis=0, or (T, k, k)
    and (T, k, k, M) with axis=1); each entry ``L[i][j]`` has the remaining (batch) shape."""
    k = A.shape[axis]

    def at(i, j):
        idx = [slice(None)] * A.ndim
        idx[axis], idx[axis + 1] = i, j
        return A[tuple(idx)]

    L = [[None] * k for _ in range(k)]
    for j in range(k):
        d2 = at(j, j)
        for p in range(j):
            d2 = d2 - L[j][p] * L[j][p]
        if np.any(d2 <= 0):
            raise ValueError(f"{name}: expected positive definite matrices (Cholesky pivot <= 0)")
        d = np.sqrt(d2)
        L[j][j] = d
        for i in range(j + 1, k):
            t = at(i, j)
            for p in range(j):
                t = t - L[i][p] * L[j][p]
            L[i][j] = t / d
    return L


def _fsub(L, b):
    """Forward substitution ``L u = b`` with ``b`` a list of k arrays; L entries broadcast against them.

    Entries that are exactly zero over the whole batch (e.g. the x/y cross terms of the CV model's
    block-diagonal covariances) are skipped: the result is the same, with fewer passes over the batch."""
    u = []
    for i in range(len(L)):
        t = b[i]
        for p in range(i):
            if np.any(L[i][p]):
                t = t - L[i][p] * u[p]
        u.append(t / L[i][i])
    return u


def _expand(L, extra):
    """Append ``extra`` trailing singleton axes to every entry of a nested Cholesky list."""
    idx = (Ellipsis,) + (None,) * extra
    return [[None if v is None else v[idx] for v in row] for row in L]


_CHUNK = 1 << 14     # elements per component in one block of _whitened_norm2 (128 kB: stays in cache)


def _whitened_norm2(L, V):
    """``v^T A^-1 v`` for time-major vectors V (T, k, M), given A's Cholesky list L (entries broadcast
    with V[:, 0, :]).

    The forward substitution ``L u = v`` and the sum of squares ``|u|^2`` of :func:`_fsub`, done in
    blocks of time steps into preallocated buffers (``out=``), so the temporaries stay in cache instead
    of streaming the whole (T, M) batch through memory once per operation. Same operations in the same
    order as ``_fsub`` (hence the same bits); exactly-zero entries of L are skipped the same way, and an
    entry that is one number over a whole block (a shared covariance past its fixed point) is applied
    as a scalar rather than broadcast row by row."""
    T, k = V.shape[0], V.shape[1]
    rest = V.shape[2:]
    out = np.empty((T,) + rest)
    width = int(np.prod(rest, dtype=np.int64)) if rest else 1
    rows = max(1, min(T, _CHUNK // max(width, 1)))
    nonzero = [[bool(np.any(L[i][p])) for p in range(i)] for i in range(k)]

    def block(a, t0, t1):                   # an entry of L restricted to time steps t0:t1
        a = np.asarray(a)
        if a.ndim == V.ndim - 1 and a.shape[0] == T:
            a = a[t0:t1]
            if a.size == t1 - t0 and a.size and np.all(a == a.flat[0]):
                return a.flat[0]            # one value for the whole block: a scalar operand
        return a

    u = np.empty((k, rows) + rest)
    tmp = np.empty((rows,) + rest)
    for t0 in range(0, T, rows):
        t1 = min(T, t0 + rows)
        c = t1 - t0
        tc = tmp[:c]
        for i in range(k):
            ui = u[i, :c]
            src = V[t0:t1, i]
            for p in range(i):
                if nonzero[i][p]:
                    np.multiply(block(L[i][p], t0, t1), u[p, :c], out=tc)
                    np.subtract(src, tc, out=ui)
                    src = ui
            np.divide(src, block(L[i][i], t0, t1), out=ui)
        q = out[t0:t1]
        np.multiply(u[0, :c], u[0, :c], out=q)
        for i in range(1, k):
            np.multiply(u[i, :c], u[i, :c], out=tc)
            q += tc
    return out


def _chol_whitened_norm2(A, V, name):
    """``v^T A^-1 v`` for per-run matrices A (T, k, k, M) and vectors V (T, k, M), shape (T, M).

    :func:`_chol` and :func:`_whitened_norm2` applied a block of time steps at a time, so the factor's
    k (k + 1) / 2 entries exist only for one cache-sized block, never as full (T, M) arrays. The same
    operations per element as factoring everything first (V must be finite: an exactly-zero factor
    entry is skipped per block)."""
    T, M = V.shape[0], V.shape[2]
    rows = max(1, min(T, _CHUNK // max(M, 1)))
    out = np.empty((T, M))
    for t0 in range(0, T, rows):
        t1 = min(T, t0 + rows)
        out[t0:t1] = _whitened_norm2(_chol(A[t0:t1], name, axis=1), V[t0:t1])
    return out


# --------------------------------------------------------------------------------------------------
# The batched filter
# --------------------------------------------------------------------------------------------------
@dataclass
class CampaignResult:
    """Everything a campaign logged. Shapes: M runs, T steps, n states, m measurement components.

    Arrays: ``truth``, ``estimates``, ``errors`` (= truth - estimates) (M, T, n); ``P`` (M, T, n, n);
    ``nees`` (M, T); ``measurements``, ``innovations`` (M, T, m); ``S`` (M, T, m, m); ``nis`` (M, T);
    ``accepted`` (M, T) bool. Missing measurements give NaN innovations and NIS. When
    ``shared_covariance`` is True, ``P`` and ``S`` are read-only broadcast views of one (T, ...)
    sequence. The arrays are (M, T, ...) views of time-major buffers (not C-contiguous; copy with
    ``np.ascontiguousarray`` if a run-major layout matters). ``config`` records the true and assumed noise, P0, the initial-error covariance, the gate
    and the seed.
    """

    truth: np.ndarray
    estimates: np.ndarray
    measurements: np.ndarray
    errors: np.ndarray
    P: np.ndarray
    nees: np.ndarray
    innovations: np.ndarray
    S: np.ndarray
    nis: np.ndarray
    accepted: np.ndarray
    shared_covariance: bool
    config: dict = field(default_factory=dict)

    def __repr__(self):
        kind = "shared" if self.shared_covariance else "per-run"
        gate = self.config.get("gate")
        return (f"CampaignResult(runs={self.runs}, steps={self.steps}, n={self.n}, m={self.m}, "
                f"covariance={kind}, gate={gate!r}, seed={self.config.get('seed')!r})")

    def summary(self, confidence=0.95, start=0, axes=None):
        """Headline numbers: time-averaged NEES/NIS with their M-run bands and verdicts, and the RMSE.

        ``axes`` restricts the RMSE to some components (e.g. ``sim.POSITION_AXES``); ``start`` skips an
        initial transient. Returns a dict of plain floats/strings (handy for glueing into prose).
        """
        out = {"runs": self.runs, "steps": self.steps}
        for stat in ("nees", "nis"):
            if stat == "nees" and self.nees is None:
                continue
            lo, hi = self.band(stat, confidence)
            out[stat] = self.time_averaged(stat, start)
            out[f"{stat}_band"] = (lo, hi)
            out[f"{stat}_verdict"] = self.verdict(stat, confidence, start)
        if self.errors is not None:
            e = self._axes(axes)[:, start:, :]
            out["rmse"] = float(np.sqrt(np.einsum("mtj,mtj->", e, e) / (e.shape[0] * e.shape[1])))
        out["rejected_fraction"] = float(1.0 - self.accepted.mean())
        return out

    @property
    def runs(self):
        return self.estimates.shape[0]

    @property
    def steps(self):
        return self.estimates.shape[1]

    @property
    def n(self):
        return self.estimates.shape[2]

    @property
    def m(self):
        return self.innovations.shape[2]

    # -- consistency -------------------------------------------------------------------------------
    def average_nees(self):
        """Run-averaged NEES per step, ``mean_i NEES[i, k]``, shape (T,). Honest: ~ chi2(M n)/M."""
        return self.nees.mean(axis=0)

    def average_nis(self):
        """Run-averaged NIS per step over the measurements present, shape (T,) (NaN if none present).

        Rejected measurements are included (their NIS is what the gate saw)."""
        present = np.isfinite(self.nis)
        cnt = present.sum(axis=0)
        tot = np.where(present, self.nis, 0.0).sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)

    def band(self, statistic="nees", confidence=0.95):
        """The chi-square band of an M-run average: ``chi2.ppf([a/2, 1-a/2], M d) / M``, d = n or m."""
        from .consistency import chi2_band
        return chi2_band(self._dof(statistic), runs=self.runs, confidence=confidence)

    def _dof(self, statistic):
        if statistic == "nees":
            return self.n
        if statistic == "nis":
            return self.m
        raise ValueError(f"statistic: expected 'nees' or 'nis', got {statistic!r}")

    def _series(self, statistic):
        return self.average_nees() if statistic == "nees" else self.average_nis()

    def time_averaged(self, statistic="nees", start=0):
        """Mean over steps ``k >= start`` of the run-averaged statistic (a scalar; honest ~ n or m)."""
        self._dof(statistic)
        k0 = check_count(start, "start", minimum=0, maximum=self.steps - 1)
        a = self._series(statistic)[k0:]
        if not np.any(np.isfinite(a)):
            raise ValueError(f"statistic: no {statistic.upper()} values from step {k0} on (every measurement missing)")
        return float(np.nanmean(a))

    def fraction_inside(self, statistic="nees", confidence=0.95, start=0):
        """Fraction of steps whose run-averaged statistic lies inside its M-run band (honest ~ confidence)."""
        lo, hi = self.band(statistic, confidence)
        k0 = check_count(start, "start", minimum=0, maximum=self.steps - 1)
        a = self._series(statistic)[k0:]
        a = a[np.isfinite(a)]
        return float(np.mean((a >= lo) & (a <= hi)))

    def verdict(self, statistic="nees", confidence=0.95, start=0):
        """``'consistent'``, ``'overconfident'`` or ``'underconfident'`` for the time-averaged statistic.

        The time average of the run-averaged NEES (or NIS) is compared with the band of a single step's
        M-run average, ``chi2_band(d, runs=M)``. Averaging over correlated steps only shrinks the spread,
        so this band is conservative (wide): a verdict outside it is decisive.
        """
        from .consistency import consistency_verdict
        return consistency_verdict(self.time_averaged(statistic, start), self._dof(statistic),
                                   self.runs, confidence)

    # -- accuracy --------------------------------------------------------------------------------------
    def _axes(self, axes):
        if axes is None:
            return self.errors
        return self.errors[..., list(axes)]

    def rmse_band(self, percentiles=(5, 50, 95), axes=None):
        """:func:`rmse_band` of the errors restricted to ``axes`` (e.g. ``sim.POSITION_AXES``)."""
        return rmse_band(self._axes(axes), percentiles)

    def squared_error(self, step=-1, axes=None):
        """Per-run squared error norm at one step, shape (M,) (e.g. terminal MSE samples)."""
        e = self._axes(axes)[:, step, :]
        return np.einsum("ij,ij->i", e, e)

    def per_run_rmse(self, axes=None, start=0):
        """Per-run RMSE over steps ``k >= start``: ``sqrt(mean_k |e_k|^2)``, shape (M,)."""
        e = self._axes(axes)[:, start:, :]
        return np.sqrt(np.einsum("mtj,mtj->m", e, e) / e.shape[1])

    def empirical_covariance(self, step, axes=None):
        """Sample covariance of the M error vectors at ``step`` (see :func:`empirical_covariance`)."""
        return empirical_covariance(self._axes(axes)[:, step, :])

    def predicted_covariance(self, step, axes=None):
        """The filter's claimed covariance at ``step``, averaged over runs (shared P: exactly P_k)."""
        P = self.P[0, step] if self.shared_covariance else self.P[:, step].mean(axis=0)
        if axes is not None:
            ix = list(axes)
            P = P[np.ix_(ix, ix)]
        return np.array(P)

    def overlay(self, step, axes=sim.POSITION_AXES):
        """The consistency overlay at one step: the cloud of errors across runs with the filter's
        predicted covariance and the cloud's empirical covariance (default: the two positions).

        Returns a dict: ``errors`` (M, k), ``predicted`` (k, k), ``empirical`` (k, k), ``ratio`` and
        ``sigma_factor`` per axis (see :func:`variance_ratio`), ``nees_average`` at that step.
        """
        emp = self.empirical_covariance(step, axes)
        pred = self.predicted_covariance(step, axes)
        vr = variance_ratio(np.diag(emp), np.diag(pred))
        return {"errors": np.array(self._axes(axes)[:, step, :]), "predicted": pred, "empirical": emp,
                "ratio": vr["ratio"], "sigma_factor": vr["sigma_factor"],
                "nees_average": float(self.nees[:, step].mean())}

    def variance_ratio(self, step, axes=None):
        """:func:`variance_ratio` of empirical vs predicted per-axis variance at ``step``."""
        return variance_ratio(np.diag(self.empirical_covariance(step, axes)),
                              np.diag(self.predicted_covariance(step, axes)))


def _check_noise(Q, name, n, allow_zero):
    """Q: symmetric PSD (zero allowed) when allow_zero, else SPD."""
    A = as_array(Q, name, ndim=2)
    if A.shape != (n, n):
        raise ValueError(f"{name}: expected a {n}x{n} matrix, got shape {A.shape}")
    if allow_zero:
        sim._psd_factor(A, name)
        return A
    return check_covariance(A, name, n=n)[0]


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
    measurements : (M, T, m), NaN rows missing.   F (n, n), H (m, n), Q (n, n) PSD, R (m, m) SPD.
    x0 : (M, n) or (n,) initial prior means;  P0 : (n, n) SPD prior covariance.
    gate : probability in (0, 1) or None.
    truth : (M, T, n), optional; when given, errors and NEES are filled in.

    Returns
    -------
    CampaignResult (truth/errors/nees are None without ``truth``).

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
    Q = _check_noise(Q, "Q", n, allow_zero=True)
    R = _check_noise(R, "R", m, allow_zero=False)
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
    est = np.empty((T, n, M))
    inn = np.empty((T, m, M))
    x = np.array(np.broadcast_to(x0, (n, M)), dtype=float)

    if shared:
        use = present[:, 0]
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
        nis = _whitened_norm2(_expand(_chol(Sseq, "S", axis=1), 1), inn)       # (T, M); NaN where missing
        P_tm, S_tm = Pseq, Sseq
        acc = np.broadcast_to(use[:, None], (T, M)).copy()
    else:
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
            L = _chol(S, "S", axis=0)
            u = _fsub(L, list(y))
            q = nis[k]
            np.multiply(u[0], u[0], out=q)
            for ua in u[1:]:
                q += ua * ua
            ok = present[k] if threshold is None else present[k] & (q <= threshold)
            acc[k] = ok
            every = bool(ok.all())
            okf = None if every else ok.astype(float)
            W = _fsub(L, [PHt[:, a, :] for a in range(m)])           # rows of L^-1 H P, each (n, M)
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

    errors_tm = nees = None
    if X is not None:
        errors_tm = X - est
        if shared:
            nees = _whitened_norm2(_expand(_chol(P_tm, "P", axis=1), 1), errors_tm)
        else:
            nees = _chol_whitened_norm2(P_tm, errors_tm, "P")
    if shared:
        P_out = np.broadcast_to(Pseq[None], (M, T, n, n))
        S_out = np.broadcast_to(Sseq[None], (M, T, m, m))
    else:
        P_out, S_out = P_tm.transpose(3, 0, 1, 2), S_tm.transpose(3, 0, 1, 2)
    run_major = lambda a: None if a is None else a.transpose(2, 0, 1)
    return CampaignResult(truth=run_major(X), estimates=run_major(est), measurements=run_major(Z),
                          errors=run_major(errors_tm), P=P_out, nees=None if nees is None else nees.T,
                          innovations=run_major(inn), S=S_out, nis=nis.T, accepted=acc.T,
                          shared_covariance=shared,
                          config={"F": F, "H": H, "Q_filter": Q, "R_filter": R, "P0": P0, "gate": gate})


# --------------------------------------------------------------------------------------------------
# The campaign
# --------------------------------------------------------------------------------------------------
def run_campaign(runs, steps, seed, *, model=None, dt=None, q_true=None, r_true=None, q_filter=None,
                 r_filter=None, Q_true=None, R_true=None, Q_filter=None, R_filter=None, x0=None,
                 x0_cov=None, init_error_cov=None, P0=None, gate=None, faults=None, truth=None):
    """A seed-controlled Monte Carlo campaign of a linear Kalman filter, batched over runs.

    Scenario (the world): a 2-D constant-velocity target (:func:`lessonkit.sim.constant_velocity`,
    state ``[x, vx, y, vy]``) with true process noise ``Q_true`` and position measurements with true
    noise ``R_true``. Filter (the belief): the same F and H with assumed ``Q_filter``, ``R_filter``.
    The defaults are honest: assumed noise = true noise, ``P0`` = the initial-error covariance.

    What is randomised, per run: the starting state (``x0 ~ N(x0, x0_cov)`` if ``x0_cov`` is given),
    the filter's initial error ``x_true_0 - x_hat_0 ~ N(0, init_error_cov)`` (a distribution you
    specify, never the filter's own P0: sampling from P0 would presume the consistency under test), the
    process noise and the measurement noise.

    Paired seeds: every random draw comes from ``numpy.random.SeedSequence(seed)`` child streams
    (starts, initial errors, process noise, measurement noise, faults) and none depends on the filter's
    settings, so two campaigns with the same seed and different ``q_filter/r_filter/Q_filter/R_filter/
    P0/gate`` see identical truth and measurements: per-seed differences cancel the shared luck.

    Batching: see :func:`batch_filter`; without a gate the covariance sequence is computed once.

    Parameters
    ----------
    runs : int >= 1 (M).  steps : int >= 1 (T).  seed : int >= 0.
    model : object with F, H, Q, R, optional: replaces the CV scenario (then leave dt/q_true/r_true).
    dt : s (default 1.0).  q_true : m^2/s^3 (default 0.1).  r_true : m^2 (default 1.0).
    q_filter, r_filter : the filter's assumed q and r (CV scenario only); default = true values.
    Q_true, R_true, Q_filter, R_filter : full matrices, overriding the scalar forms.
    x0 : (n,) mean starting state (default ``[0, 1, 0, 1]``).  x0_cov : (n, n) spread of starts.
    init_error_cov : (n, n) SPD, initial-error covariance (default ``diag(4, 1, 4, 1)``: 2 m, 1 m/s).
    P0 : (n, n) SPD, the filter's initial covariance (default ``init_error_cov``).
    gate : probability in (0, 1) or None: reject a measurement when ``NIS > chi2.ppf(gate, m)``.
    faults : sequence of dicts of :func:`lessonkit.sim.inject_fault` keyword arguments (``kind``,
        ``start``, ...), applied in order to the measurement stream (``R`` defaults to ``R_true``).
    truth : callable ``truth(rng, runs, steps) -> (runs, steps, n)``, or an array (runs, steps, n) or
        (steps, n), optional: a scenario other than the CV model's own motion, e.g.
        ``lambda rng, M, T: lessonkit.sim.maneuvering_truth(T, 1.0, rng, runs=M)``. The callable gets
        the process-noise stream, so pairing still holds. ``Q_true``/``q_true`` then only set the
        filter's default assumption (no longer "honest": pass ``q_filter``), and ``x0``/``x0_cov`` must
        be left out. A single (steps, n) trajectory for every run evaluates one maneuver, not the filter.

    Returns
    -------
    CampaignResult, with ``config`` holding every setting.

    >>> res = run_campaign(runs=200, steps=50, seed=1)
    >>> res.errors.shape, res.P.shape, res.nis.shape, res.shared_covariance
    ((200, 50, 4), (200, 50, 4, 4), (200, 50), True)
    >>> res.verdict("nees"), res.verdict("nis")
    ('consistent', 'consistent')
    >>> run_campaign(runs=200, steps=50, seed=1, r_filter=0.1).verdict("nees")   # trusts the sensor 10x
    'overconfident'
    """
    spec = _world_spec(runs, steps, seed, model=model, dt=dt, q_true=q_true, r_true=r_true,
                       Q_true=Q_true, R_true=R_true, x0=x0, x0_cov=x0_cov,
                       init_error_cov=init_error_cov, faults=faults, truth=truth)
    fspec = _filter_spec(spec, q_filter=q_filter, r_filter=r_filter, Q_filter=Q_filter,
                         R_filter=R_filter, P0=P0, gate=gate)
    return _filter_world(_simulate(spec), fspec)


_FILTER_KEYS = ("q_filter", "r_filter", "Q_filter", "R_filter", "P0", "gate")


def paired_campaigns(runs, steps, seed, filters, **world):
    """Several filter configurations on one simulated world (same seed: same truth, noise, initial errors).

    The world is simulated once and every filter runs on it, so the results share their truth and
    measurement arrays and every per-seed difference is a paired one.

    Parameters
    ----------
    runs, steps, seed : as for :func:`run_campaign`.
    filters : mapping ``name -> dict`` of filter settings, keys among ``q_filter, r_filter, Q_filter,
        R_filter, P0, gate`` (an empty dict is the honest filter).
    **world : the scenario keyword arguments of :func:`run_campaign` (``dt, q_true, r_true, model,
        Q_true, R_true, x0, x0_cov, init_error_cov, faults, truth``).

    Returns
    -------
    dict ``name -> CampaignResult``

    >>> out = paired_campaigns(100, 40, seed=3, filters={"honest": {}, "trusting": {"r_filter": 0.1}})
    >>> [out[k].verdict() for k in ("honest", "trusting")]
    ['consistent', 'overconfident']
    >>> bool(np.shares_memory(out["honest"].truth, out["trusting"].truth))   # one world, not two
    True
    """
    if not hasattr(filters, "items") or len(filters) == 0:
        raise ValueError("filters: expected a non-empty mapping of name -> filter settings")
    bad = [k for k in world if k in _FILTER_KEYS]
    if bad:
        raise ValueError(f"{bad[0]}: a filter setting; put it in filters, not in the world arguments")
    spec = _world_spec(runs, steps, seed, **world)
    fspecs = {}
    for name, cfg in filters.items():
        if not hasattr(cfg, "items"):
            raise ValueError(f"filters: expected a dict of settings for {name!r}, got {type(cfg).__name__}")
        unknown = [k for k in cfg if k not in _FILTER_KEYS]
        if unknown:
            raise ValueError(f"filters: unknown setting {unknown[0]!r} for {name!r}; use {_FILTER_KEYS}")
        fspecs[name] = _filter_spec(spec, **cfg)
    wsim = _simulate(spec)
    return {name: _filter_world(wsim, f) for name, f in fspecs.items()}


def _world_spec(runs, steps, seed, *, model=None, dt=None, q_true=None, r_true=None, Q_true=None,
                R_true=None, x0=None, x0_cov=None, init_error_cov=None, faults=None, truth=None):
    """Validate the scenario (everything that does not depend on the filter's settings)."""
    M = check_count(runs, "runs", minimum=1)
    T = check_count(steps, "steps", minimum=1)
    seed = check_count(seed, "seed", minimum=0)
    if model is not None:
        for nm, v in (("dt", dt), ("q_true", q_true), ("r_true", r_true)):
            if v is not None:
                raise ValueError(f"{nm}: pass either model or dt/q_true/r_true, not both")
        F, H, Qt, Rt = sim._model_matrices(model)
        cv = model if isinstance(model, sim.CVModel) else None
    else:
        cv = sim.constant_velocity(sim.DEFAULT_DT if dt is None else dt,
                                   sim.DEFAULT_Q if q_true is None else q_true,
                                   sim.DEFAULT_R if r_true is None else r_true)
        F, H, Qt, Rt = cv.F, cv.H, cv.Q, cv.R
    n, m = F.shape[0], H.shape[0]
    Qt = _check_noise(Qt if Q_true is None else Q_true, "Q_true", n, allow_zero=True)
    Rt = _check_noise(Rt if R_true is None else R_true, "R_true", m, allow_zero=False)
    if truth is not None:
        for nm, v in (("x0", x0), ("x0_cov", x0_cov)):
            if v is not None:
                raise ValueError(f"{nm}: the starting state comes from truth; leave {nm} out")
    if x0 is None:
        x0 = np.array([0.0, 1.0, 0.0, 1.0]) if n == 4 else np.zeros(n)
    x0 = as_array(x0, "x0", ndim=1, last_dim=n)
    if init_error_cov is None:
        init_error_cov = np.diag([4.0, 1.0, 4.0, 1.0]) if n == 4 else np.eye(n)
    C0, L0 = check_covariance(init_error_cov, "init_error_cov", n=n)
    if x0_cov is not None:
        _check_noise(x0_cov, "x0_cov", n, allow_zero=True)
    faults = list(faults or ())
    for i, f in enumerate(faults):
        if not isinstance(f, dict) or "kind" not in f or "start" not in f:
            raise ValueError(f"faults: expected dicts with at least 'kind' and 'start', item {i} is {f!r}")
    return dict(M=M, T=T, seed=seed, F=F, H=H, Qt=Qt, Rt=Rt, cv=cv, n=n, m=m, x0=x0, x0_cov=x0_cov,
                C0=C0, L0=L0, faults=faults, truth=truth)


def _filter_spec(spec, *, q_filter=None, r_filter=None, Q_filter=None, R_filter=None, P0=None,
                 gate=None):
    """Validate one filter configuration against a scenario; defaults are the honest settings."""
    n, m, cv = spec["n"], spec["m"], spec["cv"]
    if Q_filter is not None and q_filter is not None:
        raise ValueError("Q_filter: pass either q_filter or Q_filter, not both")
    if R_filter is not None and r_filter is not None:
        raise ValueError("R_filter: pass either r_filter or R_filter, not both")
    if Q_filter is None:
        if q_filter is None:
            Qf = spec["Qt"]
        elif cv is None:
            raise ValueError("q_filter: the scalar form needs the constant-velocity scenario; pass Q_filter")
        else:
            Qf = sim.constant_velocity(cv.dt, check_positive(q_filter, "q_filter", allow_zero=True), 1.0).Q
    else:
        Qf = Q_filter
    Qf = _check_noise(Qf, "Q_filter", n, allow_zero=True)
    if R_filter is None:
        Rf = spec["Rt"] if r_filter is None else check_positive(r_filter, "r_filter") * np.eye(m)
    else:
        Rf = R_filter
    Rf = _check_noise(Rf, "R_filter", m, allow_zero=False)
    P0 = spec["C0"] if P0 is None else check_covariance(P0, "P0", n=n)[0]
    if P0.ndim != 2:
        raise ValueError(f"P0: expected one ({n}, {n}) matrix, got shape {P0.shape}")
    if gate is not None:
        gate = check_probability(gate, "gate")
    return dict(Q=Qf, R=Rf, P0=P0, gate=gate)


def _simulate(spec):
    """Draw the world: truth (T, n, M), measurements (T, m, M), initial estimates (M, n).

    Five independent child streams of SeedSequence(seed): starts, initial errors, process noise,
    measurement noise, faults; none depends on the filter, which is what makes seeds pair."""
    M, T, n, m = spec["M"], spec["T"], spec["n"], spec["m"]
    F, H, Qt, Rt = spec["F"], spec["H"], spec["Qt"], spec["Rt"]
    s_start, s_init, s_proc, s_meas, s_fault = (np.random.default_rng(s)
                                                for s in np.random.SeedSequence(spec["seed"]).spawn(5))
    truth = spec["truth"]
    if truth is None:
        starts = np.broadcast_to(spec["x0"], (M, n))
        if spec["x0_cov"] is not None:
            G0 = sim._psd_factor(np.asarray(spec["x0_cov"], float), "x0_cov")
            starts = starts + s_start.standard_normal((M, n)) @ G0.T
        X = sim._truth_time_major(F, sim._psd_factor(Qt, "Q_true"), T, s_proc,
                                  np.ascontiguousarray(starts.T))
    else:
        Xr = truth(s_proc, M, T) if callable(truth) else truth
        Xr = as_array(Xr, "truth", min_ndim=2)
        if Xr.shape == (T, n):
            Xr = np.broadcast_to(Xr, (M, T, n))
        if Xr.shape != (M, T, n):
            raise ValueError(f"truth: expected shape ({M}, {T}, {n}) or ({T}, {n}), got {Xr.shape}")
        X = np.ascontiguousarray(Xr.transpose(1, 2, 0))
    Lr = np.linalg.cholesky(Rt)
    # z = H x + Lr e, e ~ N(0, I) drawn in one call; formed in place in the draws' buffer, a block of
    # steps at a time (the noise term goes through a small scratch buffer): the same bits as
    # H @ X + Lr @ e, without two full-size temporaries.
    z = s_meas.standard_normal((T, m, M))
    rows = max(1, min(T, _CHUNK // max(M, 1)))
    v = np.empty((rows, m, M))
    for t0 in range(0, T, rows):
        t1 = min(T, t0 + rows)
        vb = np.matmul(Lr, z[t0:t1], out=v[:t1 - t0])
        np.matmul(H, X[t0:t1], out=z[t0:t1])
        z[t0:t1] += vb
    if spec["faults"]:
        zr = z.transpose(2, 0, 1)
        for f in spec["faults"]:
            kw = dict(f)
            if kw["kind"] == "noise_scale":
                kw.setdefault("R", Rt)
            if kw["kind"] in ("noise_scale", "dropout"):
                kw.setdefault("rng", s_fault)
            zr = sim.inject_fault(zr, **kw)
        z = np.ascontiguousarray(zr.transpose(1, 2, 0))
    x_hat0 = X[0].T - s_init.standard_normal((M, n)) @ spec["L0"].T    # truth - estimate ~ N(0, C0)
    return dict(spec=spec, truth=X, z=z, x_hat0=x_hat0)


def _filter_world(world, f):
    spec = world["spec"]
    res = _filter_time_major(world["z"], spec["F"], spec["H"], f["Q"], f["R"],
                             np.ascontiguousarray(world["x_hat0"].T), f["P0"], f["gate"], world["truth"])
    res.config.update({"runs": spec["M"], "steps": spec["T"], "seed": spec["seed"], "Q_true": spec["Qt"],
                       "R_true": spec["Rt"], "init_error_cov": spec["C0"], "x0": spec["x0"],
                       "x0_cov": spec["x0_cov"], "initial_estimates": world["x_hat0"],
                       "faults": list(spec["faults"])})
    if spec["cv"] is not None:
        res.config["dt"] = spec["cv"].dt
    return res


# --------------------------------------------------------------------------------------------------
# Campaign statistics
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RmseBand:
    """Per-step error spread over runs: ``bands[i]`` is the ``percentiles[i]``-th percentile of the error
    norm ``|e_k|`` across runs (T,); ``rmse`` is ``sqrt(mean_runs |e_k|^2)`` (T,)."""

    percentiles: tuple
    bands: np.ndarray
    rmse: np.ndarray

    @property
    def lo(self):
        """The lowest percentile's curve (the band's lower edge), (T,)."""
        return self.bands[int(np.argmin(self.percentiles))]

    @property
    def hi(self):
        """The highest percentile's curve (the band's upper edge), (T,)."""
        return self.bands[int(np.argmax(self.percentiles))]

    @property
    def median(self):
        """The 50th-percentile curve, (T,) (AttributeError when 50 was not computed)."""
        try:
            return self[50]
        except KeyError:
            raise AttributeError("median: the 50th percentile was not computed") from None

    def __getitem__(self, p):
        """``band[50]`` -> the median curve; ``band["rmse"]`` (or "lo", "median", "hi") by name."""
        if isinstance(p, str):
            if p in ("rmse", "lo", "median", "hi", "bands", "percentiles"):
                try:
                    return getattr(self, p)
                except AttributeError as exc:
                    raise KeyError(str(exc)) from None
            raise KeyError(f"{p!r}: expected a computed percentile or one of rmse, lo, median, hi")
        for q, row in zip(self.percentiles, self.bands):
            if q == p:
                return row
        raise KeyError(f"percentile {p!r} not computed; have {self.percentiles}")


def rmse_band(errors, percentiles=(5, 50, 95)):
    """The RMSE-over-time band of a campaign.

    ``norm[i, k] = |e[i, k, :]|``; ``bands[j, k] = percentile_j over runs i of norm[i, k]``;
    ``rmse[k] = sqrt(mean_i norm[i, k]^2)``. Pass only components that share a unit (e.g. positions).

    Parameters
    ----------
    errors : array_like (M, T, n), or (M, T) for a scalar error.
    percentiles : sequence of numbers in [0, 100].

    Returns
    -------
    RmseBand with ``bands`` (len(percentiles), T) and ``rmse`` (T,), in the errors' unit.

    >>> e = np.array([[[3.0, 4.0]], [[0.0, 0.0]]])          # 2 runs, 1 step: norms 5 and 0
    >>> b = rmse_band(e, percentiles=(50,))
    >>> float(b[50][0]), round(float(b.rmse[0]), 4)          # median 2.5, RMSE sqrt(25/2)
    (2.5, 3.5355)
    """
    E = as_array(errors, "errors", min_ndim=2)
    if E.ndim > 3:
        raise ValueError(f"errors: expected shape (M, T, n) or (M, T), got {E.shape}")
    norms = np.abs(E) if E.ndim == 2 else np.sqrt(np.einsum("mtj,mtj->mt", E, E))
    p = as_array(percentiles, "percentiles", ndim=1)
    if np.any((p < 0) | (p > 100)):
        raise ValueError(f"percentiles: expected values in [0, 100], got {p.tolist()}")
    bands = np.percentile(norms, p, axis=0)
    rmse = np.sqrt(np.mean(norms**2, axis=0))
    return RmseBand(percentiles=tuple(np.asarray(percentiles).tolist()), bands=bands, rmse=rmse)


def empirical_covariance(errors_at_t):
    """Unbiased sample covariance of M error vectors: ``C = sum_i (e_i - mean)(e_i - mean)^T / (M - 1)``.

    Parameters
    ----------
    errors_at_t : array_like (M, n), M >= 2: the errors of every run at one step (state units).

    Returns
    -------
    ndarray (n, n), state units squared. Equals ``np.cov(errors_at_t, rowvar=False)``.

    >>> empirical_covariance([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]]).tolist()
    [[0.6666666666666666, 0.0], [0.0, 2.6666666666666665]]
    """
    E = as_array(errors_at_t, "errors_at_t", ndim=2)
    M = E.shape[0]
    if M < 2:
        raise ValueError(f"errors_at_t: expected at least 2 runs (rows) for a sample covariance, got {M}")
    D = E - E.mean(axis=0)
    return D.T @ D / (M - 1)


def _z(confidence):
    c = check_probability(confidence, "confidence")
    return float(stats.norm.ppf(0.5 + c / 2.0))


def mse_confidence_interval(squared_errors, confidence=0.95):
    """Normal-approximation confidence interval on a campaign's MSE, and the RMSE interval it implies.

    ``mse = mean(sq)``, ``s = std(sq, ddof=1)``, ``se = s / sqrt(M)``, ``mse_ci = mse -/+ z se`` with
    ``z = Phi^-1((1 + confidence) / 2)`` (1.96 at 95%). RMSE: ``sqrt(mse)`` and the square roots of the
    endpoints (sqrt is monotone, so coverage carries over; a negative lower end is clipped to 0).

    Parameters
    ----------
    squared_errors : array_like (M,), M >= 2, one squared error per run (units^2).

    Returns
    -------
    dict with ``mse, s, se, mse_ci, rmse, rmse_ci, runs, z``.

    >>> out = mse_confidence_interval([0.15, 0.35] * 25)            # mean 0.25, M = 50
    >>> round(out["mse"], 4), round(out["rmse"], 4)
    (0.25, 0.5)
    """
    sq = as_array(squared_errors, "squared_errors", ndim=1)
    if np.any(sq < 0):
        raise ValueError("squared_errors: expected non-negative values")
    M = sq.shape[0]
    if M < 2:
        raise ValueError(f"squared_errors: expected at least 2 runs, got {M}")
    z = _z(confidence)
    mse = float(sq.mean())
    s = float(sq.std(ddof=1))
    se = s / math.sqrt(M)
    lo, hi = mse - z * se, mse + z * se
    return {"mse": mse, "s": s, "se": se, "mse_ci": (lo, hi), "rmse": math.sqrt(mse),
            "rmse_ci": (math.sqrt(max(lo, 0.0)), math.sqrt(hi)), "runs": M, "z": z}


def runs_for_ci_width(half_width=None, *, s=None, confidence=0.95, current_runs=None, shrink=None):
    """How many runs a campaign needs for a target confidence-interval width.

    Two forms, both from ``half_width = z s / sqrt(M)``:

    * absolute: ``M = ceil((z s / half_width)^2)`` from the across-run standard deviation ``s`` of the
      per-run metric (e.g. of the squared errors) and the target half-width (same unit as the metric);
    * relative: to make the current interval ``shrink`` times narrower, ``M = current_runs * shrink^2``
      (width goes as 1/sqrt(M): halving costs 4x the runs).

    Returns
    -------
    int

    >>> runs_for_ci_width(current_runs=50, shrink=2), runs_for_ci_width(current_runs=50, shrink=4)
    (200, 800)
    >>> runs_for_ci_width(0.02772 / 2, s=0.10)       # halve the lesson's 50-run half-width
    200
    """
    if shrink is not None or current_runs is not None:
        if half_width is not None or s is not None:
            raise ValueError("shrink: pass either (half_width, s) or (current_runs, shrink), not both")
        if current_runs is None or shrink is None:
            raise ValueError("current_runs: the relative form needs both current_runs and shrink")
        M0 = check_count(current_runs, "current_runs", minimum=1)
        f = check_positive(shrink, "shrink")
        need = M0 * f * f
    else:
        if half_width is None or s is None:
            raise ValueError("half_width: pass (half_width, s=...) or (current_runs=..., shrink=...)")
        h = check_positive(half_width, "half_width")
        sd = check_positive(s, "s")
        need = (_z(confidence) * sd / h) ** 2
    # tolerate float round-off of an exact integer (e.g. 200.0000000001 -> 200)
    return max(1, int(math.ceil(need - 1e-6 * max(1.0, need))))


def paired_variance(var_a, var_b, rho):
    """Variance of a per-seed difference ``D = A - B``: ``Var(A) + Var(B) - 2 rho sqrt(Var(A) Var(B))``.

    ``rho = 0`` is the unpaired (independent campaigns) case, ``Var(A) + Var(B)``.

    >>> round(paired_variance(0.01, 0.01, 0.9), 6), round(paired_variance(0.01, 0.01, 0.0), 6)
    (0.002, 0.02)
    """
    va = check_positive(var_a, "var_a", allow_zero=True)
    vb = check_positive(var_b, "var_b", allow_zero=True)
    if isinstance(rho, bool) or not np.isfinite(rho) or not -1.0 <= float(rho) <= 1.0:
        raise ValueError(f"rho: expected a correlation in [-1, 1], got {rho!r}")
    return va + vb - 2.0 * float(rho) * math.sqrt(va * vb)


def paired_difference(a, b, confidence=0.95):
    """Compare two paired campaigns (same seeds) through their per-run metrics.

    ``d_i = a_i - b_i``; ``mean_difference = mean(d)``; ``se_paired = std(d, ddof=1) / sqrt(M)``; the
    interval is ``mean -/+ z se`` (normal approximation). For comparison, the unpaired interval treats
    the two columns as independent campaigns: ``se_unpaired = sqrt((var_a + var_b) / M)``. The sample
    variances satisfy the identity ``var_paired = var_a + var_b - 2 cov_ab`` exactly.

    Parameters
    ----------
    a, b : array_like (M,), M >= 2, the same metric per seed for the two filters.

    Returns
    -------
    dict with ``mean_difference, ci, se_paired, ci_unpaired, se_unpaired, var_a, var_b, cov_ab, rho,
    var_paired, var_unpaired, variance_reduction`` (= var_unpaired / var_paired), ``runs``.

    >>> out = paired_difference([0.50, 0.60, 0.70], [0.45, 0.56, 0.64])
    >>> round(out["mean_difference"], 4), out["ci"][0] > 0, out["ci_unpaired"][0] > 0
    (0.05, True, False)
    """
    A = as_array(a, "a", ndim=1)
    B = as_array(b, "b", ndim=1)
    if A.shape != B.shape:
        raise ValueError(f"b: expected the same number of paired runs as a ({A.shape[0]}), got {B.shape[0]}")
    M = A.shape[0]
    if M < 2:
        raise ValueError(f"a: expected at least 2 paired runs, got {M}")
    z = _z(confidence)
    d = A - B
    C = np.cov(A, B, ddof=1)
    var_a, var_b, cov_ab = float(C[0, 0]), float(C[1, 1]), float(C[0, 1])
    var_d = float(d.var(ddof=1))
    mean = float(d.mean())
    se_p = math.sqrt(var_d / M)
    var_u = var_a + var_b
    se_u = math.sqrt(var_u / M)
    rho = cov_ab / math.sqrt(var_a * var_b) if var_a > 0 and var_b > 0 else float("nan")
    return {"mean_difference": mean, "ci": (mean - z * se_p, mean + z * se_p), "se_paired": se_p,
            "ci_unpaired": (mean - z * se_u, mean + z * se_u), "se_unpaired": se_u,
            "var_a": var_a, "var_b": var_b, "cov_ab": cov_ab, "rho": rho, "var_paired": var_d,
            "var_unpaired": var_u, "variance_reduction": var_u / var_d if var_d > 0 else float("inf"),
            "runs": M}


def variance_ratio(empirical, predicted):
    """Per-axis covariance diagnosis: ``ratio = empirical variance / predicted variance``,
    ``sigma_factor = sqrt(ratio)``.

    A ratio of 4 means the actual spread is twice the claimed sigma on that axis (overconfident: that
    axis's noise model is too optimistic); below 1, underconfident.

    Parameters
    ----------
    empirical, predicted : scalars, (n,) variances, or (n, n) covariances (their diagonals are used);
        same shape, predicted > 0.

    Returns
    -------
    dict with ``ratio`` and ``sigma_factor`` (floats for scalar input, else (n,) arrays).

    >>> out = variance_ratio(0.36, 0.09)
    >>> round(out["ratio"], 6), round(out["sigma_factor"], 6)
    (4.0, 2.0)
    """
    E = as_array(empirical, "empirical")
    P = as_array(predicted, "predicted")
    if E.shape != P.shape:
        raise ValueError(f"predicted: expected the same shape as empirical {E.shape}, got {P.shape}")
    if E.ndim == 2:
        E, P = np.diag(E), np.diag(P)
    elif E.ndim > 2:
        raise ValueError(f"empirical: expected a scalar, (n,) variances or an (n, n) matrix, got {E.shape}")
    if np.any(P <= 0):
        raise ValueError("predicted: expected positive variances")
    if np.any(E < 0):
        raise ValueError("empirical: expected non-negative variances")
    ratio = E / P
    sig = np.sqrt(ratio)
    if ratio.ndim == 0:
        return {"ratio": float(ratio), "sigma_factor": float(sig)}
    return {"ratio": ratio, "sigma_factor": sig}
