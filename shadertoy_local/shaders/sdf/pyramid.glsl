// sdPyramid: square pyramid, base 1 x 1 centred in the plane y = 0, apex at (0, h, 0), h > 0.
// float sdPyramid(vec3 p, float h)
// Exact: inside, the nearest face plane (a convex solid); outside, the distance to the nearer
// of the side face and the base after folding p into one eighth by the mirror symmetries.
#ifndef SDF_PYRAMID_GLSL
#define SDF_PYRAMID_GLSL

#include "triangle.glsl"

float sdPyramid(vec3 p, float h)
{
    vec3 q = vec3(abs(p.x), p.y, abs(p.z));
    if (q.z > q.x) q.xz = q.zx;                // fold into x >= z >= 0: the +x face is nearest
    float side = (h * q.x + 0.5 * q.y - 0.5 * h) / sqrt(h * h + 0.25);
    float inner = max(side, -q.y);
    if (inner <= 0.0) return inner;
    float to_side = udTriangle(q, vec3(0.5, 0.0, -0.5), vec3(0.5, 0.0, 0.5), vec3(0.0, h, 0.0));
    float to_base = length(vec3(max(q.x - 0.5, 0.0), q.y, max(q.z - 0.5, 0.0)));
    return min(to_side, to_base);
}

#endif
