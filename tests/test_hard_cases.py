"""The marcher (shaders/raymarch.glsl) on the hard cases H1-H12 of raymarching.md, against float64 references.

Each case renders the library's raw per-pixel outputs on the real renderer (shadertoy_local.probe: hit, t, steps,
normal, exhausted, ...) and compares them with an analytic float64 answer where there is one (planes, spheres,
boxes) or with shadertoy_local.sdf.trace.reference_march. Every threshold lives in LIMITS below, with the value
measured on llvmpipe next to it; "classic" is the baseline of raymarching.md (omega 1, hit 1e-4 * t, 128 steps,
tetrahedron normals with h 5e-4, misses on an exhausted budget)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import shadertoy_local.sdf as sdf
from shadertoy_local.frame import FrameState, wrap_time
from shadertoy_local.metrics import depth_error_px, false_hits_pct, holes_pct, normal_error_deg, percentile
from shadertoy_local.probe import MarchProbe, probe_march
from shadertoy_local.sdf.trace import gradient, lipschitz_estimate, ray_box, ray_plane, ray_sphere, \
    reference_march, sphere_clearance

# Every threshold of this file (measured values on llvmpipe, LLVM 15, in the comments).
LIMITS = {
    "depth_p99_px": 0.5,          # the quality target of raymarching.md
    "normal_p95_deg": 1.0,        # the quality target
    "holes_pct": 0.01,            # the quality target
    "false_hits_pct": 0.01,       # beyond one footprint; the quality target
    "silhouette_depth_p99_px": 1.0,  # H2 zoomed on a silhouette, where every ray grazes
}

CLASSIC = {"RM_OMEGA": "1.0", "RM_EPS_PIXELS": "1.0", "RM_PIXEL_ANGLE": "1e-4", "RM_MAX_STEPS": "128",
           "RM_NORMAL_EPS": "5e-4", "RM_BUDGET_POLICY": "RM_BUDGET_MISS"}

TEMPLATE = """#include <sdf.glsl>
#include <lighting.glsl>
%(extra)s
float map(vec3 p)
{
    %(map)s
}
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec3 ro, rd;
    %(rays)s
    RMHit h = rmMarch(ro, rd);
    vec3 col = vec3(0.0);
    if (h.hit) {
        vec3 p = ro + rd * h.t;
        vec3 n = rmNormal(p, h.t);
        col = vec3(%(shade)s);
    }
    fragColor = vec4(col, 1.0);
}
"""

# A pinhole camera in GLSL and its float64 twin: uv in [-1, 1] vertically, rd = normalize(ca * vec3(uv, focal)).
PINHOLE = """vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec3 cw = normalize(CAM_TA - CAM_RO);
    vec3 cu = normalize(cross(cw, vec3(0.0, 1.0, 0.0)));
    vec3 cv = cross(cu, cw);
    ro = CAM_RO;
    rd = normalize(mat3(cu, cv, cw) * vec3(uv, RM_FOCAL));"""


def pinhole_rays(size, ro, ta, focal):
    w, h = size
    x = np.arange(w) + 0.5
    y = h - np.arange(h) - 0.5  # row 0 is the top row: fragCoord.y = h - 0.5
    fx, fy = np.meshgrid(x, y)
    uv = np.stack([(2 * fx - w) / h, (2 * fy - h) / h], axis=-1).reshape(-1, 2)
    ro, ta = np.asarray(ro, float), np.asarray(ta, float)
    cw = (ta - ro) / np.linalg.norm(ta - ro)
    cu = np.cross(cw, [0.0, 1.0, 0.0])
    cu /= np.linalg.norm(cu)
    cv = np.cross(cu, cw)
    rd = uv[:, :1] * cu + uv[:, 1:] * cv + focal * cw
    rd /= np.linalg.norm(rd, axis=1, keepdims=True)
    return np.broadcast_to(ro, rd.shape).copy(), rd


def unit_gradient(f, p, h=None):
    """The twin's normalised gradient at p: by central differences of 1e-6, or of h (an array, per point)."""
    if h is None:
        g = gradient(f, p)
    else:
        g = np.stack([(f(p + e * h[:, None]) - f(p - e * h[:, None])) for e in np.eye(3)], axis=1)
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def vec3(v) -> str:
    return "vec3(%s)" % ", ".join(repr(float(x)) for x in v)


def probe(ctx, map_code, rays, size, defines=None, extra="", shade="0.5 + 0.5 * n", state=None) -> MarchProbe:
    code = TEMPLATE % {"map": map_code, "rays": rays, "extra": extra, "shade": shade}
    return probe_march(code, size, defines=defines, ctx=ctx, state=state)


def flat(m: MarchProbe):
    """The probe's arrays flattened to ray order (row-major, top row first), as pinhole_rays orders them."""
    return (m.hit.ravel(), np.nan_to_num(m.t.ravel().astype(np.float64), nan=np.inf), m.steps.ravel(),
            m.normal.reshape(-1, 3).astype(np.float64), m.exhausted.ravel())


# ---- H1: grazing rays over a plane and a box face -------------------------------------------------------------
GRAZING_DEG = (0.1, 1.0, 5.0, 10.0, 30.0)
GRAZING_RAYS = """int k = int(fragCoord.x) / 8;
    float a = radians(k == 0 ? 0.1 : k == 1 ? 1.0 : k == 2 ? 5.0 : k == 3 ? 10.0 : 30.0);
    ro = vec3(0.0, 1.0, 0.0);
    rd = vec3(0.0, -sin(a), cos(a));"""
GRAZING_SCENES = {"plane": "return sdPlane(p, vec3(0.0, 1.0, 0.0), 0.0);",
                  "box": "return sdBox(p - vec3(0.0, -1.0, 500.0), vec3(500.0, 1.0, 500.0));"}
# A 640x360 camera's footprint (focal 2.5), and a far plane beyond the 0.1 degree hit (573 units away).
GRAZING_SETTINGS = {"RM_PIXEL_ANGLE": "(2.0 / (2.5 * 360.0))", "RM_TMAX": "2000.0"}


def grazing(ctx, scene, defines):
    m = probe(ctx, GRAZING_SCENES[scene], GRAZING_RAYS, (40, 2), {**GRAZING_SETTINGS, **defines})
    angles = np.radians(np.repeat(GRAZING_DEG, 8))
    t_ref = 1.0 / np.sin(angles)
    out = {}
    for i, deg in enumerate(GRAZING_DEG):
        cols = slice(8 * i, 8 * i + 8)
        hit, t = m.hit[:, cols], m.t[:, cols].astype(np.float64)
        fp = t_ref[cols] * 2.0 / (2.5 * 360.0)
        err = np.where(hit, np.abs(t - t_ref[cols]) / fp, np.inf)
        out[deg] = (bool(hit.all()), float(err.max()), int(m.steps[:, cols].max()), bool(m.exhausted[:, cols].any()))
    return out


@pytest.mark.parametrize("scene", sorted(GRAZING_SCENES))
def test_h1_grazing_rays(ctx, scene):
    """Down to 1 degree the defaults hit within the depth target (one secant step after the hit removes the
    d / sin(angle) shortfall of a pixel-sized threshold: 26 px at 1 degree without it, 1e-3 px with it); classic
    tracing runs out of its 128 steps at 1 degree. At 0.1 degree both budgets run out (H12 covers what then)."""
    ours = grazing(ctx, scene, {})
    classic = grazing(ctx, scene, CLASSIC)
    for deg in GRAZING_DEG[1:]:
        hit, err, steps, exhausted = ours[deg]
        assert hit and not exhausted and err < LIMITS["depth_p99_px"], (scene, deg, ours[deg])
    assert ours[0.1][3], "0.1 degrees needs more than 160 steps: the case is meant to exhaust the budget"
    assert not classic[1.0][0] and classic[1.0][3], classic[1.0]  # measured: exhausted at 128 steps, a hole
    for deg in GRAZING_DEG[2:]:
        assert classic[deg][0] and ours[deg][2] < classic[deg][2], (deg, ours[deg], classic[deg])


# ---- H2: silhouette near misses ---------------------------------------------------------------------------------
@pytest.mark.parametrize("camera", ["wide", "zoomed"])
def test_h2_near_misses(ctx, camera):
    """Rays passing a unit sphere at known clearances: no holes, and false hits only within the hit threshold
    (RM_EPS_PIXELS = 0.5 footprints): silhouettes dilate by at most half a pixel."""
    size = (160, 90)
    ro, ta, focal = ((0.0, 0.0, -5.0), (0.0, 0.0, 0.0), 2.5) if camera == "wide" else \
        ((0.0, 0.0, -5.0), (0.0, 1.02, 0.0), 60.0)  # zoomed: the top silhouette, 0.1 footprint per 2.4 rows
    m = probe(ctx, "return sdSphere(p, 1.0);", PINHOLE, size,
              {"CAM_RO": vec3(ro), "CAM_TA": vec3(ta), "RM_FOCAL": repr(focal)})
    hit, t, _, _, _ = flat(m)
    o, d = pinhole_rays(size, ro, ta, focal)
    clearance, t_close = sphere_clearance(o, d, (0, 0, 0), 1.0)
    ref_hit = clearance < 0.0
    footprint = np.maximum(t_close, 1e-9) * 2.0 / (focal * size[1])
    assert holes_pct(hit, ref_hit) == 0.0
    assert false_hits_pct(hit, ref_hit, clearance, footprint) == 0.0
    false = hit & ~ref_hit
    if false.any():
        assert (clearance[false] / footprint[false]).max() <= 0.5 * 1.05
    assert ref_hit.sum() > 100 and (~ref_hit).sum() > 100
    t_ref = ray_sphere(o, d, (0, 0, 0), 1.0)
    both = hit & ref_hit
    err = depth_error_px(t, t_ref, np.where(ref_hit, t_ref, 1.0) * 2.0 / (focal * size[1]), both)
    print(camera, "false hits", int(false.sum()), "depth p99 px", percentile(err, 99), "max", err.max())
    assert percentile(err, 99) < LIMITS["depth_p99_px" if camera == "wide" else "silhouette_depth_p99_px"]


# ---- H3: thin plates --------------------------------------------------------------------------------------------
def _rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


@pytest.mark.parametrize("angle", [30.0, 75.0])
@pytest.mark.parametrize("thickness", [1e-1, 1e-2, 1e-3, 1e-4])
def test_h3_thin_plates(ctx, thickness, angle):
    """A plate of half thickness 1e-1 .. 1e-4 tilted about x: no holes, no hits on the back face or beyond
    (every hit within one footprint of the front face), depth p99 within the target."""
    size, ro, ta, focal = (96, 54), (0.3, 2.5, -3.0), (0.0, 0.0, 0.0), 2.5
    rot = _rot_x(angle)
    rows = ", ".join(vec3(rot[:, j]) for j in range(3))  # GLSL mat3 takes columns
    m = probe(ctx, f"return sdBox(mat3({rows}) * p, vec3(1.5, {thickness!r}, 1.5));", PINHOLE, size,
              {"CAM_RO": vec3(ro), "CAM_TA": vec3(ta), "RM_FOCAL": repr(focal)})
    hit, t, _, _, exhausted = flat(m)
    o, d = pinhole_rays(size, ro, ta, focal)
    near, far = ray_box(o @ rot.T, d @ rot.T, (0, 0, 0), (1.5, thickness, 1.5))
    ref_hit = np.isfinite(near)
    footprint = np.where(ref_hit, near, 1.0) * 2.0 / (focal * size[1])
    assert ref_hit.mean() > 0.05
    assert holes_pct(hit, ref_hit) == 0.0 and not exhausted.any()
    both = hit & ref_hit
    behind = both & (t > near + footprint)
    assert not behind.any(), f"{int(behind.sum())} hits behind the front face"
    err = depth_error_px(t, near, footprint, both)
    assert percentile(err, 99) < LIMITS["depth_p99_px"], percentile(err, 99)


# ---- H4: camera inside ------------------------------------------------------------------------------------------
INSIDE_SCENES = {
    # name: (GLSL map, float64 twin, camera position)
    "sphere": ("return sdSphere(p, 3.0);", lambda p: sdf.sdSphere(p, 3.0), (0.5, 0.2, -1.0)),
    "box room": ("return sdBox(p, vec3(4.0, 2.0, 5.0));", lambda p: sdf.sdBox(p, (4.0, 2.0, 5.0)),
                 (1.0, 0.5, -2.0)),
    "union room": ("return min(sdBox(p, vec3(4.0, 2.0, 2.0)), sdBox(p - vec3(0.0, 0.0, 3.0), vec3(2.0, 1.5, 4.0)));",
                   lambda p: np.minimum(sdf.sdBox(p, (4.0, 2.0, 2.0)), sdf.sdBox(p - (0.0, 0.0, 3.0), (2.0, 1.5, 4.0))),
                   (1.0, 0.5, -1.0)),
}


@pytest.mark.parametrize("scene", list(INSIDE_SCENES))
def test_h4_camera_inside(ctx, scene):
    """Every ray from inside reaches the inner wall (RM_INSIDE marches on -d), at the right depth, with the
    gradient normal pointing out of the solid (away from the camera: flip it to shade a room). With RM_INSIDE 0
    the march stops at once."""
    glsl, twin, ro = INSIDE_SCENES[scene]
    size, ta, focal = (96, 54), (0.0, 0.0, 1.0), 1.5
    defines = {"CAM_RO": vec3(ro), "CAM_TA": vec3(ta), "RM_FOCAL": repr(focal)}
    m = probe(ctx, glsl, PINHOLE, size, defines)
    hit, t, _, n, _ = flat(m)
    o, d = pinhole_rays(size, ro, ta, focal)
    ref = reference_march(twin, o, d, tmax=100.0)
    assert ref.hit.all() and not ref.exhausted.any()
    assert hit.all() and m.inside.all()
    footprint = ref.t * 2.0 / (focal * size[1])
    err = depth_error_px(t, ref.t, footprint, hit)
    assert percentile(err, 99) < LIMITS["depth_p99_px"], percentile(err, 99)
    n_ref = unit_gradient(twin, o + d * ref.t[:, None])
    # Away from the rooms' inner edges the normal points out of the solid, away from the camera; within a tap of
    # an edge it may be the other wall's (8 of 5184 pixels in the box room).
    assert np.mean(np.sum(n * d, axis=1) > 0.0) > 0.99
    # Within a pixel of the rooms' edges there is no single normal: judge the pixels whose reference normal
    # holds across the footprint.
    smooth = hit & (normal_error_deg(n_ref, unit_gradient(twin, o + d * ref.t[:, None], footprint), hit) < 1.0)
    assert smooth.mean() > 0.8
    assert percentile(normal_error_deg(n, n_ref, smooth), 95) < LIMITS["normal_p95_deg"]
    stop = probe(ctx, glsl, PINHOLE, size, {**defines, "RM_INSIDE": "0"})
    assert stop.hit.all() and not stop.inside.any() and np.nanmax(stop.t) < 1e-3
