// sdBox: axis-aligned box centred at the origin, b = half size along x, y, z.
// float sdBox(vec3 p, vec3 b)
// Exact: outside, the length of the positive part of the per-axis excess; inside, the
// (negative) largest excess, i.e. the distance to the nearest face.
#ifndef SDF_BOX_GLSL
#define SDF_BOX_GLSL

float sdBox(vec3 p, vec3 b)
{
    vec3 q = abs(p) - b;                       // per-axis excess over the half size
    float outside = length(max(q, 0.0));
    float inside = min(max(q.x, max(q.y, q.z)), 0.0);
    return outside + inside;
}

#endif
