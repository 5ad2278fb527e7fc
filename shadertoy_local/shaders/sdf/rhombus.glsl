// sdRhombus: rhombus in the xz plane, half diagonals la (along x) and lb (along z), grown by ra
// (rounded corners), half height h along y. float sdRhombus(vec3 p, float la, float lb, float h, float ra)
// Exact: the exact 2D distance to the rhombus, minus ra, extruded like a 2D box in (that, |y| - h).
#ifndef SDF_RHOMBUS_GLSL
#define SDF_RHOMBUS_GLSL

float sdRhombus(vec3 p, float la, float lb, float h, float ra)
{
    vec2 q = abs(p.xz);
    vec2 ea = vec2(la, 0.0);
    vec2 eb = vec2(0.0, lb);
    // one edge serves the whole quadrant; q is inside below the line x / la + z / lb = 1
    vec2 eq = q - ea;
    vec2 e = eb - ea;
    float s = clamp(dot(eq, e) / dot(e, e), 0.0, 1.0);
    float d2 = length(eq - e * s);
    if (q.x * lb + q.y * la < la * lb) d2 = -d2;
    vec2 w = vec2(d2 - ra, abs(p.y) - h);
    return length(max(w, 0.0)) + min(max(w.x, w.y), 0.0);
}

#endif
