// rmPointLight(p, n, position, power): the light a point light gives a surface, Lambert with the inverse-square
// falloff (a scene file's [[lights]]; compiled scenes include this file only when they have one).
#ifndef LIGHTING_POINT_LIGHT_GLSL
#define LIGHTING_POINT_LIGHT_GLSL

#include "shading.glsl"

// The light a point light of `power` (colour times intensity) at `position` gives a surface at p facing n.
vec3 rmPointLight(vec3 p, vec3 n, vec3 position, vec3 power)
{
    vec3 toLight = position - p;
    return power * rmLambert(n, normalize(toLight)) / dot(toLight, toLight);
}

#endif
