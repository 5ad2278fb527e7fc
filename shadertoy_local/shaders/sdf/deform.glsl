// opTwist, opCheapBend (point transforms) and opDisplace: vec3 opTwist(vec3 p, float k),
// vec3 opCheapBend(vec3 p, float k), float opDisplace(float d, vec3 p, float amp, float freq).
// Not 1-Lipschitz: each stretches space, by a factor L given below for the region the marcher visits;
// march such scenes with a step scale of 1/L (RM_STEP_SCALE), or bound them first and march inside.
#ifndef SDF_DEFORM_GLSL
#define SDF_DEFORM_GLSL

// Twist about the y axis: p is turned about +y by the angle k * p.y (iq's twist; his article's version
// writes p.y into the z slot, here y stays y). Use sdBox(opTwist(p, k), b).
// Lipschitz constant within distance r of the y axis, with a = |k| r: L = (a + sqrt(a*a + 4)) / 2,
// at most 1 + a; e.g. k = 1.5, r = 1.5 gives L = 2.63.
vec3 opTwist(vec3 p, float k)
{
    float c = cos(k * p.y);
    float s = sin(k * p.y);
    return vec3(c * p.x + s * p.z, p.y, c * p.z - s * p.x);
}

// Cheap bend: the xy plane is turned by the angle k * p.x, which curls a shape lying along x.
// Lipschitz constant over |x| <= X, |y| <= Y: the largest singular value of [[1 + |k| Y, 0], [|k| X, 1]],
// L = sqrt((T + sqrt(T*T - 4 a*a)) / 2) with a = 1 + |k| Y, T = a*a + (k X)^2 + 1; at most 1 + |k| (X + Y).
// Space folds where y = -1/k: keep the shape on the side of that line that holds the origin.
vec3 opCheapBend(vec3 p, float k)
{
    float c = cos(k * p.x);
    float s = sin(k * p.x);
    return vec3(c * p.x + s * p.y, c * p.y - s * p.x, p.z);
}

// Adds ripples of height up to |amp| to the distance d of a shape (the surface moves by at most |amp|).
// The ripple's gradient is at most |amp| * freq, so L = L_d + |amp| * freq (1 + |amp| * freq for an exact d).
float opDisplace(float d, vec3 p, float amp, float freq)
{
    return d + amp * sin(freq * p.x) * sin(freq * p.y) * sin(freq * p.z);
}

#endif
