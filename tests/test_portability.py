"""What GLSL ES 3.00 allows and a known driver refuses (source/portability.py) is rewritten in the assembled text:
each table entry renders on Mesa as the same shader written without it, errors still name the user's spelling at
the user's line and column, and a word GLSL ES 3.00 reserves itself is still refused under 300 es, as on the site.

The drivers that refuse these (NVIDIA) are not here: on Mesa these tests show the rewrite changes nothing else;
the GPU suite shows the rewritten text compiles there.
"""

from __future__ import annotations

import numpy as np
import pytest

from shadertoy_local import FrameState, ImageRenderer, ShaderCompileError, ShaderSource, assemble_image_pass
from shadertoy_local.source.assembly import LINE_BLOCK
from shadertoy_local.source.diagnostics import map_diagnostics, parse_log
from shadertoy_local.source.portability import RESERVED

SIZE = FrameState(size=(64, 36))

# Uses a WORD as a global, a local, a parameter, a struct field and in a macro body and parameter; comments and
# directives other than #define keep it.
USES = """\
// WORD in a comment stays WORD
#define SCALE(WORD) (WORD * 2.0)
#ifdef WORD
#error WORD is not a macro here
#endif
struct Cell { float WORD; };
float WORD = 0.25; /* WORD */
float shade(float WORD) { return WORD * WORD; }
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    Cell cell; cell.WORD = fragCoord.x / iResolution.x;
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = vec4(shade(cell.WORD), SCALE(uv.y) * WORD, WORD, 1.0);
}
"""


def render(render_glsl, code: str, version: str = "300es") -> np.ndarray:
    return render_glsl(code, SIZE, glsl_version=version)


@pytest.mark.parametrize("version", ["300es", "330"])
@pytest.mark.parametrize("word", sorted(RESERVED))
def test_reserved_word_renders_as_the_renamed_shader(render_glsl, word, version):
    image = render(render_glsl, USES.replace("WORD", word), version)
    by_hand = render(render_glsl, USES.replace("WORD", "userName"), version)
    assert image.shape == (36, 64, 4)
    np.testing.assert_array_equal(image, by_hand)
    assert np.ptp(image[..., 0]) > 0 and np.ptp(image[..., 1]) > 0   # a picture, not a flat colour


@pytest.mark.parametrize("word", sorted(RESERVED))
def test_comments_and_conditionals_keep_the_users_spelling(word):
    src = assemble_image_pass(ShaderSource(USES.replace("WORD", word)))
    new = next(k for k, v in src.line_map.renamed.items() if v == word)
    assert len(new) == len(word) and new not in USES
    text = src.fragment
    for kept in (f"// {word} in a comment stays {word}", f"#ifdef {word}", f"#error {word} is not",
                 f"/* {word} */"):
        assert kept in text
    assert f"#define SCALE({new}) ({new} * 2.0)" in text and f"cell.{new} =" in text
    code = [line for line in text.splitlines() if not line.lstrip().startswith(("#", "//"))]
    assert not any(f" {word} " in line.split("/*")[0] for line in code)
    user = [line for line in text.splitlines() if new in line]
    assert all(len(line) == len(line.replace(new, word)) for line in user)


def test_a_spelling_the_pass_uses_is_not_taken():
    code = USES.replace("WORD", "char") + "float cha0 = 1.0; float cha1 = 2.0;\n"
    src = assemble_image_pass(ShaderSource(code))
    assert src.line_map.renamed == {"cha2": "char"}


def test_a_macro_of_that_name_is_left_alone(render_glsl):
    """`#define char float`: the compiler never sees `char`, so nothing is renamed."""
    code = ("#define char float\n"
            "void mainImage(out vec4 c, in vec2 p) { char v = p.x / iResolution.x; c = vec4(v, 0.0, 0.0, 1.0); }\n")
    src = assemble_image_pass(ShaderSource(code))
    assert src.line_map.renamed == {} and "char v =" in src.fragment
    by_hand = code.replace("#define char float\n", "").replace("char v", "float v")
    np.testing.assert_array_equal(render(render_glsl, code), render(render_glsl, by_hand))


def compile_errors(ctx, code: str, version: str = "300es") -> list:
    with pytest.raises(ShaderCompileError) as info:
        ImageRenderer(ctx, assemble_image_pass(ShaderSource(code, "scene.glsl"), glsl_version=version))
    return [d for d in info.value.diagnostics if d.severity == "error"]


def test_error_names_the_users_spelling_and_place(ctx):
    code = "float char = 1.0;\n// two\nfloat char = 2.0;\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(char); }\n"
    first = compile_errors(ctx, code)[0]
    assert "char" in first.message and "cha0" not in first.message
    assert (first.path, first.line, first.column) == ("scene.glsl", 3, 7)
    assert first.source_line == "float char = 2.0;"


def test_error_after_a_renamed_word_keeps_its_column(ctx):
    line = "void mainImage(out vec4 c, in vec2 p) { float char = 1.0;  c = vec4(char + missing_name); }"
    first = compile_errors(ctx, line + "\n")[0]
    assert "missing_name" in first.message
    assert (first.line, first.column) == (1, line.index("missing_name") + 1)


def test_a_driver_log_that_names_the_new_spelling_reads_as_the_users():
    """A log in NVIDIA's format naming the renamed identifier (as NVIDIA would, were the rename missing or an
    error at that token): the message says `char`, and the column is found in the user's line."""
    line = "    float y = char * 2.0 +;"
    code = "void mainImage(out vec4 c, in vec2 p) {\n" + line + "\n    c = vec4(y);\n}\n"
    src = assemble_image_pass(ShaderSource(code, "scene.glsl"))
    new = next(iter(src.line_map.renamed))
    reported = (src.line_map.paths.index("scene.glsl") + 1) * LINE_BLOCK + 2
    log = f'0({reported}) : error C0000: syntax error, unexpected identifier "{new}" at token "{new}"\n'
    diag = map_diagnostics(parse_log(log), src.line_map)[0]
    assert new not in diag.message and '"char"' in diag.message
    assert (diag.path, diag.line, diag.column) == ("scene.glsl", 2, line.index("char") + 1)


# Words that GLSL ES 3.00 reserves (keywords kept for future use): the site refuses them, so 300 es must too.
ES_RESERVED = ("input", "output", "filter", "sizeof", "cast", "namespace", "using", "common", "partition", "active",
               "superp", "hvec2", "fvec3", "half", "this")


def test_words_es_reserves_are_not_renamed():
    assert not set(ES_RESERVED) & RESERVED.keys()


@pytest.mark.parametrize("word", ["input", "filter", "cast", "hvec2"])
def test_300es_still_rejects_what_es_reserves(ctx, word):
    code = f"void mainImage(out vec4 c, in vec2 p) {{ float {word} = 1.0; c = vec4({word}); }}\n"
    errors = compile_errors(ctx, code, "300es")
    assert any(word in d.message for d in errors)


LENGTH = """\
const float WEIGHTS[4] = float[4](0.1, 0.2, 0.3, 0.4);
const int COUNT = WEIGHTS.length();
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float[3] local = float[3](1.0, 2.0, 3.0);
    const int LOCAL_COUNT = local.length();
    float sum = 0.0;
    for (int i = 0; i < COUNT; i++) sum += WEIGHTS[i] * fragCoord.x / iResolution.x;
    fragColor = vec4(sum, float(LOCAL_COUNT) / 4.0, 0.5, 1.0);
}
"""


def test_const_from_a_sized_arrays_length_becomes_its_size(render_glsl):
    src = assemble_image_pass(ShaderSource(LENGTH))

    def literal(call: str, size: int) -> str:  # as long as the call it replaces
        return "0x" + str(size).zfill(len(call) - 2)

    for const in (f"const int COUNT = {literal('WEIGHTS.length()', 4)};",
                  f"    const int LOCAL_COUNT = {literal('local.length()', 3)};"):
        assert const + "\n" in src.fragment
    by_hand = LENGTH.replace("WEIGHTS.length()", "4").replace("local.length()", "3")
    np.testing.assert_array_equal(render(render_glsl, LENGTH), render(render_glsl, by_hand))


def test_length_of_an_array_without_one_literal_size_is_left(render_glsl):
    code = ("const float A[] = float[](1.0, 2.0);\nconst int N = A.length();\n"
            "void mainImage(out vec4 c, in vec2 p) { for (int i = 0; i < A.length(); i++) c.x += A[i] / 3.0; }\n")
    src = assemble_image_pass(ShaderSource(code))
    assert "const int N = A.length();" in src.fragment and "i < A.length()" in src.fragment
    render(render_glsl, code)  # still compiles on Mesa


def test_a_uint_from_length_is_still_an_error(ctx):
    """length() is an int and GLSL ES 3.00 converts nothing implicitly: the rewrite must not make this compile."""
    code = ("const float A[2] = float[2](1.0, 2.0);\nconst uint N = A.length();\n"
            "void mainImage(out vec4 c, in vec2 p) { c = vec4(float(N)); }\n")
    assert compile_errors(ctx, code)[0].line == 2


def test_the_compute_pipeline_gets_the_rewritten_text(ctx):
    """The compute text is made from the assembled text, so it is portable too (the pass runs there, unblocked)."""
    from shadertoy_local.gl.renderer import ProjectRenderer
    from shadertoy_local.output.headless import run_to_frame
    from shadertoy_local.project.model import Pass, Project

    project = Project.build(image=Pass.image(ShaderSource(USES.replace("WORD", "char") + LENGTH.replace(
        "mainImage", "unusedEntry"))))
    images = {}
    for pipeline in ("fragment", "compute"):
        r = ProjectRenderer(ctx, project, pipeline=pipeline)
        try:
            last = run_to_frame(r, frame=0, size=SIZE.size, fps=60.0, target="rgba8")
            images[pipeline] = r.read(last.size, "rgba8")
            if pipeline == "compute":
                assert [used[1] for used in r.pipelines()] == ["compute"]
        finally:
            r.release()
    # At most 1/255 apart: an FMA may be contracted in one stage and not the other (as in tests/test_pipelines.py).
    diff = np.abs(images["fragment"].astype(int) - images["compute"].astype(int))
    assert diff.max() <= 1
