"""Input validation shared by every public lessonkit function.

Every check raises ``ValueError`` whose message starts with the argument's name and says what was
expected, e.g. ``"P: expected a symmetric matrix, got max |P - P^T| = 0.3"``. Nothing is coerced into a
silently wrong answer: integer-valued floats are accepted where counts are expected, but 2.5 runs is an
error, and NaN/inf never pass.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = [
    "as_array",
    "as_points",
    "check_alignment",
    "check_covariance",
    "check_model",
    "check_noise",
    "check_psd",
    "psd_factor",
    "two_sided_z",
    "check_count",
    "check_probability",
    "check_positive",
    "check_same_shape",
]


def as_array(x, name, *, min_ndim=0, ndim=None, last_dim=None, finite=True, allow_empty=False):
    """Return ``x`` as a float ndarray after checking it.

    ndim: exact number of dimensions, or None. min_ndim: minimum number of dimensions.
    last_dim: required length of the trailing axis, or None.
    """
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected an array of real numbers, got {type(x).__name__} ({exc})") from None
    if np.iscomplexobj(a):  # pragma: no cover - asarray(float) already rejects complex
        raise ValueError(f"{name}: expected real numbers, got complex values")
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name}: expected a {ndim}-D array, got shape {a.shape}")
    if a.ndim < min_ndim:
        raise ValueError(f"{name}: expected at least {min_ndim} dimension(s), got shape {a.shape}")
    if last_dim is not None and (a.ndim == 0 or a.shape[-1] != last_dim):
        raise ValueError(f"{name}: expected trailing axis of length {last_dim}, got shape {a.shape}")
    if not allow_empty and a.size == 0:
        raise ValueError(f"{name}: expected a non-empty array, got shape {a.shape}")
    if finite and not np.all(np.isfinite(a)):
        bad = int(np.size(a) - np.count_nonzero(np.isfinite(a)))
        raise ValueError(f"{name}: expected finite values, found {bad} NaN/inf entr{'y' if bad == 1 else 'ies'}")
    return a


def check_covariance(P, name, *, n=None, rtol=1e-9, atol=1e-12):
    """Check a (batch of) covariance matrices: shape (..., n, n), finite, symmetric, positive definite.

    Returns ``(P_array, cholesky_factor)`` so callers can reuse the factorisation.
    """
    a = as_array(P, name, min_ndim=2)
    if a.shape[-1] != a.shape[-2]:
        raise ValueError(f"{name}: expected square matrices (..., n, n), got shape {a.shape}")
    if n is not None and a.shape[-1] != n:
        raise ValueError(f"{name}: expected matrices of size {n}x{n} to match the vector, got shape {a.shape}")
    asym = np.abs(a - np.swapaxes(a, -1, -2))
    scale = np.maximum(np.abs(a), np.abs(np.swapaxes(a, -1, -2)))
    if np.any(asym > atol + rtol * scale):
        raise ValueError(f"{name}: expected a symmetric matrix, got max |{name} - {name}^T| = {asym.max():.3g}")
    try:
        L = np.linalg.cholesky(a)
    except np.linalg.LinAlgError:
        w = np.linalg.eigvalsh(a).min()
        raise ValueError(f"{name}: expected a positive definite matrix, smallest eigenvalue is {w:.3g}") from None
    return a, L


def check_rng(rng, name="rng"):
    """``rng`` itself when it is a ``numpy.random.Generator``; else ValueError naming the argument."""
    if isinstance(rng, np.random.Generator):
        return rng
    raise ValueError(f"{name}: expected a numpy.random.Generator (e.g. np.random.default_rng(0)), "
                     f"got {type(rng).__name__}")


def check_count(k, name, *, minimum=0, maximum=None):
    """Check an integer count (Python/numpy int, or an integer-valued float) in [minimum, maximum]."""
    if isinstance(k, bool) or not isinstance(k, numbers.Real):
        raise ValueError(f"{name}: expected an integer, got {type(k).__name__}")
    if isinstance(k, numbers.Integral):
        pass
    elif not math.isfinite(k) or float(k) != int(k):
        raise ValueError(f"{name}: expected an integer, got {k!r}")
    k = int(k)
    if k < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {k}")
    if maximum is not None and k > maximum:
        raise ValueError(f"{name}: expected an integer <= {maximum}, got {k}")
    return k


def check_probability(p, name, *, open_low=True, open_high=True):
    """Check a scalar probability; by default strictly inside (0, 1)."""
    if isinstance(p, bool) or not isinstance(p, numbers.Real) or not np.isfinite(p):
        raise ValueError(f"{name}: expected a finite real number, got {p!r}")
    p = float(p)
    lo_ok = p > 0 if open_low else p >= 0
    hi_ok = p < 1 if open_high else p <= 1
    if not (lo_ok and hi_ok):
        lo = "(0" if open_low else "[0"
        hi = "1)" if open_high else "1]"
        raise ValueError(f"{name}: expected a value in {lo}, {hi}, got {p}")
    return p


def check_positive(x, name, *, allow_zero=False):
    """Check a finite scalar > 0 (or >= 0 with allow_zero)."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not np.isfinite(x):
        raise ValueError(f"{name}: expected a finite real number, got {x!r}")
    x = float(x)
    if x < 0 or (x == 0 and not allow_zero):
        raise ValueError(f"{name}: expected a value {'>=' if allow_zero else '>'} 0, got {x}")
    return x


def check_same_shape(a, b, name_a, name_b):
    """Raise when two arrays differ in shape."""
    if a.shape != b.shape:
        raise ValueError(f"{name_b}: expected the same shape as {name_a} {a.shape}, got {b.shape}")


def _check_symmetric(a, name):
    if not np.allclose(a, np.swapaxes(a, -1, -2), rtol=1e-9, atol=1e-12):
        raise ValueError(f"{name}: expected a symmetric matrix")


def _check_eigenvalues(w, name, rtol=1e-12):
    """Positive semi-definite up to round-off: no eigenvalue below -rtol x the largest (or 1)."""
    scale = max(1.0, float(np.abs(w).max()))
    if np.any(w < -rtol * scale):
        raise ValueError(f"{name}: expected a positive semi-definite matrix, smallest eigenvalue {w.min():.3g}")


def check_psd(A, name, n, rtol=1e-9):
    """Check a (batch of) symmetric positive *semi*-definite matrices of shape (..., n, n); return it.

    ``rtol``: how negative an eigenvalue may be, relative to the largest, and still count as round-off."""
    a = as_array(A, name, min_ndim=2)
    if a.shape[-2:] != (n, n):
        raise ValueError(f"{name}: expected matrices of shape (..., {n}, {n}), got shape {a.shape}")
    _check_symmetric(a, name)
    _check_eigenvalues(np.linalg.eigvalsh(a), name, rtol)
    return a


def psd_factor(Q, name):
    """A factor ``G`` with ``G G^T = Q`` for a symmetric positive *semi*-definite Q (q = 0 allowed)."""
    Q = as_array(Q, name, ndim=2)
    if Q.shape[0] != Q.shape[1]:
        raise ValueError(f"{name}: expected a square matrix, got shape {Q.shape}")
    if not np.any(Q):
        return np.zeros_like(Q)
    _check_symmetric(Q, name)
    try:
        return np.linalg.cholesky(Q)
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh(Q)
        _check_eigenvalues(w, name)
        return V * np.sqrt(np.clip(w, 0.0, None))


def check_noise(Q, name, n, allow_zero):
    """A noise covariance: one symmetric (n, n) matrix, PSD (zero allowed) when ``allow_zero``, else SPD."""
    A = as_array(Q, name, ndim=2)
    if A.shape != (n, n):
        raise ValueError(f"{name}: expected a {n}x{n} matrix, got shape {A.shape}")
    if allow_zero:
        psd_factor(A, name)
        return A
    return check_covariance(A, name, n=n)[0]


def check_model(model, name="model"):
    """``(F, H, Q, R)`` of a model-like object (attributes F, H, Q, R), as float arrays of matching sizes."""
    try:
        F = as_array(model.F, f"{name}.F", ndim=2)
        H = as_array(model.H, f"{name}.H", ndim=2)
        Q = as_array(model.Q, f"{name}.Q", ndim=2)
        R = as_array(model.R, f"{name}.R", ndim=2)
    except AttributeError:
        raise ValueError(f"{name}: expected a model with F, H, Q, R (e.g. constant_velocity()), "
                         f"got {type(model).__name__}") from None
    n = F.shape[0]
    if F.shape != (n, n):
        raise ValueError(f"{name}.F: expected a square matrix, got shape {F.shape}")
    if H.shape[1] != n:
        raise ValueError(f"{name}.H: expected shape (m, {n}), got {H.shape}")
    return F, H, Q, R


def two_sided_z(confidence, name="confidence"):
    """The two-sided standard-normal quantile ``z`` with ``P(|Z| <= z) = confidence`` (1.96 for 0.95)."""
    from scipy import stats

    c = check_probability(confidence, name)
    return float(stats.norm.ppf(0.5 + c / 2.0))


def as_points(x, name, *, min_points=1):
    """Return ``x`` as an (N, d) float array of points with d in {2, 3} and N >= min_points."""
    a = as_array(x, name, ndim=2)
    if a.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected points as rows of 2 or 3 coordinates (N, 2) or (N, 3), got shape {a.shape}")
    if a.shape[0] < min_points:
        raise ValueError(f"{name}: expected at least {min_points} points, got {a.shape[0]}")
    return a


ALIGNMENTS = (None, "first", "se", "sim")


def check_alignment(align, name="align"):
    """A trajectory alignment: None (as given), 'first' (anchored at the first pose), 'se' (least-squares
    rotation + translation) or 'sim' (+ scale)."""
    if not (align is None or (isinstance(align, str) and align in ALIGNMENTS)):
        raise ValueError(f"{name}: expected one of None, 'first', 'se', 'sim', got {align!r}")
    return align
