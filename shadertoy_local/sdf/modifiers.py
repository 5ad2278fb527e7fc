"""Float64 twins of the distance modifiers in shadertoy_local/shaders/sdf/ (round_onion, revolution_extrusion's
opExtrusion,
deform's opDisplace, material): element-wise on arrays of distances; material values are (N, 2) arrays of
(distance, material id) rows, like GLSL's vec2.

Example, a rounded box of outer half size 1.2 and the smooth union's blend weight:
    >>> import numpy as np
    >>> from shadertoy_local.sdf import opRound, opSmoothUnionBlend, sdBox
    >>> opRound(sdBox(np.array([[2.0, 0.0, 0.0]]), (1.0, 1.0, 1.0)), 0.2)
    array([0.8])
    >>> opSmoothUnionBlend(0.1, 0.3, 0.1)
    array([0.075, 0.25 ])
"""

from __future__ import annotations

import numpy as np

from shadertoy_local.sdf._common import Array, ArrayLike, points
from shadertoy_local.sdf.operators import opSmoothIntersection, opSmoothSubtraction, opSmoothUnion


def _dist(d: ArrayLike) -> Array:
    return np.asarray(d, dtype=np.float64)


def opRound(d: ArrayLike, r: float) -> Array:
    """The shape grown by r, edges rounded: d - r."""
    return _dist(d) - r


def opOnion(d: ArrayLike, t: float) -> Array:
    """A shell of thickness 2t around d's surface: |d| - t."""
    return np.abs(_dist(d)) - t


def opExtrusion(p: ArrayLike, d2: ArrayLike, h: float) -> Array:
    """A 2D distance d2 (of p's xy) extruded along z to half length h."""
    q = points(p, 3)
    w = np.stack(np.broadcast_arrays(_dist(d2), np.abs(q[:, 2]) - h), axis=1)
    return np.minimum(np.max(w, axis=1), 0.0) + np.hypot(*np.maximum(w, 0.0).T)


def opDisplace(d: ArrayLike, p: ArrayLike, amp: float, freq: float) -> Array:
    """d plus ripples amp * sin(freq x) sin(freq y) sin(freq z) (Lipschitz constant 1 + |amp| freq)."""
    q = points(p, 3)
    return _dist(d) + amp * np.prod(np.sin(freq * q), axis=1)


def opUnionMat(a: ArrayLike, b: ArrayLike) -> Array:
    """Union of (distance, id) rows: the nearer row (a on a tie)."""
    x, y = points(a, 2), points(b, 2)
    return np.where((x[:, 0] <= y[:, 0])[:, None], x, y)


def opSubtractionMat(a: ArrayLike, b: ArrayLike) -> Array:
    """b with a cut away: (-a distance, a's id) where the cut's wall wins, else b."""
    x, y = points(a, 2), points(b, 2)
    cut = np.stack([-x[:, 0], x[:, 1]], axis=1)
    return np.where((-x[:, 0] >= y[:, 0])[:, None], cut, y)


def opIntersectionMat(a: ArrayLike, b: ArrayLike) -> Array:
    """Intersection of (distance, id) rows: the farther row (a on a tie)."""
    x, y = points(a, 2), points(b, 2)
    return np.where((x[:, 0] >= y[:, 0])[:, None], x, y)


def _weight(excess: Array, k: float) -> Array:
    """Blend weight 0.5 + 0.5 * excess / (4k), clamped to 0..1 (operators.glsl's k *= 4)."""
    return np.clip(0.5 + 0.5 * excess / max(4.0 * k, 1e-20), 0.0, 1.0)


def opSmoothUnionBlend(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """(opSmoothUnion(d1, d2, k), weight of d2): the weight is the distance's derivative with respect to d2."""
    a, b = _dist(d1), _dist(d2)
    return np.stack(np.broadcast_arrays(opSmoothUnion(a, b, k), _weight(a - b, k)), axis=-1)


def opSmoothSubtractionBlend(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """(opSmoothSubtraction(d1, d2, k), weight of d2, the shape cut into)."""
    a, b = _dist(d1), _dist(d2)
    return np.stack(np.broadcast_arrays(opSmoothSubtraction(a, b, k), _weight(a + b, k)), axis=-1)


def opSmoothIntersectionBlend(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """(opSmoothIntersection(d1, d2, k), weight of d2)."""
    a, b = _dist(d1), _dist(d2)
    return np.stack(np.broadcast_arrays(opSmoothIntersection(a, b, k), _weight(b - a, k)), axis=-1)


def opSmoothUnionMat(a: ArrayLike, b: ArrayLike, k: float) -> Array:
    """Smooth union of (distance, id) rows: the blended distance and the id of the heavier shape (a on a tie)."""
    x, y = points(a, 2), points(b, 2)
    dw = opSmoothUnionBlend(x[:, 0], y[:, 0], k)
    return np.stack([dw[:, 0], np.where(dw[:, 1] <= 0.5, x[:, 1], y[:, 1])], axis=1)
