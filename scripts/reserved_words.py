"""Which candidate names does this GL driver refuse as a variable in `#version 300 es`? The driver compiles the
text as written (no assembly), so this is its own answer: a word GLSL ES 3.00 allows (Mesa accepts it) but this
driver refuses belongs in shadertoy_local/source/portability.py's RESERVED table.

    python scripts/reserved_words.py            # on the machine whose driver is in question (EGL, headless)
"""

from __future__ import annotations

import sys
from pathlib import Path

import moderngl

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from shadertoy_local.gl.context import headless_context  # noqa: E402

VERTEX = "#version 300 es\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"
# C and C++ words and desktop-GLSL reserved words; those GLSL ES 3.00 reserves itself are refused by Mesa too.
WORDS = ("char string byte signed unsigned matrix vector auto register new delete long short fixed half inline "
         "noinline typedef operator friend virtual private protected public explicit mutable typename class "
         "template union enum goto extern static volatile sizeof cast namespace using input output filter "
         "common partition active superp hvec2 fvec3 packed this interface external double").split()


def main() -> None:
    ctx = headless_context()
    print(ctx.info["GL_RENDERER"], "|", ctx.info["GL_VERSION"])
    refused = []
    for word in WORDS:
        fragment = (f"#version 300 es\nprecision highp float;\nout vec4 o;\n"
                    f"void main() {{ float {word} = 0.5; o = vec4({word}); }}\n")
        try:
            ctx.program(vertex_shader=VERTEX, fragment_shader=fragment).release()
        except moderngl.Error as exc:
            refused.append((word, str(exc).strip().splitlines()[-1][:120]))
    print("accepted:", " ".join(sorted(set(WORDS) - {w for w, _ in refused})))
    for word, message in refused:
        print(f"refused {word}: {message}")


if __name__ == "__main__":
    main()
