// sdLink: a chain link, a torus in the xy plane (ring radius r1, tube radius r2) cut at y = 0
// and stretched by straight pieces of half length le along y.
// float sdLink(vec3 p, float le, float r1, float r2)
// Exact: an elongated torus; clamping |y| to the straight part is a true nearest-point map.
#ifndef SDF_LINK_GLSL
#define SDF_LINK_GLSL

float sdLink(vec3 p, float le, float r1, float r2)
{
    vec3 q = vec3(p.x, max(abs(p.y) - le, 0.0), p.z);
    return length(vec2(length(q.xy) - r1, q.z)) - r2;
}

#endif
