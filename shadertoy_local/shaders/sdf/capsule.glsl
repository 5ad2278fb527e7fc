// sdCapsule: segment from a to b swept by a sphere of radius r.
// float sdCapsule(vec3 p, vec3 a, vec3 b, float r)
// Exact: distance to the closest point of the segment minus r (a == b gives a sphere).
#ifndef SDF_CAPSULE_GLSL
#define SDF_CAPSULE_GLSL

float sdCapsule(vec3 p, vec3 a, vec3 b, float r)
{
    vec3 ap = p - a;
    vec3 ab = b - a;
    // position of the closest point along the segment, 0 at a, 1 at b
    float h = clamp(dot(ap, ab) / max(dot(ab, ab), 1e-20), 0.0, 1.0);
    return length(ap - ab * h) - r;
}

#endif
