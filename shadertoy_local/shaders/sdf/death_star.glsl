// sdDeathStar: sphere of radius ra at the origin with a sphere of radius rb at (d, 0, 0) carved out
// (the spheres must cross: |ra - rb| < d < ra + rb). float sdDeathStar(vec3 p, float ra, float rb, float d)
// Exact: in the (x, distance to the x axis) half plane, the nearer of the two boundary arcs (both the
// parts with x below the rim circle), each radial or, past its end, the rim point; negative inside.
#ifndef SDF_DEATH_STAR_GLSL
#define SDF_DEATH_STAR_GLSL

float sdDeathStar(vec3 p, float ra, float rb, float d)
{
    vec2 q = vec2(p.x, length(p.yz));
    float rx = (ra * ra - rb * rb + d * d) / (2.0 * d);   // the rim circle: where the spheres cross
    vec2 rim = vec2(rx, sqrt(max(ra * ra - rx * rx, 0.0)));
    vec2 qb = q - vec2(d, 0.0);                           // q seen from the carving sphere's centre
    vec2 rimb = rim - vec2(d, 0.0);
    float to_rim = length(q - rim);
    float la = length(q);
    float lb = length(qb);
    // each arc runs from the rim round to the x axis, on the side of decreasing x
    float da = rim.x * q.y - rim.y * q.x > 0.0 ? abs(la - ra) : to_rim;
    float db = rimb.x * qb.y - rimb.y * qb.x > 0.0 ? abs(lb - rb) : to_rim;
    float dist = min(da, db);
    return (la < ra && lb > rb) ? -dist : dist;
}

#endif
