// sdf.glsl: the whole signed-distance library in one include (primitives and operators).
// Conventions (y up, units, exact or bound) are in sdf/README.md; each file can also be
// included on its own, and every file has an include guard, so repeats are harmless.
#ifndef SDF_GLSL
#define SDF_GLSL

#include "sdf/sphere.glsl"
#include "sdf/box.glsl"
#include "sdf/round_box.glsl"
#include "sdf/torus.glsl"
#include "sdf/capsule.glsl"
#include "sdf/plane.glsl"
#include "sdf/operators.glsl"

#endif
