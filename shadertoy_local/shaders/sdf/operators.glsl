// Boolean operators on distances: opUnion, opSubtraction (d2 minus d1), opIntersection, opXor, and the
// quadratic blends opSmoothUnion, opSmoothSubtraction, opSmoothIntersection(d1, d2, k) in iq's current
// form (k *= 4 first): k is the most the blend moves the surface, the blend zone is |d1 - d2| < 4k.
// All are bounds, not exact: each is 1-Lipschitz when d1 and d2 are, so never above the distance to its
// own zero set; min is exact outside only, max underestimates near edges, the blends move the surface.
#ifndef SDF_OPERATORS_GLSL
#define SDF_OPERATORS_GLSL

float opUnion(float d1, float d2)
{
    return min(d1, d2);
}

// The shape of d2 with the shape of d1 cut away from it.
float opSubtraction(float d1, float d2)
{
    return max(-d1, d2);
}

float opIntersection(float d1, float d2)
{
    return max(d1, d2);
}

// Quadratic smooth minimum: equal to min(d1, d2) where |d1 - d2| >= 4k, and up to k
// below it where the two surfaces meet. k = 0 is a plain union.
float opSmoothUnion(float d1, float d2, float k)
{
    k *= 4.0;
    float h = max(k - abs(d1 - d2), 0.0);      // overlap of the two blend bands
    return min(d1, d2) - 0.25 * h * h / max(k, 1e-20);
}

// Either shape but not both: the union with the intersection cut away.
float opXor(float d1, float d2)
{
    return max(min(d1, d2), -max(d1, d2));
}

// Quadratic smooth maximum of -d1 and d2 (d2 minus d1): up to k above opSubtraction.
float opSmoothSubtraction(float d1, float d2, float k)
{
    k *= 4.0;
    float h = max(k - abs(d1 + d2), 0.0);      // |(-d1) - d2|
    return max(-d1, d2) + 0.25 * h * h / max(k, 1e-20);
}

// Quadratic smooth maximum: equal to max(d1, d2) where |d1 - d2| >= 4k, up to k above it.
float opSmoothIntersection(float d1, float d2, float k)
{
    k *= 4.0;
    float h = max(k - abs(d1 - d2), 0.0);
    return max(d1, d2) + 0.25 * h * h / max(k, 1e-20);
}

#endif
