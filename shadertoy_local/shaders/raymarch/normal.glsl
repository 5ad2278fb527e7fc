// vec3 rmNormal(vec3 p, float t): the unit gradient of map() at p by four tetrahedral taps (RM_NORMAL_TETRA,
// default) or six central differences (RM_NORMAL_CENTRAL), in a loop from RM_ZERO so map() is not inlined per
// tap. The tap distance is a fraction of the pixel footprint at t (error is U-shaped in it: noise when too small,
// rounded edges when too large; 0.02 footprints is at the bottom of the U measured in tests/test_hard_cases.py
// H9), floored at 64 ulps of |p|; RM_NORMAL_EPS fixes it instead.
#ifndef RAYMARCH_NORMAL_GLSL
#define RAYMARCH_NORMAL_GLSL

#include "config.glsl"
#include "safe.glsl"

#define RM_NORMAL_TETRA 0
#define RM_NORMAL_CENTRAL 1
#ifndef RM_NORMAL
#define RM_NORMAL RM_NORMAL_TETRA
#endif
#ifndef RM_NORMAL_EPS_PIXELS
#define RM_NORMAL_EPS_PIXELS 0.02
#endif
#ifndef RM_NORMAL_EPS_MIN
#define RM_NORMAL_EPS_MIN 1e-5
#endif
#ifndef RM_NORMAL_EPS_ULPS
#define RM_NORMAL_EPS_ULPS 64.0
#endif

// The first normal of a pixel, kept for the debug views when RM_DEBUG is defined.
vec3 rmPrimaryNormal = vec3(0.0);
bool rmHasNormal = false;

// Tap distance for a normal at p, seen from distance t.
float rmNormalEps(vec3 p, float t)
{
#ifdef RM_NORMAL_EPS
    return float(RM_NORMAL_EPS);
#else
    return max(RM_NORMAL_EPS_PIXELS * rmFootprint(t), max(RM_NORMAL_EPS_MIN, rmUlpFloor(p, RM_NORMAL_EPS_ULPS)));
#endif
}

vec3 rmNormalAt(vec3 p, float h)
{
    vec3 g = vec3(0.0);
#if RM_NORMAL == RM_NORMAL_CENTRAL
    for (int i = RM_ZERO; i < 3; i++) {
        vec3 e = vec3(i == 0 ? 1.0 : 0.0, i == 1 ? 1.0 : 0.0, i == 2 ? 1.0 : 0.0) * h;
        g[i] = rmMap(p + e) - rmMap(p - e);
    }
#else
    // The corners of a tetrahedron: their sum is zero, so sum(k * f(p + h k)) is 4h times the gradient.
    for (int i = RM_ZERO; i < 4; i++) {
        vec3 k = vec3((i == 0 || i == 3) ? 1.0 : -1.0, i >= 2 ? 1.0 : -1.0, (i == 1 || i == 3) ? 1.0 : -1.0);
        g += k * rmMap(p + k * (h * 0.57735027));
    }
#endif
    return rmSafeNormalize(g);
}

// Report n as the pixel's first normal for the debug views, if none was yet: rmNormal does; a normal known in
// closed form (an analytic floor's) reports itself.
void rmKeepNormal(vec3 n)
{
#ifdef RM_DEBUG
    if (!rmHasNormal) {
        rmPrimaryNormal = n;
        rmHasNormal = true;
    }
#endif
}

vec3 rmNormal(vec3 p, float t)
{
    vec3 n = rmNormalAt(p, rmNormalEps(p, t));
    rmKeepNormal(n);
    return n;
}

#endif
