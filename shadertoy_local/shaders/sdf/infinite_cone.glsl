// sdInfiniteCone: unbounded solid cone around y, tip at the origin, opening downwards;
// c = vec2(sin(a), cos(a)) of the half angle a. float sdInfiniteCone(vec3 p, vec2 c)
// Exact: in the (radial, -y) half plane, the distance to the ray t * c (t >= 0), negative
// on the axis side of it.
#ifndef SDF_INFINITE_CONE_GLSL
#define SDF_INFINITE_CONE_GLSL

float sdInfiniteCone(vec3 p, vec2 c)
{
    vec2 q = vec2(length(p.xz), -p.y);
    float d = length(q - c * max(dot(q, c), 0.0));
    float side = q.x * c.y - q.y * c.x;        // < 0: between the ray and the axis
    return side < 0.0 ? -d : d;
}

#endif
