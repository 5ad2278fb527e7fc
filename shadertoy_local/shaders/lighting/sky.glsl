// Backgrounds and atmosphere: rmSky(rd, sunDir) (a horizon gradient with a sun glow), rmFog(color, fogColor, t,
// density) (exponential in distance), rmGamma(color[, gamma]) (linear to display; negative input clamps to 0, so
// pow never sees a negative base).
#ifndef LIGHTING_SKY_GLSL
#define LIGHTING_SKY_GLSL

#ifndef RM_SKY_ZENITH
#define RM_SKY_ZENITH vec3(0.30, 0.50, 0.85)
#endif
#ifndef RM_SKY_HORIZON
#define RM_SKY_HORIZON vec3(0.75, 0.80, 0.88)
#endif

vec3 rmSky(vec3 rd, vec3 sunDir)
{
    float up = clamp(rd.y, 0.0, 1.0);
    vec3 col = mix(RM_SKY_HORIZON, RM_SKY_ZENITH, sqrt(up));
    float s = clamp(dot(rd, sunDir), 0.0, 1.0);
    return col + vec3(1.0, 0.85, 0.6) * (0.25 * pow(s, 8.0) + 0.6 * pow(s, 256.0));
}

vec3 rmFog(vec3 color, vec3 fogColor, float t, float density)
{
    return mix(fogColor, color, exp(-density * max(t, 0.0)));
}

vec3 rmGamma(vec3 color, float gamma)
{
    return pow(max(color, vec3(0.0)), vec3(1.0 / gamma));
}

vec3 rmGamma(vec3 color)
{
    return rmGamma(color, 2.2);
}

#endif
