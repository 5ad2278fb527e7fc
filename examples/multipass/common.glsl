// Common: code shared by every pass of this example.

// A smooth colour cycle: t in [0, 1) walks once around a ring of saturated hues.
vec3 inkColor(float t) {
    vec3 phase = vec3(0.0, 0.33, 0.67);
    return 0.5 + 0.5 * cos(6.2831853 * (t + phase));
}
