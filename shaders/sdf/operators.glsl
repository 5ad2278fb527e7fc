// Boolean operators on distances: opUnion, opSubtraction (d2 minus d1), opIntersection,
// opSmoothUnion(d1, d2, k) with blend width k. All are bounds, not exact: min is exact
// outside but not inside, max underestimates near edges, and the smooth union is
// 1-Lipschitz (a convex blend of both gradients) and lies below min(d1, d2).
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

// Quadratic smooth minimum: equal to min(d1, d2) where |d1 - d2| >= k, and up to k/4
// below it where the two surfaces meet. k = 0 is a plain union.
float opSmoothUnion(float d1, float d2, float k)
{
    float h = max(k - abs(d1 - d2), 0.0);      // overlap of the two blend bands
    return min(d1, d2) - 0.25 * h * h / max(k, 1e-20);
}

#endif
