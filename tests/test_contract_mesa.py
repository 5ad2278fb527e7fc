"""Where Mesa's strictness differs from the site (desktop GPUs through ANGLE), the assembly makes shaders behave as
they do there: full precision everywhere, a zeroed colour on entry, ESSL 1.00 extension macros undefined, and a
stated include depth. Expected values are exact float32 numbers (what a desktop GPU gives), not our own goldens."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from shadertoy_local import FrameState, IncludeError, ShaderCompileError, ShaderSource
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.project.model import Input, Pass, Project, Sampler
from shadertoy_local.source.assembly import MAX_INCLUDE_DEPTH, assemble_image_pass

HARD_VALUES = (28799.0, 3483.0, 0.1234567, 1.0 + 1.0 / 4096.0)  # half floats give 28784, 3482, 0.123413, 1.0


def draw(ctx, project: Project, size=(1, 1), frames: int = 1) -> np.ndarray:
    renderer = ProjectRenderer(ctx, project)
    try:
        for k in range(frames):
            renderer.draw(FrameState(size=size, frame=k), "rgba32f")
        return renderer.read(size, "rgba32f")
    finally:
        renderer.release()


@pytest.mark.parametrize("fetch", ["texelFetch(iChannel0, ivec2(0), 0)", "texture(iChannel0, vec2(0.5))"])
def test_buffer_values_round_trip_exactly(ctx, fetch):
    values = ", ".join(repr(v) for v in HARD_VALUES)
    a = Pass.buffer("A", ShaderSource(f"void mainImage(out vec4 c, in vec2 p) {{ c = vec4({values}); }}"))
    nearest = Sampler("nearest", "clamp", False)
    # The image forces alpha to 1, so it shows A's alpha in its red channel and A's red in green.
    image = Pass.image(ShaderSource(f"void mainImage(out vec4 c, in vec2 p) {{ vec4 v = {fetch};\n"
                                    "  c = vec4(v.a, v.r, v.g + v.b, 1.0); }"), [Input.buffer(0, "A", nearest)])
    out = draw(ctx, Project.build(buffers=[a], image=image))[0, 0]
    f = [np.float32(v) for v in HARD_VALUES]
    assert out[:3].tolist() == [f[3], f[0], f[1] + f[2]]


def test_the_users_own_lower_precision_is_ignored_as_on_desktop(ctx):
    code = ("precision mediump float;\nuniform lowp float unused;\n"
            "mediump float third(lowp float x) { return x / 3.0; }\n"
            "void mainImage(out vec4 c, in vec2 p) { c = vec4(third(1.0), 28799.0 * 1.0001, 0.1234567, 1.0); }")
    out = draw(ctx, Project.build(image=Pass.image(ShaderSource(code))))[0, 0]
    assert out[:3].tolist() == [np.float32(1.0) / np.float32(3.0), np.float32(28799.0) * np.float32(1.0001),
                                np.float32(0.1234567)]


def test_8bit_textures_and_volumes_read_as_exact_fractions(ctx, tmp_path):
    ramp = np.arange(256, dtype=np.uint8).reshape(16, 16)
    Image.fromarray(np.stack([ramp] * 3, axis=-1)).save(tmp_path / "ramp.png")
    code = ("void mainImage(out vec4 c, in vec2 p) {\n"
            "  c = vec4(texelFetch(iChannel0, ivec2(p), 0).r); }")
    image = Pass.image(ShaderSource(code), [Input("texture", 0, tmp_path / "ramp.png",
                                                  Sampler("nearest", "clamp", False))])
    out = draw(ctx, Project.build(image=image), size=(16, 16))[::-1, :, 0]  # row 0 of the read is the top
    expect = (ramp.astype(np.float32) / np.float32(255.0))
    np.testing.assert_allclose(out, expect, rtol=0, atol=1e-7)  # half floats miss by up to 2.4e-4


def test_colour_starts_at_zero_in_every_pass_kind(ctx):
    # On the site, `fragColor += ...` before any write adds to zero; GLSL leaves an out parameter undefined.
    add = "void mainImage(out vec4 fragColor, in vec2 p) { fragColor.rgb += vec3(0.25); fragColor.a += 0.5; }"
    buf = Pass.buffer("A", ShaderSource(add))
    cube = Pass.cubemap(ShaderSource("void mainCubemap(out vec4 c, in vec2 p, in vec3 o, in vec3 d)\n"
                                     "{\n  c += vec4(0.125);\n}"))
    shown = Pass.image(ShaderSource(
        "void mainImage( out vec4 o, in vec2 p ) { o = vec4(texelFetch(iChannel0, ivec2(0), 0).ra,"
        " texture(iChannel1, vec3(1, 0, 0)).ra); }"),
        [Input.buffer(0, "A"), Input("cubebuffer", 1, "A")])
    for _ in range(2):  # the same every time, not whatever the register held
        out = draw(ctx, Project.build(buffers=[buf], cubemap=cube, image=shown))[0, 0]
        assert out.tolist() == [0.25, 0.5, 0.125, 1.0]  # the image's alpha is forced to 1
    image = Pass.image(ShaderSource(add))
    assert draw(ctx, Project.build(image=image))[0, 0].tolist() == [0.25, 0.25, 0.25, 1.0]


def test_zeroing_the_colour_keeps_error_columns(ctx):
    # The code after the brace moves to its own line; Mesa's columns must still point into the user's line.
    line = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0) + undefinedThing; }"
    with pytest.raises(ShaderCompileError) as info:
        draw(ctx, Project.build(image=Pass.image(ShaderSource(line, "one.glsl"))))
    undeclared = next(d for d in info.value.diagnostics if "undefinedThing" in d.message)
    assert (undeclared.line, undeclared.column) == (1, line.index("undefinedThing") + 1)


def test_no_zeroing_for_a_commented_out_or_prototype_entry():
    code = ("// void mainImage(out vec4 x, in vec2 p) { }\nvoid mainImage(out vec4 c, in vec2 p);\n"
            "void mainImage(out vec4 c, in vec2 p)\n{\n    c = vec4(1.0);\n}\n")
    fragment = assemble_image_pass(ShaderSource(code)).fragment
    assert fragment.count("= vec4(0.0);") == 1 and "{ c = vec4(0.0);" in fragment


SITE_DERIVATIVES = """\
float helper() { return 1.0; }
#ifdef GL_OES_standard_derivatives
#extension GL_OES_standard_derivatives : enable
#define HAVE_ESSL1_DERIVATIVES 1.0
#else
#define HAVE_ESSL1_DERIVATIVES 0.0
#endif
#if defined(GL_EXT_frag_depth) || defined GL_EXT_shader_texture_lod
#error never defined on the site under ESSL 3.00
#endif
void mainImage(out vec4 c, in vec2 p) { c = vec4(HAVE_ESSL1_DERIVATIVES, dFdx(p.x), 0.0, 1.0); }
"""


def test_essl1_extension_blocks_are_skipped_as_on_the_site(ctx):
    out = draw(ctx, Project.build(image=Pass.image(ShaderSource(SITE_DERIVATIVES))), size=(2, 1))
    assert out[0, 0, :2].tolist() == [0.0, 1.0]  # the #ifdef block is skipped; derivatives are core in 300 es


def test_include_depth_is_limited_with_a_clear_message(ctx, tmp_path):
    for k in range(MAX_INCLUDE_DEPTH + 2):
        (tmp_path / f"inc{k}.glsl").write_text(f'#include "inc{k + 1}.glsl"\n')
    (tmp_path / f"inc{MAX_INCLUDE_DEPTH + 2}.glsl").write_text("float deepest() { return 1.0; }\n")
    main = tmp_path / "main.glsl"
    main.write_text('#include "inc0.glsl"\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(deepest()); }\n')
    with pytest.raises(IncludeError, match=f"nested more than {MAX_INCLUDE_DEPTH} deep"):
        assemble_image_pass(ShaderSource.from_file(main))
    run = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(main), "-o",
                          str(tmp_path / "x.png"), "--size", "4x4"], capture_output=True, text=True, timeout=60)
    # An include error is a shader error (exit 1, as for a missing include), with its file:line:col.
    assert run.returncode == 1 and "Traceback" not in run.stderr and "flatten" in run.stderr
    assert "inc199.glsl:1:1: error: includes nested more than" in run.stderr
    # Exactly MAX_INCLUDE_DEPTH levels (inc0 is level 1) render.
    (tmp_path / f"inc{MAX_INCLUDE_DEPTH - 1}.glsl").write_text("float deepest() { return 1.0; }\n")
    assert draw(ctx, Project.build(image=Pass.image(ShaderSource.from_file(main))))[0, 0, 0] == 1.0
