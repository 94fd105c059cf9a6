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
    "check_covariance",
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
