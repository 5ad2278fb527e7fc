// sdRoundBox: axis-aligned box with edges and corners rounded by radius r.
// float sdRoundBox(vec3 p, vec3 b, float r); b is the OUTER half size (the rounding is
// carved inside it, iq's current convention), 0 <= r <= min(b.x, min(b.y, b.z)).
// Exact: the offset by r of an exact box of half size b - r.
#ifndef SDF_ROUND_BOX_GLSL
#define SDF_ROUND_BOX_GLSL

float sdRoundBox(vec3 p, vec3 b, float r)
{
    vec3 q = abs(p) - (b - r);                 // excess over the shrunken inner box
    float outside = length(max(q, 0.0));
    float inside = min(max(q.x, max(q.y, q.z)), 0.0);
    return outside + inside - r;
}

#endif
