// sdBoxFrame: the 12 edges of an axis-aligned box, b = half size, e = half thickness of the bars.
// float sdBoxFrame(vec3 p, vec3 b, float e)
// Exact: the frame is a union of 12 bars; folded by symmetry, each axis's bar is an exact box
// distance and the nearest bar wins (the bars meet only at corners, where both agree).
#ifndef SDF_BOX_FRAME_GLSL
#define SDF_BOX_FRAME_GLSL

float sdBoxFrame_bar(vec3 q)                   // exact box distance from per-axis excess q
{
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

float sdBoxFrame(vec3 p, vec3 b, float e)
{
    vec3 o = abs(p) - b;                       // excess over the outer box
    vec3 i = abs(o + e) - e;                   // excess over the bar cross-section, per axis
    float bx = sdBoxFrame_bar(vec3(o.x, i.y, i.z));   // bar running along x
    float by = sdBoxFrame_bar(vec3(i.x, o.y, i.z));   // along y
    float bz = sdBoxFrame_bar(vec3(i.x, i.y, o.z));   // along z
    return min(bx, min(by, bz));
}

#endif
