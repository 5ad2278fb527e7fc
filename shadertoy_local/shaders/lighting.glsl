// lighting.glsl: soft and hard shadows (bounded too, with RM_BOUND_COUNT), ambient occlusion, Lambert / Blinn-Phong / Schlick shading, sky, fog and
// gamma, for scenes marched with raymarch.glsl (shadows and AO call the same map()). Settings are #ifndef
// defaults in each file under lighting/.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

#include "raymarch.glsl"
#include "lighting/shadow.glsl"
#include "lighting/shadow_intervals.glsl"
#include "lighting/ao.glsl"
#include "lighting/shading.glsl"
#include "lighting/sky.glsl"

#endif
