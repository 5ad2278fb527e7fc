// sdCone: solid cone around y, tip at the origin, opening downwards to a flat base at y = -h;
// c = vec2(sin(a), cos(a)) of the half angle a. float sdCone(vec3 p, vec2 c, float h)
// Exact: in the (radial, y) half plane, the distance to the nearer of the slant and base
// segments of the profile triangle, negative inside.
#ifndef SDF_CONE_GLSL
#define SDF_CONE_GLSL

#include "2d.glsl"

float sdCone(vec3 p, vec2 c, float h)
{
    vec2 q = vec2(length(p.xz), p.y);
    vec2 rim = vec2(h * c.x / c.y, -h);        // base radius h * tan(a)
    float d = min(sdSegment(q, vec2(0.0), rim), sdSegment(q, vec2(0.0, -h), rim));
    bool inside = q.y > -h && q.y < 0.0 && q.x * h < -q.y * rim.x;
    return inside ? -d : d;
}

#endif
