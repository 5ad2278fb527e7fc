// sdSolidAngle: the sector of a sphere of radius ra within half angle a of +y (an ice cream
// cone shape); c = vec2(sin(a), cos(a)). float sdSolidAngle(vec3 p, vec2 c, float ra)
// Exact: in the (radial, y) half plane, the larger of the circle distance and the signed
// distance to the straight edge (origin to ra * c); the nearer piece decides everywhere.
#ifndef SDF_SOLID_ANGLE_GLSL
#define SDF_SOLID_ANGLE_GLSL

float sdSolidAngle(vec3 p, vec2 c, float ra)
{
    vec2 q = vec2(length(p.xz), p.y);
    float to_circle = length(q) - ra;
    float to_edge = length(q - c * clamp(dot(q, c), 0.0, ra));
    float side = c.y * q.x - c.x * q.y;        // < 0: inside the opening angle
    return max(to_circle, side < 0.0 ? -to_edge : to_edge);
}

#endif
