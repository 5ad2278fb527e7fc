"""Preprocessor errors, and the errors whose driver line is not the place, compiled for real on Mesa: each family at
the user's file, line and column, the way `file:line:col: error:` and a caret print it, in the main file, an
include and Common, under both GLSL versions; the same place in a live window's `--events` and its terminal;
and NVIDIA's logs of the same families (captured on its driver, tests/logs/nvidia_preprocessor.txt) mapped to the
line Mesa reports.

Mesa's preprocessor (glcpp) counts columns in the line as written, not in the collapsed line its compiler counts
in; a comment or an `#if` left open, a macro call without its `)` and code that ends inside a declaration are
reported past or away from their place, and found in the user's lines (source/log_places.py).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from shadertoy_local import ImageRenderer, ShaderCompileError, ShaderSource, assemble_image_pass
from shadertoy_local.testing.windows import LiveProcess, save_in_place

MAIN = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }\n"

# name: (the code before MAIN, (line, column, words of the message) of the one error expected).
FAMILIES = {
    "stray directive": ("// 1\n\n  #foo\n", (3, 3, "Illegal non-directive after #")),
    "#error": ("// 1\n#error not ready: set X\n", (2, 1, "#error not ready: set X")),
    "indented #error": ("\t #  error bad\n", (1, 3, "#error bad")),
    "unterminated #if": ("// 1\n#if 1\nfloat x;\n", (2, 1, "Unterminated #if")),
    "unterminated #ifdef inside an #if": ("#if 1\n  #ifdef X\nfloat a;\n", (2, 3, "Unterminated #if")),
    "unterminated #if around a closed #ifdef": ("#if 1\n  #ifdef X\nfloat a;\n  #endif\n", (1, 1, "Unterminated #if")),
    "unterminated #if with a comment": ("  #if 1 // open\n", (1, 3, "Unterminated #if")),
    "#else without #if": ("// 1\n\n#else\n", (3, 1, "#else without #if")),
    "#endif without #if": ("// 1\n\n#endif\n", (3, 1, "#endif without #if")),
    "#elif after #else": ("#if 0\n#else\n#elif 1\n#endif\n", (3, 1, "#elif after #else")),
    "too few macro arguments": ("#define F(a, b) (a + b)\nfloat x = F(1.0);\n",
                                (2, 11, "macro F invoked with 1 arguments (expected 2)")),
    "too many macro arguments": ("#define F(a) (a)\n\n   float x = F(1.0, 2.0);\n",
                                 (3, 14, "macro F invoked with 2 arguments (expected 1)")),
    "too many over two lines, after a tab": ("#define F(a,b) (a+b)\n\tfloat x = 1.0 + F(1.0,\n  2.0, 3.0);\n",
                                             (2, 18, "macro F invoked with 3 arguments (expected 2)")),
    "macro call without its )": ("#define F(a) (a)\nfloat x = F(1.0;\n",
                                 (2, 11, "unterminated call of macro F: its ')' is missing")),
    "macro redefinition": ("#define A 1\n#define A 2\n", (2, 9, "Redefinition of macro A")),
    "reserved macro name": ("#define GL_FOO 1\n", (1, 9, 'Macro names starting with "GL_" are reserved.')),
    "#undef of a built-in": ("#undef __LINE__\n", (1, 1, "Built-in (pre-defined) names cannot be undefined.")),
    "#define of a number": ("#define 1X 2\n", (1, 9, "#define followed by a non-identifier: 1X")),
    "#if with no expression": ("// 1\n#if\n#endif\n", (2, 1, "#if with no expression")),
    "#if with a bad expression": ("// 1\n#if 1 +\n#endif\n", (2, 8, "syntax error, unexpected NEWLINE")),
    "#line without a number": ("// 1\n#line x\n", (2, 8, "expecting INTEGER")),
    "#line renumbers what follows": ("#line 10\nfloat y = nope;\n", (2, 11, "`nope' undeclared")),
    "#line through a macro": ("#define L 20\n#line L\n\nfloat y = nope;\n", (4, 11, "`nope' undeclared")),
    "#line N S, then a directive error": ("#line 10 5\n\n#foo\n", (3, 1, "Illegal non-directive after #")),
    "#version after the first line": ("float a;\n#version 300 es\n", (2, 1, "#version must appear on the first line")),
    "token pasting": ("#define P(a) ## a\n", (1, 14, "Token pasting (##) is illegal in GLES")),
    "directive after a comment's end": ("/* a\nb */ #foo\n", (2, 6, "Illegal non-directive after #")),
}
# GLSL ES rules: desktop GLSL 3.30 takes these.
ES_ONLY = {"#undef of a built-in", "token pasting"}
# Errors at the end of the file: MAIN comes first, so the text runs into the host's main().
AT_THE_END = {
    "unterminated comment": (MAIN + "float a;\n/* never\nclosed\n", (3, 1, "Unterminated comment")),
    "a statement without its end": (MAIN + "float z = \n", (2, 10, "the file ends inside a declaration")),
    "a function without its }": ("void mainImage(out vec4 c, in vec2 p) {\n  c = vec4(1.0);\n",
                                 (2, 17, "the file ends inside a declaration or a function: a '}' or ';' is missing")),
}


# What one driver refuses and another takes: Mesa refuses both, NVIDIA takes `##` under 300 es (its log in
# tests/logs/nvidia_preprocessor.txt, "paste") and a `GL_` macro name under 330. Where a driver takes it there is
# no error to place: the test asks the driver, and skips saying so.
DRIVERS_DIFFER = {("token pasting", "300es"), ("reserved macro name", "330")}


def skip_where_the_driver_takes_it(ctx, source: ShaderSource, **kw) -> None:
    try:
        renderer = ImageRenderer(ctx, assemble_image_pass(source, **kw))
    except ShaderCompileError:
        return
    renderer.release()
    pytest.skip(f"{ctx.info['GL_RENDERER']} compiles this (Mesa refuses it): no error to place")


def compile_errors(ctx, source: ShaderSource, **kw) -> tuple[list, str]:
    with pytest.raises(ShaderCompileError) as info:
        ImageRenderer(ctx, assemble_image_pass(source, **kw))
    return [d for d in info.value.diagnostics if d.severity == "error"], str(info.value)


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def on_mesa(ctx) -> bool:
    """Whether the context is Mesa's, whose words and columns the expectations quote (NVIDIA words its messages
    itself and prints no column: there the file and line are asserted, and that the tool found a column)."""
    return "Mesa" in ctx.info["GL_VERSION"]


def expect_first(ctx, errors: list, path: str, where: tuple[int, int, str]) -> None:
    """The first error is at `where` in `path`, and every one is in a user's file (none raw, none the host's)."""
    line, column, words = where
    assert errors and all(e.path == path and e.line is not None for e in errors), errors
    d = errors[0]
    assert (d.path, d.line) == (path, line), d
    if on_mesa(ctx):
        assert d.column == column and words in d.message, d
    else:
        assert d.column is not None and d.message, d


@pytest.fixture(params=["300es", "330"])
def version(request):
    return request.param


@pytest.mark.parametrize("name, version", [(name, version) for name in sorted(FAMILIES) for version in ("300es", "330")
                                           if version == "300es" or name not in ES_ONLY])
def test_each_family_in_the_main_file(ctx, tmp_path, name, version):
    code, where = FAMILIES[name]
    main = write(tmp_path / "pp.glsl", code + MAIN)
    if (name, version) in DRIVERS_DIFFER and not on_mesa(ctx):
        skip_where_the_driver_takes_it(ctx, ShaderSource.from_file(main), glsl_version=version)
    errors, text = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)
    expect_first(ctx, errors, str(main), where)
    # The printed form: clickable, the line as written, the caret under the column (tabs kept).
    line, column = where[0], errors[0].column
    source = code.splitlines()[line - 1]
    pad = "".join(ch if ch == "\t" else " " for ch in source[:column - 1])
    assert text.splitlines()[:3] == [f"{main}:{line}:{column}: error: {errors[0].message}", "    " + source,
                                     "    " + pad + "^"]


@pytest.mark.parametrize("name", sorted(AT_THE_END))
def test_errors_at_the_end_of_the_file(ctx, tmp_path, name, version):
    code, where = AT_THE_END[name]
    main = write(tmp_path / "end.glsl", code)
    errors, _ = compile_errors(ctx, ShaderSource.from_file(main), glsl_version=version)
    expect_first(ctx, errors, str(main), where)


@pytest.mark.parametrize("name", ["stray directive", "unterminated #if", "too many macro arguments",
                                  "macro call without its )", "#line renumbers what follows", "macro redefinition"])
def test_a_family_inside_an_include_names_the_include(ctx, tmp_path, name):
    code, (line, column, words) = FAMILIES[name]
    write(tmp_path / "lib" / "inc.glsl", "// two lines\n// above\n" + code)
    main = write(tmp_path / "main.glsl", '// top\n#include "lib/inc.glsl"\nfloat after;\n' + MAIN)
    errors, text = compile_errors(ctx, ShaderSource.from_file(main))
    expect_first(ctx, errors, str(tmp_path / "lib" / "inc.glsl"), (line + 2, column, words))
    assert text.startswith(f"{tmp_path / 'lib' / 'inc.glsl'}:{line + 2}:{errors[0].column}: error: ")


def test_an_include_left_open_at_the_end_is_named_at_its_end(ctx, tmp_path):
    inc = write(tmp_path / "inc.glsl", "float f(float x) {\n    return x;\n\n")
    main = write(tmp_path / "main.glsl", MAIN + '#include "inc.glsl"\n')
    errors, _ = compile_errors(ctx, ShaderSource.from_file(main))
    expect_first(ctx, errors, str(inc), (2, 14, "the file ends inside a declaration or a function"))


def test_a_macro_that_breaks_the_host_main_is_not_blamed_on_the_files_end(ctx):
    errors, _ = compile_errors(ctx, ShaderSource("#define color 1.0\n" + MAIN, "x.glsl"))
    assert len(errors) == 1 and errors[0].line is None and "no function void mainImage" in errors[0].message


def test_an_unterminated_comment_in_an_include_is_found_there(ctx, tmp_path):
    write(tmp_path / "inc.glsl", "float a;\n  /* runs on\n")
    main = write(tmp_path / "main.glsl", '#include "inc.glsl"\n' + MAIN + "float b;\n" * 30)
    errors, _ = compile_errors(ctx, ShaderSource.from_file(main))
    expect_first(ctx, errors, str(tmp_path / "inc.glsl"), (2, 3, "Unterminated comment"))


def test_preprocessor_errors_in_common_code(ctx):
    for code, (line, column, words) in (FAMILIES["stray directive"], FAMILIES["unterminated #if"],
                                         FAMILIES["too few macro arguments"]):
        errors, _ = compile_errors(ctx, ShaderSource(MAIN, "image.glsl"), common=ShaderSource(code, "common.glsl"))
        expect_first(ctx, errors, "common.glsl", (line, column, words))


def test_two_directive_errors_and_the_line_after_an_include(ctx, tmp_path):
    write(tmp_path / "inc.glsl", "float i;\n")
    main = write(tmp_path / "main.glsl", '#foo\n#include "inc.glsl"\n   #bar baz\n' + MAIN)
    errors, _ = compile_errors(ctx, ShaderSource.from_file(main))
    assert [(d.path, d.line, d.column) for d in errors] == [(str(main), 1, 1), (str(main), 3, 4)]


def test_preprocessor_errors_reach_events_and_the_terminal_mapped(xvfb, tmp_path):
    """A live window: the error event carries the include's file, line and column; stderr prints it clickable."""
    inc = write(tmp_path / "inc.glsl", "// fine\n")
    shader = write(tmp_path / "pp.glsl", '#include "inc.glsl"\n' + MAIN)
    proc = LiveProcess(xvfb, shader, "--size", "48x27", "--fps", "30", cwd=tmp_path)
    try:
        proc.wait_for(lambda e: e["event"] == "reloaded")
        for text, (line, column, words) in (("// fine\n\n  #foo\n", (3, 3, "Illegal non-directive after #")),
                                             ("#define F(a) (a)\nfloat x = F(1.0;\n",
                                              (2, 11, "unterminated call of macro F"))):
            mark = proc.mark()
            save_in_place(inc, text)
            event = proc.wait_for(lambda e: e["event"] == "error", since=mark)
            (d,) = event["diagnostics"]
            # an include is named as the user reads (and clicks) it: relative to the working directory
            assert (d["file"], d["line"], d["column"], d["severity"]) == ("inc.glsl", line, column, "error"), event
            assert words in d["message"] and "300" not in d["message"], event
            printed = f"inc.glsl:{line}:{column}: error: "
            proc.wait_for(lambda e, p=printed: any(p in s for s in proc.stderr), timeout=5)
        mark = proc.mark()
        save_in_place(inc, "// fine\n")
        proc.wait_for(lambda e: e["event"] == "reloaded", since=mark)
    finally:
        assert proc.stop() == 0, "".join(proc.stderr)
    assert "Traceback" not in "".join(proc.stderr)


# The shaders of tests/logs/nvidia_preprocessor.txt, as they were compiled on NVIDIA (with INCLUDES beside them),
# and where the first error goes: (file, line, column, words of the message).
NVIDIA_CASES = {
    "stray": ("// 1\n\n  #foo\n" + MAIN, ("main.glsl", 3, 3, "Unknown pre-processor directive #foo")),
    "error": ("// 1\n#error not ready: set X\n" + MAIN, ("main.glsl", 2, 1, "not ready: set X")),
    "if": ("// 1\n#if 1\nfloat x;\n" + MAIN, ("main.glsl", 2, 1, "unmatched #if")),
    "ifdef_include": ('#include "inc_if.glsl"\n' + MAIN, ("inc_if.glsl", 2, 1, "unmatched #if")),
    "else": ("// 1\n\n#else\n" + MAIN, ("main.glsl", 3, 1, "unmatched #else")),
    "endif": ("// 1\n\n#endif\n" + MAIN, ("main.glsl", 3, 1, "unmatched #endif")),
    "elif": ("#if 0\n#else\n#elif 1\n#endif\n" + MAIN, ("main.glsl", 3, 1, "#elif cannot follow #else")),
    "args_few": ("#define F(a, b) (a + b)\nfloat x = F(1.0);\n" + MAIN,
                 ("main.glsl", 2, 11, "Not enough arguments to macro F")),
    "args_many": ("#define F(a) (a)\n\n   float x = F(1.0, 2.0);\n" + MAIN,
                  ("main.glsl", 3, 14, "Too many arguments to macro F")),
    "redefine": ("#define A 1\n#define A 2\n" + MAIN, ("main.glsl", 2, 9, "Macro A redefined")),
    "reserved": ("#define GL_FOO 1\n" + MAIN, ("main.glsl", 1, 9, "macros prefixed with 'GL_' are reserved")),
    "undef": ("#undef __LINE__\n" + MAIN, ("main.glsl", 1, 1, "cannot undef predefined macro")),
    "line_bad": ("// 1\n#line x\n" + MAIN, ("main.glsl", 2, 1, "#line line number invalid")),
    "line_ok": ("#line 10\nfloat y = nope;\n" + MAIN, ("main.glsl", 2, 11, 'undefined variable "nope"')),
    "if_empty": ("// 1\n#if\n#endif\n" + MAIN, ("main.glsl", 2, 1, "Syntax error in #if")),
    "if_expr": ("// 1\n#if 1 +\n#endif\n" + MAIN, ("main.glsl", 2, 1, "Syntax error in #if")),
    "version": ("float a;\n#version 300 es\n" + MAIN, ("main.glsl", 2, 1, "version directive must be first")),
    "comment_eof": (MAIN + "/* never closed\n", ("main.glsl", 2, 1, "EOF inside comment")),
    "brace_eof": ("void mainImage(out vec4 c, in vec2 p) {\n  c = vec4(1.0);\n",
                  ("main.glsl", 2, 17, "the file ends inside a declaration or a function")),
    "include_stray": ('#include "inc.glsl"\n' + MAIN, ("inc.glsl", 3, 3, "Unknown pre-processor directive #bogus")),
    "define_name": ("#define 1X 2\n" + MAIN, ("main.glsl", 1, 1, "floating point constant must have exponent")),
    "paste": ("#define P(a) ## a\n" + MAIN, None),   # NVIDIA takes ## (desktop GLSL's rule)
    "extension": ("#extension GL_FOO_bar : require\n" + MAIN, ("main.glsl", 1, 1, "#extension directive must")),
    "call_open": ("#define F(a) (a)\nfloat x = F(1.0;\n" + MAIN,
                  ("main.glsl", 2, 11, "unterminated call of macro F: its ')' is missing")),
    "line_macro": ("#define L 20\n#line L\nfloat y = nope;\n" + MAIN, ("main.glsl", 3, 11, 'undefined variable')),
    "char": ("float a = 1.0 $ 2.0;\n" + MAIN, ("main.glsl", 1, None, "unexpected $undefined")),
    "ifdef_empty": ("#ifdef\n#endif\n" + MAIN, ("main.glsl", 1, 1, "Syntax error in #ifdef")),
    "extra": ("#ifdef A B\n#endif\n" + MAIN, ("main.glsl", 1, 1, "Syntax error in #ifdef")),
}
INCLUDES = {"inc.glsl": "// inc\n\n  #bogus here\n", "inc_if.glsl": "// inc\n#ifdef Z\nfloat b;\n"}


def nvidia_logs() -> dict[str, str]:
    """tests/logs/nvidia_preprocessor.txt: {case: the driver's log}."""
    logs: dict[str, str] = {}
    for line in (Path(__file__).parent / "logs" / "nvidia_preprocessor.txt").read_text().splitlines():
        if line.startswith("## "):
            name = line[3:]
            logs[name] = ""
        elif not line.startswith("# "):
            logs[name] += line + "\n"
    return logs


def assembled_case(tmp_path: Path, name: str):
    for file, text in INCLUDES.items():
        write(tmp_path / file, text)
    return assemble_image_pass(ShaderSource.from_file(write(tmp_path / "main.glsl", NVIDIA_CASES[name][0])))


def test_the_nvidia_capture_holds_every_case():
    assert sorted(nvidia_logs()) == sorted(NVIDIA_CASES)


@pytest.mark.parametrize("name", sorted(n for n, (_, where) in NVIDIA_CASES.items() if where is not None))
def test_nvidia_logs_map_to_the_users_place(tmp_path, name):
    """The logs NVIDIA's driver wrote for these shaders (no column in them): each first error at the user's line,
    the column of the token the message names, else of the directive's `#`."""
    from shadertoy_local.source.diagnostics import explain_host_errors, map_diagnostics, parse_log

    source = assembled_case(tmp_path, name)
    diags = explain_host_errors(map_diagnostics(parse_log(nvidia_logs()[name]), source.line_map), source.line_map,
                                source.main_path)
    file, line, column, words = NVIDIA_CASES[name][1]
    first = diags[0]
    assert (Path(first.path or "").name, first.line, first.column) == (file, line, column), diags
    assert words in first.message and all(d.path is not None for d in diags), diags


def test_nvidia_names_an_unknown_extension_one_line_late_and_it_maps_to_the_directive(tmp_path):
    """NVIDIA's C0202 comes on the line after the `#extension` (its log above: 300002 for the directive at
    300001), past the end of a file whose last line it is: it maps to the directive and its `#`."""
    from shadertoy_local.source.diagnostics import map_diagnostics, parse_log

    source = assembled_case(tmp_path, "extension")
    diags = map_diagnostics(parse_log(nvidia_logs()["extension"]), source.line_map)
    assert [(Path(d.path or "").name, d.line, d.column) for d in diags] == [("main.glsl", 1, 1)] * 2, diags
    assert "extension FOO_bar not supported" in diags[1].message and "past the end" not in diags[1].message
    write(tmp_path / "ext.glsl", "// extensions\n\n   #extension GL_FOO_bar : require\n")
    source = assemble_image_pass(ShaderSource.from_file(write(tmp_path / "main.glsl", '#include "ext.glsl"\n' + MAIN)))
    ext_line = source.line_map.first_line(str(tmp_path / "ext.glsl")) + 3   # the line after the directive
    diags = map_diagnostics(parse_log(f"0({ext_line}) : error C0202: extension FOO_bar not supported\n"),
                            source.line_map)
    assert [(Path(d.path or "").name, d.line, d.column) for d in diags] == [("ext.glsl", 3, 4)], diags


# NVIDIA's first error for these FAMILIES as its driver reported it (message, the reported line of pp.glsl), and
# where it maps to: the same (line, column) as Mesa's.
NVIDIA_REPORTS = {
    "directive after a comment's end": ("C0104: Unknown pre-processor directive #foo", 2),
    "unterminated #ifdef inside an #if": ("C7102: unmatched #if", 1),   # NVIDIA names the outer #if
}


@pytest.mark.parametrize("name", sorted(NVIDIA_REPORTS))
def test_nvidia_reports_map_where_mesas_do(tmp_path, name):
    from shadertoy_local.source.diagnostics import map_diagnostics, parse_log

    code, (line, column, _) = FAMILIES[name]
    main = write(tmp_path / "pp.glsl", code + MAIN)
    source = assemble_image_pass(ShaderSource.from_file(main))
    message, reported = NVIDIA_REPORTS[name]
    log = f"0({source.line_map.first_line(str(main)) + reported - 1}) : error {message}\n"
    diags = map_diagnostics(parse_log(log), source.line_map)
    assert [(d.path, d.line, d.column) for d in diags] == [(str(main), line, column)], diags


def test_nvidia_and_mesa_put_every_family_on_the_same_line(ctx, tmp_path):
    """The same shaders compiled here on Mesa: the first error lands on the same file and line as NVIDIA's log
    maps to, and on the same column where both drivers point at the same thing (a named token, a directive)."""
    mesa_columns_differ = {"line_bad", "if_expr", "define_name", "extension", "char", "ifdef_empty", "extra"}
    for name, (_, where) in sorted(NVIDIA_CASES.items()):
        source = assembled_case(tmp_path, name)
        if where is None:
            continue
        with pytest.raises(ShaderCompileError) as info:
            ImageRenderer(ctx, source)
        first = next(d for d in info.value.diagnostics if d.severity == "error")
        file, line, column, _ = where
        assert (Path(first.path or "").name, first.line) == (file, line), (name, first)
        assert name in mesa_columns_differ or first.column == column, (name, first)
