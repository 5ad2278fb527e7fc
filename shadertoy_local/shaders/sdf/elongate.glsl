// opElongate, opElongateExact: stretch a primitive by cutting it at the coordinate planes, moving the
// halves h apart and filling the gap. vec3 opElongate(vec3 p, vec3 h): use sd(opElongate(p, h)).
// vec4 opElongateExact(vec3 p, vec3 h) = e: use sd(e.xyz) + e.w. Bounds (1-Lipschitz) when sd is; exact
// outside for exact primitives symmetric about each cut plane and convex along each stretched axis (below).
#ifndef SDF_ELONGATE_GLSL
#define SDF_ELONGATE_GLSL

// Exact outside when every line along a stretched axis meets the primitive in one segment and the primitive
// is mirror-symmetric about the plane it is cut at: sphere, box, capsule, cylinder, a torus stretched along y.
// Otherwise a bound: a torus stretched along x widens its hole, but the distance still sees the old hole
// (0.2 short at the centre for h = (0.3, 0.0, 0.2), sdTorus(q, vec2(0.8, 0.25))).

// The cheap form: inside the core |p| <= h it returns the primitive's centre, so the depth there is flat.
vec3 opElongate(vec3 p, vec3 h)
{
    return p - clamp(p, -h, h);
}

// The form that keeps a depth inside the core: w = min(largest of |p| - h, 0) is added to the primitive's
// depth at its centre (exact for a sphere, a bound otherwise; the centre must be inside the primitive).
// The point is opElongate's (iq folds it with abs(p), the same for symmetric primitives), so primitives
// that are not symmetric keep their sides.
vec4 opElongateExact(vec3 p, vec3 h)
{
    vec3 q = abs(p) - h;                       // per-axis excess over the core
    return vec4(p - clamp(p, -h, h), min(max(q.x, max(q.y, q.z)), 0.0));
}

#endif
