// opSymX and opSymXZ: mirror space so one primitive shows on both sides of x = 0 (and of z = 0).
// vec3 opSymX(vec3 p), vec3 opSymXZ(vec3 p): evaluate the primitive at the returned point.
// Exact when the primitive is exact and lies in x >= 0 (and z >= 0); if it crosses the mirror plane
// only its part on the positive side is kept, and the result is a bound (always 1-Lipschitz).
#ifndef SDF_SYMMETRY_GLSL
#define SDF_SYMMETRY_GLSL

// e.g. sdSphere(opSymX(p) - vec3(1.0, 0.0, 0.0), 0.5): two spheres, at x = -1 and x = 1.
vec3 opSymX(vec3 p)
{
    return vec3(abs(p.x), p.y, p.z);
}

vec3 opSymXZ(vec3 p)
{
    return vec3(abs(p.x), p.y, abs(p.z));
}

#endif
