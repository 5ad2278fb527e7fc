// RMHit rmMarch(vec3 ro, vec3 rd) and rmMarchRange(ro, rd, tmin, tmax): sphere tracing of the user's map()
// with over-relaxation and its overlap check (Keinert 2014), a hit test in pixel footprints, inside start by
// sign tracking, a step scale for non-Lipschitz fields and a policy for an exhausted step budget (config.glsl).
#ifndef RAYMARCH_MARCH_GLSL
#define RAYMARCH_MARCH_GLSL

#include "config.glsl"

struct RMHit {
    bool hit;         // a surface was reached within [tmin, tmax]
    float t;          // where: distance along rd (on a miss, where the march stopped)
    int steps;        // map() evaluations of this march
    float d;          // map() at t, signed as the scene's (negative inside)
    bool exhausted;   // the step budget ran out before the ray hit or left [tmin, tmax]
    bool inside;      // the ray started inside a solid and marched to its inner wall
    float material;   // map(p).y at t with RM_MATERIAL, else 0
};

// The first march of a pixel, kept for the debug views (debug.glsl).
RMHit rmPrimary = RMHit(false, 0.0, 0, 0.0, false, false, 0.0);
bool rmHasPrimary = false;

RMHit rmMarchRange(vec3 ro, vec3 rd, float tmin, float tmax)
{
    RMHit res = RMHit(false, tmin, 0, 0.0, true, false, 0.0);
    float side = 1.0;                 // -1 when marching out from inside
    float omega = RM_OMEGA;
    float t = tmin;
    float lastT = tmin;               // the last sample whose sphere is trusted, and its safe radius
    float lastR = 0.0;
    float stepLen = 0.0;              // length of the step that led to t
    float bestT = tmin;               // the best candidate so far: smallest |d| per hit threshold
    float bestRatio = 1e30;
    float bestD = 0.0;
    float bestMaterial = 0.0;
    for (int i = RM_ZERO; i < RM_MAX_STEPS; i++) {
        if (t > tmax) {
            res.exhausted = false;
            break;
        }
        vec3 p = ro + rd * t;
        float d = rmMap(p);
        res.steps++;
        if (i == 0 && RM_INSIDE != 0 && d < 0.0) {
            side = -1.0;
            res.inside = true;
        }
        float r = side * d * RM_STEP_SCALE;      // safe radius: positive ahead of the surface
        if (omega > 1.0 && abs(r) + lastR < stepLen) {
            // The spheres at lastT and t do not overlap: the long step may have jumped a surface. Go back and
            // take a plain step; over-relaxation stays off for the rest of this ray.
            omega = 1.0;
            t = lastT + lastR;
            stepLen = lastR;
            continue;
        }
        float eps = rmHitEps(t, p);
        float ratio = abs(d) / eps;
        if (ratio < bestRatio) {
            bestRatio = ratio;
            bestT = t;
            bestD = d;
            bestMaterial = rmLastMaterial;
        }
        if (ratio < 1.0) {
            res = RMHit(true, t, res.steps, d, false, res.inside, rmLastMaterial);
            break;
        }
        lastT = t;
        lastR = abs(r);
        stepLen = omega * r;
        t += stepLen;
    }
    if (res.exhausted) {
#if RM_BUDGET_POLICY == RM_BUDGET_LAST
        res.hit = t <= tmax;
        res.t = t;
        res.d = rmMap(ro + rd * t);
        res.steps++;
        res.material = rmLastMaterial;
#elif RM_BUDGET_POLICY == RM_BUDGET_BEST
        res.hit = bestRatio < RM_BEST_ACCEPT;
        res.t = bestT;
        res.d = bestD;
        res.material = bestMaterial;
#else
        res.t = t;
#endif
    } else if (!res.hit) {
        res.t = t;
    }
    if (!rmHasPrimary) {
        rmPrimary = res;
        rmHasPrimary = true;
    }
    return res;
}

RMHit rmMarch(vec3 ro, vec3 rd)
{
    return rmMarchRange(ro, rd, RM_TMIN, RM_TMAX);
}

#endif
