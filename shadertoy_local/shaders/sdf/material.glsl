// Materials: combine vec2(distance, material id) so the winning surface's id comes along (opUnionMat,
// opSubtractionMat, opIntersectionMat), and the smooth operators with their blend weight for colours:
// vec2 opSmoothUnionBlend(float d1, float d2, float k) = (opSmoothUnion's distance, weight of d2 in 0..1).
// Bounds like the operators they follow (1-Lipschitz); the distances are operators.glsl's, bit for bit.
#ifndef SDF_MATERIAL_GLSL
#define SDF_MATERIAL_GLSL

#include "operators.glsl"

// The nearer one wins; on a tie, a.
vec2 opUnionMat(vec2 a, vec2 b)
{
    return (a.x <= b.x) ? a : b;
}

// b with a cut away (opSubtraction): the walls of the cut are a's surface and carry a's id.
vec2 opSubtractionMat(vec2 a, vec2 b)
{
    return (-a.x >= b.x) ? vec2(-a.x, a.y) : b;
}

// The farther one wins; on a tie, a.
vec2 opIntersectionMat(vec2 a, vec2 b)
{
    return (a.x >= b.x) ? a : b;
}

// The weight w is the derivative of the blended distance with respect to d2 (1 - w for d1): the blend's
// normal is the w-mix of the two normals, so mix(colour1, colour2, w) follows the surface. w is 0 or 1
// outside the blend zone |d1 - d2| < 4k (operators.glsl's k *= 4), 0.5 where d1 = d2, linear in between.
vec2 opSmoothUnionBlend(float d1, float d2, float k)
{
    float w = clamp(0.5 + 0.5 * (d1 - d2) / max(4.0 * k, 1e-20), 0.0, 1.0);
    return vec2(opSmoothUnion(d1, d2, k), w);
}

// Weight of d2, the shape that is cut into (1 - w is the cutter's, whose surface lines the cut).
vec2 opSmoothSubtractionBlend(float d1, float d2, float k)
{
    float w = clamp(0.5 + 0.5 * (d1 + d2) / max(4.0 * k, 1e-20), 0.0, 1.0);
    return vec2(opSmoothSubtraction(d1, d2, k), w);
}

vec2 opSmoothIntersectionBlend(float d1, float d2, float k)
{
    float w = clamp(0.5 + 0.5 * (d2 - d1) / max(4.0 * k, 1e-20), 0.0, 1.0);
    return vec2(opSmoothIntersection(d1, d2, k), w);
}

// Smooth union of vec2(distance, id): the id of the shape with the larger weight (a's on a tie), so ids stay
// whole numbers; blend colours with opSmoothUnionBlend's weight instead.
vec2 opSmoothUnionMat(vec2 a, vec2 b, float k)
{
    vec2 dw = opSmoothUnionBlend(a.x, b.x, k);
    return vec2(dw.x, (dw.y <= 0.5) ? a.y : b.y);
}

#endif
