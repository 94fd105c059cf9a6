"""Measurement faults injected into a stream: bias, noise scaling, dropouts."""
from __future__ import annotations

import numpy as np

from .._validate import as_array, check_count, check_covariance, check_positive, check_probability, check_rng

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
        rng = check_rng(rng)
        seg += np.sqrt(s * s - 1.0) * (rng.standard_normal(seg.shape) @ L.T)
    else:
        p = check_probability(rate, "rate", open_low=True, open_high=False)
        if p == 1.0:
            seg[...] = np.nan
        else:
            rng = check_rng(rng)
            drop = rng.random(seg.shape[:-1]) < p
            seg[drop] = np.nan
    return out
