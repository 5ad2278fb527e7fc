"""Real compile errors map to the right file, line and column: Mesa gives the column; NVIDIA and ANGLE give lines
only, and the tool finds the column of the token their message names (diagnostics.token_column), so both cases
here read the same on every driver.

Mesa reports source-string 0 for semantic errors whatever `#line` said, so each case is tried with a
syntax error and with a semantic error, in the main file, an included file, a nested include, after an
include and in Common code.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from shadertoy_local import ImageRenderer, ShaderCompileError, ShaderSource, assemble_image_pass

MAIN = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }\n"
ERRORS = {
    "syntax": ("float broken = 1.0 +;", 21),  # column of ';' as Mesa reports it
    "semantic": ("float broken = missing_name;", 16),
}


def compile_errors(ctx, source: ShaderSource, **kw) -> list:
    with pytest.raises(ShaderCompileError) as info:
        ImageRenderer(ctx, assemble_image_pass(source, **kw))
    return [d for d in info.value.diagnostics if d.severity == "error"]


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture(params=sorted(ERRORS))
def bad(request):
    """(code, the column to expect): the same on every driver (Mesa reports it, the tool finds it on the others)."""
    return ERRORS[request.param]


@pytest.fixture(params=["300es", "330"])
def version(request):
    return request.param


def test_error_in_main_file(ctx, tmp_path, bad, version):
    code, col = bad
    main = write(tmp_path / "main.glsl", "// line 1\n\n" + code + "\n" + MAIN)
    first = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)[0]
    assert (first.path, first.line, first.column) == (str(main), 3, col)
    assert first.source_line == code


def test_error_in_included_file(ctx, tmp_path, bad, version):
    code, col = bad
    write(tmp_path / "inc.glsl", "// inc\n" + code + "\n")
    main = write(tmp_path / "main.glsl", '#include "inc.glsl"\n' + MAIN)
    first = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)[0]
    assert (Path(first.path).name, first.line, first.column) == ("inc.glsl", 2, col)


def test_error_in_nested_include(ctx, tmp_path, bad, version):
    code, col = bad
    write(tmp_path / "lib" / "deep.glsl", "\n\n\n" + code + "\n")
    write(tmp_path / "lib" / "mid.glsl", "float mid;\n#include \"deep.glsl\"\n")
    main = write(tmp_path / "main.glsl", '#include "lib/mid.glsl"\n' + MAIN)
    first = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)[0]
    assert (Path(first.path).name, first.line, first.column) == ("deep.glsl", 4, col)


def test_error_after_an_include(ctx, tmp_path, bad, version):
    code, col = bad
    write(tmp_path / "inc.glsl", "float a;\nfloat b;\nfloat c;\n")
    main = write(tmp_path / "main.glsl", '// top\n#include "inc.glsl"\n' + code + "\n" + MAIN)
    first = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)[0]
    assert (first.path, first.line, first.column) == (str(main), 3, col)


def test_error_in_common_code(ctx, bad):
    code, col = bad
    errs = compile_errors(ctx, ShaderSource(MAIN, "image.glsl"), common=ShaderSource("\n" + code + "\n", "common.glsl"))
    assert (errs[0].path, errs[0].line, errs[0].column) == ("common.glsl", 2, col)


def test_error_in_bundled_library_include_after_user_lines(ctx, tmp_path):
    """Semantic errors on lines after a bundled include keep the user's numbering."""
    main = write(tmp_path / "main.glsl", "#include <sdf.glsl>\n\n\nfloat d = sdSphere(vec3(0.0), 1);\n" + MAIN)
    first = compile_errors(ctx, ShaderSource.from_file(main))[0]
    assert (first.path, first.line) == (str(main), 4)


def test_missing_main_image_gets_its_own_message(ctx):
    errs = compile_errors(ctx, ShaderSource("void mainImg(out vec4 c, in vec2 p) { c = vec4(1.0); }\n", "x.glsl"))
    assert len(errs) == 1 and errs[0].path == "x.glsl" and errs[0].line is None
    assert "no function void mainImage(out vec4 fragColor, in vec2 fragCoord) found" in errs[0].message


def test_wrong_main_image_signature(ctx):
    errs = compile_errors(ctx, ShaderSource("void mainImage(out vec3 c, in vec2 p) { c = vec3(1.0); }\n", "x.glsl"))
    assert any("mainImage(out vec4 fragColor, in vec2 fragCoord)" in e.message for e in errs)


def test_user_defined_main_is_explained(ctx):
    errs = compile_errors(ctx, ShaderSource("void main() { }\n" + MAIN, "x.glsl"))
    assert any("defines main()" in e.message for e in errs), errs


def test_error_message_text_is_clickable(ctx, tmp_path):
    # A syntax error: a message every driver names the token of (an implicit int-to-float cast, say, is one
    # NVIDIA reports by line only, with nothing to find the column by).
    main = write(tmp_path / "s.glsl", "float x = 1.0 +;\n" + MAIN)
    with pytest.raises(ShaderCompileError) as info:
        ImageRenderer(ctx, assemble_image_pass(ShaderSource.from_file(main)))
    lines = str(info.value).splitlines()
    assert lines[0].startswith(f"{main}:1:16: error: ")
    assert lines[1] == "    float x = 1.0 +;" and lines[2] == "    " + " " * 15 + "^"
    assert lines[-1] == f"{main}: 1 error, shader not compiled"


@pytest.mark.parametrize("line, token", [
    ("        float broken = missing_name;", "missing_name"),
    ("\t\tfloat   broken  =  missing_name;", "missing_name"),
    ("    /* a comment */ float broken = /* x */ missing_name;", "missing_name"),
])
def test_columns_point_at_the_token_despite_indentation_and_comments(ctx, line, token):
    """Mesa counts columns after collapsing whitespace and comments; the caret must still hit the token."""
    code = "void mainImage(out vec4 c, in vec2 p) {\n" + line + "\n    c = vec4(broken);\n}\n"
    first = compile_errors(ctx, ShaderSource(code, "x.glsl"))[0]
    assert first.line == 2 and first.column == line.index(token) + 1


def test_column_of_a_line_inside_a_multiline_comment_end(ctx):
    code = "/* starts here\n   ends here */   float x = y;\n" + MAIN
    first = compile_errors(ctx, ShaderSource(code, "x.glsl"))[0]
    assert first.line == 2 and first.column == code.splitlines()[1].index("y;") + 1
