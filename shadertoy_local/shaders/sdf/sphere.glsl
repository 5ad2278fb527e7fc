// sdSphere: sphere of radius s centred at the origin.
// float sdSphere(vec3 p, float s)
// Exact: distance to the centre minus the radius is the Euclidean distance everywhere.
#ifndef SDF_SPHERE_GLSL
#define SDF_SPHERE_GLSL

float sdSphere(vec3 p, float s)
{
    return length(p) - s;
}

#endif
