// Shadows that march only where a bound is (raymarch/intervals.glsl, with RM_BOUND_COUNT and rmBoundInterval
// defined): a shadow ray that crosses no bound is lit without a map() call, and one that does stops after the last
// bound instead of at tmax. It still starts at tmin and takes the steps an unbounded march would: a soft shadow's
// penumbra is an estimate from where its samples fall, and jumping to the first bound moved those samples and the
// penumbra with them (up to 0.4 of the shadow term with a wide penumbra, measured on the course's union scene).
// Give pad >= sqrt(2) * tmax / k, the penumbra's reach: farther than that from every object the shadow term stays
// 1 (tmax / k for the classic shadow; the improved one's estimate d can read 1/sqrt(2) of the true distance).
#ifndef LIGHTING_SHADOW_INTERVALS_GLSL
#define LIGHTING_SHADOW_INTERVALS_GLSL

#include "shadow.glsl"
#include "../raymarch/intervals.glsl"

#ifdef RM_BOUND_COUNT
float rmSoftShadowBounded(vec3 ro, vec3 rd, float tmin, float tmax, float k, float pad)
{
    vec2 span = rmBoundsSpan(ro, rd, tmin, tmax, pad);
    return span.y < span.x ? 1.0 : rmSoftShadow(ro, rd, tmin, min(tmax, span.y), k);
}

float rmHardShadowBounded(vec3 ro, vec3 rd, float tmin, float tmax, float pad)
{
    vec2 span = rmBoundsSpan(ro, rd, tmin, tmax, pad);
    return span.y < span.x ? 1.0 : rmHardShadow(ro, rd, tmin, min(tmax, span.y));
}
#endif

#endif
