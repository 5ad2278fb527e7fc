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
#include "sdf/box_frame.glsl"
#include "sdf/capped_torus.glsl"
#include "sdf/link.glsl"
#include "sdf/cylinder.glsl"
#include "sdf/capped_cylinder.glsl"
#include "sdf/vertical_capsule.glsl"
#include "sdf/rounded_cylinder.glsl"
#include "sdf/cone.glsl"
#include "sdf/infinite_cone.glsl"
#include "sdf/capped_cone.glsl"
#include "sdf/round_cone.glsl"
#include "sdf/solid_angle.glsl"
#include "sdf/cut_sphere.glsl"
#include "sdf/cut_hollow_sphere.glsl"
#include "sdf/death_star.glsl"
#include "sdf/vesica_segment.glsl"
#include "sdf/rhombus.glsl"
#include "sdf/hex_prism.glsl"
#include "sdf/tri_prism.glsl"
#include "sdf/octahedron.glsl"
#include "sdf/pyramid.glsl"
#include "sdf/ellipsoid.glsl"
#include "sdf/triangle.glsl"
#include "sdf/quad.glsl"
#include "sdf/2d.glsl"
#include "sdf/axis_frame.glsl"
#include "sdf/operators.glsl"

#endif
