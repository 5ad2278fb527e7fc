"""Float64 twins of the point transforms in shadertoy_local/shaders/sdf/ (elongate, revolution_extrusion, symmetry,
repetition,
deform, scale): each takes points p of shape (N, 3) and returns the point (N, 3) at which to evaluate a primitive
(opElongateExact: (N, 4), the point and the inside term w; opRevolution: (N, 2), a point for a 2D primitive).

Example, a box twisted about y and twice as big:
    >>> import numpy as np
    >>> from shadertoy_local.sdf import opScaleDistance, opScalePoint, opTwist, sdBox
    >>> p = np.array([[0.0, 0.0, 3.0]])
    >>> opScaleDistance(sdBox(opTwist(opScalePoint(p, 2.0), 0.5), (1.0, 1.0, 1.0)), 2.0)
    array([1.])
"""

from __future__ import annotations

import numpy as np

from shadertoy_local.sdf._common import Array, ArrayLike, Vec, points, vec


def opElongate(p: ArrayLike, h: Vec) -> Array:
    """Cheap elongation: evaluate a primitive at p - clamp(p, -h, h) (exact outside for symmetric primitives)."""
    q = points(p, 3)
    hh = vec(h, 3)
    return q - np.clip(q, -hh, hh)


def opElongateExact(p: ArrayLike, h: Vec) -> Array:
    """Elongation with an inside term: returns e (N, 4); the distance is sd(e[:, :3]) + e[:, 3]."""
    q = points(p, 3)
    hh = vec(h, 3)
    w = np.minimum(np.max(np.abs(q) - hh, axis=1), 0.0)
    return np.concatenate([q - np.clip(q, -hh, hh), w[:, None]], axis=1)


def opRevolution(p: ArrayLike, o: float) -> Array:
    """The 2D point (distance from the y axis - o, y) at which a 2D sdf revolved around y is evaluated."""
    q = points(p, 3)
    return np.stack([np.hypot(q[:, 0], q[:, 2]) - o, q[:, 1]], axis=1)


def opSymX(p: ArrayLike) -> Array:
    """Mirror across x = 0: (|x|, y, z)."""
    q = points(p, 3).copy()
    q[:, 0] = np.abs(q[:, 0])
    return q


def opSymXZ(p: ArrayLike) -> Array:
    """Mirror across x = 0 and z = 0: (|x|, y, |z|)."""
    q = points(p, 3).copy()
    q[:, [0, 2]] = np.abs(q[:, [0, 2]])
    return q


def _positive(name: str, value: float | Array) -> None:
    if not np.all(np.asarray(value) > 0.0):
        raise ValueError(f"{name} must be positive, got {value!r}")


def opRepetition(p: ArrayLike, s: Vec) -> Array:
    """Infinite repetition with cells of size s (> 0): p - s * round(p / s)."""
    q = points(p, 3)
    ss = vec(s, 3)
    _positive("the cell size s", ss)
    return q - ss * np.round(q / ss)


def opLimitedRepetition(p: ArrayLike, s: float, l: Vec) -> Array:  # noqa: E741 (iq's name)
    """Repetition in cubes of size s, cell indices clamped to -l..l (2l + 1 copies per axis for whole l)."""
    q = points(p, 3)
    ll = vec(l, 3)
    _positive("the cell size s", s)
    if not np.all(ll >= 0.0):
        raise ValueError(f"the cell counts l must be >= 0, got {l!r}")
    return q - s * np.clip(np.round(q / s), -ll, ll)


def opTwist(p: ArrayLike, k: float) -> Array:
    """p turned about +y by the angle k * y (not Lipschitz-1: see shadertoy_local/shaders/sdf/deform.glsl)."""
    q = points(p, 3)
    c, s = np.cos(k * q[:, 1]), np.sin(k * q[:, 1])
    return np.stack([c * q[:, 0] + s * q[:, 2], q[:, 1], c * q[:, 2] - s * q[:, 0]], axis=1)


def opCheapBend(p: ArrayLike, k: float) -> Array:
    """The xy plane turned by the angle k * x (not Lipschitz-1: see shadertoy_local/shaders/sdf/deform.glsl)."""
    q = points(p, 3)
    c, s = np.cos(k * q[:, 0]), np.sin(k * q[:, 0])
    return np.stack([c * q[:, 0] + s * q[:, 1], c * q[:, 1] - s * q[:, 0], q[:, 2]], axis=1)


def opScalePoint(p: ArrayLike, s: float) -> Array:
    """The point p / s for a primitive scaled by s > 0; pass its distance through opScaleDistance(d, s)."""
    _positive("the scale s", s)
    return points(p, 3) / s


def opScaleDistance(d: ArrayLike, s: float) -> Array:
    """A distance measured in the scaled space, back in scene units: d * s (s > 0)."""
    _positive("the scale s", s)
    return np.asarray(d, dtype=np.float64) * s


def twist_lipschitz(k: float, r: float) -> float:
    """opTwist's Lipschitz constant within distance r of the y axis: (a + sqrt(a^2 + 4)) / 2 with a = |k| r."""
    a = abs(k) * r
    return 0.5 * (a + float(np.sqrt(a * a + 4.0)))


def bend_lipschitz(k: float, x: float, y: float) -> float:
    """opCheapBend's Lipschitz constant over |x| <= X, |y| <= Y: the largest singular value of its Jacobian."""
    a = 1.0 + abs(k) * y
    b = abs(k) * x
    t = a * a + b * b + 1.0
    return float(np.sqrt(0.5 * (t + np.sqrt(t * t - 4.0 * a * a))))

