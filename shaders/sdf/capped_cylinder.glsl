// sdCappedCylinder: a closed cylinder of radius r.
// float sdCappedCylinder(vec3 p, float h, float r): along y, centred, half height h.
// float sdCappedCylinder(vec3 p, vec3 a, vec3 b, float r): axis from a to b (a != b).
// Exact: a 2D box distance in the (distance to axis, position along axis) half plane.
#ifndef SDF_CAPPED_CYLINDER_GLSL
#define SDF_CAPPED_CYLINDER_GLSL

float sdCappedCylinder_box2(vec2 q)            // exact 2D box distance from per-axis excess q
{
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
}

float sdCappedCylinder(vec3 p, float h, float r)
{
    return sdCappedCylinder_box2(vec2(length(p.xz) - r, abs(p.y) - h));
}

float sdCappedCylinder(vec3 p, vec3 a, vec3 b, float r)
{
    vec3 axis = b - a;
    float len = length(axis);
    vec3 u = axis / len;
    vec3 ap = p - a;
    float t = dot(ap, u);                      // position along the axis, 0 at a
    float radial = length(ap - u * t);
    float half_len = 0.5 * len;
    return sdCappedCylinder_box2(vec2(radial - r, abs(t - half_len) - half_len));
}

#endif
