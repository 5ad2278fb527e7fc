// sdCutHollowSphere: shell of a sphere of radius r, thickness 2t, with the part above y = h cut away
// (a bowl open at the top, -r < h < r). float sdCutHollowSphere(vec3 p, float r, float h, float t)
// Exact: in the (radial, y) half plane, the distance to the arc of the circle below the rim
// (radial when the direction of q is below the rim, else to the rim point) minus t.
#ifndef SDF_CUT_HOLLOW_SPHERE_GLSL
#define SDF_CUT_HOLLOW_SPHERE_GLSL

float sdCutHollowSphere(vec3 p, float r, float h, float t)
{
    vec2 q = vec2(length(p.xz), p.y);
    vec2 rim = vec2(sqrt(r * r - h * h), h);
    // q turns past the rim direction (towards +y): the rim is the nearest point of the arc
    bool past_rim = rim.x * q.y - rim.y * q.x > 0.0;
    float d = past_rim ? length(q - rim) : abs(length(q) - r);
    return d - t;
}

#endif
