// sdCappedCone: frustum around y between y = -h (radius r1) and y = h (radius r2).
// float sdCappedCone(vec3 p, float h, float r1, float r2)
// Exact: in the (radial, y) half plane, the distance to the nearest of the bottom, slant
// and top segments of the profile, negative inside.
#ifndef SDF_CAPPED_CONE_GLSL
#define SDF_CAPPED_CONE_GLSL

#include "2d.glsl"

float sdCappedCone(vec3 p, float h, float r1, float r2)
{
    vec2 q = vec2(length(p.xz), p.y);
    vec2 lo = vec2(r1, -h);
    vec2 hi = vec2(r2, h);
    float d = min(sdSegment(q, lo, hi),
                  min(sdSegment(q, vec2(0.0, -h), lo), sdSegment(q, vec2(0.0, h), hi)));
    float radius_here = mix(r1, r2, (q.y + h) / (2.0 * h));
    bool inside = abs(q.y) < h && q.x < radius_here;
    return inside ? -d : d;
}

#endif
