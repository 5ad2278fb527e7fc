"""The accuracy metrics of docs/raymarching.md ("Metrics"), defined once: per-pixel test data against a reference.

Conventions: `hit` arrays are bool, `t` arrays hold distances along the ray (anything where there is no hit),
normals are unit vectors in (..., 3) arrays, and `footprint` is the width of a pixel at the reference distance
(t * pixel angle, see pixel_angle). Percentages are of all pixels.

Edges of the reference image (one sample per pixel cannot say which side of an edge a pixel belongs to, so the
measures that aliasing dominates leave such pixels out; see measure/accuracy.py for which measure uses which):
- `silhouette(hit)`: pixels with one of their 8 neighbours on the other side of a hit/miss boundary.
- `continuous_depth(t, hit, footprint)`: reference hits whose depth is one smooth surface across each line of three
  pixels through them (horizontal, vertical, both diagonals): every neighbour hits, and the second difference
  |t_a - 2 t + t_b| is at most half the sum of the two first differences plus one footprint. On a smooth surface
  the second difference is the small curvature term (a grazing plane n pixels from its horizon gives a ratio of
  about 1/n); across a silhouette, one side on the near surface and the other on the far one, it equals the jump
  and the ratio is 1. Pixels on the image border are judged by the lines that fit inside the image.
"""

from __future__ import annotations

import numpy as np

# The lines of three pixels through a pixel: (row step, column step).
_LINES = ((0, 1), (1, 0), (1, 1), (1, -1))


def _shifted(a: np.ndarray, dy: int, dx: int, fill: float | bool) -> np.ndarray:
    """out[y, x] = a[y + dy, x + dx], `fill` where that lies outside the image."""
    h, w = a.shape
    out = np.full_like(a, fill)
    ys, yd = slice(max(dy, 0), h + min(dy, 0)), slice(max(-dy, 0), h + min(-dy, 0))
    xs, xd = slice(max(dx, 0), w + min(dx, 0)), slice(max(-dx, 0), w + min(-dx, 0))
    out[yd, xd] = a[ys, xs]
    return out


def silhouette(hit: np.ndarray) -> np.ndarray:
    """Pixels with an 8-neighbour (inside the image) whose hit differs from theirs: both sides of every edge."""
    edge = np.zeros(hit.shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                edge |= (_shifted(hit, dy, dx, False) != hit) & _shifted(np.ones_like(hit), dy, dx, False)
    return edge


def continuous_depth(t: np.ndarray, hit: np.ndarray, footprint: np.ndarray, *, ratio: float = 0.5,
                     slack: float = 1.0) -> np.ndarray:
    """Hits whose depth is continuous across their neighbours (the rule is in the module doc)."""
    tt = np.where(hit, t, 0.0).astype(float)
    ok = hit.copy()
    for dy, dx in _LINES:
        ends = []
        for sign in (-1, 1):
            inside = _shifted(np.ones_like(hit), sign * dy, sign * dx, False)
            ok &= _shifted(hit, sign * dy, sign * dx, False) | ~inside  # a neighbour in the image must hit
            ends.append((_shifted(tt, sign * dy, sign * dx, 0.0), inside))
        (ta, ia), (tb, ib) = ends
        second = np.abs(ta - 2.0 * tt + tb)
        first = np.abs(ta - tt) + np.abs(tb - tt)
        ok &= ~(ia & ib) | (second <= ratio * first + slack * footprint)
    return ok


def pixel_angle(focal: float, height: int) -> float:
    """Angle one pixel subtends at the image centre for rays normalize(vec3(uv, focal)), uv in [-1, 1] vertically."""
    return 2.0 / (focal * height)


def holes_pct(hit: np.ndarray, ref_hit: np.ndarray, excluded: np.ndarray | None = None) -> float:
    """Pixels the reference hits and the test misses, in percent (of all pixels); not those `excluded`."""
    holes = ref_hit & ~hit
    if excluded is not None:
        holes &= ~excluded
    return 100.0 * float(np.count_nonzero(holes)) / hit.size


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
