"""scene/bounds.py against the float64 twins (shadertoy_local.sdf, scene/twin.py's _object_distance).

Guarantee G: outside an object's Bound B, f(p) >= B.distance(p) / B.slope. It is checked for every primitive the
catalog knows, at hand-picked arguments (each branch of each rule, the clamped and fallback ones included) and
random valid ones, under random rotations, scales, rounds and animations at several time phases, at random points
and at points projected onto the surface (Newton steps along the numerical gradient), and again for every object
of the course and benchmark scenes at 10 phases. The operator formulas (skip conditions, reaches, intersect and
hull) are checked against the twins' operators, algebraically on random distances and on pairs of real shapes.
Tolerance: 1e-9 on f - distance / slope (the twins are float64; the bounds' arithmetic rounds at 1e-15)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import sdf
from shadertoy_local.scene.bounds import (
    MANDELBULB_BOUND_RADIUS,
    MANDELBULB_RAW_BOUND_RADIUS,
    RULES,
    Bound,
    blend_reach,
    can_skip,
    local_bound,
    object_bound,
    skip_margin,
    skip_threshold,
    smooth_union_reach,
)
from shadertoy_local.scene.catalog import Primitive, match_overload, primitives
from shadertoy_local.scene.model import SceneObject, Wave, load_scene
from shadertoy_local.scene.twin import _object_distance
from shadertoy_local.sdf.fractals import _mandelbulb_orbit

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-9
Args = tuple[object, ...]


def _sc(angle: float) -> tuple[float, float]:
    return (math.sin(angle), math.cos(angle))


# ---- arguments: every branch of every rule, then random valid ones -------------------------------------------

EDGE_ARGS: dict[str, list[Args]] = {
    "sdSphere": [(0.8,), (0.0,), (-0.5,)],
    "sdBox": [((0.9, 0.5, 0.7),), ((1.0, 0.0, 0.5),), ((-0.3, 0.5, 0.5),)],
    "sdRoundBox": [((0.9, 0.5, 0.7), 0.2), ((0.5, 0.3, 0.8), 0.4), ((0.5, 0.5, 0.5), -0.1)],
    "sdBoxFrame": [((0.9, 0.7, 0.6), 0.08), ((0.6, 0.4, 0.5), 0.3), ((0.5, 0.5, 0.5), -0.05)],
    "sdTorus": [((0.8, 0.25),), ((-0.5, 0.2),), ((0.5, -0.1),), ((0.2, 0.5),)],
    "sdCappedTorus": [(_sc(0.9), 0.8, 0.2), (_sc(2.5), 0.8, 0.1), (_sc(0.5 * math.pi), 0.6, 0.15),
                      ((0.0, 1.0), 0.5, 0.1), ((0.0, -1.0), 0.5, 0.1), ((0.6, 0.6), 0.7, 0.1),
                      ((0.3, 0.4), 0.7, 0.1), ((-0.5, 0.8), 0.5, 0.1), ((0.5, 0.8), -0.5, 0.1), (_sc(1.0), 0.6, -0.1)],
    "sdLink": [(0.4, 0.5, 0.15), (0.0, 0.5, 0.1), (0.4, -0.3, 0.1), (0.3, 0.4, -0.05)],
    "sdCapsule": [((-0.5, -0.3, 0.2), (0.6, 0.7, -0.4), 0.3), ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.4),
                  ((0.1, 0.0, 0.0), (0.9, 0.0, 0.0), -0.1)],
    "sdVerticalCapsule": [(1.2, 0.35), (0.0, 0.3), (0.8, -0.1)],
    "sdCappedCylinder": [(0.8, 0.5), (0.5, -0.1), (-0.2, 0.4), ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.3),
                         ((-0.4, -0.6, 0.1), (0.5, 0.7, -0.3), 0.4), ((0.3, -0.2, 0.1), (-0.5, 0.6, 0.7), -0.1)],
    "sdRoundedCylinder": [(0.35, 0.15, 0.6), (0.1, 0.5, 0.3), (0.3, 0.1, -0.2), (0.3, -0.1, 0.2)],
    "sdCappedCone": [(0.7, 0.8, 0.3), (0.5, 0.0, 0.4), (0.5, 0.6, 0.0),
                     ((-0.4, -0.6, 0.1), (0.5, 0.6, -0.3), 0.5, 0.2), ((0.0, 0.0, 0.0), (0.5, 1.0, 0.2), 0.0, 0.4)],
    "sdRoundCone": [(0.5, 0.2, 1.0), (0.1, 0.4, 0.6), ((-0.3, -0.6, 0.1), (0.4, 0.5, -0.2), 0.45, 0.2),
                    ((0.0, 0.0, 0.0), (1.0, 0.5, 0.0), 0.3, 0.5)],
    "sdCone": [(_sc(0.5), 1.2), ((0.3, 0.6), 0.8), (_sc(1.3), 0.4), ((0.0, 1.0), 0.7)],
    "sdSolidAngle": [(_sc(0.87), 1.1), (_sc(2.1), 1.0), ((0.9, 0.9), 0.7), ((0.3, 0.4), 0.8), ((-0.5, 0.8), 0.7),
                     ((0.0, 1.0), 0.6), ((0.0, -1.0), 0.6), (_sc(0.5 * math.pi), 0.5), (_sc(0.5), -0.3)],
    "sdCutSphere": [(0.9, 0.3), (0.9, -0.4), (1.0, 0.0), (1.0, 0.99), (1.0, -0.99)],
    "sdCutHollowSphere": [(0.9, 0.4, 0.08), (0.9, -0.3, 0.1), (1.0, 0.0, 0.05), (1.0, 0.5, -0.02)],
    "sdDeathStar": [(1.0, 0.8, 0.9), (1.0, 1.3, 0.5), (0.5, 0.3, 0.7), (1.0, 0.4, 1.3)],
    "sdVesicaSegment": [((0.0, -0.7, 0.0), (0.0, 0.7, 0.0), 0.1), ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.5),
                        ((-0.5, -0.2, 0.1), (0.5, 0.4, -0.2), 0.25)],
    "sdRhombus": [(0.6, 0.3, 0.2, 0.1), (0.6, 0.0, 0.2, 0.05), (0.5, 0.4, -0.1, 0.1), (0.5, 0.4, 0.1, -0.05)],
    "sdHexPrism": [((0.5, 0.3),), ((0.4, -0.1),), ((0.0, 0.4),)],
    "sdTriPrism": [((0.8, 0.4),), ((0.5, 0.0),), ((0.6, -0.2),), ((0.0, 0.3),)],
    "sdOctahedron": [(1.0,), (0.0,)],
    "sdOctahedronBound": [(1.0,), (-0.3,)],
    "sdPyramid": [(1.0,), (0.2,), (3.0,)],
    "sdEllipsoid": [((1.0, 0.5, 0.3),), ((-0.4, 0.8, 0.6),), ((0.5, 0.5, 0.5),), ((2.0, 0.1, 0.4),)],
    "udTriangle": [((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
                   ((0.1, 0.2, -0.3), (-0.8, 0.5, 0.4), (0.6, -0.7, 0.9))],
    "udQuad": [((-0.5, 0.0, -0.5), (0.5, 0.0, -0.5), (0.5, 0.0, 0.5), (-0.5, 0.0, 0.5)),
               ((-0.5, 0.0, 0.5), (0.5, 0.0, 0.5), (0.5, 0.0, -0.5), (-0.5, 0.0, -0.5)),
               ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 0.5, 1.0), (0.0, 0.0, 1.0)),
               # c off the plane of a, b, d, its projection outside the corners' AABB
               ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 3.0, -1.0), (0.0, 0.5, 0.5))],
    "sdMandelbulb": [()],
}

# Arguments no rule can prove a bound for (or that the GLSL does not define): None.
UNPROVABLE: list[tuple[str, Args]] = [
    ("sdLink", (-0.1, 0.5, 0.1)), ("sdVerticalCapsule", (-0.5, 0.2)),
    ("sdCappedCylinder", ((0.2, 0.3, 0.4), (0.2, 0.3, 0.4), 0.5)), ("sdCappedCone", (0.0, 0.3, 0.2)),
    ("sdCappedCone", (0.5, -0.1, 0.2)), ("sdRoundCone", (0.6, 0.1, 0.4)), ("sdCone", ((0.5, 0.0), 1.0)),
    ("sdCone", ((0.5, 0.8), -1.0)), ("sdCutSphere", (1.0, 1.2)), ("sdCutHollowSphere", (1.0, -1.1, 0.1)),
    ("sdDeathStar", (1.0, 0.5, 2.0)), ("sdDeathStar", (1.0, 0.2, 0.5)),
    ("sdVesicaSegment", ((0, 0, 0), (1, 0, 0), 0.6)),
    ("sdRhombus", (-0.5, 0.4, 0.2, 0.1)), ("sdHexPrism", ((-0.5, 0.3),)), ("sdTriPrism", ((-0.5, 0.3),)),
    ("sdOctahedron", (-1.0,)), ("sdPyramid", (0.0,)), ("sdEllipsoid", ((1.0, 0.0, 0.5),)),
    ("udTriangle", ((0, 0, 0), (1, 1, 1), (2, 2, 2))),
    ("udQuad", ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.3, 0.3, 0.0), (0.0, 1.0, 0.0))),   # not convex
]


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _p3(rng: np.random.Generator, s: float = 1.0) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in rng.uniform(-s, s, 3))
    return (x, y, z)


def _planar_convex_quad(rng: np.random.Generator) -> Args:
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, 4))
    if np.max(np.diff(np.r_[angles, angles[0] + 2.0 * math.pi])) >= math.pi:  # keep the centre inside
        angles = np.array([0.3, 1.9, 3.4, 5.0]) + rng.uniform(0.0, 0.5)
    radii = rng.uniform(0.4, 1.0, 4)
    frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    origin = rng.uniform(-0.3, 0.3, 3)
    return tuple(tuple(float(v) for v in origin + frame[:, 0] * r * math.cos(a) + frame[:, 1] * r * math.sin(a))
                 for a, r in zip(angles, radii, strict=True))


def _random_cap(rng: np.random.Generator) -> Args:
    r = _u(rng, 0.4, 1.2)
    return (r, _u(rng, -0.95, 0.95) * r)


def _random_death_star(rng: np.random.Generator) -> Args:
    ra, rb = _u(rng, 0.4, 1.2), _u(rng, 0.2, 1.2)
    return (ra, rb, _u(rng, abs(ra - rb) + 0.02, ra + rb - 0.02))


def _random_vesica(rng: np.random.Generator) -> Args:
    a, b = np.array(_p3(rng)), np.array(_p3(rng))
    return (tuple(a), tuple(b), _u(rng, 0.05, 0.5) * float(np.linalg.norm(b - a)))


RANDOM_ARGS: dict[str, Callable[[np.random.Generator], Args]] = {
    "sdSphere": lambda g: (_u(g, 0.2, 1.5),),
    "sdBox": lambda g: (tuple(abs(v) + 0.05 for v in _p3(g)),),
    "sdRoundBox": lambda g: (b := tuple(abs(v) + 0.1 for v in _p3(g)), _u(g, 0.0, min(b))),
    "sdBoxFrame": lambda g: (b := tuple(abs(v) + 0.1 for v in _p3(g)), _u(g, 0.01, 0.5 * min(b))),
    "sdTorus": lambda g: ((big := _u(g, 0.3, 1.5), _u(g, 0.05, big)),),
    "sdCappedTorus": lambda g: (_sc(_u(g, 0.05, math.pi - 0.05)), _u(g, 0.3, 1.2), _u(g, 0.02, 0.3)),
    "sdLink": lambda g: (_u(g, 0.0, 0.8), _u(g, 0.2, 0.8), _u(g, 0.02, 0.2)),
    "sdCapsule": lambda g: (_p3(g), _p3(g), _u(g, 0.05, 0.5)),
    "sdVerticalCapsule": lambda g: (_u(g, 0.0, 1.5), _u(g, 0.05, 0.5)),
    "sdCappedCylinder": lambda g: (_u(g, 0.1, 1.0), _u(g, 0.1, 1.0)) if g.random() < 0.5
    else (_p3(g), _p3(g), _u(g, 0.05, 0.6)),
    "sdRoundedCylinder": lambda g: (ra := _u(g, 0.1, 0.6), _u(g, 0.0, 2.0 * ra), _u(g, 0.05, 0.8)),
    "sdCappedCone": lambda g: (_u(g, 0.1, 1.0), _u(g, 0.0, 0.8), _u(g, 0.0, 0.8)) if g.random() < 0.5
    else (_p3(g), _p3(g), _u(g, 0.0, 0.6), _u(g, 0.0, 0.6)),
    "sdRoundCone": lambda g: (r1 := _u(g, 0.05, 0.6), r2 := _u(g, 0.05, 0.6), abs(r1 - r2) + _u(g, 0.05, 1.0))
    if g.random() < 0.5 else ((a := _p3(g)), tuple(np.add(a, 2.0 * np.array(_p3(g)) + 0.8)), _u(g, 0.05, 0.5),
                              _u(g, 0.05, 0.5)),
    "sdCone": lambda g: (_sc(_u(g, 0.05, 1.45)), _u(g, 0.2, 1.5)),
    "sdSolidAngle": lambda g: (_sc(_u(g, 0.05, math.pi - 0.05)), _u(g, 0.3, 1.3)),
    "sdCutSphere": _random_cap,
    "sdCutHollowSphere": lambda g: (*_random_cap(g), _u(g, 0.01, 0.15)),
    "sdDeathStar": _random_death_star,
    "sdVesicaSegment": _random_vesica,
    "sdRhombus": lambda g: (_u(g, 0.1, 1.0), _u(g, 0.1, 1.0), _u(g, 0.02, 0.5), _u(g, 0.0, 0.2)),
    "sdHexPrism": lambda g: ((_u(g, 0.1, 1.0), _u(g, 0.05, 1.0)),),
    "sdTriPrism": lambda g: ((_u(g, 0.1, 1.2), _u(g, 0.05, 1.0)),),
    "sdOctahedron": lambda g: (_u(g, 0.2, 1.5),),
    "sdOctahedronBound": lambda g: (_u(g, 0.2, 1.5),),
    "sdPyramid": lambda g: (_u(g, 0.1, 2.5),),
    "sdEllipsoid": lambda g: (tuple(abs(v) + 0.08 for v in _p3(g)),),
    "udTriangle": lambda g: (_p3(g), _p3(g), _p3(g)),
    "udQuad": _planar_convex_quad,
    "sdMandelbulb": lambda g: (),
}
BOUNDED = sorted(RANDOM_ARGS)
UNBOUNDED = ["sdApollonian", "sdCylinder", "sdInfiniteCone", "sdPlane"]


# ---- helpers --------------------------------------------------------------------------------------------------

def make_object(name: str, args: Args, **fields: object) -> SceneObject:
    """A SceneObject as the scene loader builds it (overload matched, numbers as floats)."""
    prim = primitives()[name]
    overload = match_overload(prim, [list(a) if isinstance(a, tuple) else a for a in args])
    assert overload is not None, (name, args)
    clean = tuple(tuple(float(x) for x in a) if isinstance(a, tuple) else float(a) for a in args)  # type: ignore
    return SceneObject(shape=prim, overload=overload, args=clean, **fields)  # type: ignore[arg-type]


def random_variants(name: str, args: Args, rng: np.random.Generator) -> list[SceneObject]:
    """The object plain, then rotated/scaled/rounded, by quaternion with a moving position, and tumbling."""
    euler = tuple(float(v) for v in rng.uniform(-180.0, 180.0, 3))
    quat = tuple(float(v) for v in rng.normal(size=4))
    amplitude = _p3(rng)
    return [
        make_object(name, args),
        make_object(name, args, position=_p3(rng, 2.0), rotation=euler, scale=_u(rng, 0.4, 2.5),
                    round=_u(rng, 0.0, 0.2)),
        make_object(name, args, position=_p3(rng, 2.0), quaternion=quat, scale=_u(rng, 0.5, 2.0),
                    animate_position=Wave(amplitude, _u(rng, 0.3, 3.0))),
        make_object(name, args, position=_p3(rng, 2.0), rotation=euler, round=_u(rng, 0.0, 0.1),
                    animate_rotation=Wave(_p3(rng, 90.0), _u(rng, 0.3, 3.0)),
                    animate_position=Wave(amplitude, _u(rng, 0.3, 3.0))),
    ]


def sample_points(bound: Bound, rng: np.random.Generator, n: int) -> np.ndarray:
    """Points in and around the bound's box, near its faces, and far out."""
    lo, hi = np.asarray(bound.lo), np.asarray(bound.hi)
    centre, size = 0.5 * (lo + hi), max(0.5 * float(np.max(hi - lo)), 0.05)
    k = n // 4
    box = rng.uniform(lo - 0.5 * size, hi + 0.5 * size, (k, 3))
    blob = centre + rng.normal(scale=size, size=(k, 3))
    d = rng.normal(size=(k, 3))
    far = centre + d / np.linalg.norm(d, axis=1)[:, None] * (size * rng.uniform(1.0, 8.0, k))[:, None]
    # just outside a face of the box: move a box point onto one face and out by a little
    face = rng.uniform(lo, hi, (n - 3 * k, 3))
    axis = rng.integers(0, 3, len(face))
    side = rng.random(len(face)) < 0.5
    rows = np.arange(len(face))
    face[rows, axis] = np.where(side, hi[axis], lo[axis]) + np.where(side, 1.0, -1.0) * rng.uniform(0, 0.05 * size,
                                                                                                      len(face))
    return np.concatenate([box, blob, far, face])


def project_to_surface(f: Callable[[np.ndarray], np.ndarray], p: np.ndarray, size: float,
                       steps: int = 4) -> np.ndarray:
    """Newton steps p - f grad f / |grad f|^2, by forward differences a thousandth of |f| long (so they stay on one
    side of an unsigned surface): one step lands on the surface of an exact field, to about 1e-9."""
    v = f(p)
    for _ in range(steps):
        h = np.clip(1e-3 * np.abs(v), 1e-13 * size, 1e-6 * size)
        offsets = np.eye(3)[:, None, :] * h[None, :, None]
        values = f((p[None, :, :] + offsets).reshape(-1, 3)).reshape(3, len(p))   # one call for the 3 steps
        grad = ((values - v) / h).T
        gg = np.sum(grad * grad, axis=1)
        step = np.where(gg > 1e-12, v / np.maximum(gg, 1e-12), 0.0)
        p = p - step[:, None] * grad
        v = f(p)
    return p


def check_guarantee(bound: Bound, values: np.ndarray, points: np.ndarray, what: str) -> int:
    """Assert G at the points outside the bound; returns how many were outside."""
    dist = bound.distance(points)
    outside = dist > 0.0
    short = values - dist / bound.slope
    bad = outside & (short < -TOL * (1.0 + np.abs(dist)))
    if bad.any():
        i = int(np.argmin(np.where(bad, short, np.inf)))
        raise AssertionError(f"{what}: f = {values[i]:.6g} < distance {dist[i]:.6g} / slope {bound.slope:.4g} at "
                             f"p = {points[i].tolist()} ({int(bad.sum())} of {len(points)} points); {bound}")
    return int(outside.sum())


def check_object(obj: SceneObject, bound: Bound, rng: np.random.Generator, what: str, times: list[float],
                 n: int = 800, projected_times: int = 3) -> None:
    """G for obj at each time at random points, and at the first few times at points projected onto its surface."""
    size = max(0.5 * float(np.max(np.subtract(bound.hi, bound.lo))), 0.05)
    points = sample_points(bound, rng, n)
    for i, t in enumerate(times):
        def f(p: np.ndarray, t: float = t) -> np.ndarray:
            return _object_distance(obj, p, t)
        if i < projected_times:
            both = np.concatenate([points, project_to_surface(f, points[: n // 3], size, steps=3)])
        else:
            both = points
        check_guarantee(bound, f(both), both, f"{what} at t = {t:g}")


# ---- the table ------------------------------------------------------------------------------------------------

def test_every_catalog_primitive_has_a_rule():
    names = {p.name for p in primitives().values()}
    assert names == set(RULES), f"missing rules: {sorted(names - set(RULES))}; stale: {sorted(set(RULES) - names)}"
    assert set(BOUNDED) | set(UNBOUNDED) == names      # and this file tests every one
    assert set(EDGE_ARGS) == set(BOUNDED)


@pytest.mark.parametrize("name", UNBOUNDED)
def test_unbounded_primitives_have_no_bound_and_reach_far(name):
    """None is justified: each has surface (f <= 0) a thousand units out."""
    args, far = {"sdPlane": (((0.0, 1.0, 0.0), 0.5), [0.0, -1000.0, 300.0]),
                 "sdCylinder": (((0.2, -0.3, 0.6),), [0.2, 1000.0, -0.3]),
                 "sdInfiniteCone": ((_sc(0.5),), [0.0, -1000.0, 0.0]),
                 "sdApollonian": ((), [1000.3, 0.0, -700.1])}[name]
    assert local_bound(name, args) is None
    assert object_bound(make_object(name, args)) is None
    assert float(primitives()[name].twin()(np.array([far]), *args)[0]) <= 0.0


def test_aliases_and_repetition():
    assert local_bound("sphere", (1.0,)) == local_bound("sdSphere", (1.0,))
    assert local_bound("not_a_primitive", ()) is None
    assert object_bound(make_object("sdSphere", (1.0,), repeat=4.0)) is None   # opRepetition tiles every axis


@pytest.mark.parametrize(("name", "args"), UNPROVABLE, ids=[f"{n}{a}" for n, a in UNPROVABLE])
def test_arguments_outside_a_rule_give_none(name, args):
    assert local_bound(name, args) is None


def raw_mandelbulb(p: np.ndarray) -> np.ndarray:
    """sdMandelbulb under MANDELBULB_FAR_BOUND 0: the estimate everywhere (the twin always has the far bound)."""
    m, dz, _ = _mandelbulb_orbit(np.asarray(p, float))
    m = np.maximum(m, 1e-30)
    return 0.25 * np.log(m) * np.sqrt(m) / dz


class RawMandelbulb(Primitive):
    def twin(self) -> Callable[..., object]:
        return raw_mandelbulb


def with_defines(obj: SceneObject, defines: tuple[tuple[str, str], ...]) -> SceneObject:
    """The object as the GLSL evaluates it under the scene's defines (only MANDELBULB_FAR_BOUND matters)."""
    if obj.shape.name == "sdMandelbulb" and ("MANDELBULB_FAR_BOUND", "0") in defines:
        return replace(obj, shape=RawMandelbulb(**vars(obj.shape)))
    return obj


def _shell(rng: np.random.Generator, n: int, r_max: float) -> tuple[np.ndarray, np.ndarray]:
    d = rng.normal(size=(n, 3))
    r = np.concatenate([rng.uniform(1.105, r_max, n // 2), 1.5 - rng.uniform(0.0, 0.02, n // 4),
                        rng.uniform(2.4, 3.0, n - n // 2 - n // 4)])
    return d / np.linalg.norm(d, axis=1)[:, None] * r[:, None], r


def test_mandelbulb_balls_hold_in_the_shell():
    """Between the escape radius 1.105 and 1.5 the estimate is below |p| - 1.105 (so that ball would need a
    slope) but above |p| - 1.25; the raw estimate (MANDELBULB_FAR_BOUND 0) stays above |p| - 1.5 out to 16, where
    it becomes 0.5 |p| ln |p| without iterating, and dips below |p| - 1.25 (so it needs the larger ball)."""
    rng = np.random.default_rng(7)
    p, r = _shell(rng, 40000, 1.5)
    p, r = p[r <= 1.5], r[r <= 1.5]
    est = sdf.sdMandelbulb(p)
    assert np.max((r - 1.105) / est) > 1.5
    assert np.max(r - est) < MANDELBULB_BOUND_RADIUS - 0.02
    p, r = _shell(rng, 40000, 16.0)
    raw = raw_mandelbulb(p)
    assert MANDELBULB_BOUND_RADIUS < np.max(r - raw) < MANDELBULB_RAW_BOUND_RADIUS - 0.1
    far = np.array([[16.5, 0.0, 0.0], [0.0, 300.0, 0.0]])
    size = np.linalg.norm(far, axis=1)
    np.testing.assert_allclose(raw_mandelbulb(far), 0.5 * size * np.log(size))
    obj = make_object("sdMandelbulb", ())
    raw_bound = object_bound(obj, (("MANDELBULB_FAR_BOUND", "0"),))
    assert raw_bound is not None and raw_bound.radius == MANDELBULB_RAW_BOUND_RADIUS
    assert object_bound(obj, (("MANDELBULB_FAR_BOUND", "1"),)) == object_bound(obj, ())
    assert object_bound(obj, ()).radius == MANDELBULB_BOUND_RADIUS
    assert object_bound(obj) == raw_bound          # defines unknown: the bound that holds under both settings
    assert object_bound(obj, (("MANDELBULB_FAR_BOUND", "yes"),)) is None
    for i, variant in enumerate(random_variants("sdMandelbulb", (), rng)):
        bound = object_bound(variant, (("MANDELBULB_FAR_BOUND", "0"),))
        assert bound is not None
        check_object(with_defines(variant, (("MANDELBULB_FAR_BOUND", "0"),)), bound, rng, f"raw bulb variant {i}",
                     [0.0, 3.7], n=600)


# ---- G for every primitive ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", BOUNDED)
def test_guarantee_for_every_primitive(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    arg_sets = EDGE_ARGS[name] + [RANDOM_ARGS[name](rng) for _ in range(2 if name != "sdMandelbulb" else 0)]
    for j, args in enumerate(arg_sets):
        local = local_bound(name, args)
        assert local is not None, f"{name}{args}: expected a bound"
        variants = random_variants(name, args, rng)
        if j < len(EDGE_ARGS[name]):        # a hand-picked set: plain and one transformed variant, in turn
            variants = [variants[0], variants[1 + j % 3]]
        for i, obj in enumerate(variants):
            bound = object_bound(obj, ())
            assert bound is not None
            animated = obj.animate_position.active or obj.animate_rotation.active
            times = [float(t) for t in rng.uniform(0.0, 20.0, 2)] if animated else [0.0]
            check_object(obj, bound, rng, f"{name}{args} variant {i}", times)


@pytest.mark.parametrize("name", [n for n in BOUNDED if n != "sdMandelbulb"])
def test_local_boxes_are_tight(name):
    """The rules are not just safe: at the first hand-picked and at random valid arguments the surface reaches
    within 3 % of every face of the local box. (The clamped and fallback branches are loose by design, and the
    vesica's box is its cylinder's, tight only along the axes: its first arguments are axis-aligned.)"""
    rng = np.random.default_rng(3)
    arg_sets = EDGE_ARGS[name][:1] + ([] if name == "sdVesicaSegment" else [RANDOM_ARGS[name](rng) for _ in range(2)])
    for args in arg_sets:
        bound = local_bound(name, args)
        assert bound is not None
        lo, hi = np.asarray(bound.lo), np.asarray(bound.hi)
        size = float(np.max(hi - lo))
        fn = primitives()[name].twin()

        def f(p: np.ndarray, fn=fn, args=args) -> np.ndarray:
            return np.asarray(fn(p, *args), float)
        start = rng.uniform(lo - 0.3 * size, hi + 0.3 * size, (2500, 3))
        surface = project_to_surface(f, start, size, steps=4)
        surface = surface[np.abs(f(surface)) < 1e-9]
        assert len(surface) > 500, f"{name}{args}: too few surface points"
        reach_lo, reach_hi = surface.min(axis=0), surface.max(axis=0)
        slack = np.maximum(reach_lo - lo, hi - reach_hi)
        assert np.all(slack <= 0.03 * size), f"{name}{args}: box {lo}..{hi}, surface {reach_lo}..{reach_hi}"


def test_slopes_are_needed_and_tight():
    """Far out along the worst direction, distance / f tends to the stated slope from below."""
    # sdTriPrism from a base corner between a side, the base and an end cap: -> sqrt(5)
    hx, hy = 0.8, 0.4
    corner = np.array([0.5 * math.sqrt(3.0) * hx, -0.5 * hx, hy])
    m = np.array([math.cos(math.radians(-30.0)), math.sin(math.radians(-30.0)), 0.0])
    u = 2.0 / math.sqrt(5.0) * m + 1.0 / math.sqrt(5.0) * np.array([0.0, 0.0, 1.0])
    cases = [("sdTriPrism", ((hx, hy),), corner + 1e4 * u)]
    # sdOctahedronBound along an axis: exactly sqrt(3)
    cases.append(("sdOctahedronBound", (1.0,), np.array([1e4, 0.0, 0.0])))
    # sdEllipsoid with half its weight on the largest and half on the smallest axis: Kantorovich's bound
    r = (1.0, 0.5, 0.3)
    s = np.array([r[0] / math.sqrt(2.0), 0.0, r[2] / math.sqrt(2.0)])
    cases.append(("sdEllipsoid", (r,), 1e4 * s))
    for name, args, p in cases:
        bound = local_bound(name, args)
        assert bound is not None and bound.slope > 1.0
        f = float(primitives()[name].twin()(p[None, :], *args)[0])
        ratio = float(bound.distance(p[None, :])[0]) / f
        assert 0.999 * bound.slope < ratio <= bound.slope * (1.0 + 1e-12), (name, ratio, bound.slope)
    assert local_bound("sdEllipsoid", (r,)).slope == pytest.approx((1.0 + 0.09) / 0.6)


def test_guarantee_is_outside_only():
    """Inside its bound a lower-bound field can be below distance / slope (here the centre of a flat tri prism),
    which is why can_skip asks for a positive distance."""
    obj = make_object("sdTriPrism", ((0.8, 0.05),))
    bound = object_bound(obj)
    assert bound is not None
    centre = np.zeros((1, 3))
    f, dist = _object_distance(obj, centre, 0.0), bound.distance(centre)
    assert dist[0] < 0.0 and f[0] < dist[0] / bound.slope
    assert not can_skip("union", 0.0, dist / bound.slope, f - 1.0)[0]


def test_transforms_are_applied():
    """Scale, rotation, round and animation each move the bound the way the formulas say."""
    base = object_bound(make_object("sdBox", ((1.0, 0.5, 0.25),)))
    assert base is not None and base.lo == (-1.0, -0.5, -0.25) and base.hi == (1.0, 0.5, 0.25)
    turned = object_bound(make_object("sdBox", ((1.0, 0.5, 0.25),), rotation=(0.0, 0.0, 90.0), position=(1, 2, 3),
                                      scale=2.0, round=0.1))
    assert turned is not None
    np.testing.assert_allclose(turned.lo, (1 - 1.1, 2 - 2.1, 3 - 0.6), atol=1e-12)
    np.testing.assert_allclose(turned.hi, (1 + 1.1, 2 + 2.1, 3 + 0.6), atol=1e-12)
    moving = object_bound(make_object("sdSphere", (1.0,), animate_position=Wave((0.0, 2.0, -1.0), 1.0)))
    assert moving is not None
    np.testing.assert_allclose(moving.lo, (-1.0, -3.0, -2.0))
    np.testing.assert_allclose(moving.hi, (1.0, 3.0, 2.0))
    tumbling = object_bound(make_object("sdVerticalCapsule", (2.0, 0.5), animate_rotation=Wave((10, 0, 0), 1.0)))
    assert tumbling is not None        # |local centre| + local radius: 1 + 1.5 about the object's origin
    assert tumbling.radius == pytest.approx(2.5) and tumbling.center == (0.0, 0.0, 0.0)
    # a quaternion within np.allclose of the identity is emitted as no rotation at all (glsl.inverse_rotation)
    almost = make_object("sdBox", ((10.0, 0.1, 0.1),), quaternion=(0.0, 0.0, 5e-9, 1.0))
    assert object_bound(almost) == object_bound(make_object("sdBox", ((10.0, 0.1, 0.1),)))
    slope = local_bound("sdEllipsoid", ((1.0, 0.5, 0.3),)).slope
    rounded = object_bound(make_object("sdEllipsoid", ((1.0, 0.5, 0.3),), round=0.1))
    assert rounded is not None and rounded.hi[0] == pytest.approx(1.0 + slope * 0.1)


# ---- the Bound's own methods ----------------------------------------------------------------------------------

def random_bound(rng: np.random.Generator, slope: float = 1.0) -> Bound:
    c = rng.uniform(-1.0, 1.0, 3)
    h = rng.uniform(0.1, 1.0, 3)
    sc = c + rng.uniform(-0.3, 0.3, 3)
    return Bound(tuple(sc), float(rng.uniform(0.3, 1.5)), tuple(c - h), tuple(c + h), slope)


def test_bound_distance_grown_intersect_hull():
    rng = np.random.default_rng(11)
    p = rng.uniform(-4.0, 4.0, (4000, 3))
    for _ in range(20):
        b = random_bound(rng, float(rng.uniform(1.0, 2.0)))
        lo, hi = np.asarray(b.lo), np.asarray(b.hi)
        expect = np.maximum(sdf.sdSphere(p - b.center, b.radius), sdf.sdBox(p - 0.5 * (lo + hi), 0.5 * (hi - lo)))
        np.testing.assert_allclose(b.distance(p), expect, atol=1e-14)
        g = b.grown(0.3)
        assert g.radius == pytest.approx(b.radius + 0.3 * b.slope)
        np.testing.assert_allclose(g.hi, hi + 0.3 * b.slope)
        assert np.all(g.distance(p) <= b.distance(p) - 0.3 * b.slope + 1e-12)
        other = random_bound(rng)
        both = b.intersect(other)
        h = b.hull(other)
        inside_both = (b.distance(p) <= 0) & (other.distance(p) <= 0)
        if both is None:
            assert not inside_both.any()
        else:
            assert np.all(both.distance(p)[inside_both] <= 1e-12)
        inside_either = (b.distance(p) <= 0) | (other.distance(p) <= 0)
        assert np.all(h.distance(p)[inside_either] <= 1e-12)
    with pytest.raises(ValueError, match="c >= 0"):
        b.grown(-1.0)
    far = Bound((10.0, 0.0, 0.0), 1.0, (9.0, -1.0, -1.0), (11.0, 1.0, 1.0))
    assert far.intersect(Bound((0.0, 0.0, 0.0), 1.0, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))) is None


# ---- the operators ------------------------------------------------------------------------------------------

def random_distances(rng: np.random.Generator, n: int, k: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (d, o) spread over the blend zone and beyond, with exact ties and 4k gaps."""
    d = rng.uniform(-3.0, 3.0, n)
    o = d + rng.uniform(-6.0 * k - 0.1, 6.0 * k + 0.1, n)
    o[: n // 10] = d[: n // 10] + 4.0 * k
    o[n // 10: n // 5] = -d[n // 10: n // 5] + 4.0 * k
    return d, o


@pytest.mark.parametrize("k", [0.0, 0.05, 0.3])
def test_operator_algebra(k):
    """The skip conditions give the operator's exact value; the reaches hold and 4k is their supremum."""
    rng = np.random.default_rng(int(k * 100) + 1)
    d, o = random_distances(rng, 200_000, k)
    union = sdf.opSmoothUnion(d, o, k) if k else np.minimum(d, o)
    cut = sdf.opSmoothSubtraction(o, d, k) if k else np.maximum(-o, d)
    inter = sdf.opSmoothIntersection(d, o, k) if k else np.maximum(d, o)
    lower = o - rng.uniform(0.0, 0.5, len(o)) * (rng.random(len(o)) < 0.5)     # any L <= o, half of them = o
    for op, value in (("union", union), ("subtraction", cut)):
        skip = can_skip(op, k, lower, d)
        assert skip.mean() > 0.1
        assert np.array_equal(value[skip], d[skip]), op
        # and the threshold is the exact condition: at L = o, wherever o > 0 and the value is d, L >= threshold
        # or the operator returns d for another reason (min picks d with o < d + 4k only when the blend is 0)
        exact = (o > 0) & (o >= skip_threshold(op, k, d))
        assert np.array_equal(value[exact], d[exact])
    assert skip_margin("union", k) == skip_margin("subtraction", k) == 4.0 * k
    assert skip_margin("intersection", k) == math.inf and not can_skip("intersection", k, lower, d).any()
    # smooth union: min - k <= U <= min; U != d only where o <= U + 4k
    assert np.all(union >= np.minimum(d, o) - smooth_union_reach(k) - 1e-15) and np.all(union <= np.minimum(d, o))
    changed = union != d
    assert np.all(o[changed] <= union[changed] + blend_reach(k) + 1e-12)
    # smooth subtraction: S >= d, and S != d only where o <= 4k - S
    assert np.all(cut >= d)
    changed = cut != d
    assert np.all(o[changed] <= blend_reach(k) - cut[changed] + 1e-12)
    # intersection: never below max(d, o)
    assert np.all(inter >= np.maximum(d, o))
    if k:
        # the supremum: o - d just under 4k makes o - U approach 4k
        d0 = np.zeros(1000)
        o0 = 4.0 * k * (1.0 - np.geomspace(1e-8, 1e-2, 1000))
        assert np.max(o0 - sdf.opSmoothUnion(d0, o0, k)) > 0.999 * 4.0 * k
        assert np.max(-d0 + o0 + sdf.opSmoothSubtraction(o0 - d0, d0, k) - o0) > 0.0
    with pytest.raises(ValueError, match="op must be"):
        skip_margin("xor", k)


def _random_object(rng: np.random.Generator) -> SceneObject:
    name = str(rng.choice([n for n in BOUNDED if n != "sdMandelbulb"]))
    return random_variants(name, RANDOM_ARGS[name](rng), rng)[int(rng.integers(0, 4))]


def test_operators_on_shapes():
    """Pairs of random objects: skipping gives the operator's value; the smooth union's surface lies in
    Bd.grown(k) | Bo.grown(k) and in {d <= 0} | Bo.grown(4k); intersect and hull satisfy G for max and min."""
    rng = np.random.default_rng(5)
    skipped = 0
    for trial in range(30):
        a, b = _random_object(rng), _random_object(rng)
        ba, bb = object_bound(a), object_bound(b)
        assert ba is not None and bb is not None
        k = float(rng.choice([0.0, 0.02, 0.1, 0.4]))
        t = float(rng.uniform(0.0, 10.0))
        points = np.concatenate([sample_points(ba, rng, 400), sample_points(bb, rng, 400)])
        d, o = _object_distance(a, points, t), _object_distance(b, points, t)
        lower = bb.distance(points) / bb.slope
        union = sdf.opSmoothUnion(d, o, k) if k else np.minimum(d, o)
        cut = sdf.opSmoothSubtraction(o, d, k) if k else np.maximum(-o, d)
        for op, value in (("union", union), ("subtraction", cut)):
            skip = can_skip(op, k, lower, d)
            skipped += int(skip.sum())
            np.testing.assert_allclose(value[skip], d[skip], rtol=0, atol=1e-12, err_msg=f"trial {trial} {op}")

        def smooth_union(p: np.ndarray, a: SceneObject = a, b: SceneObject = b, t: float = t,
                         k: float = k) -> np.ndarray:
            da, db = _object_distance(a, p, t), _object_distance(b, p, t)
            return sdf.opSmoothUnion(da, db, k) if k else np.minimum(da, db)
        size = max(ba.radius, bb.radius)
        surface = project_to_surface(smooth_union, points, size, steps=3)
        on = np.abs(smooth_union(surface)) < 1e-7
        s = surface[on]
        near_k = (ba.grown(smooth_union_reach(k) + 1e-7).distance(s) <= 0) | \
                 (bb.grown(smooth_union_reach(k) + 1e-7).distance(s) <= 0)
        assert near_k.all(), f"trial {trial}: union surface outside the operands' bounds grown by k"
        near_4k = (_object_distance(a, s, t) <= 1e-7) | (bb.grown(blend_reach(k) + 1e-7).distance(s) <= 0)
        assert near_4k.all(), f"trial {trial}: union surface outside {{d <= 0}} and Bo grown by 4k"
        # intersection and union as whole bounds
        inter = sdf.opSmoothIntersection(d, o, k) if k else np.maximum(d, o)
        both = ba.intersect(bb)
        if both is None:
            assert np.all(inter > 0.0)
        else:
            check_guarantee(both, inter, points, f"trial {trial}: intersection")
        outside_b = lower > 0
        assert np.all(inter[outside_b] >= np.maximum(d, lower)[outside_b] - TOL)
        check_guarantee(ba.hull(bb), np.minimum(d, o), points, f"trial {trial}: hull")
        check_guarantee(ba.hull(bb).grown(smooth_union_reach(k)), union, points, f"trial {trial}: smooth hull")
    assert skipped > 5_000


# ---- the course and benchmark scenes ----------------------------------------------------------------------

SCENES = sorted((ROOT / "examples" / "course").glob("*.toml")) + sorted((ROOT / "benchmarks" / "scenes").glob("*.toml"))


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_scene_objects_keep_their_bounds(path):
    scene = load_scene(path)
    rng = np.random.default_rng(len(path.stem))
    times = [float(t) for t in np.linspace(0.0, 9.0, 10) + rng.uniform(0.0, 0.5, 10)]
    bounded = 0
    for i, obj in enumerate(scene.objects):
        bound = object_bound(obj, scene.defines)
        if bound is None:
            assert obj.repeat or obj.shape.name in UNBOUNDED, f"{path.name} object {i}: no bound"
            continue
        bounded += 1
        animated = obj.animate_position.active or obj.animate_rotation.active
        check_object(with_defines(obj, scene.defines), bound, rng, f"{path.name} object {i} ({obj.shape.name})",
                     times if animated else [0.0], n=400)
    assert bounded or all(o.repeat or o.shape.name in UNBOUNDED for o in scene.objects)
