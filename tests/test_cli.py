"""The command line as a real subprocess: every exit-code path, and the messages users see."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shadertoy_local.cli import main, parse_date

SHADER = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5, 1.0); }\n"


def run_cli(*args: str, cwd: Path | None = None, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *args], capture_output=True, text=True,
                          cwd=cwd, env={**os.environ, **(env or {})}, timeout=120)


def assert_clean_failure(proc: subprocess.CompletedProcess, code: int, *needles: str) -> None:
    __tracebackhide__ = True
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    for needle in needles:
        assert needle in proc.stderr, proc.stderr


@pytest.fixture
def shader(tmp_path) -> Path:
    p = tmp_path / "grad.glsl"
    p.write_text(SHADER)
    return p


def test_console_script_renders_png(tmp_path, shader):
    script = Path(sys.executable).parent / "shadertoy-local"
    out = tmp_path / "out.png"
    proc = subprocess.run([str(script), "render", str(shader), "-o", str(out), "--size", "32x16"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    img = Image.open(out)
    assert img.size == (32, 16) and img.mode == "RGB"
    px = np.asarray(img)
    assert px[0, 0, 1] > px[-1, 0, 1], "row 0 of the PNG is the top (largest fragCoord.y)"


def test_render_npy_is_float32_unclamped_top_row_first(tmp_path):
    shader = tmp_path / "big.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(p.y * 10.0, -1.0, iTime, 0.0); }\n")
    out = tmp_path / "out.npy"
    proc = run_cli("render", str(shader), "-o", str(out), "--size", "4x3", "--frame", "30", "--fps", "30")
    assert proc.returncode == 0, proc.stderr
    arr = np.load(out)
    assert arr.dtype == np.float32 and arr.shape == (3, 4, 4)
    np.testing.assert_array_equal(arr[:, 0, 0], [25.0, 15.0, 5.0])
    assert (arr[..., 1] == -1.0).all() and (arr[..., 2] == 1.0).all() and (arr[..., 3] == 1.0).all()


def test_render_passes_mouse_date_time_and_fps(tmp_path):
    shader = tmp_path / "u.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) {\n"
                      "  c = p.x < 1.0 ? vec4(iMouse.xyz, 0.0) : p.x < 2.0 ? vec4(iDate.xyz, 0.0)\n"
                      "    : vec4(iDate.w, iTime, iTimeDelta * 1000.0, 0.0); c.w = iFrameRate; }\n")
    out = tmp_path / "u.npy"
    proc = run_cli("render", str(shader), "-o", str(out), "--size", "3x1", "--mouse", "1,2,-3,-4",
                   "--date", "2024-01-15T01:00:00.5", "--time", "2.5", "--fps", "50")
    assert proc.returncode == 0, proc.stderr
    px = np.load(out)[0]
    np.testing.assert_array_equal(px[0, :3], [1, 2, -3])
    np.testing.assert_array_equal(px[1, :3], [2024, 0, 15])
    np.testing.assert_allclose(px[2, :3], [3600.5, 2.5, 20.0], rtol=1e-6)


def test_compile_error_exit_1_with_located_diagnostic(tmp_path, session_ctx):
    bad = tmp_path / "bad.glsl"
    bad.write_text("// comment\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(undefined_name); }\n")
    proc = run_cli("render", str(bad), "-o", str(tmp_path / "x.png"))
    # Mesa reports the column; on NVIDIA and ANGLE the tool finds it from the name the message gives.
    assert_clean_failure(proc, 1, f"{bad}:2:50", "undefined_name", "void mainImage(out vec4 c", "^")
    assert not (tmp_path / "x.png").exists()


def test_missing_include_exit_1(tmp_path):
    bad = tmp_path / "inc.glsl"
    bad.write_text('#include "nope.glsl"\n' + SHADER)
    assert_clean_failure(run_cli("render", str(bad), "-o", str(tmp_path / "x.png")), 1,
                         f"{bad}:1:1: error: cannot find include file 'nope.glsl'")


def test_include_dir_option(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "shade.glsl").write_text("vec4 shade() { return vec4(0.25); }\n")
    s = tmp_path / "s.glsl"
    s.write_text("#include <shade.glsl>\nvoid mainImage(out vec4 c, in vec2 p) { c = shade(); }\n")
    out = tmp_path / "s.npy"
    proc = run_cli("render", str(s), "-o", str(out), "-I", str(tmp_path / "lib"), "--size", "2x2")
    assert proc.returncode == 0, proc.stderr
    assert (np.load(out)[..., 0] == 0.25).all()


def test_glsl_version_330_accepts_implicit_conversion(tmp_path):
    s = tmp_path / "s.glsl"
    s.write_text("void mainImage(out vec4 c, in vec2 p) { float x = 1; c = vec4(x); }\n")
    assert run_cli("render", str(s), "-o", str(tmp_path / "a.png"), "--size", "2x2").returncode == 1
    proc = run_cli("render", str(s), "-o", str(tmp_path / "b.png"), "--size", "2x2", "--glsl-version", "330")
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("args, needle", [
    (["--size", "0x0"], "size must be at least 1x1"),
    (["--size", "640by360"], "expected WxH, e.g. 1920x1080"),
    (["--mouse", "1,2"], "expected 4 comma-separated numbers"),
    (["--date", "yesterday"], "expected an ISO date-time"),
    (["--date", "2024-13-01"], "bad date"),
    (["--date", "2024,12,1,0"], "month is 0-11"),
    (["--time", "nan"], "expected a number"),
    (["--fps", "0"], "expected a number > 0"),
    (["--frame", "-1"], "expected a whole number"),
    (["--glsl-version", "450"], "invalid choice"),
    (["-I", "/no/such/dir"], "include folder"),
    (["-D", "9LIVES=1"], "not a usable macro name"),
    (["-D", "GL_ES=1"], "not a usable macro name"),
    (["--time-wrap", "0"], "expected a number > 0"),
])
def test_bad_options_exit_2(tmp_path, shader, args, needle):
    proc = run_cli("render", str(shader), "-o", str(tmp_path / "x.png"), *args)
    assert_clean_failure(proc, 2, needle)
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def test_size_above_the_gl_maximum_exit_2(tmp_path, shader, session_ctx):
    from shadertoy_local.gl.program import size_limit

    too_big = f"{size_limit(session_ctx) + 1}x8"
    proc = run_cli("render", str(shader), "-o", str(tmp_path / "x.png"), "--size", too_big)
    assert_clean_failure(proc, 2, "larger than this GL allows")


def test_bad_input_files_exit_2(tmp_path):
    (tmp_path / "empty.glsl").write_text("  \n")
    (tmp_path / "bin.glsl").write_bytes(b"\x7fELF\x00\x00")
    (tmp_path / "latin1.glsl").write_bytes(b"// caf\xe9\n" + SHADER.encode())
    (tmp_path / "adir").mkdir()
    cases = {
        "missing.glsl": "no such file",
        "adir": "folder has no shadertoy.toml",
        "empty.glsl": "file is empty",
        "bin.glsl": "binary file",
        "latin1.glsl": "latin1.glsl:1: not UTF-8 text",
    }
    for name, needle in cases.items():
        proc = run_cli("render", str(tmp_path / name), "-o", str(tmp_path / "x.png"))
        assert_clean_failure(proc, 2, str(tmp_path / name), needle)


@pytest.mark.parametrize("out, needle", [
    ("no/such/folder/x.png", "does not exist: create it first"),
    ("x.jpg", "unknown output type '.jpg'"),
    ("adir", "unknown output type"),
    ("/proc/x.png", "is not writable"),
])
def test_bad_output_paths_exit_2(tmp_path, shader, out, needle):
    (tmp_path / "adir").mkdir(exist_ok=True)
    proc = run_cli("render", str(shader), "-o", out, cwd=tmp_path)
    assert_clean_failure(proc, 2, needle)


def test_output_that_is_a_directory(tmp_path, shader):
    (tmp_path / "d.png").mkdir()
    assert_clean_failure(run_cli("render", str(shader), "-o", "d.png", cwd=tmp_path), 2, "is a directory")


def test_missing_output_option_is_usage_error(shader):
    assert_clean_failure(run_cli("render", str(shader)), 2, "-o/--output")


def test_context_failure_is_one_clear_message(tmp_path, shader):
    proc = run_cli("render", str(shader), "-o", str(tmp_path / "x.png"),
                   env={"__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "none.json"),
                        "SHADERTOY_LOCAL_HEADLESS_BACKEND": "egl"})  # no hidden-window fallback on a display
    assert_clean_failure(proc, 2, "no headless OpenGL 3.3 context", "libegl1")


def test_info_lists_the_context():
    proc = run_cli("info")
    assert proc.returncode == 0, proc.stderr
    for key in ("vendor:", "renderer:", "version:", "GLSL (auto):", "ES3 compatibility:", "float64",
                "timer queries:", "max texture size:"):
        assert key in proc.stdout


def test_main_in_process_returns_codes(tmp_path, shader, capsys):
    assert main(["render", str(shader), "-o", str(tmp_path / "a.png"), "--size", "8x8"]) == 0
    assert main(["render", str(tmp_path / "missing.glsl"), "-o", str(tmp_path / "a.png")]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["render", str(shader), "-o", "a.png", "--size", "x"])
    assert info.value.code == 2


def test_parse_date_forms():
    assert parse_date("2024-01-15T01:00:00.5") == (2024.0, 0.0, 15.0, 3600.5)
    assert parse_date("2024-12-31") == (2024.0, 11.0, 31.0, 0.0)
    assert parse_date("2024,0,15,3600.5") == (2024.0, 0.0, 15.0, 3600.5)


def test_defines_and_time_wrap_reach_the_shader(tmp_path):
    """-D sets a macro before the shader's code; --time-wrap uploads iTime modulo the period, computed in double."""
    shader = tmp_path / "d.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(float(LEVEL), iTime, FLAG, 1.0); }\n")
    out = tmp_path / "d.npy"
    proc = run_cli("render", str(shader), "-o", str(out), "--size", "2x2", "-D", "LEVEL=3", "-D", "FLAG",
                   "--time", "86400.13", "--time-wrap", "6.283185307179586")
    assert proc.returncode == 0, proc.stderr
    px = np.load(out)[0, 0]
    assert px[0] == 3.0 and px[2] == 1.0
    assert px[1] == pytest.approx(86400.13 % 6.283185307179586, abs=1e-6)  # float32 of 86400.13 alone is 86400.13281


def test_a_reader_that_stops_early_gets_no_traceback():
    """`shadertoy-local info | head -1`: the pipe closes before the output is written; one quiet exit, no traceback."""
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", "info"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()   # as head does once it has its lines
    with proc.stderr:
        err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 1, err
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
