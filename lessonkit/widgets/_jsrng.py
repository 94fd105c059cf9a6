"""A Python mirror of the widgets' seeded random numbers (``makeRng`` in ``static/lessonkit_core.js``).

Widgets draw their noise in the browser; when the Python side must show or check the *same* draws (a
fallback figure of exactly what the widget shows, a Node fixture of the exact series), it uses this
port: mulberry32 for uniforms on [0, 1) and Box-Muller (both values kept, cosine first) for normals.
All integer arithmetic is modulo 2**32, as JavaScript's ``Math.imul``, ``^`` and ``>>>`` do.
``tests/js/anatomy.test.mjs`` checks that the two languages give the same stream (to a few ulp: the
two ``log``/``sin``/``cos`` implementations may round differently in the last bit).

>>> rng = JsRng(42)
>>> 0.0 <= rng.uniform() < 1.0
True
>>> len(JsRng(1).normals(3))
3
"""
from __future__ import annotations

import math

import numpy as np

_M32 = 0xFFFFFFFF


def _imul(a: int, b: int) -> int:
    return (a * b) & _M32


class JsRng:
    """``makeRng(seed)``: ``uniform()`` in [0, 1), ``normal()`` standard normal, ``normals(n)`` an array."""

    def __init__(self, seed: int):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise ValueError(f"seed: expected an integer, got {seed!r}")
        self._a = int(seed) & _M32
        self._spare = None

    def uniform(self) -> float:
        self._a = (self._a + 0x6D2B79F5) & _M32
        t = self._a
        t = _imul(t ^ (t >> 15), t | 1)
        t ^= (t + _imul(t ^ (t >> 7), t | 61)) & _M32
        return ((t ^ (t >> 14)) & _M32) / 4294967296.0

    def normal(self) -> float:
        if self._spare is not None:
            s, self._spare = self._spare, None
            return s
        u1 = self.uniform()
        while u1 <= 0:
            u1 = self.uniform()
        r = math.sqrt(-2.0 * math.log(u1))
        th = 2.0 * math.pi * self.uniform()
        self._spare = r * math.sin(th)
        return r * math.cos(th)

    def normals(self, n: int) -> np.ndarray:
        return np.array([self.normal() for _ in range(int(n))], dtype=float)
