// raymarch.glsl: sphere tracing of a user-written map() with robust defaults, normals, analytic bounds, ray
// intervals through object bounds and debug views. Define float map(vec3 p) after the include (or vec2 map(vec3 p)
// with RM_MATERIAL defined first); every setting is a #define with a default in raymarch/config.glsl. Methods:
// docs/sdf.md.
#ifndef RAYMARCH_GLSL
#define RAYMARCH_GLSL

#include "raymarch/config.glsl"
#include "raymarch/safe.glsl"
#include "raymarch/bounds.glsl"
#include "raymarch/march.glsl"
#include "raymarch/intervals.glsl"
#include "raymarch/normal.glsl"
#include "raymarch/debug.glsl"

#endif
