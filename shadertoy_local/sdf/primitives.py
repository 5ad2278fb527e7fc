"""Float64 twins of the 3D primitives in shadertoy_local/shaders/sdf/: points p of shape (N, 3), results of shape (N,).

Same names, argument orders and meanings as the GLSL (iq's), y up; see shadertoy_local/shaders/sdf/README.md.
"""

from __future__ import annotations

from typing import overload

import numpy as np

from shadertoy_local.sdf._common import Array, ArrayLike, Vec, box_excess, length, points, segment, vec

_INV_SQRT3 = 1.0 / np.sqrt(3.0)


def _radial(p: Array) -> Array:
    """Distance to the y axis."""
    return np.hypot(p[:, 0], p[:, 2])


def _seg2(q: Array, a: tuple[float, float], b: tuple[float, float]) -> Array:
    """Distance from 2D points q (N, 2) to the segment a-b."""
    return segment(q, np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))


def sdSphere(p: ArrayLike, s: float) -> Array:
    """Sphere of radius s at the origin (exact)."""
    return length(points(p, 3)) - s


def sdBox(p: ArrayLike, b: Vec) -> Array:
    """Axis-aligned box of half size b (exact)."""
    return box_excess(np.abs(points(p, 3)) - vec(b, 3))


def sdRoundBox(p: ArrayLike, b: Vec, r: float) -> Array:
    """Box of outer half size b with edges rounded by r (exact)."""
    return box_excess(np.abs(points(p, 3)) - (vec(b, 3) - r)) - r


def sdTorus(p: ArrayLike, t: Vec) -> Array:
    """Torus around y: t[0] major radius, t[1] tube radius (exact)."""
    q = points(p, 3)
    tt = vec(t, 2)
    return np.hypot(_radial(q) - tt[0], q[:, 1]) - tt[1]


def sdCapsule(p: ArrayLike, a: Vec, b: Vec, r: float) -> Array:
    """Segment a-b swept by a sphere of radius r (exact)."""
    return segment(points(p, 3), vec(a, 3), vec(b, 3)) - r


def sdPlane(p: ArrayLike, n: Vec, h: float) -> Array:
    """Plane dot(p, n) + h = 0 for unit n (exact)."""
    return points(p, 3) @ vec(n, 3) + h


def sdBoxFrame(p: ArrayLike, b: Vec, e: float) -> Array:
    """The 12 edges of a box of half size b, bars of half thickness e (exact)."""
    o = np.abs(points(p, 3)) - vec(b, 3)
    i = np.abs(o + e) - e
    bars = [np.stack([o[:, 0], i[:, 1], i[:, 2]], axis=1),
            np.stack([i[:, 0], o[:, 1], i[:, 2]], axis=1),
            np.stack([i[:, 0], i[:, 1], o[:, 2]], axis=1)]
    return np.minimum.reduce([box_excess(q) for q in bars])


def sdCappedTorus(p: ArrayLike, sc: Vec, ra: float, rb: float) -> Array:
    """Arc of a torus in the xy plane around +y, half angle a with sc = (sin a, cos a) (exact)."""
    q = points(p, 3)
    s = vec(sc, 2)
    xy = np.stack([np.abs(q[:, 0]), q[:, 1]], axis=1)
    ln = length(xy)
    past_end = (s[1] * xy[:, 0] > s[0] * xy[:, 1]) | (ln == 0.0)
    direction = np.where(past_end[:, None], s, xy / np.where(ln == 0.0, 1.0, ln)[:, None])
    arc = xy - ra * direction
    return np.sqrt(np.sum(arc * arc, axis=1) + q[:, 2] ** 2) - rb


def sdLink(p: ArrayLike, le: float, r1: float, r2: float) -> Array:
    """Chain link: torus in xy (radii r1, r2) stretched by le along y (exact)."""
    q = points(p, 3)
    y = np.maximum(np.abs(q[:, 1]) - le, 0.0)
    return np.hypot(np.hypot(q[:, 0], y) - r1, q[:, 2]) - r2


def sdCylinder(p: ArrayLike, c: Vec) -> Array:
    """Infinite cylinder along y through (c[0], _, c[1]) with radius c[2] (exact)."""
    q = points(p, 3)
    cc = vec(c, 3)
    return np.hypot(q[:, 0] - cc[0], q[:, 2] - cc[1]) - cc[2]


@overload
def sdCappedCylinder(p: ArrayLike, h: float, r: float, /) -> Array: ...
@overload
def sdCappedCylinder(p: ArrayLike, a: Vec, b: Vec, r: float, /) -> Array: ...
def sdCappedCylinder(p: ArrayLike, *args: float | Vec) -> Array:  # noqa: E302
    """Closed cylinder: (p, h, r) along y with half height h, or (p, a, b, r) from a to b (exact)."""
    q = points(p, 3)
    if len(args) == 2:
        h, r = (float(x) for x in args)  # type: ignore[arg-type]
        e = np.stack([_radial(q) - r, np.abs(q[:, 1]) - h], axis=1)
        return box_excess(e)
    if len(args) == 3:
        a = vec(args[0], 3)  # type: ignore[arg-type]
        b = vec(args[1], 3)  # type: ignore[arg-type]
        r = float(args[2])  # type: ignore[arg-type]
        axis = b - a
        ln = float(np.sqrt(axis @ axis))
        u = axis / ln
        ap = q - a
        t = ap @ u
        radial = length(ap - t[:, None] * u)
        e = np.stack([radial - r, np.abs(t - 0.5 * ln) - 0.5 * ln], axis=1)
        return box_excess(e)
    raise TypeError(f"sdCappedCylinder takes (p, h, r) or (p, a, b, r), got {len(args) + 1} arguments")


def sdVerticalCapsule(p: ArrayLike, h: float, r: float) -> Array:
    """Segment from y = 0 to y = h swept by a sphere of radius r (exact)."""
    q = points(p, 3).copy()
    q[:, 1] -= np.clip(q[:, 1], 0.0, h)
    return length(q) - r


def sdRoundedCylinder(p: ArrayLike, ra: float, rb: float, h: float) -> Array:
    """Cylinder along y, outer radius 2*ra, half height h + rb, edges rounded by rb (exact)."""
    q = points(p, 3)
    e = np.stack([_radial(q) - (2.0 * ra - rb), np.abs(q[:, 1]) - h], axis=1)
    return box_excess(e) - rb


def sdCone(p: ArrayLike, c: Vec, h: float) -> Array:
    """Cone, tip at the origin, base at y = -h, half angle with c = (sin, cos) (exact)."""
    q3 = points(p, 3)
    cc = vec(c, 2)
    q = np.stack([_radial(q3), q3[:, 1]], axis=1)
    rim = (h * cc[0] / cc[1], -h)
    d = np.minimum(_seg2(q, (0.0, 0.0), rim), _seg2(q, (0.0, -h), rim))
    inside = (q[:, 1] > -h) & (q[:, 1] < 0.0) & (q[:, 0] * h < -q[:, 1] * rim[0])
    return np.where(inside, -d, d)


def sdInfiniteCone(p: ArrayLike, c: Vec) -> Array:
    """Unbounded cone, tip at the origin, opening downwards, c = (sin, cos) (exact)."""
    q3 = points(p, 3)
    cc = vec(c, 2)
    q = np.stack([_radial(q3), -q3[:, 1]], axis=1)
    d = length(q - np.maximum(q @ cc, 0.0)[:, None] * cc)
    return np.where(q[:, 0] * cc[1] - q[:, 1] * cc[0] < 0.0, -d, d)


def _axis_frame(q: Array, a: Vec, b: Vec) -> tuple[Array, Array, float]:
    """(distance to the axis a-b, position along it from a, its length) for points q (N, 3)."""
    aa = vec(a, 3)
    axis = vec(b, 3) - aa
    ln = float(np.sqrt(axis @ axis))
    u = axis / ln
    ap = q - aa
    t = ap @ u
    return length(ap - t[:, None] * u), t, ln


def _capped_cone_y(q: Array, h: float, r1: float, r2: float) -> Array:
    q2 = np.stack([_radial(q), q[:, 1]], axis=1)
    lo, hi = (r1, -h), (r2, h)
    d = np.minimum.reduce([_seg2(q2, lo, hi), _seg2(q2, (0.0, -h), lo), _seg2(q2, (0.0, h), hi)])
    radius_here = r1 + (r2 - r1) * (q2[:, 1] + h) / (2.0 * h)
    inside = (np.abs(q2[:, 1]) < h) & (q2[:, 0] < radius_here)
    return np.where(inside, -d, d)


@overload
def sdCappedCone(p: ArrayLike, h: float, r1: float, r2: float, /) -> Array: ...
@overload
def sdCappedCone(p: ArrayLike, a: Vec, b: Vec, ra: float, rb: float, /) -> Array: ...
def sdCappedCone(p: ArrayLike, *args: float | Vec) -> Array:  # noqa: E302
    """Frustum: (p, h, r1, r2) along y, r1 at y = -h, r2 at y = h; or (p, a, b, ra, rb), ra at a, rb at b (exact)."""
    q = points(p, 3)
    if len(args) == 3:
        h, r1, r2 = (float(x) for x in args)  # type: ignore[arg-type]
        return _capped_cone_y(q, h, r1, r2)
    if len(args) == 4:
        radial, t, ln = _axis_frame(q, args[0], args[1])  # type: ignore[arg-type]
        local = np.stack([radial, t - 0.5 * ln, np.zeros_like(t)], axis=1)
        return _capped_cone_y(local, 0.5 * ln, float(args[2]), float(args[3]))  # type: ignore[arg-type]
    raise TypeError(f"sdCappedCone takes (p, h, r1, r2) or (p, a, b, ra, rb), got {len(args) + 1} arguments")


def _round_cone_y(x: Array, y: Array, r1: float, r2: float, h: float) -> Array:
    nb = (r1 - r2) / h
    na = float(np.sqrt(1.0 - nb * nb))
    along = -nb * x + na * y
    return np.where(along < 0.0, np.hypot(x, y) - r1,
                    np.where(along > na * h, np.hypot(x, y - h) - r2, na * x + nb * y - r1))


@overload
def sdRoundCone(p: ArrayLike, r1: float, r2: float, h: float, /) -> Array: ...
@overload
def sdRoundCone(p: ArrayLike, a: Vec, b: Vec, r1: float, r2: float, /) -> Array: ...
def sdRoundCone(p: ArrayLike, *args: float | Vec) -> Array:  # noqa: E302
    """Hull of spheres: (p, r1, r2, h), r1 at the origin and r2 at (0, h, 0); or (p, a, b, r1, r2), r1 at a and
    r2 at b. Needs |r1 - r2| < h = |b - a| (exact)."""
    q = points(p, 3)
    if len(args) == 3:
        r1, r2, h = (float(x) for x in args)  # type: ignore[arg-type]
        return _round_cone_y(_radial(q), q[:, 1], r1, r2, h)
    if len(args) == 4:
        radial, t, ln = _axis_frame(q, args[0], args[1])  # type: ignore[arg-type]
        return _round_cone_y(radial, t, float(args[2]), float(args[3]), ln)  # type: ignore[arg-type]
    raise TypeError(f"sdRoundCone takes (p, r1, r2, h) or (p, a, b, r1, r2), got {len(args) + 1} arguments")


def sdSolidAngle(p: ArrayLike, c: Vec, ra: float) -> Array:
    """Sphere sector of radius ra within half angle a of +y, c = (sin a, cos a) (exact)."""
    q3 = points(p, 3)
    cc = vec(c, 2)
    q = np.stack([_radial(q3), q3[:, 1]], axis=1)
    to_circle = length(q) - ra
    to_edge = length(q - np.clip(q @ cc, 0.0, ra)[:, None] * cc)
    side = cc[1] * q[:, 0] - cc[0] * q[:, 1]
    return np.maximum(to_circle, np.where(side < 0.0, -to_edge, to_edge))


def sdCutSphere(p: ArrayLike, r: float, h: float) -> Array:
    """Sphere of radius r with the part below y = h removed, -r < h < r (exact)."""
    q3 = points(p, 3)
    x, y = _radial(q3), q3[:, 1]
    ln = np.hypot(x, y)
    w = float(np.sqrt(r * r - h * h))
    inner = np.maximum(ln - r, h - y)
    on_cap = (ln > r) & (y * r >= h * ln)
    on_disc = (y < h) & (x <= w)
    out = np.where(on_cap, ln - r, np.where(on_disc, h - y, np.hypot(x - w, y - h)))
    return np.where(inner <= 0.0, inner, out)


def sdCutHollowSphere(p: ArrayLike, r: float, h: float, t: float) -> Array:
    """Shell of radius r, thickness 2t, the part above y = h cut away (a bowl open at the top), -r < h < r (exact)."""
    q3 = points(p, 3)
    x, y = _radial(q3), q3[:, 1]
    w = float(np.sqrt(r * r - h * h))
    past_rim = w * y - h * x > 0.0
    return np.where(past_rim, np.hypot(x - w, y - h), np.abs(np.hypot(x, y) - r)) - t


def sdDeathStar(p: ArrayLike, ra: float, rb: float, d: float) -> Array:
    """Sphere ra at the origin minus sphere rb at (d, 0, 0); the spheres must cross, |ra - rb| < d < ra + rb (exact)."""
    q3 = points(p, 3)
    x, y = q3[:, 0], np.hypot(q3[:, 1], q3[:, 2])
    rx = (ra * ra - rb * rb + d * d) / (2.0 * d)
    ry = float(np.sqrt(max(ra * ra - rx * rx, 0.0)))
    to_rim = np.hypot(x - rx, y - ry)
    la = np.hypot(x, y)
    lb = np.hypot(x - d, y)
    da = np.where(rx * y - ry * x > 0.0, np.abs(la - ra), to_rim)
    db = np.where((rx - d) * y - ry * (x - d) > 0.0, np.abs(lb - rb), to_rim)
    dist = np.minimum(da, db)
    return np.where((la < ra) & (lb > rb), -dist, dist)


def sdVesicaSegment(p: ArrayLike, a: Vec, b: Vec, w: float) -> Array:
    """Vesica with tips at a and b, half width w at the middle, revolved around a-b, 0 < w <= |b - a| / 2 (exact)."""
    q = points(p, 3)
    aa, bb = vec(a, 3), vec(b, 3)
    axis = bb - aa
    half_len = 0.5 * float(np.sqrt(axis @ axis))
    u = axis / (2.0 * half_len)
    mp = q - 0.5 * (aa + bb)
    s = mp @ u
    t = np.abs(s)
    rho = length(mp - s[:, None] * u)
    c = (half_len * half_len - w * w) / (2.0 * w)
    big_r = c + w
    lc = np.hypot(t, rho + c)
    on_arc = (rho + c) * big_r >= c * lc
    return np.where(on_arc, lc - big_r, np.hypot(t - half_len, rho))


def sdRhombus(p: ArrayLike, la: float, lb: float, h: float, ra: float) -> Array:
    """Rhombus in xz, half diagonals la (x) and lb (z), grown by ra, half height h along y (exact)."""
    q3 = points(p, 3)
    q = np.abs(q3[:, [0, 2]])
    d2 = _seg2(q, (la, 0.0), (0.0, lb))
    d2 = np.where(q[:, 0] * lb + q[:, 1] * la < la * lb, -d2, d2)
    return box_excess(np.stack([d2 - ra, np.abs(q3[:, 1]) - h], axis=1))


def sdHexPrism(p: ArrayLike, h: Vec) -> Array:
    """Hexagonal prism along z: h[0] apothem (flat sides at y = +-h[0]), h[1] half length (exact)."""
    q3 = points(p, 3)
    hh = vec(h, 2)
    q = np.abs(q3[:, :2])
    m = np.array([-np.sqrt(3.0) / 2.0, 0.5])
    q = q - 2.0 * np.minimum(q @ m, 0.0)[:, None] * m
    half_edge = hh[0] * _INV_SQRT3
    edge_x = np.clip(q[:, 0], -half_edge, half_edge)
    d2 = np.hypot(q[:, 0] - edge_x, q[:, 1] - hh[0]) * np.sign(q[:, 1] - hh[0])
    return box_excess(np.stack([d2, np.abs(q3[:, 2]) - hh[1]], axis=1))


def sdTriPrism(p: ArrayLike, h: Vec) -> Array:
    """Triangular prism along z, apex up, h[0] = 2 * inradius, h[1] half length (bound)."""
    q = points(p, 3)
    hh = vec(h, 2)
    sides = np.maximum(np.sqrt(3.0) / 2.0 * np.abs(q[:, 0]) + 0.5 * q[:, 1], -q[:, 1]) - 0.5 * hh[0]
    return np.maximum(sides, np.abs(q[:, 2]) - hh[1])


def sdOctahedron(p: ArrayLike, s: float) -> Array:
    """Regular octahedron |x| + |y| + |z| = s (exact)."""
    q = np.abs(points(p, 3))
    total = np.sum(q, axis=1)
    m = total - s
    hi, lo = np.max(q, axis=1), np.min(q, axis=1)
    mid = total - hi - lo
    t = m / 3.0
    t2 = 0.5 * (hi + mid - s)
    t = np.where(lo <= t, np.where(mid <= t2, hi - s, t2), t)
    outside = length(q - np.maximum(q - t[:, None], 0.0))
    return np.where(m <= 0.0, m * _INV_SQRT3, outside)


def sdOctahedronBound(p: ArrayLike, s: float) -> Array:
    """Regular octahedron |x| + |y| + |z| = s, face-plane distance (bound)."""
    return (np.sum(np.abs(points(p, 3)), axis=1) - s) * _INV_SQRT3


def sdPyramid(p: ArrayLike, h: float) -> Array:
    """Square pyramid, base 1 x 1 centred at y = 0, apex (0, h, 0) (exact)."""
    q = points(p, 3)
    ax, az = np.abs(q[:, 0]), np.abs(q[:, 2])
    f = np.stack([np.maximum(ax, az), q[:, 1], np.minimum(ax, az)], axis=1)
    side = (h * f[:, 0] + 0.5 * f[:, 1] - 0.5 * h) / np.sqrt(h * h + 0.25)
    inner = np.maximum(side, -f[:, 1])
    to_side = udTriangle(f, (0.5, 0.0, -0.5), (0.5, 0.0, 0.5), (0.0, h, 0.0))
    base = np.stack([np.maximum(f[:, 0] - 0.5, 0.0), f[:, 1], np.maximum(f[:, 2] - 0.5, 0.0)], axis=1)
    return np.where(inner <= 0.0, inner, np.minimum(to_side, length(base)))


def sdEllipsoid(p: ArrayLike, r: Vec) -> Array:
    """Axis-aligned ellipsoid with semi-axes r: a bound outside (one Newton step), not exact; may overshoot inside."""
    q = points(p, 3)
    rr = vec(r, 3)
    k0 = length(q / rr)
    k1 = length(q / (rr * rr))
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-20)


def _inside_polygon(q: Array, corners: list[Array], n: Array) -> Array:
    """Whether points q project inside the convex planar polygon with normal n."""
    inside = np.ones(len(q), dtype=bool)
    for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
        inside &= (q - a) @ np.cross(n, b - a) >= 0.0
    return inside


def udTriangle(p: ArrayLike, a: Vec, b: Vec, c: Vec) -> Array:
    """Unsigned distance to the triangle a, b, c (exact)."""
    q = points(p, 3)
    corners = [vec(a, 3), vec(b, 3), vec(c, 3)]
    n = np.cross(corners[1] - corners[0], corners[2] - corners[0])
    plane = np.abs((q - corners[0]) @ n) / np.sqrt(n @ n)
    edges = np.minimum.reduce([segment(q, corners[i], corners[(i + 1) % 3]) for i in range(3)])
    return np.where(_inside_polygon(q, corners, n), plane, edges)


def udQuad(p: ArrayLike, a: Vec, b: Vec, c: Vec, d: Vec) -> Array:
    """Unsigned distance to the planar convex quad a, b, c, d (exact)."""
    q = points(p, 3)
    corners = [vec(a, 3), vec(b, 3), vec(c, 3), vec(d, 3)]
    n = np.cross(corners[1] - corners[0], corners[3] - corners[0])
    plane = np.abs((q - corners[0]) @ n) / np.sqrt(n @ n)
    edges = np.minimum.reduce([segment(q, corners[i], corners[(i + 1) % 4]) for i in range(4)])
    return np.where(_inside_polygon(q, corners, n), plane, edges)
