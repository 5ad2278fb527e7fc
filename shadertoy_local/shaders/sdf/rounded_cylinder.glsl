// sdRoundedCylinder: capped cylinder along y with edges rounded by rb; iq's parameters:
// outer radius 2*ra, half height h + rb. float sdRoundedCylinder(vec3 p, float ra, float rb, float h)
// Exact (for 0 <= rb <= 2*ra): the offset by rb of an exact cylinder of radius 2*ra - rb,
// half height h.
#ifndef SDF_ROUNDED_CYLINDER_GLSL
#define SDF_ROUNDED_CYLINDER_GLSL

float sdRoundedCylinder(vec3 p, float ra, float rb, float h)
{
    vec2 q = vec2(length(p.xz) - (2.0 * ra - rb), abs(p.y) - h);
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0) - rb;
}

#endif
