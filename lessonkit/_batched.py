"""Batched small-matrix kernels shared by the campaign machinery (internal).

Matrices here are 2x2 or 4x4 over thousands of runs: an elementwise Cholesky over the batch is several
times faster than a LAPACK call per matrix. Also the time-major truth recursion that both
:func:`lessonkit.sim.simulate_truth` and :func:`lessonkit.run_campaign` draw their worlds with.
"""
from __future__ import annotations

import numpy as np

def chol(A, name="matrix", axis=0):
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


def fsub(L, b):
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


def expand(L, extra):
    """Append ``extra`` trailing singleton axes to every entry of a nested Cholesky list."""
    idx = (Ellipsis,) + (None,) * extra
    return [[None if v is None else v[idx] for v in row] for row in L]


CHUNK = 1 << 14     # elements per component in one block of whitened_norm2 (128 kB: stays in cache)


def whitened_norm2(L, V):
    """``v^T A^-1 v`` for time-major vectors V (T, k, M), given A's Cholesky list L (entries broadcast
    with V[:, 0, :]).

    The forward substitution ``L u = v`` and the sum of squares ``|u|^2`` of :func:`fsub`, done in
    blocks of time steps into preallocated buffers (``out=``), so the temporaries stay in cache instead
    of streaming the whole (T, M) batch through memory once per operation. Same operations in the same
    order as ``fsub`` (hence the same bits); exactly-zero entries of L are skipped the same way, and an
    entry that is one number over a whole block (a shared covariance past its fixed point) is applied
    as a scalar rather than broadcast row by row."""
    T, k = V.shape[0], V.shape[1]
    rest = V.shape[2:]
    out = np.empty((T,) + rest)
    width = int(np.prod(rest, dtype=np.int64)) if rest else 1
    rows = max(1, min(T, CHUNK // max(width, 1)))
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


def chol_whitened_norm2(A, V, name):
    """``v^T A^-1 v`` for per-run matrices A (T, k, k, M) and vectors V (T, k, M), shape (T, M).

    :func:`chol` and :func:`whitened_norm2` applied a block of time steps at a time, so the factor's
    k (k + 1) / 2 entries exist only for one cache-sized block, never as full (T, M) arrays. The same
    operations per element as factoring everything first (V must be finite: an exactly-zero factor
    entry is skipped per block)."""
    T, M = V.shape[0], V.shape[2]
    rows = max(1, min(T, CHUNK // max(M, 1)))
    out = np.empty((T, M))
    for t0 in range(0, T, rows):
        t1 = min(T, t0 + rows)
        out[t0:t1] = whitened_norm2(chol(A[t0:t1], name, axis=1), V[t0:t1])
    return out




def truth_time_major(F, G, T, rng, starts):
    """Core of :func:`simulate_truth` in time-major layout: returns (T, n, M) from starts (n, M).

    Draws ``rng.standard_normal((T - 1, n, M))`` (for M = 1 the same numbers as ``(T - 1, n)``)."""
    n, M = starts.shape
    out = np.empty((T, n, M))
    out[0] = starts
    if T > 1:
        # The normals are drawn straight into rows 1.. of the output (a contiguous (T - 1, n, M) block:
        # the same numbers as standard_normal((T - 1, n, M))), then each row k holding e_{k-1} becomes
        # x_k = F x_{k-1} + G e_{k-1}: no separate noise buffer, and the same arithmetic (so the same
        # bits) as computing w = G e for all steps first.
        rng.standard_normal(out=out[1:])
        if M >= 128:
            # wide batches: the step's G e is formed while e_{k-1} is still in cache
            ge = np.empty((n, M))
            for k in range(1, T):
                np.matmul(G, out[k], out=ge)
                np.matmul(F, out[k - 1], out=out[k])
                out[k] += ge
        else:
            # narrow batches (e.g. a single run): per-call overhead dominates, so scale all steps at once
            # (numpy buffers the overlapping in-place product)
            np.matmul(G, out[1:], out=out[1:])
            fx = np.empty((n, M))
            for k in range(1, T):
                np.matmul(F, out[k - 1], out=fx)
                out[k] += fx
    return out
