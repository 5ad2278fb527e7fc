// float rmAO(vec3 p, vec3 n): ambient occlusion from RM_AO_TAPS distance samples along the normal (5 by default),
// 1 = open, 0 = fully occluded. Each tap at height h adds (h - map) weighted by a falloff: how much nearer the
// scene is than it would be above a flat surface. Multiply by a sky term such as 0.5 + 0.5 * n.y for ambient light.
#ifndef LIGHTING_AO_GLSL
#define LIGHTING_AO_GLSL

#include "../raymarch/config.glsl"
#include "../raymarch/debug.glsl"

#ifndef RM_AO_TAPS
#define RM_AO_TAPS 5
#endif
// Tap heights: RM_AO_START + RM_AO_SPAN * i / (taps - 1).
#ifndef RM_AO_START
#define RM_AO_START 0.01
#endif
#ifndef RM_AO_SPAN
#define RM_AO_SPAN 0.12
#endif
#ifndef RM_AO_FALLOFF
#define RM_AO_FALLOFF 0.95
#endif
#ifndef RM_AO_STRENGTH
#define RM_AO_STRENGTH 3.0
#endif

float rmAO(vec3 p, vec3 n)
{
    float occ = 0.0;
    float weight = 1.0;
    for (int i = RM_ZERO; i < RM_AO_TAPS; i++) {
        float h = RM_AO_START + RM_AO_SPAN * float(i) / float(max(RM_AO_TAPS - 1, 1));
        occ += (h - rmMap(p + h * n)) * weight;
        weight *= RM_AO_FALLOFF;
    }
    float ao = clamp(1.0 - RM_AO_STRENGTH * occ, 0.0, 1.0);
#ifdef RM_DEBUG
    if (rmPrimaryAO < 0.0) rmPrimaryAO = ao;
#endif
    return ao;
}

#endif
