// sdHexPrism: hexagonal prism along z; h.x = apothem (centre to flat side, flat sides at
// y = +-h.x), h.y = half length. float sdHexPrism(vec3 p, vec2 h)
// Exact: the hexagon's 2D distance (folded into one edge by its mirror symmetries) extruded
// along z.
#ifndef SDF_HEX_PRISM_GLSL
#define SDF_HEX_PRISM_GLSL

float sdHexPrism(vec3 p, vec2 h)
{
    vec2 q = abs(p.xy);
    vec2 m = vec2(-0.86602540378, 0.5);        // normal of the mirror line at 60 degrees
    q -= 2.0 * min(dot(m, q), 0.0) * m;        // fold the 30-degree edge onto the top edge
    float half_edge = h.x * 0.57735026919;     // apothem / sqrt(3)
    vec2 edge = vec2(clamp(q.x, -half_edge, half_edge), h.x);
    float d2 = length(q - edge) * sign(q.y - h.x);
    vec2 e = vec2(d2, abs(p.z) - h.y);
    return length(max(e, 0.0)) + min(max(e.x, e.y), 0.0);
}

#endif
