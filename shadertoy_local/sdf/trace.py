"""Float64 ray references for the marcher's accuracy tests: exact ray-primitive intersections, and a robust
reference march of any distance function written with the twins.

Rays are arrays: origins `ro` and unit directions `rd` of shape (N, 3). A miss is t = inf.

The reference march (for scenes without an analytic answer) follows docs/raymarching.md, "References": sphere tracing
with steps of d / L (L the field's Lipschitz constant, measured or known), a tiny relative hit threshold, a large
step budget, and bisection wherever a step crosses the surface (a sign change), so a field that is not quite
L-Lipschitz still gives the first crossing instead of a tunnelled one.

Example:
    >>> import numpy as np
    >>> from shadertoy_local.sdf import sdSphere
    >>> from shadertoy_local.sdf.trace import reference_march, ray_sphere
    >>> ro, rd = np.array([[0.0, 0.0, -5.0]]), np.array([[0.0, 0.0, 1.0]])
    >>> float(reference_march(lambda p: sdSphere(p, 1.0), ro, rd).t[0]), float(ray_sphere(ro, rd, (0, 0, 0), 1.0)[0])
    (4.0, 4.0)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shadertoy_local.sdf._common import Array, Vec, points, vec

DistanceFunction = Callable[[Array], Array]


def _rays(ro: Array, rd: Array) -> tuple[Array, Array]:
    ro, rd = points(ro, 3), points(rd, 3)
    if ro.shape != rd.shape:
        raise ValueError(f"ray origins {ro.shape} and directions {rd.shape} differ in shape")
    return ro, rd


def ray_plane(ro: Array, rd: Array, n: Vec, h: float) -> Array:
    """t > 0 where the ray crosses dot(p, n) + h = 0 (sdPlane's zero set, n unit), else inf."""
    ro, rd = _rays(ro, rd)
    n = vec(n, 3)
    along = rd @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -(ro @ n + h) / along
    return np.where((np.abs(along) > 0.0) & (t > 0.0), t, np.inf)


def ray_sphere(ro: Array, rd: Array, c: Vec, r: float) -> Array:
    """The first t >= 0 on the sphere of radius r at c (the exit when ro is inside), else inf."""
    ro, rd = _rays(ro, rd)
    oc = ro - vec(c, 3)
    b = np.sum(oc * rd, axis=1)
    disc = b * b - (np.sum(oc * oc, axis=1) - r * r)
    s = np.sqrt(np.maximum(disc, 0.0))
    t0, t1 = -b - s, -b + s
    t = np.where(t0 >= 0.0, t0, t1)
    return np.where((disc >= 0.0) & (t >= 0.0), t, np.inf)


def sphere_clearance(ro: Array, rd: Array, c: Vec, r: float) -> tuple[Array, Array]:
    """(closest distance of the ray to the sphere's surface, t where it is closest); negative clearance: it hits."""
    ro, rd = _rays(ro, rd)
    oc = vec(c, 3) - ro
    t = np.maximum(np.sum(oc * rd, axis=1), 0.0)
    closest = np.linalg.norm(ro + rd * t[:, None] - vec(c, 3), axis=1)
    return closest - r, t


def ray_box(ro: Array, rd: Array, c: Vec, b: Vec) -> tuple[Array, Array]:
    """(t entering, t leaving) the axis-aligned box of half size b at c; both inf where the ray misses it."""
    ro, rd = _rays(ro, rd)
    lo_corner, hi_corner = vec(c, 3) - vec(b, 3), vec(c, 3) + vec(b, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / rd
        t1 = (lo_corner - ro) * inv
        t2 = (hi_corner - ro) * inv
    # A zero component: inside the slab the interval is all of t, outside it is empty.
    parallel = rd == 0.0
    inside = (ro >= lo_corner) & (ro <= hi_corner)
    enter = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    leave = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    near = np.max(enter, axis=1)
    far = np.min(leave, axis=1)
    miss = (near > far) | (far < 0.0)
    return np.where(miss, np.inf, near), np.where(miss, np.inf, far)


@dataclass(frozen=True)
class ReferenceHits:
    """Per ray: hit, t (inf on a miss), the iterations used, whether the budget ran out (must be none), and the
    smallest distance a sample saw (for a miss: about how near it passed; sphere tracing samples the closest
    approach closely because its steps shrink there)."""

    hit: np.ndarray
    t: Array
    iterations: np.ndarray
    exhausted: np.ndarray
    closest: Array


def reference_march(f: DistanceFunction, ro: Array, rd: Array, *, tmin: float = 0.0, tmax: float = 100.0,
                    lipschitz: float = 1.0, rel_eps: float = 1e-9, max_steps: int = 200_000,
                    inside: bool = True) -> ReferenceHits:
    """The first surface crossing along each ray in [tmin, tmax], in float64.

    Steps are |d| / lipschitz, never shorter than rel_eps * max(t, 1); a ray stops when |d| falls below that,
    or when a step lands past the surface (d changes sign), in which case 60 bisections find the crossing. With
    `inside`, a ray that starts inside marches to the inner wall (the first sign change from negative).
    """
    ro, rd = _rays(ro, rd)
    n = len(ro)
    t = np.full(n, float(tmin))
    start = f(ro + rd * t[:, None])
    side = np.where(inside & (start < 0.0), -1.0, 1.0)
    hit = np.zeros(n, bool)
    iterations = np.zeros(n, np.int64)
    active = np.ones(n, bool)
    prev_t = t.copy()
    closest = np.full(n, np.inf)
    for _ in range(max_steps):
        idx = np.nonzero(active)[0]
        if len(idx) == 0:
            break
        ti = t[idx]
        d = side[idx] * f(ro[idx] + rd[idx] * ti[:, None])
        iterations[idx] += 1
        closest[idx] = np.minimum(closest[idx], d)
        eps = rel_eps * np.maximum(ti, 1.0)
        crossed = d < 0.0
        done = (np.abs(d) < eps) & ~crossed
        if crossed.any():
            ci = idx[crossed]
            t[ci] = _bisect(f, ro[ci], rd[ci], side[ci], prev_t[ci], t[ci])
            done |= crossed
        hit[idx[done]] = True
        active[idx[done]] = False
        go = ~done
        gi = idx[go]
        prev_t[gi] = t[gi]
        t[gi] = t[gi] + np.maximum(d[go] / lipschitz, eps[go])
        gone = t[gi] > tmax
        active[gi[gone]] = False
    t = np.where(hit, t, np.inf)
    return ReferenceHits(hit=hit, t=t, iterations=iterations, exhausted=active.copy(), closest=closest)


def _bisect(f: DistanceFunction, ro: Array, rd: Array, side: Array, a: Array, b: Array) -> Array:
    """The crossing between a (side * f > 0) and b (side * f < 0), to float64 resolution."""
    a, b = a.copy(), b.copy()
    for _ in range(60):
        m = 0.5 * (a + b)
        ahead = side * f(ro + rd * m[:, None]) > 0.0
        a = np.where(ahead, m, a)
        b = np.where(ahead, b, m)
    return 0.5 * (a + b)


def gradient(f: DistanceFunction, p: Array, h: float = 1e-6) -> Array:
    """Central-difference gradient of f at points p (N, 3), in float64."""
    p = points(p, 3)
    g = np.empty_like(p)
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = h
        g[:, axis] = (f(p + e) - f(p - e)) / (2.0 * h)
    return g


def lipschitz_estimate(f: DistanceFunction, lo: float, hi: float, *, pairs: int = 200_000, seed: int = 1,
                       max_gap: float = 0.05) -> float:
    """The largest |f(a) - f(b)| / |a - b| over random nearby pairs in the cube [lo, hi]^3 (a lower bound of L)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(lo, hi, (pairs, 3))
    b = a + rng.normal(0.0, max_gap, (pairs, 3))
    return float(np.max(np.abs(f(a) - f(b)) / np.linalg.norm(a - b, axis=1)))
