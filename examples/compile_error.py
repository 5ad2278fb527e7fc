"""Show how compile errors come back: structured diagnostics at the user's own file and line.

    python examples/compile_error.py
"""

from __future__ import annotations

import shadertoy_local as st

BROKEN = """\
#include <sdf.glsl>

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float d = sdSphere(vec3(fragCoord, 0.0), 1);   // 1 is an int: an error under WebGL2's rules
    fragColor = vec4(d);
}
"""


def main() -> None:
    ctx = st.headless_context()
    try:
        st.ImageRenderer(ctx, st.assemble_image_pass(st.ShaderSource(BROKEN, "broken.glsl")))
    except st.ShaderCompileError as exc:
        for d in exc.diagnostics:
            print(f"{d.path} line {d.line} column {d.column}: {d.message}")
        print(exc)
    else:
        raise SystemExit("expected a compile error")


if __name__ == "__main__":
    main()
