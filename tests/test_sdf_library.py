"""The GLSL distance library (shadertoy_local/shaders/sdf/) against its float64 twin (shadertoy_local.sdf), on the
real renderer.

Every primitive and operator is evaluated in a fragment shader, under #version 300 es and 330 core, at 10,240
seeded points (uploaded as an RGBA32F texture, one point per texel; the distance is written to an RGBA32F target)
and compared with the twin at the same float32 points. For solids half the points lie within 1e-3 of the surface,
where float32 cancellation would show. Tolerance: |glsl - twin| <= 1e-6 * (1 + |p|); the largest error measured
on llvmpipe (LLVM 15) is 2.0e-7 * (1 + |p|) (sdCappedCylinder(a, b)), most cases are at 1e-7 or below.

Then the twins are checked against a dense sampling of their own zero set (bisection from inside to outside
points): for the exact primitives |f| equals the distance to the nearest sample within the sampling error (0.03;
measured up to 0.022), and for the bounds f never exceeds it outside the shape."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from gl_eval import case_shader, compile_in_both_versions, gl_evaluate

import shadertoy_local.sdf as sdf

W, H = 128, 80  # 10,240 points
TOL = 1e-6

A30 = (math.sin(math.radians(30.0)), math.cos(math.radians(30.0)))
A50 = (math.sin(math.radians(50.0)), math.cos(math.radians(50.0)))
A120 = (math.sin(math.radians(120.0)), math.cos(math.radians(120.0)))

# (label, function name, arguments after p, exactness); "2d" cases use p.xy, "op" cases take (p.x, p.y, ...).
CASES: list[tuple[str, str, tuple, str]] = [
    ("sdSphere", "sdSphere", (0.9,), "exact"),
    ("sdBox", "sdBox", ((0.9, 0.5, 0.7),), "exact"),
    ("sdRoundBox", "sdRoundBox", ((0.9, 0.5, 0.7), 0.2), "exact"),
    ("sdTorus", "sdTorus", ((0.8, 0.25),), "exact"),
    ("sdCapsule", "sdCapsule", ((-0.5, -0.3, 0.2), (0.6, 0.7, -0.4), 0.3), "exact"),
    ("sdPlane", "sdPlane", ((0.6, 0.8, 0.0), 0.3), "exact"),
    ("sdBoxFrame", "sdBoxFrame", ((0.9, 0.7, 0.6), 0.08), "exact"),
    ("sdCappedTorus", "sdCappedTorus", (A50, 0.8, 0.2), "exact"),
    ("sdLink", "sdLink", (0.4, 0.5, 0.15), "exact"),
    ("sdCylinder", "sdCylinder", ((0.2, -0.3, 0.6),), "exact"),
    ("sdCappedCylinder", "sdCappedCylinder", (0.8, 0.5), "exact"),
    ("sdCappedCylinder(a,b)", "sdCappedCylinder", ((-0.4, -0.6, 0.1), (0.5, 0.7, -0.3), 0.4), "exact"),
    ("sdVerticalCapsule", "sdVerticalCapsule", (1.2, 0.35), "exact"),
    ("sdRoundedCylinder", "sdRoundedCylinder", (0.35, 0.15, 0.6), "exact"),
    ("sdCone", "sdCone", (A30, 1.2), "exact"),
    ("sdInfiniteCone", "sdInfiniteCone", (A30,), "exact"),
    ("sdCappedCone", "sdCappedCone", (0.7, 0.8, 0.3), "exact"),
    ("sdRoundCone", "sdRoundCone", (0.5, 0.2, 1.0), "exact"),
    ("sdCappedCone(a,b)", "sdCappedCone", ((-0.4, -0.6, 0.1), (0.5, 0.6, -0.3), 0.5, 0.2), "exact"),
    ("sdRoundCone(a,b)", "sdRoundCone", ((-0.3, -0.6, 0.1), (0.4, 0.5, -0.2), 0.45, 0.2), "exact"),
    ("sdSolidAngle", "sdSolidAngle", (A50, 1.1), "exact"),
    ("sdSolidAngle(wide)", "sdSolidAngle", (A120, 1.0), "exact"),
    ("sdCutSphere", "sdCutSphere", (0.9, 0.3), "exact"),
    ("sdCutSphere(low)", "sdCutSphere", (0.9, -0.4), "exact"),
    ("sdCutHollowSphere", "sdCutHollowSphere", (0.9, 0.4, 0.08), "exact"),
    ("sdCutHollowSphere(low)", "sdCutHollowSphere", (0.9, -0.3, 0.1), "exact"),
    ("sdDeathStar", "sdDeathStar", (1.0, 0.8, 0.9), "exact"),
    ("sdVesicaSegment", "sdVesicaSegment", ((-0.6, -0.5, 0.2), (0.5, 0.7, -0.3), 0.35), "exact"),
    ("sdRhombus", "sdRhombus", (0.9, 0.6, 0.15, 0.1), "exact"),
    ("sdHexPrism", "sdHexPrism", ((0.6, 0.5),), "exact"),
    ("sdTriPrism", "sdTriPrism", ((0.9, 0.5),), "bound"),
    ("sdOctahedron", "sdOctahedron", (1.0,), "exact"),
    ("sdOctahedronBound", "sdOctahedronBound", (1.0,), "bound"),
    ("sdPyramid", "sdPyramid", (1.3,), "exact"),
    ("sdEllipsoid", "sdEllipsoid", ((1.0, 0.5, 0.3),), "bound"),
    ("udTriangle", "udTriangle", ((-0.7, -0.2, 0.1), (0.8, 0.1, -0.3), (0.1, 0.9, 0.5)), "surface"),
    ("udQuad", "udQuad", ((-0.8, -0.5, 0.2), (0.7, -0.5, 0.2), (0.85, 0.7, -0.3), (-0.5, 0.7, -0.3)), "surface"),
    ("sdCircle", "sdCircle", (0.8,), "2d"),
    ("sdBox2D", "sdBox2D", ((0.9, 0.4),), "2d"),
    ("sdSegment", "sdSegment", ((-0.6, 0.2), (0.7, -0.4)), "2d"),
    ("opUnion", "opUnion", (), "op"),
    ("opSubtraction", "opSubtraction", (), "op"),
    ("opIntersection", "opIntersection", (), "op"),
    ("opSmoothUnion", "opSmoothUnion", (0.6,), "op"),
    ("opXor", "opXor", (), "op"),
    ("opSmoothSubtraction", "opSmoothSubtraction", (0.6,), "op"),
    ("opSmoothIntersection", "opSmoothIntersection", (0.6,), "op"),
]


def glsl_literal(v) -> str:
    if isinstance(v, tuple):
        return f"vec{len(v)}({', '.join(glsl_literal(x) for x in v)})"
    text = repr(float(v))
    return text if ("." in text or "e" in text) else text + ".0"


def glsl_call(name: str, args: tuple, kind: str) -> str:
    inputs = {"2d": ["p.xy"], "op": ["p.x", "p.y"]}.get(kind, ["p"])
    return f"{name}({', '.join(inputs + [glsl_literal(a) for a in args])})"


def twin(name: str, args: tuple, kind: str, p: np.ndarray) -> np.ndarray:
    fn = getattr(sdf, name)
    if kind == "2d":
        return fn(p[:, :2], *args)
    if kind == "op":
        return fn(p[:, 0], p[:, 1], *args)
    return fn(p, *args)


SHADER = case_shader("#include <sdf.glsl>", "vec3 p", returns="float")

def random_points(n: int, seed: int = 20261213) -> np.ndarray:
    rng = np.random.default_rng(seed)
    wide = rng.uniform(-2.0, 2.0, (n // 2, 3))
    near = rng.uniform(-1.0, 1.0, (n - n // 2, 3))  # more points inside and near the shapes
    return np.concatenate([wide, near]).astype(np.float32)


def case_points(case: tuple[str, str, tuple, str]) -> np.ndarray:
    """10,240 float32 points: for solids half are random and half lie within 1e-3 of the surface (where float32
    cancellation shows), found from the twin's zero set; surfaces, 2D shapes and operators get random points."""
    label, name, args, kind = case
    pts = random_points(W * H)
    if kind in ("exact", "bound"):
        rng = np.random.default_rng(sum(map(ord, label)))
        surface = surface_samples(case)[: W * H // 2]
        near = surface + rng.uniform(-1e-3, 1e-3, surface.shape)
        pts[: len(near)] = near.astype(np.float32)
    return pts


@pytest.fixture(scope="module")
def gl_results(session_ctx):
    """{(glsl_version, label): (float32 points, float32 distances)} for every case."""
    points = {case[0]: case_points(case) for case in CASES}
    cases = [(label, glsl_call(name, args, kind)) for label, name, args, kind in CASES]
    inputs = {label: (np.concatenate([pts, np.ones((len(pts), 1), np.float32)], axis=1),)
              for label, pts in points.items()}
    values = gl_evaluate(session_ctx, SHADER, cases, inputs, size=(W, H))
    return {key: (points[key[1]], v[:, 0].copy()) for key, v in values.items()}


@pytest.mark.parametrize("version", ["300es", "330"])
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_glsl_matches_twin(gl_results, case, version):
    label, name, args, kind = case
    p32, got32 = gl_results[(version, label)]
    got = got32.astype(np.float64)
    p = p32.astype(np.float64)
    want = twin(name, args, kind, p)
    assert want.shape == (len(p),) and want.dtype == np.float64
    scale = 1.0 + np.linalg.norm(p, axis=1)
    err = np.abs(got - want) / scale
    worst = int(np.argmax(err))
    assert err[worst] <= TOL, (f"{label} ({version}): |glsl - twin| = {abs(got[worst] - want[worst]):.3g} at "
                               f"p = {p[worst].tolist()} (glsl {got[worst]!r}, twin {want[worst]!r}), "
                               f"limit {TOL} * (1 + |p|)")
    assert np.isfinite(got).all()


def zero_set_samples(f, lo: float, hi: float, n: int, rng) -> np.ndarray:
    """Points on the zero set of f, by bisecting segments from inside points to outside points."""
    inside = np.empty((0, 3))
    while len(inside) < 200:
        cand = rng.uniform(lo, hi, (20000, 3))
        inside = np.concatenate([inside, cand[f(cand) < 0.0]])
    a = inside[rng.integers(0, len(inside), n)]
    b = rng.uniform(lo, hi, (n, 3))
    b = b[f(b) > 0.0]
    a = a[: len(b)]
    for _ in range(34):
        m = 0.5 * (a + b)
        neg = f(m) < 0.0
        a = np.where(neg[:, None], m, a)
        b = np.where(neg[:, None], b, m)
    return 0.5 * (a + b)


_SURFACES: dict[str, np.ndarray] = {}


def surface_samples(case: tuple[str, str, tuple, str]) -> np.ndarray:
    """About 30,000 points on the zero set of the case's twin, computed once per case."""
    label, name, args, kind = case
    if label not in _SURFACES:
        _SURFACES[label] = zero_set_samples(lambda x: twin(name, args, kind, x), -1.6, 1.6, 30000,
                                            np.random.default_rng(sum(map(ord, label))))
    return _SURFACES[label]


def nearest_sample_distance(q: np.ndarray, s: np.ndarray) -> np.ndarray:
    d2 = (q * q).sum(1)[:, None] - 2.0 * q @ s.T + (s * s).sum(1)[None, :]
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0))


SOLIDS = [c for c in CASES if c[3] in ("exact", "bound") and c[1] not in ("sdPlane", "sdCylinder", "sdInfiniteCone")]


@pytest.mark.parametrize("case", SOLIDS, ids=[c[0] for c in SOLIDS])
def test_twin_against_sampled_surface(case):
    """Exact: |f| = distance to the nearest surface sample (within sampling error); bound: |f| <= it."""
    label, name, args, kind = case
    rng = np.random.default_rng(7)

    def f(x):
        return twin(name, args, kind, x)

    surface = surface_samples(case)
    q = rng.uniform(-1.3, 1.3, (250, 3))
    d_samples = nearest_sample_distance(q, surface)
    d = np.abs(f(q))
    # A bound is promised outside (where sphere tracing steps); sdEllipsoid's depth inside may exceed the truth.
    checked = d_samples >= 0.0 if kind == "exact" else f(q) >= 0.0
    excess = np.where(checked, d - d_samples, 0.0)
    assert excess.max() <= 1e-9, f"{label}: |f| exceeds the distance to a surface point by {excess.max():.3g}"
    if kind == "exact":
        gap = d_samples - d
        assert gap.max() < 0.03, f"{label}: |f| is {gap.max():.3g} short of the sampled distance"


def test_known_values():
    """Spot values that pin the meaning of the parameters (iq's conventions)."""
    o = np.zeros((1, 3))
    up = np.array([[0.0, 1.0, 0.0]])
    np.testing.assert_allclose(sdf.sdCone(o, A30, 1.2), 0.0, atol=1e-12)  # tip at the origin
    np.testing.assert_allclose(sdf.sdCone(np.array([[0.0, -1.2, 0.0]]), A30, 1.2), 0.0, atol=1e-12)  # base
    np.testing.assert_allclose(sdf.sdPyramid(np.array([[0.0, 1.3, 0.0]]), 1.3), 0.0, atol=1e-12)  # apex
    np.testing.assert_allclose(sdf.sdPyramid(np.array([[0.5, 0.0, 0.5]]), 1.3), 0.0, atol=1e-12)  # base corner
    np.testing.assert_allclose(sdf.sdRoundedCylinder(np.array([[0.7, 0.0, 0.0]]), 0.35, 0.15, 0.6), 0.0,
                               atol=1e-12)  # outer radius 2 * ra
    np.testing.assert_allclose(sdf.sdVerticalCapsule(np.array([[0.0, 1.55, 0.0]]), 1.2, 0.35), 0.0, atol=1e-12)
    np.testing.assert_allclose(sdf.sdCutSphere(up * 0.9, 0.9, 0.3), 0.0, atol=1e-12)  # the kept cap is on top
    np.testing.assert_allclose(sdf.sdCutSphere(o, 0.9, 0.3), 0.3, atol=1e-12)  # centre is below the cut
    np.testing.assert_allclose(sdf.sdCappedCone(np.array([[0.8, -0.7, 0.0], [0.3, 0.7, 0.0]]), 0.7, 0.8, 0.3),
                               0.0, atol=1e-12)  # r1 at the bottom, r2 at the top
    np.testing.assert_allclose(sdf.sdHexPrism(np.array([[0.0, 0.6, 0.0]]), (0.6, 0.5)), 0.0, atol=1e-12)
    np.testing.assert_allclose(sdf.sdOctahedron(np.array([[3.0, 0.0, 0.0]]), 1.0), 2.0, atol=1e-12)
    np.testing.assert_allclose(sdf.sdInfiniteCone(np.array([[0.0, 5.0, 0.0]]), A30), 5.0, atol=1e-12)
    tri = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    pts = np.array([[0.2, 0.2, 0.5], [2.0, 0.0, 0.0], [-1.0, -1.0, 0.0], [0.5, 0.5, -1.0]])
    np.testing.assert_allclose(sdf.udTriangle(pts, *tri), [0.5, 1.0, math.sqrt(2.0), 1.0], atol=1e-12)
    quad = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0))
    np.testing.assert_allclose(sdf.udQuad(pts, *quad), [0.5, 1.0, math.sqrt(2.0), 1.0], atol=1e-12)
    # the two capped-cylinder overloads agree on the y axis
    p = random_points(500).astype(np.float64)
    np.testing.assert_allclose(sdf.sdCappedCylinder(p, (0.0, -0.8, 0.0), (0.0, 0.8, 0.0), 0.5),
                               sdf.sdCappedCylinder(p, 0.8, 0.5), atol=1e-12)
    # and so do the two forms of the capped cone (ra at a, rb at b) and of the round cone (r1 at a, r2 at b)
    np.testing.assert_allclose(sdf.sdCappedCone(p, (0.0, -0.7, 0.0), (0.0, 0.7, 0.0), 0.8, 0.3),
                               sdf.sdCappedCone(p, 0.7, 0.8, 0.3), atol=1e-12)
    np.testing.assert_allclose(sdf.sdRoundCone(p, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.5, 0.2),
                               sdf.sdRoundCone(p, 0.5, 0.2, 1.0), atol=1e-12)
    # the hollow sphere is a bowl open at the top: shell of thickness 2t, rim at y = h
    w = math.sqrt(0.9**2 - 0.4**2)
    np.testing.assert_allclose(sdf.sdCutHollowSphere(np.array([[0.0, -0.9, 0.0], [w, 0.4, 0.0], [0.0, 0.0, 0.0],
                                                               [0.0, 0.9, 0.0]]), 0.9, 0.4, 0.08),
                               [-0.08, -0.08, 0.82, math.hypot(w, 0.5) - 0.08], atol=1e-12)
    # the death star: ra at the origin, rb carved out at (d, 0, 0)
    np.testing.assert_allclose(sdf.sdDeathStar(np.array([[-1.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]),
                                               1.0, 0.8, 0.9), [0.0, 0.0, -0.1], atol=1e-12)
    # the vesica: tips at a and b, half width w at the middle
    a, b = np.array([-0.6, -0.5, 0.2]), np.array([0.5, 0.7, -0.3])
    side = np.cross(b - a, (0.0, 0.0, 1.0))
    mid_rim = 0.5 * (a + b) + 0.35 * side / np.linalg.norm(side)
    np.testing.assert_allclose(sdf.sdVesicaSegment(np.stack([a, b, mid_rim]), a, b, 0.35), 0.0, atol=1e-12)
    # the rhombus: half diagonals la along x and lb along z, grown by ra; half height h along y
    np.testing.assert_allclose(sdf.sdRhombus(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -0.7], [0.0, 0.15, 0.0]]),
                                             0.9, 0.6, 0.15, 0.1), 0.0, atol=1e-12)
    # operators: xor, and the smooth forms agree with the sharp ones away from the blend band |d1 - d2| < 4k
    # (and move the surface by k where d1 = d2)
    d1, d2 = np.array([-1.0, -1.0, 0.5, 2.0]), np.array([-1.0, 2.0, -0.3, 1.0])
    np.testing.assert_allclose(sdf.opXor(d1, d2), [1.0, -1.0, -0.3, 1.0], atol=1e-12)
    far = [0, 1, 3]  # where |(-d1) - d2| >= 4k = 0.5
    np.testing.assert_allclose(sdf.opSmoothSubtraction(d1[far], d2[far], 0.125), sdf.opSubtraction(d1[far], d2[far]),
                               atol=1e-12)
    np.testing.assert_allclose(sdf.opSmoothIntersection(d1[1:], d2[1:], 0.125), sdf.opIntersection(d1[1:], d2[1:]),
                               atol=1e-12)
    np.testing.assert_allclose(sdf.opSmoothIntersection(0.2, 0.2, 0.15), 0.35, atol=1e-12)
    np.testing.assert_allclose(sdf.opSmoothSubtraction(-0.2, 0.2, 0.15), 0.35, atol=1e-12)
    np.testing.assert_allclose(sdf.opSmoothUnion(0.2, 0.2, 0.15), 0.05, atol=1e-12)


def test_twin_rejects_bad_shapes():
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        sdf.sdSphere(np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="vector of 3"):
        sdf.sdBox(np.zeros((1, 3)), (1.0, 2.0))


def test_import_is_lazy():
    import subprocess
    import sys

    code = "import sys, shadertoy_local; print('shadertoy_local.sdf' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() \
        == "False"


SDF_DIR = Path(__file__).resolve().parent.parent / "shadertoy_local" / "shaders" / "sdf"
SDF_FILES = sorted(p.name for p in SDF_DIR.glob("*.glsl"))


@pytest.mark.parametrize("name", SDF_FILES)
def test_each_file_stands_alone(ctx, name):
    """Every file compiles on its own (twice included, to exercise its guard) in both GLSL versions, has a short
    header comment and an include guard, and is part of the umbrella sdf.glsl."""
    text = (SDF_DIR / name).read_text()
    lines = text.splitlines()
    header = [line for line in lines[:6] if line.startswith("//")]
    assert 2 <= len(header) <= 5 and lines[0].startswith("// "), f"{name}: expected a 2-4 line header comment"
    guard = "SDF_" + name.removesuffix(".glsl").upper() + "_GLSL"
    assert f"#ifndef {guard}\n#define {guard}\n" in text and text.rstrip().endswith("#endif"), name
    assert f'#include "sdf/{name}"' in (SDF_DIR.parent / "sdf.glsl").read_text(), f"{name} is not in sdf.glsl"
    code = f"#include <sdf/{name}>\n#include <sdf/{name}>\nvoid mainImage(out vec4 c, in vec2 p) {{ c = vec4(1.0); }}\n"
    compile_in_both_versions(ctx, code)
