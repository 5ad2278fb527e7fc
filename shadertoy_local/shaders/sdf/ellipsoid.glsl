// sdEllipsoid: axis-aligned ellipsoid centred at the origin, semi-axes r.
// float sdEllipsoid(vec3 p, vec3 r)
// Bound outside, not exact (the exact distance needs an iterative solve): the Newton step
// f / |grad f| of f = |p / r| - 1, exact on the axes. Inside it may be deeper than the true
// depth (1.6x measured for r = (1, 0.5, 0.3)) and it is 0 at the centre.
#ifndef SDF_ELLIPSOID_GLSL
#define SDF_ELLIPSOID_GLSL

float sdEllipsoid(vec3 p, vec3 r)
{
    float k0 = length(p / r);                  // 1 on the surface
    float k1 = length(p / (r * r));            // k1 / k0 = |grad k0|
    return k0 * (k0 - 1.0) / max(k1, 1e-20);
}

#endif
