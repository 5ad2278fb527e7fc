// Debug views by define, for any shader that marches with this library: -D RM_DEBUG=RM_VIEW_STEPS (heat map of
// the first march's steps), RM_VIEW_EVALS (all map() calls), RM_VIEW_NORMALS, RM_VIEW_DEPTH, RM_VIEW_AO, or the
// raw float outputs RM_OUT_MARCH (hit ? t : -1, steps, evals), RM_OUT_NORMAL, RM_OUT_STATE (d, exhausted +
// 2 * inside, closest).
#ifndef RAYMARCH_DEBUG_GLSL
#define RAYMARCH_DEBUG_GLSL

#include "march.glsl"
#include "normal.glsl"

#define RM_VIEW_STEPS 1
#define RM_VIEW_EVALS 2
#define RM_VIEW_NORMALS 3
#define RM_VIEW_DEPTH 4
#define RM_VIEW_AO 5
#define RM_OUT_MARCH 10
#define RM_OUT_NORMAL 11
#define RM_OUT_STATE 12

// The first AO value of a pixel (lighting/ao.glsl sets it), for RM_VIEW_AO.
float rmPrimaryAO = -1.0;

// A heat ramp for x in 0..1: dark blue, cyan, green, yellow, red; white above 1 (budget exceeded).
vec3 rmHeat(float x)
{
    if (x > 1.0) return vec3(1.0);
    x = clamp(x, 0.0, 1.0);
    return clamp(vec3(1.5 - abs(4.0 * x - 3.0), 1.5 - abs(4.0 * x - 2.0), 1.5 - abs(4.0 * x - 1.0)), 0.0, 1.0);
}

#ifdef RM_DEBUG
vec4 rmDebugColor(vec4 color)
{
    RMHit h = rmPrimary;
#if RM_DEBUG == RM_VIEW_STEPS
    return vec4(rmHeat(float(h.steps) / float(RM_MAX_STEPS)), 1.0);
#elif RM_DEBUG == RM_VIEW_EVALS
    return vec4(rmHeat(float(rmEvals) / float(2 * RM_MAX_STEPS)), 1.0);
#elif RM_DEBUG == RM_VIEW_NORMALS
    return vec4(rmHasNormal && h.hit ? 0.5 + 0.5 * rmPrimaryNormal : vec3(0.0), 1.0);
#elif RM_DEBUG == RM_VIEW_DEPTH
    return vec4(vec3(h.hit ? exp(-0.15 * h.t) : 0.0), 1.0);
#elif RM_DEBUG == RM_VIEW_AO
    return vec4(vec3(rmPrimaryAO >= 0.0 ? rmPrimaryAO : 0.0), 1.0);
#elif RM_DEBUG == RM_OUT_MARCH
    return vec4(rmHasPrimary && h.hit ? h.t : -1.0, float(h.steps), float(rmEvals), 1.0);
#elif RM_DEBUG == RM_OUT_NORMAL
    return vec4(rmHasNormal ? rmPrimaryNormal : vec3(0.0), 1.0);
#elif RM_DEBUG == RM_OUT_STATE
    return vec4(h.d, (h.exhausted ? 1.0 : 0.0) + (h.inside ? 2.0 : 0.0), h.closest, 1.0);
#else
    return color;
#endif
}

// Wrap the user's mainImage: rename it, and have the host's main() call the wrapper (source.py's
// SHADERTOY_ENTRY). On shadertoy.com the renamed mainImage simply runs unwrapped.
void rmUserMainImage(out vec4 fragColor, in vec2 fragCoord);
void rmDebugMainImage(out vec4 fragColor, in vec2 fragCoord)
{
    rmUserMainImage(fragColor, fragCoord);
    fragColor = rmDebugColor(fragColor);
}
#define mainImage rmUserMainImage
#define SHADERTOY_ENTRY rmDebugMainImage
#endif

#endif
