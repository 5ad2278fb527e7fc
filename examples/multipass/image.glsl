// Image: the ink of Buffer A on dark paper, lit as if its density were a height field.
// iChannel0: Buffer A (its current frame).

float density(vec2 uv) {
    return texture(iChannel0, uv).a;
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec2 px = 1.0 / iResolution.xy;
    vec4 ink = texture(iChannel0, uv);

    // Slope of the density field by central differences; a shallow z keeps the relief soft.
    float dx = density(uv + vec2(px.x, 0.0)) - density(uv - vec2(px.x, 0.0));
    float dy = density(uv + vec2(0.0, px.y)) - density(uv - vec2(0.0, px.y));
    vec3 normal = normalize(vec3(-dx, -dy, 0.06));
    vec3 light = normalize(vec3(-0.5, 0.6, 1.0));
    float diffuse = max(dot(normal, light), 0.0);
    float shine = pow(max(reflect(-light, normal).z, 0.0), 24.0);

    vec3 paper = vec3(0.05, 0.055, 0.07);
    vec3 color = paper + (1.0 - exp(-2.5 * ink.rgb)) * (0.5 + 0.5 * diffuse);
    color += 0.3 * shine * min(ink.a, 1.0);
    color *= 0.55 + 0.45 * pow(16.0 * uv.x * uv.y * (1.0 - uv.x) * (1.0 - uv.y), 0.25);  // vignette
    fragColor = vec4(color, 1.0);
}
