// 2D distances in the plane of p: sdCircle (radius r), sdBox2D (half size b, axis aligned),
// sdSegment (segment from a to b, unsigned). float sdCircle(vec2 p, float r),
// float sdBox2D(vec2 p, vec2 b), float sdSegment(vec2 p, vec2 a, vec2 b).
// All exact; sdSegment is the unsigned distance (offset it by a radius for a 2D capsule).
#ifndef SDF_2D_GLSL
#define SDF_2D_GLSL

float sdCircle(vec2 p, float r)
{
    return length(p) - r;
}

float sdBox2D(vec2 p, vec2 b)
{
    vec2 q = abs(p) - b;                       // per-axis excess over the half size
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
}

float sdSegment(vec2 p, vec2 a, vec2 b)
{
    vec2 ap = p - a;
    vec2 ab = b - a;
    float t = clamp(dot(ap, ab) / max(dot(ab, ab), 1e-20), 0.0, 1.0);
    return length(ap - ab * t);
}

#endif
