"""The accuracy metrics of raymarching.md section 3, defined once: per-pixel test data against a reference.

Conventions: `hit` arrays are bool, `t` arrays hold distances along the ray (anything where there is no hit),
normals are unit vectors in (..., 3) arrays, and `footprint` is the width of a pixel at the reference distance
(t * pixel angle, see pixel_angle). Percentages are of all pixels.
"""

from __future__ import annotations

import numpy as np


def pixel_angle(focal: float, height: int) -> float:
    """Angle one pixel subtends at the image centre for rays normalize(vec3(uv, focal)), uv in [-1, 1] vertically."""
    return 2.0 / (focal * height)


def holes_pct(hit: np.ndarray, ref_hit: np.ndarray) -> float:
    """Pixels the reference hits and the test misses, in percent."""
    return 100.0 * float(np.count_nonzero(ref_hit & ~hit)) / hit.size


def false_hits_pct(hit: np.ndarray, ref_hit: np.ndarray, clearance: np.ndarray | None = None,
                   footprint: np.ndarray | None = None) -> float:
    """Pixels the test hits and the reference misses, in percent; with `clearance` (how far the reference ray
    passes from the surface) and `footprint`, only those that miss by more than one footprint."""
    false = hit & ~ref_hit
    if clearance is not None and footprint is not None:
        false &= clearance > footprint
    return 100.0 * float(np.count_nonzero(false)) / hit.size


def depth_error_px(t: np.ndarray, t_ref: np.ndarray, footprint: np.ndarray, both: np.ndarray) -> np.ndarray:
    """|t - t_ref| in pixel footprints, where both hit."""
    return np.abs(t[both] - t_ref[both]) / footprint[both]


def normal_error_deg(n: np.ndarray, n_ref: np.ndarray, both: np.ndarray) -> np.ndarray:
    """Angle between test and reference normals in degrees, where both hit."""
    cos = np.sum(n[both] * n_ref[both], axis=-1)
    cos /= np.maximum(np.linalg.norm(n[both], axis=-1) * np.linalg.norm(n_ref[both], axis=-1), 1e-30)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def percentile(values: np.ndarray, q: float) -> float:
    """The q-th percentile, 0 for an empty array (no pixel to be wrong)."""
    return float(np.percentile(values, q)) if values.size else 0.0


def warp_cost(iterations: np.ndarray, tile: tuple[int, int] = (8, 4)) -> float:
    """Mean over tiles (8x4 pixels by default, a GPU warp) of the tile's largest iteration count."""
    h, w = iterations.shape
    tw, th = tile
    padded = np.zeros((-(-h // th) * th, -(-w // tw) * tw), iterations.dtype)
    padded[:h, :w] = iterations
    tiles = padded.reshape(padded.shape[0] // th, th, padded.shape[1] // tw, tw)
    return float(tiles.max(axis=(1, 3)).mean())
