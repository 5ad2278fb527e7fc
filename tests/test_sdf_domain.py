"""The domain and modifier operators of shadertoy_local/shaders/sdf/ (round_onion, elongate, revolution_extrusion,
symmetry,
repetition, deform, scale, material) against their float64 twins (shadertoy_local.sdf.domain, .modifiers).

1. GLSL against the twin on the real renderer, under #version 300 es and 330 core, at the 10,240 seeded points of
   test_sdf_library: each case writes a vec4 (the transformed point and a primitive evaluated there, or the
   distances and weights), every component within TOL * (1 + |p|). Points on a discontinuity of the operator
   (a repetition cell wall, a tie between two materials) are left out: there either side is right.
2. Properties of the twins: the blend variants' distance is the plain smooth operator's, bit for bit, and their
   weight is the distance's derivative with respect to d2 (0 or 1 outside the blend zone); repetition is periodic
   and, for a symmetric object inside its cell, equal to the distance to the nearest of all copies; known values
   of elongated, revolved, extruded, mirrored, scaled and rounded shapes; the operators documented as exact or as
   bounds are 1-Lipschitz; the deformations' measured Lipschitz constants stay below the bounds documented in
   shadertoy_local/shaders/sdf/deform.glsl and come close to them (so the bounds are not loose).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from gl_eval import case_shader, gl_evaluate
from test_sdf_library import H, W, glsl_literal, nearest_sample_distance, random_points, zero_set_samples

import shadertoy_local.sdf as sdf

# Thresholds, in one place, with the values measured on llvmpipe (LLVM 15) / in float64 next to them.
TOL = 1e-6  # GLSL vs twin, per component, times (1 + |p|); measured worst 1.5e-7 (opScale's distance)
WALL = 1e-5  # points this close to a cell wall or a tie are left out of the GLSL comparison (1 of 10,240)
LIP_SLACK = 1e-9  # |f(a) - f(b)| <= |a - b| * (1 + LIP_SLACK) for the 1-Lipschitz operators; measured <= 0.99999
TIGHT = 0.97  # a deformation's measured constant reaches at least TIGHT * its documented bound; measured >= 0.989

B = (0.6, 0.4, 0.5)  # box half size used with the point transforms
T = (0.8, 0.25)  # torus
EL = (0.3, 0.2, 0.0)  # elongation
REP_S = (1.0, 1.5, 0.8)  # repetition cells
K_TWIST, K_BEND = 1.5, 0.8
AMP, FREQ = 0.1, 5.0
SCALE = 1.7
K_BLEND = 0.3


def cat(*columns: np.ndarray) -> np.ndarray:
    """Columns (N,) or (N, k) side by side, padded with zeros to (N, 4) like the shader's vec4."""
    cols = [c[:, None] if c.ndim == 1 else c for c in columns]
    out = np.concatenate(cols, axis=1)
    return np.concatenate([out, np.zeros((len(out), 4 - out.shape[1]))], axis=1)


def near_cell_wall(p: np.ndarray, s) -> np.ndarray:
    """Points within WALL of a repetition cell wall (where round(p / s) may go either way)."""
    f = p / np.asarray(s)
    return (np.abs(np.abs(f - np.floor(f)) - 0.5) < WALL).any(axis=1)


def sphere_at(p: np.ndarray, c, r: float) -> np.ndarray:
    return sdf.sdSphere(p - np.asarray(c), r)


C1 = (0.5, 0.2, -0.1)  # the sphere used with the material helpers

# (label, GLSL body returning a vec4 from p, twin p -> (N, 4), points to leave out or None)
GL_CASES: list[tuple[str, str, object, object]] = [
    ("opRound", f"return vec4(opRound(sdBox(p, {glsl_literal(B)}), 0.2), opRound(sdSphere(p, 0.5), -0.1), 0.0, 0.0);",
     lambda p: cat(sdf.opRound(sdf.sdBox(p, B), 0.2), sdf.opRound(sdf.sdSphere(p, 0.5), -0.1)), None),
    ("opOnion", "return vec4(opOnion(sdSphere(p, 0.9), 0.1), opOnion(opOnion(sdTorus(p, vec2(0.8, 0.25)), 0.1), "
     "0.03), 0.0, 0.0);",
     lambda p: cat(sdf.opOnion(sdf.sdSphere(p, 0.9), 0.1), sdf.opOnion(sdf.opOnion(sdf.sdTorus(p, T), 0.1), 0.03)),
     None),
    ("opElongate", f"vec3 q = opElongate(p, {glsl_literal(EL)}); return vec4(q, sdTorus(q, {glsl_literal(T)}));",
     lambda p: cat(q := sdf.opElongate(p, EL), sdf.sdTorus(q, T)), None),
    ("opElongateExact", f"return opElongateExact(p, {glsl_literal(EL)});",
     lambda p: sdf.opElongateExact(p, EL), None),
    ("opElongateExact(sd)", f"vec4 e = opElongateExact(p, {glsl_literal(EL)}); "
     f"return vec4(sdBox(e.xyz, {glsl_literal(B)}) + e.w, sdSphere(e.xyz, 0.5) + e.w, sdTorus(e.xyz, "
     f"{glsl_literal(T)}) + e.w, 0.0);",
     lambda p: cat(sdf.sdBox((e := sdf.opElongateExact(p, EL))[:, :3], B) + e[:, 3],
                   sdf.sdSphere(e[:, :3], 0.5) + e[:, 3], sdf.sdTorus(e[:, :3], T) + e[:, 3]), None),
    ("opRevolution", "vec2 q = opRevolution(p, 0.8); return vec4(q, sdBox2D(q, vec2(0.2, 0.3)), sdCircle(q, 0.25));",
     lambda p: cat(q := sdf.opRevolution(p, 0.8), sdf.sdBox2D(q, (0.2, 0.3)), sdf.sdCircle(q, 0.25)), None),
    ("opExtrusion", "return vec4(opExtrusion(p, sdBox2D(p.xy, vec2(0.5, 0.3)), 0.4), "
     "opExtrusion(p, sdCircle(p.xy, 0.6), 0.7), opExtrusion(p, sdSegment(p.xy, vec2(-0.5, 0.1), vec2(0.4, 0.6)) - 0.1,"
     " 0.2), 0.0);",
     lambda p: cat(sdf.opExtrusion(p, sdf.sdBox2D(p[:, :2], (0.5, 0.3)), 0.4),
                   sdf.opExtrusion(p, sdf.sdCircle(p[:, :2], 0.6), 0.7),
                   sdf.opExtrusion(p, sdf.sdSegment(p[:, :2], (-0.5, 0.1), (0.4, 0.6)) - 0.1, 0.2)), None),
    ("opSymX", "vec3 q = opSymX(p); return vec4(q, sdSphere(q - vec3(0.8, 0.1, -0.2), 0.5));",
     lambda p: cat(q := sdf.opSymX(p), sphere_at(q, (0.8, 0.1, -0.2), 0.5)), None),
    ("opSymXZ", "vec3 q = opSymXZ(p); return vec4(q, sdSphere(q - vec3(0.8, 0.1, 0.6), 0.5));",
     lambda p: cat(q := sdf.opSymXZ(p), sphere_at(q, (0.8, 0.1, 0.6), 0.5)), None),
    ("opRepetition", f"vec3 q = opRepetition(p, {glsl_literal(REP_S)}); return vec4(q, sdBox(q, vec3(0.3, 0.5, 0.2)));",
     lambda p: cat(q := sdf.opRepetition(p, REP_S), sdf.sdBox(q, (0.3, 0.5, 0.2))),
     lambda p: near_cell_wall(p, REP_S)),
    ("opLimitedRepetition", "vec3 q = opLimitedRepetition(p, 0.7, vec3(1.0, 0.0, 2.0)); "
     "return vec4(q, sdSphere(q, 0.25));",
     lambda p: cat(q := sdf.opLimitedRepetition(p, 0.7, (1.0, 0.0, 2.0)), sdf.sdSphere(q, 0.25)),
     lambda p: near_cell_wall(p, (0.7, 0.7, 0.7))),
    ("opTwist", f"vec3 q = opTwist(p, {glsl_literal(K_TWIST)}); return vec4(q, sdBox(q, {glsl_literal(B)}));",
     lambda p: cat(q := sdf.opTwist(p, K_TWIST), sdf.sdBox(q, B)), None),
    ("opCheapBend", f"vec3 q = opCheapBend(p, {glsl_literal(K_BEND)}); return vec4(q, sdBox(q, vec3(1.0, 0.1, 0.3)));",
     lambda p: cat(q := sdf.opCheapBend(p, K_BEND), sdf.sdBox(q, (1.0, 0.1, 0.3))), None),
    ("opDisplace", f"return vec4(opDisplace(sdSphere(p, 0.9), p, {glsl_literal(AMP)}, {glsl_literal(FREQ)}), "
     "opDisplace(sdBox(p, vec3(0.5)), p, -0.05, 11.0), 0.0, 0.0);",
     lambda p: cat(sdf.opDisplace(sdf.sdSphere(p, 0.9), p, AMP, FREQ),
                   sdf.opDisplace(sdf.sdBox(p, (0.5, 0.5, 0.5)), p, -0.05, 11.0)), None),
    ("opScale", f"vec3 q = opScalePoint(p, {glsl_literal(SCALE)}); "
     f"return vec4(q, opScaleDistance(sdTorus(q, {glsl_literal(T)}), {glsl_literal(SCALE)}));",
     lambda p: cat(q := sdf.opScalePoint(p, SCALE), sdf.opScaleDistance(sdf.sdTorus(q, T), SCALE)), None),
    ("opUnionMat/opIntersectionMat", f"vec2 a = vec2(sdSphere(p - {glsl_literal(C1)}, 0.7), 1.0); "
     f"vec2 b = vec2(sdBox(p, {glsl_literal(B)}), 2.0); return vec4(opUnionMat(a, b), opIntersectionMat(a, b));",
     lambda p: cat(sdf.opUnionMat(*(ab := _mat_pair(p))), sdf.opIntersectionMat(*ab)), lambda p: _mat_tie(p)),
    ("opSubtractionMat/opSmoothUnionMat", f"vec2 a = vec2(sdSphere(p - {glsl_literal(C1)}, 0.7), 1.0); "
     f"vec2 b = vec2(sdBox(p, {glsl_literal(B)}), 2.0); return vec4(opSubtractionMat(a, b), "
     f"opSmoothUnionMat(a, b, {glsl_literal(K_BLEND)}));",
     lambda p: cat(sdf.opSubtractionMat(*(ab := _mat_pair(p))), sdf.opSmoothUnionMat(*ab, K_BLEND)),
     lambda p: _mat_tie(p, subtraction=True)),
    # Blend variants on d1 = p.x, d2 = p.y; the third component is blend.x - plain operator, which must be 0.0.
    ("opSmoothUnionBlend", f"vec2 b = opSmoothUnionBlend(p.x, p.y, {K_BLEND}); "
     f"return vec4(b, b.x - opSmoothUnion(p.x, p.y, {K_BLEND}), 0.0);",
     lambda p: cat(sdf.opSmoothUnionBlend(p[:, 0], p[:, 1], K_BLEND)), None),
    ("opSmoothSubtractionBlend", f"vec2 b = opSmoothSubtractionBlend(p.x, p.y, {K_BLEND}); "
     f"return vec4(b, b.x - opSmoothSubtraction(p.x, p.y, {K_BLEND}), 0.0);",
     lambda p: cat(sdf.opSmoothSubtractionBlend(p[:, 0], p[:, 1], K_BLEND)), None),
    ("opSmoothIntersectionBlend", f"vec2 b = opSmoothIntersectionBlend(p.x, p.y, {K_BLEND}); "
     f"return vec4(b, b.x - opSmoothIntersection(p.x, p.y, {K_BLEND}), 0.0);",
     lambda p: cat(sdf.opSmoothIntersectionBlend(p[:, 0], p[:, 1], K_BLEND)), None),
]


def _mat_pair(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.stack([sphere_at(p, C1, 0.7), np.full(len(p), 1.0)], axis=1)
    b = np.stack([sdf.sdBox(p, B), np.full(len(p), 2.0)], axis=1)
    return a, b


def _mat_tie(p: np.ndarray, subtraction: bool = False) -> np.ndarray:
    a, b = _mat_pair(p)
    tie = np.abs(a[:, 0] - b[:, 0]) < WALL
    return tie | (np.abs(a[:, 0] + b[:, 0]) < WALL) if subtraction else tie


SHADER = case_shader("#include <sdf.glsl>", "vec3 p")


@pytest.fixture(scope="module")
def gl_vec4(session_ctx):
    """{(glsl_version, label): float32 (N, 4) results} for every case, all at the same 10,240 points."""
    pts = random_points(W * H)
    points = np.concatenate([pts, np.ones((len(pts), 1), np.float32)], axis=1)
    cases = [(label, code) for label, code, *_r in GL_CASES]
    return pts, gl_evaluate(session_ctx, SHADER, cases, {label: (points,) for label, _ in cases}, size=(W, H),
                            statements=True)


@pytest.mark.parametrize("version", ["300es", "330"])
@pytest.mark.parametrize("case", GL_CASES, ids=[c[0] for c in GL_CASES])
def test_glsl_matches_twin(gl_vec4, case, version):
    label, _code, twin, skip = case
    pts, results = gl_vec4
    p = pts.astype(np.float64)
    got = results[(version, label)].astype(np.float64)
    want = twin(p)
    assert want.shape == (len(p), 4) and np.isfinite(got).all()
    keep = ~skip(p) if skip else np.ones(len(p), bool)
    assert keep.mean() > 0.998, f"{label}: {1 - keep.mean():.2%} of the points left out"
    err = np.abs(got - want)[keep] / (1.0 + np.linalg.norm(p[keep], axis=1))[:, None]
    worst = np.unravel_index(int(np.argmax(err)), err.shape)
    i = np.flatnonzero(keep)[worst[0]]
    print(f"{label} ({version}): worst |glsl - twin| / (1 + |p|) = {err[worst]:.2g} (component {worst[1]})")
    assert err[worst] <= TOL, (f"{label} ({version}) component {worst[1]}: glsl {got[i].tolist()} vs twin "
                               f"{want[i].tolist()} at p = {p[i].tolist()}, limit {TOL} * (1 + |p|)")
    if "Blend" in label:  # the blend's distance is the plain operator's, bit for bit, on the GPU too
        assert np.all(results[(version, label)][:, 2] == 0.0), label


# ---- properties of the twins (float64) -------------------------------------------------------------------------

RNG_SEED = 20261214


def test_blend_variants_match_the_smooth_operators():
    """Distance equal to the plain smooth operator bit for bit; weight 0/1 outside |d1 - d2| < 4k (the zone for
    union and intersection; |d1 + d2| < 4k for subtraction), 0.5 at its middle, and the derivative of the distance
    with respect to d2 inside it."""
    rng = np.random.default_rng(RNG_SEED)
    d1, d2 = rng.uniform(-2.0, 2.0, (2, 20000))
    k = K_BLEND
    for blend, plain, signed_gap in [(sdf.opSmoothUnionBlend, sdf.opSmoothUnion, d1 - d2),
                                     (sdf.opSmoothSubtractionBlend, sdf.opSmoothSubtraction, d1 + d2),
                                     (sdf.opSmoothIntersectionBlend, sdf.opSmoothIntersection, d2 - d1)]:
        dw = blend(d1, d2, k)
        assert np.array_equal(dw[:, 0], plain(d1, d2, k)), blend.__name__
        w = dw[:, 1]
        outside = np.abs(signed_gap) >= 4.0 * k
        assert np.array_equal(w[outside], (signed_gap[outside] > 0).astype(float)), blend.__name__
        assert 0.2 < outside.mean() < 0.8  # both regions are exercised
        middle = np.abs(signed_gap) < 1e-3  # the middle of the blend zone: half of each
        np.testing.assert_allclose(w[middle], 0.5, atol=1e-3 / (8.0 * k) + 1e-12)
        e = 1e-6
        dd2 = (plain(d1, d2 + e, k) - plain(d1, d2 - e, k)) / (2.0 * e)
        np.testing.assert_allclose(w, dd2, atol=1e-6, err_msg=blend.__name__)
    # the material form keeps the heavier shape's id; ids stay whole
    a = np.stack([d1, np.full_like(d1, 1.0)], axis=1)
    b = np.stack([d2, np.full_like(d2, 2.0)], axis=1)
    m = sdf.opSmoothUnionMat(a, b, k)
    assert np.array_equal(m[:, 0], sdf.opSmoothUnion(d1, d2, k))
    assert np.array_equal(m[:, 1], np.where(d1 <= d2, 1.0, 2.0))
    assert np.array_equal(sdf.opUnionMat(a, b), np.where((d1 <= d2)[:, None], a, b))


def test_material_helpers_agree_with_the_operators():
    rng = np.random.default_rng(RNG_SEED + 1)
    d = rng.uniform(-2.0, 2.0, (2, 5000))
    a = np.stack([d[0], np.full(5000, 1.0)], axis=1)
    b = np.stack([d[1], np.full(5000, 2.0)], axis=1)
    for mat, op in [(sdf.opUnionMat, sdf.opUnion), (sdf.opSubtractionMat, sdf.opSubtraction),
                    (sdf.opIntersectionMat, sdf.opIntersection)]:
        assert np.array_equal(mat(a, b)[:, 0], op(d[0], d[1])), mat.__name__
    # the id follows the surface: a's id where a's (negated) distance is the one returned
    sub = sdf.opSubtractionMat(a, b)
    assert np.array_equal(sub[:, 1] == 1.0, -d[0] >= d[1])
    np.testing.assert_array_equal(sdf.opSubtractionMat([[0.5, 1.0]], [[-1.0, 2.0]]), [[-0.5, 1.0]])


def test_repetition_is_periodic_and_exact_for_a_symmetric_object_in_its_cell():
    rng = np.random.default_rng(RNG_SEED + 2)
    p = rng.uniform(-3.0, 3.0, (20000, 3))
    p = p[~near_cell_wall(p, REP_S)]
    s = np.asarray(REP_S)
    n = rng.integers(-5, 6, (len(p), 3))
    np.testing.assert_allclose(sdf.opRepetition(p + n * s, REP_S), sdf.opRepetition(p, REP_S), atol=1e-12)
    q = sdf.opRepetition(p, REP_S)
    assert np.all(np.abs(q) <= 0.5 * s + 1e-12)

    def nearest_copy(f, cells: np.ndarray, centres_of) -> np.ndarray:
        return np.min([f(p - centres_of(c)) for c in cells], axis=0)

    near_cells = np.array([(i, j, m) for i in (-1, 0, 1) for j in (-1, 0, 1) for m in (-1, 0, 1)])
    own = np.round(p / s)

    def box(x: np.ndarray) -> np.ndarray:
        return sdf.sdBox(x, (0.3, 0.5, 0.2))

    brute = nearest_copy(box, near_cells, lambda c: (own + c) * s)
    np.testing.assert_allclose(box(q), brute, atol=1e-12)  # a symmetric object inside its cell: exact

    def lopsided(x: np.ndarray) -> np.ndarray:  # inside its cell but off-centre: the own copy is not always nearest
        return sphere_at(x, (0.3, 0.0, 0.0), 0.15)

    over = lopsided(q) - nearest_copy(lopsided, near_cells, lambda c: (own + c) * s)
    assert over.max() > 0.1  # the documented failure: an overestimate, not a bound
    # limited repetition: the same as the infinite one inside the block, the end copy outside it
    lim = sdf.opLimitedRepetition(p, 0.7, (1.0, 0.0, 2.0))
    cells = np.round(p / 0.7)
    inside = (np.abs(cells) <= (1.0, 0.0, 2.0)).all(axis=1)
    np.testing.assert_allclose(lim[inside], sdf.opRepetition(p[inside], (0.7, 0.7, 0.7)), atol=1e-12)
    np.testing.assert_allclose(lim, p - 0.7 * np.clip(cells, -np.array([1.0, 0.0, 2.0]), [1.0, 0.0, 2.0]),
                               atol=1e-12)
    block = np.array([(i, 0, m) for i in (-1, 0, 1) for m in (-2, -1, 0, 1, 2)])
    np.testing.assert_allclose(sdf.sdSphere(lim, 0.25), nearest_copy(lambda x: sdf.sdSphere(x, 0.25), block,
                                                                     lambda c: c * 0.7), atol=1e-12)


def test_known_values_of_the_modifiers():
    p = random_points(4000).astype(np.float64) * 1.3
    h = np.array([0.3, 0.2, 0.4])
    # elongation: a sphere stretched into a rounded box (exact form exact everywhere, cheap form outside only)
    e = sdf.opElongateExact(p, h)
    rbox = sdf.sdRoundBox(p, h + 0.5, 0.5)
    np.testing.assert_allclose(sdf.sdSphere(e[:, :3], 0.5) + e[:, 3], rbox, atol=1e-12)
    np.testing.assert_array_equal(e[:, :3], sdf.opElongate(p, h))
    cheap = sdf.sdSphere(sdf.opElongate(p, h), 0.5)
    np.testing.assert_allclose(cheap[rbox >= 0.0], rbox[rbox >= 0.0], atol=1e-12)
    core = (np.abs(p) <= h).all(axis=1)
    assert core.sum() > 20 and np.all(cheap[core] == -0.5)
    assert np.all(cheap >= rbox - 1e-12)  # inside a bound: never deeper than the truth
    # a box grows into a bigger box outside; inside the exact form is a bound (never deeper than the truth)
    b = np.array([0.4, 0.3, 0.2])
    big = sdf.sdBox(p, b + h)
    eb = sdf.sdBox(e[:, :3], b) + e[:, 3]
    out = big >= 0.0
    np.testing.assert_allclose(eb[out], big[out], atol=1e-12)
    np.testing.assert_allclose(sdf.sdBox(sdf.opElongate(p, h), b)[out], big[out], atol=1e-12)
    assert np.all(eb[~out] >= big[~out] - 1e-12) and np.all(eb[~out] < 0.0)
    # along y only: a sphere becomes a vertical capsule
    hy = (0.0, 0.6, 0.0)
    ey = sdf.opElongateExact(p, hy)
    np.testing.assert_allclose(sdf.sdSphere(ey[:, :3], 0.3) + ey[:, 3],
                               sdf.sdVerticalCapsule(p + (0.0, 0.6, 0.0), 1.2, 0.3), atol=1e-12)
    # revolution and extrusion rebuild primitives from 2D shapes
    np.testing.assert_allclose(sdf.sdCircle(sdf.opRevolution(p, 0.8), 0.25), sdf.sdTorus(p, (0.8, 0.25)), atol=1e-12)
    np.testing.assert_allclose(sdf.sdBox2D(sdf.opRevolution(p, 0.0), (0.5, 0.4)), sdf.sdCappedCylinder(p, 0.4, 0.5),
                               atol=1e-12)
    np.testing.assert_allclose(sdf.opExtrusion(p, sdf.sdBox2D(p[:, :2], (0.6, 0.4)), 0.5), sdf.sdBox(p, B), atol=1e-12)
    np.testing.assert_allclose(sdf.opExtrusion(p, sdf.sdCircle(p[:, :2], 0.5), 0.7),
                               sdf.sdCappedCylinder(p[:, [0, 2, 1]], 0.7, 0.5), atol=1e-12)
    # round and onion
    np.testing.assert_allclose(sdf.opRound(sdf.sdBox(p, b), 0.1), sdf.sdRoundBox(p, b + 0.1, 0.1), atol=1e-12)
    r = np.linalg.norm(p, axis=1)
    np.testing.assert_allclose(sdf.opOnion(sdf.sdSphere(p, 0.8), 0.05), np.abs(r - 0.8) - 0.05, atol=1e-12)
    # symmetry: the mirrored sphere is the union of the sphere and its mirror image
    c = np.array([0.7, 0.1, 0.4])
    np.testing.assert_allclose(sphere_at(sdf.opSymX(p), c, 0.5),
                               np.minimum(sphere_at(p, c, 0.5), sphere_at(p, c * (-1, 1, 1), 0.5)), atol=1e-12)
    four = [sphere_at(p, c * (sx, 1, sz), 0.3) for sx in (-1, 1) for sz in (-1, 1)]
    np.testing.assert_allclose(sphere_at(sdf.opSymXZ(p), c, 0.3), np.min(four, axis=0), atol=1e-12)
    # uniform scale: the scaled primitive is the primitive of the scaled size
    np.testing.assert_allclose(sdf.opScaleDistance(sdf.sdBox(sdf.opScalePoint(p, SCALE), b), SCALE),
                               sdf.sdBox(p, SCALE * b), atol=1e-12)
    np.testing.assert_allclose(sdf.opScaleDistance(sdf.sdTorus(sdf.opScalePoint(p, 0.5), T), 0.5),
                               sdf.sdTorus(p, (0.4, 0.125)), atol=1e-12)
    # the deformations: identities at k = 0, y and the distance to the y axis kept by the twist
    np.testing.assert_allclose(sdf.opTwist(p, 0.0), p, atol=0)
    np.testing.assert_allclose(sdf.opCheapBend(p, 0.0), p, atol=0)
    tw = sdf.opTwist(p, K_TWIST)
    np.testing.assert_allclose(tw[:, 1], p[:, 1], atol=0)
    np.testing.assert_allclose(np.hypot(tw[:, 0], tw[:, 2]), np.hypot(p[:, 0], p[:, 2]), atol=1e-12)
    np.testing.assert_allclose(sdf.opTwist([[1.0, math.pi / 3.0, 0.0]], 1.5), [[0.0, math.pi / 3.0, -1.0]],
                               atol=1e-12)  # a quarter turn about +y at y = pi / 3 for k = 1.5: x goes to -z
    assert np.all(np.abs(sdf.opDisplace(np.zeros(len(p)), p, AMP, FREQ)) <= AMP)


def test_elongated_torus_against_its_sampled_surface():
    """Stretched along y (symmetric about the cut plane, convex along y) the torus stays exact outside; stretched
    across its hole (along x and z) it is only a bound: the hole grows but the formula still sees the old one."""
    rng = np.random.default_rng(RNG_SEED + 3)
    q = rng.uniform(-1.5, 1.5, (400, 3))
    gaps = {}
    for label, h in [("along y", (0.0, 0.3, 0.0)), ("across the hole", (0.3, 0.0, 0.2))]:
        def f(x: np.ndarray, h=h) -> np.ndarray:
            e = sdf.opElongateExact(x, h)
            return sdf.sdTorus(e[:, :3], T) + e[:, 3]

        d = f(q)
        truth = nearest_sample_distance(q, zero_set_samples(f, -1.6, 1.6, 30000, rng))
        out = d > 0.0
        assert np.all(d[out] <= truth[out] + 1e-9), label  # never above the distance to a surface point
        gaps[label] = float(np.max(truth[out] - d[out]))
    print(f"elongated torus: largest shortfall outside {gaps}")
    assert gaps["along y"] < 0.03  # exact within the sampling error (measured 0.014)
    assert gaps["across the hole"] > 0.1  # a bound (measured 0.112 at these points)
    e = sdf.opElongateExact(np.zeros((1, 3)), (0.3, 0.0, 0.2))  # at the centre: 0.55, the hole's edge is 0.75 away
    np.testing.assert_allclose(sdf.sdTorus(e[:, :3], T) + e[:, 3], [0.55], atol=1e-12)


def random_pairs(n: int, lo, hi, rng, smallest: float = 1e-4, largest: float = 1.0):
    """Pairs of points a, b in the box lo..hi, |a - b| log-uniform in smallest..largest (both kept in the box)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    a = rng.uniform(lo, hi, (n, 3))
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    b = a + u * np.exp(rng.uniform(np.log(smallest), np.log(largest), n))[:, None]
    keep = ((b >= lo) & (b <= hi)).all(axis=1)
    return a[keep], b[keep]


def lipschitz_ratio(f, a: np.ndarray, b: np.ndarray) -> float:
    """The largest |f(a) - f(b)| / |a - b| over the pairs (for a map to points, the length of f(a) - f(b))."""
    fa, fb = f(a), f(b)
    diff = np.abs(fa - fb) if fa.ndim == 1 else np.linalg.norm(fa - fb, axis=1)
    return float(np.max(diff / np.linalg.norm(a - b, axis=1)))


def _elongated_box(x: np.ndarray) -> np.ndarray:
    e = sdf.opElongateExact(x, EL)
    return sdf.sdBox(e[:, :3], B) + e[:, 3]


# The new operators documented as exact or as bounds (1-Lipschitz), each applied to exact primitives.
LIPSCHITZ_ONE = {
    "opRound": lambda x: sdf.opRound(sdf.sdBox(x, B), 0.2),
    "opOnion": lambda x: sdf.opOnion(sdf.opOnion(sdf.sdTorus(x, T), 0.1), 0.03),
    "opElongate": lambda x: sdf.sdTorus(sdf.opElongate(x, EL), T),
    "opElongateExact": _elongated_box,
    "opRevolution": lambda x: sdf.sdBox2D(sdf.opRevolution(x, 0.8), (0.2, 0.3)),
    "opExtrusion": lambda x: sdf.opExtrusion(x, sdf.sdSegment(x[:, :2], (-0.5, 0.1), (0.4, 0.6)) - 0.1, 0.2),
    "opSymXZ": lambda x: sphere_at(sdf.opSymXZ(x), (0.3, 0.1, 0.2), 0.5),  # crosses its mirror planes: a bound
    "opRepetition": lambda x: sdf.sdBox(sdf.opRepetition(x, REP_S), (0.3, 0.5, 0.2)),
    "opLimitedRepetition": lambda x: sdf.sdSphere(sdf.opLimitedRepetition(x, 0.7, (1.0, 0.0, 2.0)), 0.25),
    "opScale": lambda x: sdf.opScaleDistance(sdf.sdTorus(sdf.opScalePoint(x, SCALE), T), SCALE),
    "opSmoothUnionMat": lambda x: sdf.opSmoothUnionMat(*_mat_pair(x), K_BLEND)[:, 0],
    "opSubtractionMat": lambda x: sdf.opSubtractionMat(*_mat_pair(x))[:, 0],
}


@pytest.mark.parametrize("name", list(LIPSCHITZ_ONE))
def test_new_operators_are_1_lipschitz(name):
    a, b = random_pairs(60000, (-2.5, -2.5, -2.5), (2.5, 2.5, 2.5), np.random.default_rng(RNG_SEED + 4))
    ratio = lipschitz_ratio(LIPSCHITZ_ONE[name], a, b)
    print(f"{name}: largest |f(a) - f(b)| / |a - b| = {ratio:.12f} over {len(a)} pairs")
    assert ratio <= 1.0 + LIP_SLACK, f"{name}: {ratio!r}"


def test_deformation_lipschitz_constants():
    """Measured constants by random pairs (points within the region each bound is stated for) against the bounds
    of deform.glsl: the point map itself (which must come within TIGHT of the bound) and a primitive evaluated
    through it (which must stay below)."""
    rng = np.random.default_rng(RNG_SEED + 5)
    report = []
    # twist within r <= 1.2 of the y axis, |y| <= 1.5 (a convex region: the segments stay in it)
    r_max = 1.2
    a, b = random_pairs(400000, (-r_max, -1.5, -r_max), (r_max, 1.5, r_max), rng, 1e-5, 0.05)
    in_cyl = (np.hypot(a[:, 0], a[:, 2]) <= r_max) & (np.hypot(b[:, 0], b[:, 2]) <= r_max)
    a, b = a[in_cyl], b[in_cyl]
    bound = sdf.twist_lipschitz(K_TWIST, r_max)
    cases = [("opTwist map", lambda x: sdf.opTwist(x, K_TWIST), bound, True),
             ("sdBox(opTwist)", lambda x: sdf.sdBox(sdf.opTwist(x, K_TWIST), B), bound, False)]
    for label, f, lim, tight in cases:
        report.append((label, lipschitz_ratio(f, a, b), lim, tight))
    # cheap bend over |x| <= 1.2, |y| <= 1.0
    a, b = random_pairs(200000, (-1.2, -1.0, -1.0), (1.2, 1.0, 1.0), rng, 1e-5, 0.05)
    bound = sdf.bend_lipschitz(K_BEND, 1.2, 1.0)
    assert bound <= 1.0 + abs(K_BEND) * (1.2 + 1.0)  # the simple bound quoted in deform.glsl
    report.append(("opCheapBend map", lipschitz_ratio(lambda x: sdf.opCheapBend(x, K_BEND), a, b), bound, True))
    report.append(("sdBox(opCheapBend)", lipschitz_ratio(lambda x: sdf.sdBox(sdf.opCheapBend(x, K_BEND),
                                                                             (1.0, 0.1, 0.3)), a, b), bound, False))
    # displacement anywhere: the ripple alone has constant |amp| * freq, added to an exact d at most 1 + |amp| freq
    a, b = random_pairs(200000, (-2.0, -2.0, -2.0), (2.0, 2.0, 2.0), rng, 1e-5, 0.05)
    ripple = AMP * FREQ
    report.append(("opDisplace ripple", lipschitz_ratio(lambda x: sdf.opDisplace(np.zeros(len(x)), x, AMP, FREQ),
                                                        a, b), ripple, True))
    report.append(("opDisplace(sdSphere)", lipschitz_ratio(lambda x: sdf.opDisplace(sdf.sdSphere(x, 0.9), x, AMP,
                                                                                    FREQ), a, b), 1.0 + ripple, False))
    for label, measured, lim, _tight in report:
        print(f"{label}: measured L = {measured:.4f}, documented bound {lim:.4f} (ratio {measured / lim:.4f})")
    for label, measured, lim, tight in report:
        assert measured <= lim * (1.0 + LIP_SLACK), f"{label}: measured {measured} above the bound {lim}"
        if tight:
            assert measured >= TIGHT * lim, f"{label}: measured {measured} far below the bound {lim}: loose?"


def test_twins_reject_bad_arguments():
    p = np.zeros((2, 3))
    with pytest.raises(ValueError, match="scale s must be positive"):
        sdf.opScalePoint(p, 0.0)
    with pytest.raises(ValueError, match="scale s must be positive"):
        sdf.opScaleDistance(np.zeros(2), -1.0)
    with pytest.raises(ValueError, match="cell size s must be positive"):
        sdf.opRepetition(p, (1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="cell counts l"):
        sdf.opLimitedRepetition(p, 1.0, (1.0, -1.0, 0.0))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        sdf.opTwist(np.zeros(3), 1.0)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        sdf.opUnionMat(np.zeros((2, 3)), np.zeros((2, 2)))
