// Uniform scale by s > 0 in two halves: vec3 opScalePoint(vec3 p, float s) = p / s goes in, the
// primitive is evaluated there, float opScaleDistance(float d, float s) = d * s comes out: a box twice
// as big is opScaleDistance(sdBox(opScalePoint(p, 2.0), b), 2.0). Exact (or a bound) when the primitive is:
// a uniform scale keeps distances in proportion. Non-uniform scales do not (see deform.glsl's step scale).
#ifndef SDF_SCALE_GLSL
#define SDF_SCALE_GLSL

vec3 opScalePoint(vec3 p, float s)
{
    return p / s;
}

// Without this step back the distance would be measured in the scaled units: s times too small or large.
float opScaleDistance(float d, float s)
{
    return d * s;
}

#endif
