"""Build a multipass program in code (no files) and render it headless.

    python examples/build_project.py [--out DIR]

Buffer A integrates a moving bright spot into a fading trail (it reads its own previous frame); the Image pass
colours the trail. The same program as a shadertoy.toml would name the same passes and inputs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import shadertoy_local as st
from shadertoy_local.output.files import write_png
from shadertoy_local.output.headless import run_to_frame

TRAIL = """
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec2 spot = 0.5 + 0.35 * vec2(cos(iTime * 1.3), sin(iTime * 2.1));
    float d = length((uv - spot) * vec2(iResolution.x / iResolution.y, 1.0));
    float previous = texture(iChannel0, uv).r;
    fragColor = vec4(max(previous * 0.97, smoothstep(0.05, 0.0, d)), 0.0, 0.0, 1.0);
}
"""
SHOW = """
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float trail = texture(iChannel0, fragCoord / iResolution.xy).r;
    fragColor = vec4(pow(vec3(trail), vec3(0.6, 1.4, 3.0)), 1.0);
}
"""


def build() -> st.Project:
    trail = st.Pass.buffer("A", st.ShaderSource(TRAIL, "trail.glsl"), [st.Input.buffer(0, "A")])
    show = st.Pass.image(st.ShaderSource(SHOW, "show.glsl"), [st.Input.buffer(0, "A")])
    return st.Project.build(buffers=[trail], image=show)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("."))
    args = parser.parse_args()
    renderer = st.ProjectRenderer(st.headless_context(), build())
    run_to_frame(renderer, frame=180, size=(320, 180))  # frames 0..180, as the site would have run them
    print(f"wrote {write_png(args.out / 'trail.png', renderer.read((320, 180)))}")


if __name__ == "__main__":
    main()
