// udTriangle: unsigned distance to the triangle a, b, c (not degenerate).
// float udTriangle(vec3 p, vec3 a, vec3 b, vec3 c)
// Exact: the distance to the plane where p projects inside the triangle, else to the nearest
// edge. A surface, not a solid: there is no inside, hence ud rather than sd.
#ifndef SDF_TRIANGLE_GLSL
#define SDF_TRIANGLE_GLSL

float udTriangle_segment(vec3 p, vec3 a, vec3 b)   // distance to the segment a-b
{
    vec3 ap = p - a;
    vec3 ab = b - a;
    float t = clamp(dot(ap, ab) / max(dot(ab, ab), 1e-20), 0.0, 1.0);
    return length(ap - ab * t);
}

float udTriangle(vec3 p, vec3 a, vec3 b, vec3 c)
{
    vec3 n = cross(b - a, c - a);
    // p projects inside when it is on the inner side of all three edges (n x edge points in)
    bool inside = dot(cross(n, b - a), p - a) >= 0.0
               && dot(cross(n, c - b), p - b) >= 0.0
               && dot(cross(n, a - c), p - c) >= 0.0;
    if (inside) return abs(dot(n, p - a)) / length(n);
    return min(udTriangle_segment(p, a, b),
               min(udTriangle_segment(p, b, c), udTriangle_segment(p, c, a)));
}

#endif
