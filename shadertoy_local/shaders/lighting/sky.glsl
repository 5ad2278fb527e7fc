// Backgrounds and atmosphere: rmSky(rd, sunDir) (a horizon gradient with a sun glow), rmSceneSky(...) (the course
// template's sky, which scene files draw), rmFog(color, fogColor, t, density) (exponential in distance),
// rmGamma(color[, gamma]) (linear to display; negative input clamps to 0, so pow never sees a negative base).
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

// The sky of a scene file ([sky] and [sun], docs/scenes.md), as the course template draws it: the zenith colour
// darkening toward 0.85 x the horizon colour, a glow around the sun, and 0.68 x the ground colour below the
// horizon. Compiled scenes pass literals (folded by the compiler), the generic scene shader uniforms.
vec3 rmSceneSky(vec3 rd, vec3 zenith, vec3 horizon, vec3 ground, vec3 sunDir, vec3 sunColor)
{
    vec3 col = zenith - rd.y * rd.y * 0.5;
    // A normalised y can exceed 1 by an ulp (NVIDIA's normalize), and pow() of a negative base is undefined (NaN
    // there, a black pixel after max()): the base is clamped.
    float below = 1.0 - clamp(rd.y, 0.0, 1.0);
    col = mix(col, 0.85 * horizon, pow(below, 4.0));
    float s = clamp(dot(rd, sunDir), 0.0, 1.0);
    col += 0.25 * sunColor * pow(s, 5.0) + 0.25 * vec3(1.0, 0.8, 0.6) * pow(s, 64.0)
        + 0.2 * vec3(1.0, 0.8, 0.6) * pow(s, 512.0);
    return mix(col, 0.68 * ground, pow(below, 16.0));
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
