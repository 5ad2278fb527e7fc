// sdCutSphere: sphere of radius r with the part below the plane y = h cut away (-r < h < r).
// float sdCutSphere(vec3 p, float r, float h)
// Exact: a convex intersection; inside, the nearer of sphere and plane; outside, the sphere's
// or the plane's nearest point if it lies on the solid, else the rim circle.
#ifndef SDF_CUT_SPHERE_GLSL
#define SDF_CUT_SPHERE_GLSL

float sdCutSphere(vec3 p, float r, float h)
{
    vec2 q = vec2(length(p.xz), p.y);
    float len = length(q);
    float w = sqrt(r * r - h * h);             // rim radius
    float inner = max(len - r, h - q.y);
    if (inner <= 0.0) return inner;
    if (len > r && q.y * r >= h * len) return len - r;   // radial projection lands on the cap
    if (q.y < h && q.x <= w) return h - q.y;              // vertical projection lands on the disc
    return length(q - vec2(w, h));
}

#endif
