"""The constant-velocity state's order and its conversion to the widgets' JavaScript order."""
from __future__ import annotations

import numpy as np

#: names of the constant-velocity state's entries, in lessonkit's order (one position-velocity block per
#: axis). The widgets' JS core orders the same state ``x, y, vx, vy`` (its ``STATE_ORDER``); convert
#: only with :func:`to_js_order` / :func:`from_js_order`.
STATE_ORDER = ("x", "vx", "y", "vy")
#: indices of the position entries ``(x, y)`` in :data:`STATE_ORDER`
POSITION_AXES = (STATE_ORDER.index("x"), STATE_ORDER.index("y"))
#: indices of the velocity entries ``(vx, vy)`` in :data:`STATE_ORDER`
VELOCITY_AXES = (STATE_ORDER.index("vx"), STATE_ORDER.index("vy"))
#: the JS core's order of the same state (mirrors ``STATE_ORDER`` in ``widgets/static/lessonkit_core.js``)
JS_STATE_ORDER = ("x", "y", "vx", "vy")
_TO_JS = [STATE_ORDER.index(name) for name in JS_STATE_ORDER]
_FROM_JS = [JS_STATE_ORDER.index(name) for name in STATE_ORDER]


def to_js_order(a, axis=-1):
    """Reorder a state vector (or a covariance, with ``axis=(-2, -1)``) from :data:`STATE_ORDER` to the JS core's.

    >>> to_js_order([1, 2, 3, 4])      # [x, vx, y, vy] -> [x, y, vx, vy]
    array([1, 3, 2, 4])
    """
    return _permute(a, _TO_JS, axis)


def from_js_order(a, axis=-1):
    """Inverse of :func:`to_js_order`.

    >>> from_js_order([1, 3, 2, 4])
    array([1, 2, 3, 4])
    """
    return _permute(a, _FROM_JS, axis)


def _permute(a, order, axis):
    a = np.asarray(a)
    for ax in (axis if isinstance(axis, tuple) else (axis,)):
        if a.ndim == 0 or a.shape[ax] != len(order):
            raise ValueError(f"a: expected length {len(order)} along axis {ax} (a constant-velocity state), "
                             f"got shape {a.shape}")
        a = np.take(a, order, axis=ax)
    return a
