// Analytic ray intersections for bounding a march (iq's trick: trace the floor and a bounding box exactly and
// march only inside): plane, sphere and axis-aligned box. Rays are ro + t * rd with |rd| = 1; NaN-free for
// rays parallel to a face or an axis. A miss is t = -1 (plane) or vec2(-1) (sphere, box).
#ifndef RAYMARCH_BOUNDS_GLSL
#define RAYMARCH_BOUNDS_GLSL

#include "safe.glsl"

// The plane dot(p, n) + h = 0 (the zero set of sdPlane(p, n, h), n unit): t > 0 of the crossing, or -1.
float rmIntersectPlane(vec3 ro, vec3 rd, vec3 n, float h)
{
    float along = dot(rd, n);
    if (abs(along) < 1e-12) return -1.0;   // parallel: no single crossing
    float t = -(dot(ro, n) + h) / along;
    return t > 0.0 ? t : -1.0;
}

// The sphere of radius r at the origin: vec2(t entering, t leaving), or vec2(-1) if the line misses it.
vec2 rmIntersectSphere(vec3 ro, vec3 rd, float r)
{
    // The squared half chord from q, the ray's point nearest the centre: it errs by ulps of |ro| times r, so t is
    // within 16 ulps of |ro| + r away from tangent rays (tests/test_bound_stability.py). b^2 - (|ro|^2 - r^2)
    // would cancel ulps of |ro|^2, which outgrow r^2 some 3000 radii away: the sphere is lost.
    float b = dot(ro, rd);
    vec3 q = ro - b * rd;
    float h = r * r - dot(q, q);
    if (h < 0.0) return vec2(-1.0);
    h = sqrt(h);
    return vec2(-b - h, -b + h);
}

// The box of half size b at the origin: vec2(t entering, t leaving) (entering < 0 when ro is inside),
// or vec2(-1) when the ray misses it or it lies behind.
vec2 rmIntersectBox(vec3 ro, vec3 rd, vec3 b)
{
    vec3 inv = rmSafeInverse(rd);
    vec3 t1 = (-b - ro) * inv;
    vec3 t2 = (b - ro) * inv;
    vec3 lo = min(t1, t2);
    vec3 hi = max(t1, t2);
    float tNear = max(max(lo.x, lo.y), lo.z);
    float tFar = min(min(hi.x, hi.y), hi.z);
    return (tNear > tFar || tFar < 0.0) ? vec2(-1.0) : vec2(tNear, tFar);
}

#endif
