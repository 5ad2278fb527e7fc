"""GLSL expressions evaluated per texel on the real renderer: the harness the library tests share.

A case is (label, GLSL expression returning vec4), or with statements=True a block of statements that returns one;
its inputs are float RGBA arrays of shape (N, 4), one per sampler uA, uB, uC, ... of the shader template, which
holds `%s` where the cases go (as `if (uCase == i) ...` lines); case_shader writes that template. The pass is a
buffer pass, so all four output channels come back unclamped."""

from __future__ import annotations

import numpy as np

from shadertoy_local import ShaderSource
from shadertoy_local.gl.program import compile_program
from shadertoy_local.source.assembly import assemble_pass

SAMPLERS = ("uA", "uB", "uC", "uD")
_TEXEL_PART = {"vec4": "", "vec3": ".xyz", "vec2": ".xy", "float": ".x"}  # what of its texel a parameter takes


def case_shader(prelude: str, *params: str, returns: str = "vec4") -> str:
    """The shader template gl_evaluate fills: `prelude` (includes, helpers), then `returns evalCase(params)` holding
    the cases, its parameters read from samplers uA, uB, ... at the pixel's texel (a vec3 takes .xyz), and its value
    written out (a float to the red channel).

    Example: case_shader("#include <sdf.glsl>", "vec3 p") for cases such as "return vec4(sdSphere(p, 1.0));".
    """
    if not params or len(params) > len(SAMPLERS):
        raise ValueError(f"expected 1 to {len(SAMPLERS)} evalCase parameters, got {params!r}")
    kinds = [param.split()[0] for param in params]
    if any(kind not in _TEXEL_PART for kind in kinds) or returns not in ("vec4", "float"):
        raise ValueError(f"expected parameters of {sorted(_TEXEL_PART)} and a vec4 or float result, "
                         f"got {params!r} -> {returns!r}")
    samplers = SAMPLERS[:len(params)]
    uniforms = "".join(f"uniform highp sampler2D {name};\n" for name in samplers)
    reads = ", ".join(f"texelFetch({name}, ij, 0){_TEXEL_PART[kind]}"
                      for name, kind in zip(samplers, kinds, strict=True))
    value = f"evalCase({reads})" if returns == "vec4" else f"vec4(evalCase({reads}), 0.0, 0.0, 1.0)"
    fallback = "vec4(0.0)" if returns == "vec4" else "0.0"  # no case matched
    return (prelude.replace("%", "%%").rstrip("\n") + "\n" + uniforms + "uniform int uCase;\n"
            f"{returns} evalCase({', '.join(params)})\n{{\n%s\n    return {fallback};\n}}\n"
            "void mainImage(out vec4 fragColor, in vec2 fragCoord)\n{\n"
            f"    ivec2 ij = ivec2(fragCoord);\n    fragColor = {value};\n}}\n")


def compile_in_both_versions(ctx, code: str) -> None:
    """Compile `code` as an image pass as GLSL ES 3.00 and as GLSL 3.30; a compile error raises ShaderCompileError."""
    for version in ("300es", "330"):
        compile_program(ctx, assemble_pass("image", ShaderSource(code), glsl_version=version)).release()


def gl_evaluate(ctx, shader: str, cases: list[tuple[str, str]], inputs: dict[str, tuple[np.ndarray, ...]], *,
                size: tuple[int, int] = (128, 80), versions: tuple[str, ...] = ("300es", "330"),
                statements: bool = False) -> dict:
    """{(glsl_version, label): (N, 4) float32} for every case, N = width * height."""
    w, h = size
    form = ("    if (uCase == {i}) {{ {code} }}  // {label}" if statements
            else "    if (uCase == {i}) return {code};  // {label}")
    body = "\n".join(form.format(i=i, code=code, label=label) for i, (label, code) in enumerate(cases))
    count = max(len(v) for v in inputs.values())
    _ = ctx.error
    textures = [ctx.texture((w, h), 4, dtype="f4") for _ in range(count)]
    target = ctx.texture((w, h), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    out: dict = {}
    try:
        for version in versions:
            prog = compile_program(ctx, assemble_pass("buffer", ShaderSource(shader % body), glsl_version=version))
            vao = ctx.vertex_array(prog, [])
            try:
                for unit, (tex, name) in enumerate(zip(textures, SAMPLERS, strict=False)):
                    tex.use(location=unit)
                    if name in prog:
                        prog[name].value = unit
                fbo.use()
                ctx.viewport = (0, 0, w, h)
                for i, (label, _expr) in enumerate(cases):
                    for tex, data in zip(textures, inputs[label], strict=False):
                        tex.write(np.ascontiguousarray(data, dtype=np.float32).tobytes())
                    prog["uCase"].value = i
                    vao.render(mode=4, vertices=3)  # 4 = TRIANGLES
                    out[(version, label)] = np.frombuffer(fbo.read(components=4, dtype="f4"),
                                                          np.float32).reshape(w * h, 4)
            finally:
                vao.release()
                prog.release()
    finally:
        ctx.detect_framebuffer(0).use()  # never leave moderngl bound to a framebuffer about to be deleted
        fbo.release()
        target.release()
        for tex in textures:
            tex.release()
    assert ctx.error == "GL_NO_ERROR"
    return out
