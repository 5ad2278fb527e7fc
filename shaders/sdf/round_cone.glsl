// sdRoundCone: the convex hull of a sphere of radius r1 at the origin and one of radius r2 at
// (0, h, 0). float sdRoundCone(vec3 p, float r1, float r2, float h), needs |r1 - r2| < h.
// Exact: in the (radial, y) half plane the profile is two circles joined by their common
// tangent; project on the tangent direction to pick the nearest piece.
#ifndef SDF_ROUND_CONE_GLSL
#define SDF_ROUND_CONE_GLSL

float sdRoundCone(vec3 p, float r1, float r2, float h)
{
    vec2 q = vec2(length(p.xz), p.y);
    float nb = (r1 - r2) / h;                  // tangent line normal n = (na, nb)
    float na = sqrt(1.0 - nb * nb);
    float along = dot(q, vec2(-nb, na));       // position along the tangent line
    if (along < 0.0) return length(q) - r1;
    if (along > na * h) return length(q - vec2(0.0, h)) - r2;
    return dot(q, vec2(na, nb)) - r1;
}

#endif
