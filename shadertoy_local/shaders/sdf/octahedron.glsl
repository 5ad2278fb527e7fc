// sdOctahedron: regular octahedron |x| + |y| + |z| = s (vertices at distance s on the axes).
// float sdOctahedron(vec3 p, float s)        exact: inside, the distance to the face plane of
//   p's octant; outside, the distance to that face, found as p's projection on the simplex.
// float sdOctahedronBound(vec3 p, float s)   bound: the face-plane distance everywhere, cheaper,
//   exact inside, an underestimate outside near edges and vertices.
#ifndef SDF_OCTAHEDRON_GLSL
#define SDF_OCTAHEDRON_GLSL

float sdOctahedron(vec3 p, float s)
{
    p = abs(p);                                // the octant face: x + y + z = s, all >= 0
    float sum = p.x + p.y + p.z;
    float m = sum - s;
    if (m <= 0.0) return m * 0.57735026919;
    // Euclidean projection of p on the face {q >= 0, q.x + q.y + q.z = s} is max(p - t, 0.0)
    // for the threshold t that keeps the largest possible set of coordinates positive.
    float hi = max(p.x, max(p.y, p.z));
    float lo = min(p.x, min(p.y, p.z));
    float mid = sum - hi - lo;
    float t = m / 3.0;
    if (lo <= t) {
        t = 0.5 * (hi + mid - s);
        if (mid <= t) t = hi - s;
    }
    return length(p - max(p - t, 0.0));
}

float sdOctahedronBound(vec3 p, float s)
{
    p = abs(p);
    return (p.x + p.y + p.z - s) * 0.57735026919;
}

#endif
