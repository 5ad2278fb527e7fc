// sdCylinder: infinite cylinder parallel to y, axis through (c.x, _, c.y), radius c.z.
// float sdCylinder(vec3 p, vec3 c)
// Exact: the distance to the axis minus the radius.
#ifndef SDF_CYLINDER_GLSL
#define SDF_CYLINDER_GLSL

float sdCylinder(vec3 p, vec3 c)
{
    return length(p.xz - c.xy) - c.z;
}

#endif
