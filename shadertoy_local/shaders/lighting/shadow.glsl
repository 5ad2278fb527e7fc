// Shadows toward a light along rd from ro (a surface point pushed off along its normal): rmSoftShadow(ro, rd,
// tmin, tmax, k) in 0..1, classic (k * d / t, banding at low step counts) or improved (estimates the closest
// approach between two samples; Aaltonen, iq), by RM_SHADOW; and rmHardShadow, 0 or 1. k: larger is harder.
// Start them at rmShadowOrigin(p, n, t), which clears the hit's float32 residual (no acne).
#ifndef LIGHTING_SHADOW_GLSL
#define LIGHTING_SHADOW_GLSL

#include "../raymarch/config.glsl"

#define RM_SHADOW_CLASSIC 0
#define RM_SHADOW_IMPROVED 1
#ifndef RM_SHADOW
#define RM_SHADOW RM_SHADOW_IMPROVED
#endif
#ifndef RM_SHADOW_STEPS
#define RM_SHADOW_STEPS 64
#endif
// Step clamps: the minimum keeps the march moving in creases, the maximum keeps thin occluders from being jumped.
#ifndef RM_SHADOW_MIN_STEP
#define RM_SHADOW_MIN_STEP 0.005
#endif
#ifndef RM_SHADOW_MAX_STEP
#define RM_SHADOW_MAX_STEP 0.5
#endif

// Where a shadow ray from a hit at p (normal n, seen from distance t) should start: pushed out by RM_SHADOW_BIAS
// (scene units), RM_SHADOW_BIAS_PIXELS footprints or 256 ulps of |p|, whichever is largest, past the float32
// residual of the hit (acne). The sweep in tests/test_hard_cases.py (H10) found 1e-3 free of acne and leaks.
#ifndef RM_SHADOW_BIAS
#define RM_SHADOW_BIAS 1e-3
#endif
#ifndef RM_SHADOW_BIAS_PIXELS
#define RM_SHADOW_BIAS_PIXELS 0.01
#endif
vec3 rmShadowOrigin(vec3 p, vec3 n, float t)
{
    return p + n * max(max(RM_SHADOW_BIAS, RM_SHADOW_BIAS_PIXELS * rmFootprint(t)), rmUlpFloor(p, 256.0));
}

// Smooth the penumbra's edge: res^2 (3 - 2 res) keeps 0 and 1 and flattens the ends.
float rmShadowShape(float res)
{
    res = clamp(res, 0.0, 1.0);
    return res * res * (3.0 - 2.0 * res);
}

float rmSoftShadowClassic(vec3 ro, vec3 rd, float tmin, float tmax, float k)
{
    float res = 1.0;
    float t = tmin;
    for (int i = RM_ZERO; i < RM_SHADOW_STEPS; i++) {
        float h = rmMap(ro + rd * t);
        res = min(res, k * h / max(t, 1e-6));
        t += clamp(h, RM_SHADOW_MIN_STEP, RM_SHADOW_MAX_STEP);
        if (res < 0.001 || t > tmax) break;
    }
    return rmShadowShape(res);
}

float rmSoftShadowImproved(vec3 ro, vec3 rd, float tmin, float tmax, float k)
{
    float res = 1.0;
    float t = tmin;
    float prevH = 0.0;      // the previous sample's distance, and whether the step from it was a plain one
    bool plainStep = false;
    for (int i = RM_ZERO; i < RM_SHADOW_STEPS; i++) {
        float h = rmMap(ro + rd * t);
        if (h < 0.0) {
            res = 0.0;
            break;
        }
        // After a step of prevH (not lengthened by the minimum step), the previous sample's sphere and this
        // one meet in a plane y = h^2 / (2 prevH) before t; the occluder's closest approach to the ray lies about
        // there, at sqrt(h^2 - y^2), closer than h at t itself. After a lengthened step the spheres need not meet
        // and say nothing (using y anyway turns surfaces black where the ray leaves them): the classic term.
        // The approach sought lies between the two samples, so y stops at the previous one (y <= prevH), where
        // the clearance sqrt(h^2 - prevH^2) is then the segment's narrowest. Beyond it (h > sqrt(2) prevH: the
        // ray moves away from the occluder) the plane lies where earlier samples already cleared the ray, and as
        // h -> 2 prevH (leaving straight along a normal: a light above a floor, the point of a sphere that faces
        // it, or any ray receding from a convex object) it shrinks to the point behind both spheres, on the
        // surface the ray left, even behind the ray's origin: d = 0, a shadow of 0 (docs/raymarching.md, H13).
        float y = plainStep ? min(h * h / (2.0 * prevH), prevH) : 0.0;
        float d = sqrt(max(h * h - y * y, 0.0));
        res = min(res, k * d / max(t - y, 1e-6));
        float stepLen = clamp(h, RM_SHADOW_MIN_STEP, RM_SHADOW_MAX_STEP);
        plainStep = stepLen <= h;
        prevH = h;
        t += stepLen;
        if (res < 0.001 || t > tmax) break;
    }
    return rmShadowShape(res);
}

float rmSoftShadow(vec3 ro, vec3 rd, float tmin, float tmax, float k)
{
#if RM_SHADOW == RM_SHADOW_CLASSIC
    return rmSoftShadowClassic(ro, rd, tmin, tmax, k);
#else
    return rmSoftShadowImproved(ro, rd, tmin, tmax, k);
#endif
}

// 0 when anything lies on the segment (within the hit threshold), else 1.
float rmHardShadow(vec3 ro, vec3 rd, float tmin, float tmax)
{
    float t = tmin;
    for (int i = RM_ZERO; i < RM_SHADOW_STEPS; i++) {
        float h = rmMap(ro + rd * t);
        if (h < max(RM_EPS_MIN, rmUlpFloor(ro + rd * t, RM_EPS_ULPS)) + 1e-4 * t) return 0.0;
        t += h;
        if (t > tmax) break;
    }
    return 1.0;
}

#endif
