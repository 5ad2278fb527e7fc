// sdCappedTorus: an arc of a torus in the xy plane, centred on +y, tube radius rb around a
// circle of radius ra, half opening angle a with sc = vec2(sin(a), cos(a)).
// float sdCappedTorus(vec3 p, vec2 sc, float ra, float rb)
// Exact: distance to the nearest point of the arc (its interior or an end), minus rb.
#ifndef SDF_CAPPED_TORUS_GLSL
#define SDF_CAPPED_TORUS_GLSL

float sdCappedTorus(vec3 p, vec2 sc, float ra, float rb)
{
    p.x = abs(p.x);                            // the arc is symmetric about the yz plane
    float len = length(p.xy);
    // Direction of the nearest arc point: along p.xy inside the opening, else the arc's end.
    bool past_end = sc.y * p.x > sc.x * p.y;
    vec2 dir = (past_end || len == 0.0) ? sc : p.xy / len;
    return length(vec3(p.xy - ra * dir, p.z)) - rb;
}

#endif
