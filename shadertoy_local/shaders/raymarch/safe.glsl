// Helpers that never make NaN or Inf: a normalize that survives zero vectors, a ray-direction inverse for
// slab tests that survives zero components, and a division that survives a zero denominator.
// Use them where an axis-aligned ray or a point at a shape's centre would otherwise poison a pixel.
#ifndef RAYMARCH_SAFE_GLSL
#define RAYMARCH_SAFE_GLSL

// v / |v|, or `fallback` when v is too short to have a direction (or is not finite).
vec3 rmSafeNormalize(vec3 v, vec3 fallback)
{
    float len2 = dot(v, v);
    return (len2 > 1e-30 && len2 < 1e30) ? v * inversesqrt(len2) : fallback;
}

vec3 rmSafeNormalize(vec3 v)
{
    return rmSafeNormalize(v, vec3(0.0, 1.0, 0.0));
}

// 1 / rd per component, with zero components replaced by +-1e20 (sign kept, +0 and -0 both give +1e20),
// so slab products like (b - o) * inv stay finite instead of 0 * inf = NaN.
vec3 rmSafeInverse(vec3 rd)
{
    vec3 s = vec3(rd.x < 0.0 ? -1.0 : 1.0, rd.y < 0.0 ? -1.0 : 1.0, rd.z < 0.0 ? -1.0 : 1.0);
    return s / max(abs(rd), vec3(1e-20));
}

// a / b with |b| raised to at least `tiny` (sign kept).
float rmSafeDiv(float a, float b, float tiny)
{
    return a / (b < 0.0 ? min(b, -tiny) : max(b, tiny));
}

#endif
