"""Conservative world-space bounds of scene objects, and what the boolean operators let a bounded march skip.

A Bound is a sphere and an axis-aligned box; the object lies in both. The guarantee, for an object's distance
f (the float64 twin of object_i(p): scene/twin.py's _object_distance) and its Bound B:

    G: for every p outside B (B.distance(p) > 0):   f(p) >= B.distance(p) / B.slope

so {f <= c} lies inside B.grown(c) for every c >= 0. slope is 1 for exact (or exact-outside) fields; a field that
is only a lower bound of the distance (sdTriPrism, sdOctahedronBound, sdEllipsoid) needs a slope above 1.
G is claimed outside B only: inside, a lower-bound field may sit below B's (negative) distance over slope, so
every skip must also ask B.distance(p) > 0 (can_skip).

Why the rules compose: each rule in RULES proves f(x) >= dist(x, K) / slope for a set K (the solid, or a set
holding it), and a Bound is any box and sphere that both hold K, since dist(p, B) <= dist(p, K) for a superset.
Scale s maps K to s K (f scales by s); rotation and translation move K rigidly, and the box taken is the AABB of
the rotated one; round r gives f - r >= dist(p, K (+) ball(slope r)) / slope, so the bound grows by slope r;
an animated position or rotation takes the union of K over every time. Repetition (opRepetition on all three
axes) and the infinite primitives have no bound (None): they are evaluated everywhere.

Example:
    >>> from shadertoy_local.scene import load_scene  # doctest: +SKIP
    >>> scene = load_scene("examples/course/union.toml")  # doctest: +SKIP
    >>> bounds = [object_bound(o, scene.defines) for o in scene.objects]  # doctest: +SKIP
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from shadertoy_local.scene.catalog import primitives
from shadertoy_local.scene.model import SceneObject, Vec3
from shadertoy_local.sdf.quat import qFromEulerDeg, qToInverseMat3

_SQRT2 = math.sqrt(2.0)


def _vec3(v: Iterable[float]) -> Vec3:
    x, y, z = (float(c) for c in v)
    return (x, y, z)


@dataclass(frozen=True)
class Bound:
    """A sphere and an axis-aligned box that both hold an object (world space; the primitive's own frame for
    local_bound); see guarantee G in the module docstring."""

    center: Vec3       # the sphere
    radius: float
    lo: Vec3           # the box
    hi: Vec3
    slope: float = 1.0  # f(p) >= distance(p) / slope outside the bound

    def grown(self, c: float) -> Bound:
        """The bound of {f <= c}: sphere radius and box faces moved out by slope * c (c >= 0)."""
        if c < 0.0:
            raise ValueError(f"Bound.grown takes c >= 0 (G says nothing about f inside the bound), got {c!r}")
        g = self.slope * c
        return Bound(self.center, self.radius + g, _vec3(np.subtract(self.lo, g)), _vec3(np.add(self.hi, g)),
                     self.slope)

    def distance(self, p: np.ndarray) -> np.ndarray:
        """max(distance to the sphere, signed distance to the box) of points (N, 3); <= 0 inside both."""
        q = np.asarray(p, dtype=np.float64)
        sphere = np.sqrt(np.sum((q - self.center) ** 2, axis=-1)) - self.radius
        lo, hi = np.asarray(self.lo), np.asarray(self.hi)
        e = np.abs(q - 0.5 * (lo + hi)) - 0.5 * (hi - lo)
        box = np.sqrt(np.sum(np.maximum(e, 0.0) ** 2, axis=-1)) + np.minimum(np.max(e, axis=-1), 0.0)
        return np.maximum(sphere, box)

    def intersect(self, other: Bound) -> Bound | None:
        """A bound of the intersection (max(f1, f2), and the smooth intersection, which is never below it): the
        boxes' intersection and the smaller sphere; None where they cannot meet.

        G holds for it with slope sqrt(2) * max(slopes), or max(slopes) when one box holds the other: the distance
        to the boxes' intersection is at most sqrt(d1^2 + d2^2) <= sqrt(2) max(d1, d2), d_i the distance to box i
        where positive and 0 inside it (per axis, max(e1, e2, 0)^2 <= max(e1, 0)^2 + max(e2, 0)^2), and
        max(f1, f2) >= max(d1 / s1, d2 / s2); the smaller sphere is one operand's own. For containment alone,
        {max(f1, f2) <= c} lies in both B1.grown(c) and B2.grown(c)."""
        lo = np.maximum(self.lo, other.lo)
        hi = np.minimum(self.hi, other.hi)
        gap = float(np.linalg.norm(np.subtract(self.center, other.center)))
        if np.any(lo > hi) or gap > self.radius + other.radius:
            return None
        nested = _holds(self, other) or _holds(other, self)
        slope = max(self.slope, other.slope) * (1.0 if nested else _SQRT2)
        small = self if self.radius <= other.radius else other
        return Bound(small.center, small.radius, _vec3(lo), _vec3(hi), slope)

    def hull(self, other: Bound) -> Bound:
        """A bound of the union (min(f1, f2)): the box and the sphere holding both, slope max(slopes). Outside it
        both operands are outside their own bounds, each farther than from the hull."""
        c1, c2 = np.asarray(self.center), np.asarray(other.center)
        gap = float(np.linalg.norm(c2 - c1))
        if gap + other.radius <= self.radius:
            center, radius = c1, self.radius
        elif gap + self.radius <= other.radius:
            center, radius = c2, other.radius
        else:
            radius = 0.5 * (gap + self.radius + other.radius)
            center = c1 + (radius - self.radius) / gap * (c2 - c1)
        return Bound(_vec3(center), radius, _vec3(np.minimum(self.lo, other.lo)),
                     _vec3(np.maximum(self.hi, other.hi)), max(self.slope, other.slope))


def _holds(outer: Bound, inner: Bound) -> bool:
    return bool(np.all(np.less_equal(outer.lo, inner.lo)) and np.all(np.greater_equal(outer.hi, inner.hi)))


# ---- the operators: what a bound lets map() skip ------------------------------------------------------------

def skip_margin(op: str, k: float) -> float:
    """The margin m of the skip test: with L = B.distance(p) / B.slope of the object's bound and d the running
    distance, op(d, object(p)) == d wherever L > 0 and L >= s d + m, s = +1 for union and -1 for subtraction
    (skip_threshold). m = 4k (0 for a sharp operator); inf for intersection, which is never skipped.

    Derivation (k *= 4 form, K = 4k, h = max(K - |a - b|, 0)); G gives object(p) = o >= L outside the bound:
    - union, opSmoothUnion(d, o, k) = min(d, o) - h^2 / (4K): equals d exactly iff o >= d and h = 0, that is
      o - d >= 4k; so L >= d + 4k suffices (sharp: min(d, o) = d iff o >= d).
    - subtraction, opSmoothSubtraction(o, d, k) = max(-o, d) + h^2 / (4K) with h = max(K - |o + d|, 0): equals d
      iff -o <= d and |o + d| >= K, that is o >= 4k - d; so L >= 4k - d suffices (sharp: o >= -d). Since
      4k - d <= |d| + 4k, testing against |d| + 4k is also safe, only looser.
    - intersection, max(d, o) and the smooth form (never below it) differ from d wherever o > d: no skip; outside
      the bound both are >= max(d, L), a lower bound that may stand in for them only where a bound is enough.
    Rounding: 4k is exact in binary, and o - d >= 4k implies fl(o - d) >= 4k, so h is exactly 0 and the result
    is exactly d."""
    _check_op(op)
    if op == "intersection":
        return math.inf
    return 4.0 * k


def skip_threshold(op: str, k: float, d: np.ndarray) -> np.ndarray:
    """The L above which op(d, object) == d: d + 4k (union), 4k - d (subtraction), inf (intersection)."""
    _check_op(op)
    d = np.asarray(d, dtype=np.float64)
    if op == "intersection":
        return np.full(d.shape, math.inf)
    return (d if op == "union" else -d) + skip_margin(op, k)


def can_skip(op: str, k: float, lower: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Where map() may leave d as it is: lower = B.distance(p) / B.slope > 0 (outside the bound, where G holds)
    and lower >= skip_threshold(op, k, d). In GLSL: `if (L <= max(threshold, 0.0)) d = op(d, object(p));`."""
    lower = np.asarray(lower, dtype=np.float64)
    return (lower > 0.0) & (lower >= skip_threshold(op, k, d))


def smooth_union_reach(k: float) -> float:
    """k: opSmoothUnion(d, o, k) >= min(d, o) - k everywhere (h <= 4k, so h^2 / 16k <= k), hence
    {union <= c} lies in {d <= c + k} and {o <= c + k}: inside Bd.grown(c + k) and Bo.grown(c + k)."""
    return k


def blend_reach(k: float) -> float:
    """4k: where a smooth union or subtraction leaves d's level sets, the object is within 4k of them.

    - union: U = opSmoothUnion(d, o, k) != d only where o <= U + 4k; so {U <= c} lies in {d <= c} plus
      Bo.grown(c + 4k). (o <= d: o <= U + k. o = d + delta, 0 <= delta < 4k: U = d - (4k - delta)^2 / 16k, and
      o - U = delta + (4k - delta)^2 / 16k rises from k to 4k over delta in [0, 4k): the 4k is the supremum.)
    - subtraction: S = opSmoothSubtraction(o, d, k) >= d, and S != d only where o <= 4k - S: the carved part of
      the level set {S = c} lies in Bo.grown(4k - c) (the same algebra with o + d in place of o - d).
    A sharp operator (k = 0) changes d only on the object's own level sets."""
    return 4.0 * k


def _check_op(op: str) -> None:
    if op not in ("union", "subtraction", "intersection"):
        raise ValueError(f"op must be union, subtraction or intersection, got {op!r}")


# ---- building bounds ----------------------------------------------------------------------------------------

def _make(lo: np.ndarray, hi: np.ndarray, center: np.ndarray, radius: float, slope: float = 1.0) -> Bound:
    """A Bound from a box and a sphere that both hold K: the box is cut to the sphere's AABB and the sphere
    replaced by the box's circumscribed one where that is smaller (both still hold K)."""
    lo, hi, center = np.asarray(lo, float), np.asarray(hi, float), np.asarray(center, float)
    lo, hi = np.maximum(lo, center - radius), np.minimum(hi, center + radius)
    half_diagonal = 0.5 * float(np.linalg.norm(hi - lo))
    if half_diagonal < radius:
        center, radius = 0.5 * (lo + hi), half_diagonal
    return Bound(_vec3(center), float(radius), _vec3(lo), _vec3(hi), slope)


def _centred(half: Iterable[float], radius: float, slope: float = 1.0) -> Bound:
    h = np.asarray(list(half), float)
    return _make(-h, h, np.zeros(3), radius, slope)


def _pos(x: float) -> float:
    return max(float(x), 0.0)


def _disc_half(axis: np.ndarray, r: float) -> np.ndarray:
    """Half extents of a disc of radius r perpendicular to the unit axis: r sqrt(1 - axis_i^2) per axis."""
    return r * np.sqrt(np.maximum(1.0 - axis * axis, 0.0))


def _discs(a: np.ndarray, b: np.ndarray, ra: float, rb: float) -> Bound:
    """The hull of a disc of radius ra at a and one of rb at b, perpendicular to a-b (a != b): the union of the
    discs' AABBs, and the sphere through both circles with its centre on the axis (clamped to the segment)."""
    length = float(np.linalg.norm(b - a))
    u = (b - a) / length
    ha, hb = _disc_half(u, ra), _disc_half(u, rb)
    t = min(max((rb * rb - ra * ra + length * length) / (2.0 * length * length), 0.0), 1.0)
    radius = max(math.hypot(ra, t * length), math.hypot(rb, (1.0 - t) * length))
    return _make(np.minimum(a - ha, b - hb), np.maximum(a + ha, b + hb), a + t * (b - a), radius)


def _balls(a: np.ndarray, b: np.ndarray, ra: float, rb: float) -> Bound:
    """The hull of a ball of radius ra at a and one of rb at b: the union of their AABBs, and the smallest sphere
    holding both (centre on the segment)."""
    length = float(np.linalg.norm(b - a))
    t = min(max((length + rb - ra) / (2.0 * length), 0.0), 1.0) if length > 0.0 else 0.0
    radius = max(t * length + ra, (1.0 - t) * length + rb)
    return _make(np.minimum(a - ra, b - rb), np.maximum(a + ra, b + rb), a + t * (b - a), radius)


def _points(pts: list[np.ndarray]) -> Bound:
    """A set holding these points' convex hull: their AABB and the sphere about the AABB centre."""
    arr = np.asarray(pts, float)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    centre = 0.5 * (lo + hi)
    return _make(lo, hi, centre, float(np.max(np.linalg.norm(arr - centre, axis=1))))


def _v(x: object) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


# ---- the rules, one per primitive: the local bound in the primitive's own frame -----------------------------
# Notation: x+ = max(x, 0); K is the set f is measured from (f(p) >= dist(p, K) / slope); "monotone" means f is
# box_excess(q) = |max(q, 0)| + min(max(q), 0) of an excess q that only grows as a size shrinks, so a negative size
# may be clamped to 0 (box_excess is non-decreasing in every component).

def _sphere(s: float) -> Bound:
    r = _pos(s)                                  # |p| - s >= |p| - s+
    return _centred((r, r, r), r)


def _box(b: Vec3) -> Bound:
    h = np.maximum(_v(b), 0.0)                   # monotone in b
    return _centred(h, float(np.linalg.norm(h)))


def _round_box(b: Vec3, r: float) -> Bound:
    core = np.maximum(_v(b) - r, 0.0)            # sdBox(p, b - r) - r >= dist(p, box(core)) - r+
    g = _pos(r)
    return _centred(core + g, float(np.linalg.norm(core)) + g)


def _box_frame(b: Vec3, e: float) -> Bound:
    # Every bar's excess (o.x, |o.y + e| - e, ...) is >= o = |p| - b per component, so f >= sdBox(p, b), any e.
    return _box(b)


def _torus(t: tuple[float, float]) -> Bound:
    big, r = abs(float(t[0])), _pos(t[1])        # dist to the circle |t.x| in xz, minus t.y (t.x < 0: >= |p| - t.y)
    return _centred((big + r, r, big + r), big + r)


def _capped_torus(sc: tuple[float, float], ra: float, rb: float) -> Bound:
    s, c = float(sc[0]), float(sc[1])
    g = _pos(rb)
    ra = float(ra)
    reach = abs(ra) * max(1.0, math.hypot(s, c))
    if ra < 0.0 or s <= 0.0:
        # f = |(|x|, y, z) - ra dir| - rb with |ra dir| <= reach and dir in the xy plane
        return _centred((reach + g, reach + g, g), reach + g)
    # The nearest point is ra u for a unit u within angle a = atan2(s, c) of +y, or the end ra sc (mirrored in x).
    a = math.atan2(s, c)
    x_half = ra * max(math.sin(min(a, 0.5 * math.pi)), s)
    y_lo, y_hi = ra * min(math.cos(a), c), ra * max(1.0, c)
    return _make(np.array([-x_half - g, y_lo - g, -g]), np.array([x_half + g, y_hi + g, g]), np.zeros(3), reach + g)


def _link(le: float, r1: float, r2: float) -> Bound | None:
    if le < 0.0:
        return None
    r1, g = abs(float(r1)), _pos(r2)             # dist to the stadium curve (x, |y| - le clamped) minus r2
    return _centred((r1 + g, le + r1 + g, g), le + r1 + g)


def _capsule(a: Vec3, b: Vec3, r: float) -> Bound:
    return _balls(_v(a), _v(b), _pos(r), _pos(r))  # dist to the segment a-b minus r


def _vertical_capsule(h: float, r: float) -> Bound | None:
    if h < 0.0:                                  # clamp(p.y, 0, h) is undefined for h < 0
        return None
    return _balls(np.zeros(3), np.array([0.0, h, 0.0]), _pos(r), _pos(r))


def _capped_cylinder(*args: object) -> Bound | None:
    if len(args) == 2:                           # (h, r): monotone in h and r
        h, r = _pos(args[0]), _pos(args[1])  # type: ignore[arg-type]
        return _centred((r, h, r), math.hypot(r, h))
    a, b, r = _v(args[0]), _v(args[1]), _pos(args[2])  # type: ignore[arg-type]
    if not np.linalg.norm(b - a) > 0.0:
        return None
    return _discs(a, b, r, r)                    # (a, b, r): monotone in r


def _rounded_cylinder(ra: float, rb: float, h: float) -> Bound:
    core_r, core_h, g = _pos(2.0 * ra - rb), _pos(h), _pos(rb)   # cylinder(2ra - rb, h) offset by rb; monotone
    return _centred((core_r + g, core_h + g, core_r + g), math.hypot(core_r, core_h) + g)


def _capped_cone(*args: object) -> Bound | None:
    if len(args) == 3:                           # (h, r1, r2): r1 at y = -h, r2 at y = h
        h, r1, r2 = (float(x) for x in args)  # type: ignore[arg-type]
        if not (h > 0.0 and r1 >= 0.0 and r2 >= 0.0):
            return None
        return _discs(np.array([0.0, -h, 0.0]), np.array([0.0, h, 0.0]), r1, r2)
    a, b = _v(args[0]), _v(args[1])
    ra, rb = float(args[2]), float(args[3])  # type: ignore[arg-type]
    if not (np.linalg.norm(b - a) > 0.0 and ra >= 0.0 and rb >= 0.0):
        return None
    return _discs(a, b, ra, rb)                  # (a, b, ra, rb): ra at a, rb at b


def _round_cone(*args: object) -> Bound | None:
    if len(args) == 3:                           # (r1, r2, h): r1 at the origin, r2 at (0, h, 0)
        r1, r2, h = (float(x) for x in args)  # type: ignore[arg-type]
        a, b = np.zeros(3), np.array([0.0, h, 0.0])
    else:
        a, b = _v(args[0]), _v(args[1])
        r1, r2 = float(args[2]), float(args[3])  # type: ignore[arg-type]
    if not (r1 >= 0.0 and r2 >= 0.0 and np.linalg.norm(b - a) > abs(r1 - r2)):
        return None
    return _balls(a, b, r1, r2)


def _cone(c: tuple[float, float], h: float) -> Bound | None:
    s, co = float(c[0]), float(c[1])
    if not (h > 0.0 and s >= 0.0 and co > 0.0):
        return None
    rim = h * s / co                             # tip at the origin, base radius h tan a at y = -h
    return _discs(np.zeros(3), np.array([0.0, -h, 0.0]), 0.0, rim)


def _solid_angle(c: tuple[float, float], ra: float) -> Bound:
    s, co = float(c[0]), float(c[1])
    lam = math.hypot(s, co)
    if ra < 0.0 or s < 0.0 or lam == 0.0:
        r = _pos(ra)                             # f >= |p| - ra always
        return _centred((r, r, r), r)
    # f >= the distance to the sector of radius ra max(1, |c|) within a = atan2(c.x, c.y) of +y (a non-unit c
    # moves the edge point along the same ray, within that radius)
    big = ra * max(1.0, lam)
    a = math.atan2(s, co)
    rho = big * math.sin(min(a, 0.5 * math.pi))
    return _make(np.array([-rho, min(0.0, big * math.cos(a)), -rho]), np.array([rho, big, rho]), np.zeros(3), big)


def _cut_sphere(r: float, h: float) -> Bound | None:
    if not (r > 0.0 and abs(h) <= r):
        return None
    w = math.sqrt(r * r - h * h)                 # the cap y >= h of the ball r; rim radius w
    if h >= 0.0:                                 # the cap fits the ball of radius w about (0, h, 0)
        return _make(np.array([-w, h, -w]), np.array([w, r, w]), np.array([0.0, h, 0.0]), w)
    return _make(np.array([-r, h, -r]), np.array([r, r, r]), np.zeros(3), r)


def _cut_hollow_sphere(r: float, h: float, t: float) -> Bound | None:
    if not (r > 0.0 and abs(h) <= r):
        return None
    w = math.sqrt(r * r - h * h)                 # dist to the arc of the circle r below y = h, minus t
    g = _pos(t)
    rho = r if h >= 0.0 else w
    lo, hi = np.array([-rho - g, -r - g, -rho - g]), np.array([rho + g, h + g, rho + g])
    if h <= 0.0:                                 # the bowl fits the ball of radius w about (0, h, 0)
        return _make(lo, hi, np.array([0.0, h, 0.0]), w + g)
    return _make(lo, hi, np.zeros(3), r + g)


def _death_star(ra: float, rb: float, d: float) -> Bound | None:
    if not (ra > 0.0 and rb > 0.0 and abs(ra - rb) < d < ra + rb):
        return None
    # ball ra minus ball rb at (d, 0, 0): the part of ball ra beyond the rim plane x = rx lies in ball rb
    rx = (ra * ra - rb * rb + d * d) / (2.0 * d)
    ry = math.sqrt(max(ra * ra - rx * rx, 0.0))
    if rx >= 0.0:
        return _make(np.array([-ra, -ra, -ra]), np.array([rx, ra, ra]), np.zeros(3), ra)
    return _make(np.array([-ra, -ry, -ry]), np.array([rx, ry, ry]), np.array([rx, 0.0, 0.0]), ry)


def _vesica_segment(a: Vec3, b: Vec3, w: float) -> Bound | None:
    pa, pb = _v(a), _v(b)
    length = float(np.linalg.norm(pb - pa))
    if not (length > 0.0 and 0.0 < w <= 0.5 * length):
        return None
    # the lens lies in the cylinder of radius w about a-b, and in the ball of radius |b - a| / 2 about its middle
    cylinder = _discs(pa, pb, w, w)
    return _make(_v(cylinder.lo), _v(cylinder.hi), 0.5 * (pa + pb), 0.5 * length)


def _rhombus(la: float, lb: float, h: float, ra: float) -> Bound | None:
    if not (la >= 0.0 and lb >= 0.0 and la + lb > 0.0):
        return None
    g, hh = _pos(ra), _pos(h)                    # the rhombus grown by ra in xz, half height h; monotone in h, ra
    return _centred((la + g, hh, lb + g), math.hypot(max(la, lb) + g, hh))


def _hex_prism(h: tuple[float, float]) -> Bound | None:
    apothem, half_len = float(h[0]), _pos(h[1])
    if apothem < 0.0:
        return None
    corner = 2.0 * apothem / math.sqrt(3.0)      # vertices at x = +-2 h.x / sqrt(3), flat sides at y = +-h.x
    return _centred((corner, apothem, half_len), math.hypot(corner, half_len))


def _tri_prism(h: tuple[float, float]) -> Bound | None:
    size, half_len = float(h[0]), _pos(h[1])
    if size < 0.0:
        return None
    # Triangle: base y = -h.x / 2, apex (0, h.x), base corners x = +-(sqrt(3) / 2) h.x. f is the largest of five
    # unit-normal plane distances: at a nearest point x* of the prism, f(p) >= max n_i . (p - x*) over the planes
    # through x*, and the worst direction is at a corner (two sides 120 degrees apart and an end cap): 1/sqrt(5).
    half_w = 0.5 * math.sqrt(3.0) * size
    return _make(np.array([-half_w, -0.5 * size, -half_len]), np.array([half_w, size, half_len]), np.zeros(3),
                 math.hypot(size, half_len), slope=math.sqrt(5.0))


def _octahedron(s: float) -> Bound | None:
    if s < 0.0:
        return None
    return _centred((s, s, s), s)                # |x| + |y| + |z| <= s


def _octahedron_bound(s: float) -> Bound:
    r = _pos(s)                                  # (|p|_1 - s) / sqrt(3) >= (|p| - s+) / sqrt(3): K = ball(s+)
    return _centred((r, r, r), r, slope=math.sqrt(3.0))


def _pyramid(h: float) -> Bound | None:
    if not h > 0.0:
        return None
    c = min(max((h * h - 0.5) / (2.0 * h), 0.0), h)   # centre equidistant from the apex and the base corners
    return _make(np.array([-0.5, 0.0, -0.5]), np.array([0.5, h, 0.5]), np.array([0.0, c, 0.0]),
                 max(math.sqrt(0.5 + c * c), h - c))


def _ellipsoid(r: Vec3) -> Bound | None:
    semi = np.abs(_v(r))
    if not np.all(semi > 0.0):
        return None
    # f = (k0 - 1) / |s / r^2| at p = k0 s, s on the surface, and dist(p, E) <= |p - s| = (k0 - 1) |s|, so the
    # slope is max |s| |s / r^2| over the surface: by Kantorovich's inequality (R^2 + rho^2) / (2 R rho), R and
    # rho the largest and smallest semi-axes (1 for a sphere), reached far out along the worst direction.
    big, small = float(semi.max()), float(semi.min())
    return _centred(semi, big, slope=(big * big + small * small) / (2.0 * big * small))


def _triangle(a: Vec3, b: Vec3, c: Vec3) -> Bound | None:
    pa, pb, pc = _v(a), _v(b), _v(c)
    if not np.linalg.norm(np.cross(pb - pa, pc - pa)) > 0.0:
        return None                              # degenerate: the GLSL divides by |n| = 0
    return _points([pa, pb, pc])                 # the unsigned distance to the triangle


def _quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Bound | None:
    pa, pb, pc, pd = _v(a), _v(b), _v(c), _v(d)
    n = np.cross(pb - pa, pd - pa)
    nn = float(n @ n)
    if not nn > 0.0:
        return None
    # The inside test is the in-plane test of the polygon a, b, c', d (c' = c projected on the plane of a, b, d),
    # which is that polygon when it is convex; elsewhere f is the distance to an edge. So K lies in the hull of
    # a, b, c, d, c'.
    cp = pc - ((pc - pa) @ n) / nn * n
    ring = [pa, pb, cp, pd]
    for i in range(4):
        turn = np.cross(ring[i] - ring[i - 1], ring[(i + 1) % 4] - ring[i]) @ n
        if turn < 0.0:
            return None                          # not convex: the half-plane test is not the polygon
    return _points([pa, pb, pc, pd, cp])


# sdMandelbulb: beyond |p| = 1.5 it is |p| - 1.105, but between 1.105 and 1.5 the estimate is below |p| - 1.105
# (up to 1.64 times, measured by random search and local maximisation), so the ball of radius 1.105 would need
# slope 1.64. Measured the same way, |p| - f(p) <= 1.2211 for |p| > 1.105 (the worst at |p| -> 1.5): the ball of
# radius 1.25 keeps slope 1 with that margin. With MANDELBULB_FAR_BOUND 0 the raw estimate is used everywhere: it
# is 0.5 |p| ln |p| >= |p| beyond |p| = 16 (no iteration runs), and below that |p| - f(p) <= 1.3607 (worst near
# |p| = 2.7): the ball of radius 1.5. tests/test_scene_bounds.py samples both again.
MANDELBULB_BOUND_RADIUS = 1.25
MANDELBULB_RAW_BOUND_RADIUS = 1.5


def _mandelbulb(far_bound: bool = True) -> Bound:
    r = MANDELBULB_BOUND_RADIUS if far_bound else MANDELBULB_RAW_BOUND_RADIUS
    return _centred((r, r, r), r)


def _unbounded(*args: object) -> None:
    return None


# name -> rule(*args) -> the local Bound (None: unbounded, or arguments outside the primitive's domain). The
# comment: the set K the rule bounds, the box, the sphere; slope 1 unless given.
RULES: dict[str, Callable[..., Bound | None]] = {
    "sdSphere": _sphere,                   # ball s+: box +-s, sphere s
    "sdBox": _box,                         # box b+: sphere |b+|
    "sdRoundBox": _round_box,              # box(core = (b - r)+) grown by r+: box core + r+, sphere |core| + r+
    "sdBoxFrame": _box_frame,              # inside box b+ for any e: as sdBox
    "sdTorus": _torus,                     # circle |t.x| in xz grown by t.y+: box (R + r, r, R + r), sphere R + r
    "sdCappedTorus": _capped_torus,        # arc of ra within atan2(sc) of +y (and end ra sc) grown by rb+: its AABB
    "sdLink": _link,                       # stadium (r1, le) in xy grown by r2+: box (r1+r2, le+r1+r2, r2)
    "sdCapsule": _capsule,                 # segment a-b grown by r+: AABB of the two balls, sphere |b-a|/2 + r
    "sdVerticalCapsule": _vertical_capsule,  # segment (0,0,0)-(0,h,0) grown by r+ (h >= 0)
    "sdCappedCylinder": _capped_cylinder,  # (h, r): box (r, h, r), sphere hypot(r, h); (a, b, r): end discs' AABBs
    "sdRoundedCylinder": _rounded_cylinder,  # radius 2ra, half height h + rb: box, sphere hypot(core) + rb
    "sdCappedCone": _capped_cone,          # hull of the end discs (h, r1, r2) or (a, b, ra, rb): their AABBs, sphere
    "sdRoundCone": _round_cone,            # hull of balls r1, r2 (|r1 - r2| < length): their AABBs, sphere
    "sdCone": _cone,                       # tip 0, base disc h tan a at y = -h: box (R, [-h, 0], R), sphere
    "sdSolidAngle": _solid_angle,          # sector ra max(1, |c|) within atan2(c) of +y: (rho, [min(0, R cos a), R])
    "sdCutSphere": _cut_sphere,            # cap y >= h of ball r: box (w or r, [h, r]), sphere w about (0, h, 0)
    "sdCutHollowSphere": _cut_hollow_sphere,  # arc y <= h of circle r grown by t+: box ([-r, h]), sphere
    "sdDeathStar": _death_star,            # ball ra cut at x = rx: box x in [-ra, rx], sphere ra (or ry about rx)
    "sdVesicaSegment": _vesica_segment,    # cylinder w about a-b, ball |b - a| / 2 about the middle
    "sdRhombus": _rhombus,                 # box (la + ra, h, lb + ra), sphere hypot(max(la, lb) + ra, h)
    "sdHexPrism": _hex_prism,              # box (2 h.x / sqrt 3, h.x, h.y), sphere hypot
    "sdTriPrism": _tri_prism,              # box (sqrt3/2 h.x, [-h.x/2, h.x], h.y), sphere hypot(h.x, h.y); slope sqrt 5
    "sdOctahedron": _octahedron,           # box +-s, sphere s
    "sdOctahedronBound": _octahedron_bound,  # ball s+ ((|p|_1 - s) / sqrt3 >= (|p| - s) / sqrt3); slope sqrt 3
    "sdPyramid": _pyramid,                 # box (0.5, [0, h], 0.5), sphere through apex and base corners
    "sdEllipsoid": _ellipsoid,             # box |r|, sphere max|r|; slope (R^2 + rho^2) / (2 R rho)
    "udTriangle": _triangle,               # AABB of the corners, sphere about its centre
    "udQuad": _quad,                       # AABB of the corners and c projected on the plane (convex quads)
    "sdMandelbulb": _mandelbulb,           # ball 1.25, or 1.5 with MANDELBULB_FAR_BOUND 0 (measured, see above)
    "sdApollonian": _unbounded,            # tiles all space (the planes y = 0, +-2, ... are on its surface)
    "sdPlane": _unbounded,                 # a half space
    "sdCylinder": _unbounded,              # infinite along y
    "sdInfiniteCone": _unbounded,          # infinite
}


def _define(defines: Iterable[tuple[str, str]], name: str) -> str | None:
    found = None
    for key, value in defines:
        if key == name:
            found = value
    return found


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def local_bound(shape_name: str, args: tuple[object, ...],
                defines: Iterable[tuple[str, str]] | None = None) -> Bound | None:
    """The bound of a primitive in its own frame (GLSL name or alias, the scene's args); None where it is unbounded
    or the arguments are outside what the rule can prove. `defines` are the scene's [defines] (Scene.defines):
    with MANDELBULB_FAR_BOUND 0 sdMandelbulb's raw estimate needs the larger ball (MANDELBULB_RAW_BOUND_RADIUS);
    None (not known) takes the bound that holds under every setting."""
    prim = primitives().get(shape_name)
    rule = RULES.get(prim.name if prim else shape_name)
    if rule is None:
        return None
    if rule is _mandelbulb:
        far = None if defines is None else _define(defines, "MANDELBULB_FAR_BOUND")
        if far is not None and _number(far) is None:
            return None                          # not a number: the rule cannot tell what the GLSL does
        bound: Bound | None = _mandelbulb(defines is not None and (far is None or _number(far) != 0.0))
    else:
        bound = rule(*args)
    if bound is None or not all(math.isfinite(x) for x in (*bound.lo, *bound.hi, *bound.center, bound.radius)):
        return None
    return bound


def _local_to_world(obj: SceneObject) -> np.ndarray:
    """The rotation taking the object's frame to the world: the transpose of glsl.inverse_rotation's matrix, with
    its rule for a quaternion that is the identity to np.allclose (no rotation is emitted), mirrored here because
    glsl.py imports this module."""
    if obj.quaternion is not None:
        q = np.asarray(obj.quaternion, float)
        q = q / np.linalg.norm(q)
        if np.allclose(q, (0.0, 0.0, 0.0, 1.0)) or np.allclose(q, (0.0, 0.0, 0.0, -1.0)):
            return np.eye(3)
        return np.asarray(qToInverseMat3(q), float).T
    return np.asarray(qToInverseMat3(qFromEulerDeg(obj.rotation)), float).T


def object_bound(obj: SceneObject, defines: Iterable[tuple[str, str]] | None = None) -> Bound | None:
    """The world bound of a scene object, valid at every time (both animations over their whole waves); None where
    it is unbounded (repetition, an infinite primitive, arguments no rule covers). Pass the scene's defines
    (Scene.defines) for the tightest bound; without them it holds under every setting of the library's options."""
    if obj.repeat:
        return None
    local = local_bound(obj.shape.name, obj.args, defines)
    if local is None:
        return None
    s = obj.scale
    position = np.asarray(obj.position, float)
    lo_l, hi_l, c_l = np.asarray(local.lo), np.asarray(local.hi), np.asarray(local.center)
    if obj.animate_rotation.active:
        # every rotation about the object's origin: the ball about it holding the local sphere or the local box
        corner = float(np.linalg.norm(np.maximum(np.abs(lo_l), np.abs(hi_l))))
        reach = s * min(float(np.linalg.norm(c_l)) + local.radius, corner)
        center, radius = position, reach
        box_c, box_h = position, np.full(3, reach)
    else:
        rot = _local_to_world(obj)
        center, radius = position + rot @ (s * c_l), s * local.radius
        box_c = position + rot @ (s * 0.5 * (lo_l + hi_l))
        box_h = np.abs(rot) @ (s * 0.5 * (hi_l - lo_l))       # the AABB of the rotated box's 8 corners
    grow = local.slope * max(obj.round, 0.0)                   # f - round: grown by slope * round
    radius += grow
    box_h = box_h + grow
    if obj.animate_position.active:
        amplitude = np.abs(np.asarray(obj.animate_position.amplitude, float))
        box_h = box_h + amplitude
        radius += float(np.linalg.norm(amplitude))
    return _make(box_c - box_h, box_c + box_h, center, radius, local.slope)
