// sdTriPrism: equilateral triangular prism along z, apex up; h.x = 2 * inradius of the
// triangle, h.y = half length. float sdTriPrism(vec3 p, vec2 h)
// Bound: the largest signed distance to the five face planes; exact inside and where a face is
// nearest, an underestimate outside near edges and corners.
#ifndef SDF_TRI_PRISM_GLSL
#define SDF_TRI_PRISM_GLSL

float sdTriPrism(vec3 p, vec2 h)
{
    float sides = max(0.86602540378 * abs(p.x) + 0.5 * p.y, -p.y) - 0.5 * h.x;
    return max(sides, abs(p.z) - h.y);
}

#endif
