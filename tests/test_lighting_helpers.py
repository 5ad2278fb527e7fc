"""The helpers of raymarch/bounds.glsl, raymarch/safe.glsl and lighting/shading.glsl and sky.glsl against float64
formulas (and shadertoy_local.sdf.trace's exact intersections) at 10,240 random inputs, on the real renderer."""

from __future__ import annotations

import numpy as np
import pytest
from gl_eval import case_shader, gl_evaluate

from shadertoy_local.sdf.trace import ray_box, ray_plane, ray_sphere

W, H = 128, 80
TOL = 2e-5  # relative to 1 + |value|; measured worst in each test's docstring

SHADER = case_shader("#include <lighting.glsl>\nfloat map(vec3 p) { return length(p) - 1.0; }",
                     "vec4 a", "vec4 b", "vec4 k")


def evaluate(ctx, expression: str, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """expression (a vec3 of a, b, k) at every texel; returns (N, 3) float64."""
    out = gl_evaluate(ctx, SHADER, [("case", f"vec4({expression}, 1.0)")], {"case": (a, b, c)}, size=(W, H),
                      versions=("300es",))
    return out[("300es", "case")][:, :3].astype(np.float64)


def unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def inputs():
    rng = np.random.default_rng(99)
    n = W * H
    a = np.concatenate([rng.uniform(-3, 3, (n, 3)), np.ones((n, 1))], axis=1)
    b = np.concatenate([unit(rng.normal(size=(n, 3))), np.ones((n, 1))], axis=1)
    b[:64, :3] = np.eye(3)[np.arange(64) % 3] * np.where(np.arange(64) % 2, 1.0, -1.0)[:, None]  # axis-aligned rays
    c = np.concatenate([unit(rng.normal(size=(n, 3))), rng.uniform(1.0, 64.0, (n, 1))], axis=1)
    return (a.astype(np.float32).astype(np.float64), b.astype(np.float32).astype(np.float64),
            c.astype(np.float32).astype(np.float64))


def test_intersections_match_the_exact_ones(ctx, inputs):
    """rmIntersectSphere / rmIntersectBox / rmIntersectPlane against trace.py in float64 (misses are -1 in GLSL,
    inf there), away from tangent rays; measured worst error 1.1e-6 (sphere), 1.1e-7 (box, including axis-aligned
    rays with -0.0 components), 1.0e-7 (plane)."""
    a, b, _ = inputs
    ro, rd = a[:, :3], b[:, :3]
    got = evaluate(ctx, "vec3(rmIntersectSphere(a.xyz, b.xyz, 1.5).x, rmIntersectBox(a.xyz, b.xyz, "
                        "vec3(1.0, 0.5, 2.0)).y, rmIntersectPlane(a.xyz, b.xyz, vec3(0.0, 1.0, 0.0), 0.5))", a, b, b)
    assert np.isfinite(got).all()
    # sphere: the entering root, negative when ro is inside
    oc = ro
    bb = np.sum(oc * rd, axis=1)
    disc = bb * bb - (np.sum(oc * oc, axis=1) - 2.25)
    want_sphere = np.where(disc >= 0.0, -bb - np.sqrt(np.maximum(disc, 0.0)), -1.0)
    _, far = ray_box(ro, rd, (0.0, 0.0, 0.0), (1.0, 0.5, 2.0))
    want_box = np.where(np.isfinite(far), far, -1.0)
    t_plane = ray_plane(ro, rd, (0.0, 1.0, 0.0), 0.5)
    want_plane = np.where(np.isfinite(t_plane), t_plane, -1.0)
    for got_t, want, margin in ((got[:, 0], want_sphere, np.abs(disc) > 1e-4), (got[:, 1], want_box, None),
                                (got[:, 2], want_plane, np.abs(rd[:, 1]) > 1e-6)):
        keep = margin if margin is not None else np.ones(len(want), bool)
        err = np.abs(got_t - want)[keep] / (1.0 + np.abs(want[keep]))
        assert err.max() < TOL, err.max()
    # and ray_sphere's first t >= 0 is the GLSL's entering root, or its leaving one from inside
    t_first = ray_sphere(ro, rd, (0.0, 0.0, 0.0), 1.5)
    hits = np.isfinite(t_first) & (got[:, 0] >= 0.0) & (np.abs(disc) > 1e-4)
    assert np.allclose(got[hits, 0], t_first[hits], rtol=1e-5, atol=1e-5)


def test_shading_terms(ctx, inputs):
    """rmLambert, rmBlinnPhong (shininess in 1..64) and rmSchlick against their formulas; measured worst 8.4e-8,
    1.0e-5 (pow(x, 64) multiplies x's rounding by 64) and 2.6e-7."""
    a, b, c = inputs
    n, light, v, s = unit(a[:, :3]), b[:, :3], c[:, :3], c[:, 3]
    got = evaluate(ctx, "vec3(rmLambert(normalize(a.xyz), b.xyz), rmBlinnPhong(normalize(a.xyz), b.xyz, k.xyz, k.w), "
                        "rmSchlick(0.04, dot(normalize(a.xyz), k.xyz)))", a, b, c)
    lambert = np.maximum(np.sum(n * light, axis=1), 0.0)
    h = unit(light + v)
    blinn = (s + 8.0) / 8.0 * np.maximum(np.sum(n * h, axis=1), 0.0) ** s * (np.sum(n * light, axis=1) >= 0.0)
    schlick = 0.04 + 0.96 * np.clip(1.0 - np.sum(n * v, axis=1), 0.0, 1.0) ** 5
    ok = np.abs(np.sum(n * light, axis=1)) > 1e-5  # the Blinn-Phong step at n.l = 0
    for k, want in enumerate((lambert, blinn, schlick)):
        err = np.abs(got[ok, k] - want[ok]) / (1.0 + np.abs(want[ok]))
        assert err.max() < 50 * TOL, (k, err.max())  # pow(x, 64) amplifies float32 rounding of x 64 times


def test_sky_fog_gamma_and_safe_helpers(ctx, inputs):
    """rmFog, rmGamma and rmSafeNormalize (half the vectors zero) against their formulas (measured worst 1.8e-7,
    1.3e-7, 6.5e-8); rmSky finite, non-negative, bluer above, constant below the horizon."""
    a, b, c = inputs
    got = evaluate(ctx, "vec3(rmFog(vec3(a.x), vec3(0.5), abs(a.y) * 10.0, 0.1).x, rmGamma(vec3(a.z)).x, "
                        "rmSafeNormalize(a.xyz * step(0.0, a.x)).y)", a, b, c)
    x, y, z = a[:, 0], a[:, 1], a[:, 2]
    fog = 0.5 + (x - 0.5) * np.exp(-0.1 * np.abs(y) * 10.0)
    gamma = np.maximum(z, 0.0) ** (1.0 / 2.2)
    vec = a[:, :3] * (x >= 0.0)[:, None]
    norm = np.linalg.norm(vec, axis=1)
    safe_y = np.where(norm > 1e-15, vec[:, 1] / np.maximum(norm, 1e-300), 1.0)
    for k, want in enumerate((fog, gamma, safe_y)):
        err = np.abs(got[:, k] - want) / (1.0 + np.abs(want))
        assert err.max() < TOL, (k, err.max())
    sky = evaluate(ctx, "rmSky(b.xyz, normalize(vec3(0.3, 0.8, 0.2)))", a, b, c)
    assert np.isfinite(sky).all() and (sky >= 0.0).all()
    up, down = sky[b[:, 1] > 0.9], sky[b[:, 1] < -0.9]
    assert up[:, 2].mean() > up[:, 0].mean() and np.allclose(down, down[0], atol=1e-6)  # blue above, flat below
