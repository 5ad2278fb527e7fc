// sdVerticalCapsule: segment from y = 0 to y = h on the y axis, swept by a sphere of radius r.
// float sdVerticalCapsule(vec3 p, float h, float r)
// Exact: distance to the closest point of the segment minus r.
#ifndef SDF_VERTICAL_CAPSULE_GLSL
#define SDF_VERTICAL_CAPSULE_GLSL

float sdVerticalCapsule(vec3 p, float h, float r)
{
    p.y -= clamp(p.y, 0.0, h);                 // offset from the closest point of the segment
    return length(p) - r;
}

#endif
