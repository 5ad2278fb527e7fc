// opRevolution and opExtrusion: 3D solids from 2D distances (sdCircle, sdBox2D, ... in 2d.glsl).
// vec2 opRevolution(vec3 p, float o): the point at which to evaluate a 2D sdf revolved around y at radius o.
// float opExtrusion(vec3 p, float d2, float h): a 2D distance d2 of p.xy extruded along z to half length h.
// Exact when the 2D distance is (opRevolution: and the 2D shape stays on x >= -o); bounds when it is a bound.
#ifndef SDF_REVOLUTION_EXTRUSION_GLSL
#define SDF_REVOLUTION_EXTRUSION_GLSL

// q.x is the distance from the y axis minus o, q.y the height: sdCircle(opRevolution(p, R), r) is
// sdTorus(p, vec2(R, r)). A 2D shape reaching past x = -o crosses the axis: then only a bound.
vec2 opRevolution(vec3 p, float o)
{
    return vec2(length(p.xz) - o, p.y);
}

// e.g. opExtrusion(p, sdBox2D(p.xy, b), h) is sdBox(p, vec3(b, h)).
float opExtrusion(vec3 p, float d2, float h)
{
    vec2 w = vec2(d2, abs(p.z) - h);           // excess in the plane and along z
    return min(max(w.x, w.y), 0.0) + length(max(w, 0.0));
}

#endif
