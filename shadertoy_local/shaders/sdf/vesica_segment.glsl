// sdVesicaSegment: a vesica (lens of two circular arcs) with tips at a and b and half width w at the
// middle, revolved around a-b, 0 < w <= |b - a| / 2. float sdVesicaSegment(vec3 p, vec3 a, vec3 b, float w)
// Exact: in the (along axis, distance to axis) half plane the profile is one arc of a circle centred
// below the axis; distance radially to it, or to the nearer tip where the projection misses the arc.
#ifndef SDF_VESICA_SEGMENT_GLSL
#define SDF_VESICA_SEGMENT_GLSL

float sdVesicaSegment(vec3 p, vec3 a, vec3 b, float w)
{
    vec3 axis = b - a;
    float half_len = 0.5 * length(axis);
    vec3 u = axis / (2.0 * half_len);
    vec3 mp = p - 0.5 * (a + b);               // from the middle of the segment
    float t = abs(dot(mp, u));
    float rho = length(mp - u * dot(mp, u));
    float c = (half_len * half_len - w * w) / (2.0 * w);  // arc centre at (0, -c), radius c + w
    float R = c + w;
    vec2 qc = vec2(t, rho + c);
    float lc = length(qc);
    // the radial projection lies on the arc when it is on or above the axis
    if (qc.y * R >= c * lc) return lc - R;
    return length(vec2(t - half_len, rho));
}

#endif
