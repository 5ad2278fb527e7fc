"""Source assembly without GL: header, includes, include-once, cycles, line map."""

from __future__ import annotations

from pathlib import Path

import pytest

from shadertoy_local import IncludeError, ProjectError, ShaderSource, assemble_image_pass
from shadertoy_local.source.assembly import HEADER_PATH, HOST_MAIN_PATH, LINE_BLOCK, bundled_shader_dir

MAIN = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }\n"

UNIFORM_ORDER = [
    "uniform vec3 iResolution;", "uniform float iTime;", "uniform float iChannelTime[4];", "uniform vec4 iMouse;",
    "uniform vec4 iDate;", "uniform float iSampleRate;", "uniform vec3 iChannelResolution[4];",
    "uniform int iFrame;", "uniform float iTimeDelta;", "uniform float iFrameRate;",
    "uniform sampler2D iChannel0;", "uniform sampler2D iChannel1;", "uniform sampler2D iChannel2;",
    "uniform sampler2D iChannel3;",
]


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_300es_prefix_header_order_and_defines():
    lines = assemble_image_pass(ShaderSource(MAIN), glsl_version="300es").fragment.splitlines()
    assert lines[0] == "#version 300 es"
    for stmt in ("precision highp float;", "precision highp int;", "precision highp sampler2D;",
                 "precision highp samplerCube;", "precision highp sampler3D;", "#define mediump highp"):
        assert stmt in lines
    uniforms = [ln for ln in lines if ln.startswith("uniform ")]
    assert uniforms == UNIFORM_ORDER
    assert "#define HW_PERFORMANCE 1" in lines and "#define iGlobalTime iTime" in lines
    # Host main comes after the user's code, starts from opaque black and forces alpha.
    text = "\n".join(lines)
    assert text.index("mainImage(out vec4 c") < text.index("void main()")
    assert "vec4 color = vec4(0.0, 0.0, 0.0, 1.0);" in text and "vec4(color.rgb, 1.0)" in text


def test_330_prefix_has_no_precision_statements():
    src = assemble_image_pass(ShaderSource(MAIN), glsl_version="330")
    assert src.fragment.startswith("#version 330 core\n") and "precision" not in src.fragment
    assert src.vertex.startswith("#version 330 core\n")


def test_unknown_version_is_rejected():
    with pytest.raises(ValueError, match="300es"):
        assemble_image_pass(ShaderSource(MAIN), glsl_version="450")


def test_common_code_comes_before_the_pass():
    src = assemble_image_pass(ShaderSource(MAIN, "image.glsl"), common=ShaderSource("float common_f;\n", "common.glsl"))
    text = src.fragment
    assert text.index("uniform int iFrame;") < text.index("float common_f;") < text.index("mainImage")


def test_line_map_names_file_and_line_for_each_block(tmp_path):
    write(tmp_path / "inc.glsl", "float a;\nfloat b;\n")
    main = write(tmp_path / "main.glsl", "// one\n#include \"inc.glsl\"\nfloat c;\n" + MAIN)
    src = assemble_image_pass(ShaderSource.from_file(main))
    lm = src.line_map
    assert lm.lookup(1 * LINE_BLOCK + 3).path == HEADER_PATH
    assert lm.lookup(2 * LINE_BLOCK + 1).path == HOST_MAIN_PATH
    loc = lm.lookup(3 * LINE_BLOCK + 3)
    assert (loc.path, loc.line, loc.text) == (str(main), 3, "float c;")
    inc = lm.lookup(4 * LINE_BLOCK + 2)
    assert inc.path.endswith("inc.glsl") and inc.line == 2 and inc.text == "float b;"
    assert lm.lookup(17) is None and lm.lookup(99 * LINE_BLOCK) is None


def test_line_directives_resume_the_includer_after_an_include(tmp_path):
    write(tmp_path / "inc.glsl", "float a;\n")
    main = write(tmp_path / "main.glsl", "#include \"inc.glsl\"\nfloat c;\n" + MAIN)
    lines = assemble_image_pass(ShaderSource.from_file(main)).fragment.splitlines()
    i = lines.index("float a;")
    # `#line N` numbers the NEXT line: "float c;" is line 2 of main.glsl (file index 2 -> block 3).
    assert lines[i + 1] == f"#line {3 * LINE_BLOCK + 2} 2" and lines[i + 2] == "float c;"


def test_nested_quoted_includes_are_relative_to_the_including_file(tmp_path):
    write(tmp_path / "lib" / "sub" / "deep.glsl", "float deep;\n")
    write(tmp_path / "lib" / "mid.glsl", '#include "sub/deep.glsl"\nfloat mid;\n')
    main = write(tmp_path / "main.glsl", '#include "lib/mid.glsl"\n' + MAIN)
    src = assemble_image_pass(ShaderSource.from_file(main))
    assert src.fragment.index("float deep;") < src.fragment.index("float mid;")
    assert [p.name for p in src.dependencies] == ["main.glsl", "mid.glsl", "deep.glsl"]


def test_angle_includes_search_dirs_in_order_then_the_bundled_library(tmp_path):
    write(tmp_path / "first" / "x.glsl", "float from_first;\n")
    write(tmp_path / "second" / "x.glsl", "float from_second;\n")
    code = "#include <x.glsl>\n#include <sdf.glsl>\n" + MAIN
    src = assemble_image_pass(ShaderSource(code), include_dirs=[tmp_path / "first", tmp_path / "second"])
    assert "from_first" in src.fragment and "from_second" not in src.fragment
    assert (bundled_shader_dir() / "sdf.glsl").resolve() in src.dependencies


def test_include_once_by_real_path(tmp_path):
    write(tmp_path / "once.glsl", "float once_only;\n")
    write(tmp_path / "a.glsl", '#include "once.glsl"\n')
    main = write(tmp_path / "main.glsl", '#include "once.glsl"\n#include "a.glsl"\n#include "./once.glsl"\n' + MAIN)
    assert assemble_image_pass(ShaderSource.from_file(main)).fragment.count("float once_only;") == 1


def test_include_cycle_names_the_including_file_and_line(tmp_path):
    write(tmp_path / "a.glsl", '// a\n#include "b.glsl"\n')
    write(tmp_path / "b.glsl", '#include "a.glsl"\n')
    main = write(tmp_path / "main.glsl", '#include "a.glsl"\n' + MAIN)
    with pytest.raises(IncludeError) as info:
        assemble_image_pass(ShaderSource.from_file(main))
    d = info.value.diagnostic
    assert d.path.endswith("b.glsl") and d.line == 1 and "include cycle" in d.message
    assert "a.glsl -> " in d.message and d.message.count("a.glsl") == 2


def test_self_include_of_the_main_file_is_a_cycle(tmp_path):
    main = write(tmp_path / "main.glsl", '#include "main.glsl"\n' + MAIN)
    with pytest.raises(IncludeError, match="include cycle"):
        assemble_image_pass(ShaderSource.from_file(main))


def test_missing_include_names_file_line_and_search_path(tmp_path):
    main = write(tmp_path / "main.glsl", "float x;\n\n   #include <nope.glsl>\n" + MAIN)
    with pytest.raises(IncludeError) as info:
        assemble_image_pass(ShaderSource.from_file(main), include_dirs=[tmp_path])
    d = info.value.diagnostic
    assert (d.path, d.line, d.column) == (str(main), 3, 4)
    assert "nope.glsl" in d.message and "-I DIR" in d.message
    assert str(info.value).startswith(f"{main}:3:4: error: cannot find include file 'nope.glsl'")


@pytest.mark.parametrize("line", ["#include nope.glsl", '#include "unterminated', "#include"])
def test_malformed_include(line):
    with pytest.raises(IncludeError, match="malformed #include"):
        assemble_image_pass(ShaderSource(line + "\n" + MAIN))


def test_includes_inside_comments_are_ignored():
    code = "// #include <gone.glsl>\n/* start\n#include <gone.glsl>\nend */\n" + MAIN
    src = assemble_image_pass(ShaderSource(code))
    assert "#include <gone.glsl>" in src.fragment  # left as comment text


def test_unreadable_include_is_an_include_error(tmp_path):
    (tmp_path / "bin.glsl").write_bytes(b"\x00\x01")
    main = write(tmp_path / "main.glsl", '#include "bin.glsl"\n' + MAIN)
    with pytest.raises(IncludeError, match="binary"):
        assemble_image_pass(ShaderSource.from_file(main))


def test_crlf_and_bom_are_handled(tmp_path):
    p = tmp_path / "win.glsl"
    p.write_bytes(b"\xef\xbb\xbf// win\r\n" + MAIN.encode().replace(b"\n", b"\r\n"))
    src = assemble_image_pass(ShaderSource.from_file(p))
    assert "\r" not in src.fragment and "\ufeff" not in src.fragment


def test_expand_includes_gives_one_self_contained_file(tmp_path):
    from shadertoy_local.source.assembly import expand_includes

    write(tmp_path / "lib" / "a.glsl", "float a;\n")
    main = write(tmp_path / "main.glsl", '#include "lib/a.glsl"\n#include <sdf.glsl>\n' + MAIN)
    text = expand_includes(ShaderSource.from_file(main))
    assert "#include" not in text and "#line" not in text
    assert text.index("float a;") < text.index("float sdSphere(") < text.index("void mainImage(")


def test_defines_precede_the_code_and_are_checked():
    src = assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(N); }"),
                              defines={"N": "0.5", "EMPTY": ""})
    text = src.fragment
    assert text.index("#define N 0.5") < text.index("void mainImage") and "#define EMPTY\n" in text
    for bad in ("1X", "GL_FOO", "A__B", "A B"):
        with pytest.raises(ProjectError, match="not a usable macro name"):
            assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"),
                                defines={bad: "1"})
    with pytest.raises(ProjectError, match="one line"):
        assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"),
                            defines={"X": "1\n2"})


def test_shadertoy_entry_lets_a_library_wrap_main_image(render_glsl):
    """A library may rename the user's mainImage and name its own wrapper as the entry point."""
    code = """
void userImage(out vec4 c, in vec2 p);
void wrapper(out vec4 c, in vec2 p) { userImage(c, p); c.g = 0.75; }
#define mainImage userImage
#define SHADERTOY_ENTRY wrapper
void mainImage(out vec4 c, in vec2 p) { c = vec4(0.25, 0.0, 0.0, 1.0); }
"""
    px = render_glsl(code)[0, 0]
    assert px[0] == 0.25 and px[1] == 0.75
