// Copies of a primitive on a grid: vec3 opRepetition(vec3 p, vec3 s) (cells of size s centred on multiples
// of s, no end) and vec3 opLimitedRepetition(vec3 p, float s, vec3 l) (cubes of size s, 2l + 1 per axis, l
// whole); evaluate the primitive at the returned point. Exact when it is exact, inside its cell and symmetric
// about the cell's mid planes; otherwise not even a bound (see below).
#ifndef SDF_REPETITION_GLSL
#define SDF_REPETITION_GLSL

// Why the conditions: only the copy in p's own cell is evaluated. A copy in a neighbouring cell can be
// nearer when the primitive reaches out of its cell or is lopsided in it; the result then overestimates
// (holes, jumps at cell walls). Fix such scenes by also evaluating the neighbour cells and taking the min.
// On a cell wall either cell may be chosen (GLSL leaves round(0.5) to the driver); with a symmetric
// primitive both give the same distance.
vec3 opRepetition(vec3 p, vec3 s)
{
    return p - s * round(p / s);
}

// Points outside the block are measured against the nearest end copy, which is the nearest copy under
// the same conditions.
vec3 opLimitedRepetition(vec3 p, float s, vec3 l)
{
    return p - s * clamp(round(p / s), -l, l);
}

#endif
