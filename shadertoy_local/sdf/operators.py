"""Float64 twins of shadertoy_local/shaders/sdf/operators.glsl: element-wise on arrays of distances."""

from __future__ import annotations

import numpy as np

from shadertoy_local.sdf._common import Array, ArrayLike


def opUnion(d1: ArrayLike, d2: ArrayLike) -> Array:
    """Union of two shapes: min(d1, d2)."""
    return np.minimum(np.asarray(d1, dtype=np.float64), np.asarray(d2, dtype=np.float64))


def opSubtraction(d1: ArrayLike, d2: ArrayLike) -> Array:
    """The shape of d2 with the shape of d1 cut away: max(-d1, d2)."""
    return np.maximum(-np.asarray(d1, dtype=np.float64), np.asarray(d2, dtype=np.float64))


def opIntersection(d1: ArrayLike, d2: ArrayLike) -> Array:
    """Intersection of two shapes: max(d1, d2)."""
    return np.maximum(np.asarray(d1, dtype=np.float64), np.asarray(d2, dtype=np.float64))


def opSmoothUnion(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """Quadratic smooth minimum, iq's current form: min(d1, d2) where |d1 - d2| >= 4k, at most k below it."""
    a = np.asarray(d1, dtype=np.float64)
    b = np.asarray(d2, dtype=np.float64)
    k = 4.0 * k
    h = np.maximum(k - np.abs(a - b), 0.0)
    return np.minimum(a, b) - 0.25 * h * h / max(k, 1e-20)


def opXor(d1: ArrayLike, d2: ArrayLike) -> Array:
    """Either shape but not both: max(min(d1, d2), -max(d1, d2))."""
    a = np.asarray(d1, dtype=np.float64)
    b = np.asarray(d2, dtype=np.float64)
    return np.maximum(np.minimum(a, b), -np.maximum(a, b))


def opSmoothSubtraction(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """Quadratic smooth maximum of -d1 and d2 (d2 minus d1), up to k above opSubtraction (blend zone 4k)."""
    a = -np.asarray(d1, dtype=np.float64)
    b = np.asarray(d2, dtype=np.float64)
    k = 4.0 * k
    h = np.maximum(k - np.abs(a - b), 0.0)
    return np.maximum(a, b) + 0.25 * h * h / max(k, 1e-20)


def opSmoothIntersection(d1: ArrayLike, d2: ArrayLike, k: float) -> Array:
    """Quadratic smooth maximum: max(d1, d2) where |d1 - d2| >= 4k, at most k above it."""
    a = np.asarray(d1, dtype=np.float64)
    b = np.asarray(d2, dtype=np.float64)
    k = 4.0 * k
    h = np.maximum(k - np.abs(a - b), 0.0)
    return np.maximum(a, b) + 0.25 * h * h / max(k, 1e-20)
