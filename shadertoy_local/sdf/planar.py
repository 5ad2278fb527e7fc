"""Float64 twins of shadertoy_local/shaders/sdf/2d.glsl: points p of shape (N, 2), results of shape (N,)."""

from __future__ import annotations

import numpy as np

from shadertoy_local.sdf._common import Array, ArrayLike, Vec, box_excess, length, points, segment, vec


def sdCircle(p: ArrayLike, r: float) -> Array:
    """Circle of radius r at the origin (exact)."""
    return length(points(p, 2)) - r


def sdBox2D(p: ArrayLike, b: Vec) -> Array:
    """Axis-aligned rectangle of half size b (exact)."""
    return box_excess(np.abs(points(p, 2)) - vec(b, 2))


def sdSegment(p: ArrayLike, a: Vec, b: Vec) -> Array:
    """Unsigned distance to the segment from a to b (exact)."""
    return segment(points(p, 2), vec(a, 2), vec(b, 2))
