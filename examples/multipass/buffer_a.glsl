// Buffer A: ink that curls, fades and is fed by a brush.
// The brush is the mouse while the left button is down, otherwise it wanders along a Lissajous path.
// iChannel0: this buffer's previous frame. iChannel1: the keyboard (space clears).

const int KEY_SPACE = 32;

vec2 wanderingBrush(float t) {
    return iResolution.xy * (0.5 + vec2(0.32 * sin(0.71 * t), 0.27 * sin(1.13 * t + 1.0)));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;

    // Read the previous frame a little rotated about the centre (more near the middle), so the ink curls.
    vec2 c = (uv - 0.5) * vec2(iResolution.x / iResolution.y, 1.0);
    float angle = 0.002 + 0.01 * exp(-8.0 * dot(c, c));
    mat2 turn = mat2(cos(angle), sin(angle), -sin(angle), cos(angle));
    vec2 from = (turn * c * 0.999) / vec2(iResolution.x / iResolution.y, 1.0) + 0.5;
    vec4 ink = texture(iChannel0, from) * 0.996;

    bool painting = iMouse.z > 0.0;
    vec2 brush = painting ? iMouse.xy : wanderingBrush(iTime);
    float radius = (painting ? 0.025 : 0.018) * iResolution.y;
    vec2 d = fragCoord - brush;
    float amount = exp(-dot(d, d) / (radius * radius));
    ink += vec4(inkColor(0.12 * iTime), 1.0) * amount * 0.5;

    bool clear = iFrame == 0 || texelFetch(iChannel1, ivec2(KEY_SPACE, 1), 0).x > 0.5;
    fragColor = clear ? vec4(0.0) : min(ink, vec4(4.0));
}
