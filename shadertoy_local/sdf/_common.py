"""Array helpers shared by the float64 twins of shadertoy_local/shaders/sdf/."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

Array: TypeAlias = npt.NDArray[np.float64]
ArrayLike: TypeAlias = npt.ArrayLike
Vec: TypeAlias = Sequence[float] | npt.NDArray[np.floating]


def points(p: ArrayLike, dim: int) -> Array:
    """p as a float64 (N, dim) array; raises ValueError naming the shape otherwise."""
    arr = np.asarray(p, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise ValueError(f"expected points of shape (N, {dim}), got shape {arr.shape!r}")
    return arr


def vec(v: Vec, dim: int) -> Array:
    """A parameter vector as float64 of shape (dim,); raises ValueError otherwise."""
    arr = np.asarray(v, dtype=np.float64)
    if arr.shape != (dim,):
        raise ValueError(f"expected a vector of {dim} numbers, got {v!r}")
    return arr


def last_axis(a: ArrayLike, n: int, what: str) -> Array:
    """a as float64 with n numbers on the last axis (any leading shape, e.g. one vector or a grid of them);
    raises ValueError naming `what` and the shape otherwise."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ValueError(f"expected {what} with {n} numbers on the last axis, got shape {arr.shape!r}")
    return arr


def length(v: Array) -> Array:
    """Euclidean length along the last axis."""
    return np.sqrt(np.sum(v * v, axis=-1))


def box_excess(q: Array) -> Array:
    """Exact box distance from per-axis excess q (N, k): outside length plus inside max."""
    return length(np.maximum(q, 0.0)) + np.minimum(np.max(q, axis=-1), 0.0)


def segment(p: Array, a: Array, b: Array) -> Array:
    """Distance from points p (N, k) to the segment a-b (any dimension k)."""
    ap = p - a
    ab = b - a
    t = np.clip(ap @ ab / max(float(ab @ ab), 1e-20), 0.0, 1.0)
    return length(ap - t[:, None] * ab)
