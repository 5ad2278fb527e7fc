// sdPlane: plane dot(p, n) + h = 0; n must be normalized, the plane lies at distance h
// from the origin on the side opposite n. float sdPlane(vec3 p, vec3 n, float h)
// Exact for unit n (positive on the side n points to); a non-unit n scales the result.
#ifndef SDF_PLANE_GLSL
#define SDF_PLANE_GLSL

float sdPlane(vec3 p, vec3 n, float h)
{
    return dot(p, n) + h;
}

#endif
