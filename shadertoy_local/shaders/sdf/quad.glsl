// udQuad: unsigned distance to the planar convex quad a, b, c, d (corners in order).
// float udQuad(vec3 p, vec3 a, vec3 b, vec3 c, vec3 d)
// Exact for planar convex quads: the distance to the plane where p projects inside, else to
// the nearest edge. A surface, not a solid, hence ud.
#ifndef SDF_QUAD_GLSL
#define SDF_QUAD_GLSL

#include "triangle.glsl"

float udQuad(vec3 p, vec3 a, vec3 b, vec3 c, vec3 d)
{
    vec3 n = cross(b - a, d - a);
    bool inside = dot(cross(n, b - a), p - a) >= 0.0
               && dot(cross(n, c - b), p - b) >= 0.0
               && dot(cross(n, d - c), p - c) >= 0.0
               && dot(cross(n, a - d), p - d) >= 0.0;
    if (inside) return abs(dot(n, p - a)) / length(n);
    return min(min(udTriangle_segment(p, a, b), udTriangle_segment(p, b, c)),
               min(udTriangle_segment(p, c, d), udTriangle_segment(p, d, a)));
}

#endif
