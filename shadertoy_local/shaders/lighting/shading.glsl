// Surface shading terms: rmLambert(n, l), rmBlinnPhong(n, l, v, shininess) (normalised specular lobe) and
// rmSchlick(f0, cosTheta) (Fresnel). n, l (toward the light) and v (toward the eye) are unit vectors; every
// term is clamped so back-facing or grazing geometry gives 0, never a negative or NaN.
#ifndef LIGHTING_SHADING_GLSL
#define LIGHTING_SHADING_GLSL

#include "../raymarch/safe.glsl"

float rmLambert(vec3 n, vec3 l)
{
    return max(dot(n, l), 0.0);
}

// Blinn-Phong with the (s + 8) / 8 factor that keeps the lobe's energy roughly constant as it narrows.
float rmBlinnPhong(vec3 n, vec3 l, vec3 v, float shininess)
{
    vec3 h = rmSafeNormalize(l + v, n);
    return (shininess + 8.0) / 8.0 * pow(max(dot(n, h), 0.0), shininess) * step(0.0, dot(n, l));
}

float rmSchlick(float f0, float cosTheta)
{
    return f0 + (1.0 - f0) * pow(clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
}

vec3 rmSchlick(vec3 f0, float cosTheta)
{
    return f0 + (1.0 - f0) * pow(clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
}

#endif
