"""Inputs that once ended in a traceback get one clear line and exit 2, and answers that once
lied (compare, scene files, bench, accuracy, float32 limits) tell the truth.

Most command-line cases run in-process through cli.main (fast); a few run as a real subprocess to prove the exit
code and that no traceback reaches the user."""

from __future__ import annotations

import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import shadertoy_local as st
from shadertoy_local.cli import main
from shadertoy_local.errors import ProjectError, UsageError, UsageTypeError
from shadertoy_local.measure.bench import BenchResult, format_table
from shadertoy_local.output.comparison import compare, load_image
from shadertoy_local.scene import compile_scene, load_scene

SHADER = "void mainImage(out vec4 c, in vec2 p) { c = vec4(float(iFrame), iTime, iMouse.x, 1.0); }\n"
SCENE = """name = "t"
[camera]
position = [0.0, 1.0, -6.0]
focal_length = 2.0
[march]
max_steps = 50
[[objects]]
shape = "sphere"
args = [1.0]
"""


def run_main(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """cli.main in-process; argparse errors exit through SystemExit, which is the exit code too."""
    try:
        code = main(args)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line(code: int, err: str, *needles: str) -> None:
    __tracebackhide__ = True
    assert code == 2, (code, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *args], capture_output=True, text=True,
                          timeout=120)


@pytest.fixture
def shader(tmp_path: Path) -> Path:
    p = tmp_path / "s.glsl"
    p.write_text(SHADER)
    return p


def write_scene(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def deep_json(tmp_path: Path) -> Path:
    p = tmp_path / "deep.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    return p


def png_header_only(path: Path, width: int, height: int) -> Path:
    """A PNG signature and IHDR claiming width x height: enough for the size check, no pixel data needed."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = struct.pack(">I", len(ihdr)) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk)
    return path


def bmp_header_only(path: Path, width: int, height: int) -> Path:
    """A 24-bit BMP header claiming width x height (Pillow's own decompression-bomb check refuses it)."""
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, 0, 2835, 2835, 0, 0)
    path.write_bytes(b"BM" + struct.pack("<IHHI", 14 + 40, 0, 0, 14 + 40) + info)
    return path


# ---- one clear line instead of a traceback --------------------------------------------------------------------------

@pytest.mark.parametrize(("args", "needle"), [
    (["--frame", "2147483648"], "argument --frame: expected a whole number >= 0 and <= 2147483647"),
    (["--fps", "1e-320"], "argument --fps: expected a frame rate whose 1/fps float32 can hold"),
    (["--time", "1e300"], "argument --time: expected a number float32 can hold (finite, |x| <= 3.4e38)"),
    (["--time", "-1e39"], "argument --time: expected a number float32 can hold"),
    (["--mouse", "1e39,0,0,0"], "argument --mouse: expected 4 numbers float32 can hold"),
    (["--size", "-5x10"], "argument --size: size must be at least 1x1, got '-5x10'"),
    (["--size", "-5"], "argument --size: expected WxH"),
])
def test_render_option_values_are_refused_for_what_they_are(shader, tmp_path, capsys, args, needle):
    code, _, err = run_main(["render", str(shader), "-o", str(tmp_path / "o.png"), "--size", "1x1", *args], capsys)
    assert_one_line(code, err, needle)
    assert "expected one argument" not in err
    assert not (tmp_path / "o.png").exists()


def test_frame_over_int32_via_a_large_time_is_named(shader, tmp_path, capsys):
    # iTime = frame / fps beyond float32: the message says which values and what to change
    code, _, err = run_main(["render", str(shader), "-o", str(tmp_path / "o.png"), "--size", "1x1",
                             "--frame", "2000000000", "--fps", "1e-30"], capsys)
    assert_one_line(code, err, "iTime = frame / fps", "beyond float32")


def test_negative_values_that_start_like_options_are_values(shader, tmp_path, capsys):
    out = tmp_path / "o.npy"
    code, _, err = run_main(["render", str(shader), "-o", str(out), "--size", "1x1", "--time", "-1e30",
                             "--mouse", "-2.5,0,0,0", "--frame", "2147483647"], capsys)
    assert code == 0, err
    px = np.load(out)[0, 0]
    assert px[0] == np.float32(2147483647) and px[1] == np.float32(-1e30) and px[2] == -2.5


@pytest.mark.parametrize("command", [["render", "DEEP", "-o", "OUT/o.png"], ["bench", "DEEP", "--size", "8x8"],
                                     ["scene", "compile", "DEEP"]])
def test_json_nested_100000_deep(tmp_path, capsys, command):
    path = deep_json(tmp_path)
    args = [str(path) if a == "DEEP" else a.replace("OUT", str(tmp_path)) for a in command]
    code, _, err = run_main(args, capsys)
    assert_one_line(code, err, "deep.json", "nested too deeply")


def test_scene_toml_nested_3000_deep(tmp_path, capsys):
    path = write_scene(tmp_path, SCENE + "extra = " + "[" * 3000 + "]" * 3000 + "\n")
    code, _, err = run_main(["scene", "compile", str(path)], capsys)
    assert_one_line(code, err, "scene.toml: TOML nested too deeply to be a scene file")
    code, _, err = run_main(["render", str(path), "-o", str(tmp_path / "o.png")], capsys)
    assert_one_line(code, err, "nested too deeply")


def test_manifest_toml_nested_3000_deep(tmp_path, capsys):
    (tmp_path / "s.glsl").write_text(SHADER)
    manifest = tmp_path / "shadertoy.toml"
    manifest.write_text('[image]\nfile = "s.glsl"\nx = ' + "[" * 3000 + "]" * 3000 + "\n")
    code, _, err = run_main(["render", str(manifest), "-o", str(tmp_path / "o.png")], capsys)
    assert_one_line(code, err, "shadertoy.toml", "TOML nested too deeply to be a manifest")


def test_a_toml_date_inside_a_scene_vector(tmp_path, capsys):
    path = write_scene(tmp_path, SCENE.replace("position = [0.0, 1.0, -6.0]", "position = [1979-05-27, 1.0, -6.0]"))
    code, _, err = run_main(["scene", "compile", str(path)], capsys)
    assert_one_line(code, err, "scene.toml:3: camera.position: expected a list of 3 numbers",
                    "got [1979-05-27, 1.0, -6.0]")


def test_a_toml_time_where_a_number_goes(tmp_path, capsys):
    path = write_scene(tmp_path, SCENE.replace("focal_length = 2.0", "focal_length = 07:32:00"))
    code, _, err = run_main(["scene", "compile", str(path)], capsys)
    assert_one_line(code, err, "scene.toml:4: camera.focal_length: expected a number, got a time of day")


@pytest.mark.parametrize("kind", ["png", "bmp"])
def test_compare_refuses_a_decompression_bomb(tmp_path, capsys, kind):
    small = tmp_path / "small.png"
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(small)
    bomb = (png_header_only(tmp_path / "bomb.png", 30000, 30000) if kind == "png"
            else bmp_header_only(tmp_path / "bomb.bmp", 30000, 30000))
    code, _, err = run_main(["compare", str(small), str(bomb)], capsys)
    assert_one_line(code, err, str(bomb), f"{Image.MAX_IMAGE_PIXELS:,} pixels", "decompression-bomb limit")
    if kind == "png":
        assert "30000x30000 is 900,000,000 pixels" in err


def test_compare_refuses_the_warning_range_too(tmp_path, capsys):
    # Pillow only warns between MAX_IMAGE_PIXELS and twice that; compare refuses there as well
    side = int((Image.MAX_IMAGE_PIXELS * 1.5) ** 0.5)
    bomb = bmp_header_only(tmp_path / "big.bmp", side, side)
    code, _, err = run_main(["compare", str(bomb), str(bomb)], capsys)
    assert_one_line(code, err, "decompression-bomb limit")


def test_accuracy_checks_the_output_folder_before_the_sweep(tmp_path, capsys):
    scene = write_scene(tmp_path, SCENE)
    existing = tmp_path / "report"
    existing.write_text("keep me")
    code, out, err = run_main(["accuracy", str(scene), "--size", "8x8", "-o", str(existing)], capsys)
    assert_one_line(code, err, f"-o {existing}: {existing} is a file, not a folder")
    assert out == "" and existing.read_text() == "keep me"  # refused before the sweep: no report printed


def test_accuracy_on_a_shader_without_raymarch_glsl(shader, capsys):
    code, _, err = run_main(["accuracy", str(shader), "--size", "8x8", "--frames", "1"], capsys)
    assert_one_line(code, err, f"{shader}: does not march with the library's raymarch.glsl")
    assert f"{shader}:2" not in err and f"{shader}:3" not in err  # no location in a line the file lacks


@pytest.mark.parametrize("args", [
    ["render", "DEEP", "-o", "OUT/o.png"],
    ["render", "SHADER", "-o", "OUT/o.png", "--frame", "2147483648"],
    ["compare", "BOMB", "BOMB"],
])
def test_real_process_exit_2_without_traceback(tmp_path, shader, args):
    subs = {"DEEP": str(deep_json(tmp_path)), "SHADER": str(shader),
            "BOMB": str(png_header_only(tmp_path / "bomb.png", 30000, 30000)), "OUT": str(tmp_path)}
    argv = [subs.get(a, a.replace("OUT", str(tmp_path))) for a in args]
    proc = run_cli(*argv)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr


# ---- the Python API checks its arguments at the boundary ------------------------------------------------------------

CODE = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"
STATE = st.FrameState(size=(2, 2))
ZEROS = np.zeros((2, 2, 3), np.uint8)


@pytest.mark.parametrize(("call", "error", "needle"), [
    (lambda: st.render(123, STATE), UsageTypeError, "shader must be GLSL code, a path"),
    (lambda: st.render(None, STATE), UsageTypeError, "shader must be"),
    (lambda: st.render(CODE, (4, 4)), UsageTypeError, "state must be a FrameState"),
    (lambda: st.render(CODE, STATE, target="rgb"), UsageError, "target must be one of rgba8, rgba32f"),
    (lambda: st.render(CODE, STATE, include_dirs=[1]), UsageTypeError, "include_dirs[0] must be a path"),
    (lambda: st.render(CODE, STATE, defines=["A"]), UsageTypeError, "defines must be a mapping"),
    (lambda: st.render(CODE, STATE, defines={"A": None}), UsageTypeError, "defines['A'] must be a string"),
    (lambda: st.render(CODE, STATE, ctx="gl"), UsageTypeError, "ctx must be a Context"),
    (lambda: st.FrameState(size=16), UsageTypeError, "size must be (width, height)"),
    (lambda: st.FrameState(size="16x16"), UsageTypeError, "size must be (width, height)"),
    (lambda: st.FrameState(size=(0, 4)), UsageError, "size width must be a whole number from 1"),
    (lambda: st.FrameState(time="1"), UsageTypeError, "time must be a number, got str '1'"),
    (lambda: st.FrameState(time=None), UsageTypeError, "time must be a number"),
    (lambda: st.FrameState(time=1e300), UsageError, "time must be a finite number float32 can hold"),
    (lambda: st.FrameState(mouse=1), UsageTypeError, "mouse must be 4 numbers"),
    (lambda: st.FrameState(mouse=(1e39, 0, 0, 0)), UsageError, "mouse[0] must be a finite number float32"),
    (lambda: st.FrameState(frame=2.5), UsageTypeError, "frame must be a whole number, got float 2.5"),
    (lambda: st.FrameState(frame=True), UsageTypeError, "frame must be a whole number, got bool"),
    (lambda: st.FrameState(frame=2**31), UsageError, "frame must be a whole number from 0 to 2147483647"),
    (lambda: st.FrameState.offline(size=(2, 2), fps=1e-320), UsageError, "fps must be a number > 0 whose 1/fps"),
    (lambda: st.ShaderSource(123), UsageTypeError, "ShaderSource text must be a str"),
    (lambda: st.ShaderSource(b"void"), UsageTypeError, "ShaderSource text must be a str"),
    (lambda: st.ShaderSource(CODE, 1), UsageTypeError, "ShaderSource path must be a path"),
    (lambda: st.ShaderSource.from_file(1), UsageTypeError, "path must be a path"),
    (lambda: st.assemble_image_pass(CODE), UsageTypeError, "source must be a ShaderSource"),
    (lambda: st.load_project(1), UsageTypeError, "path must be a path (str or pathlib.Path), got int 1"),
    (lambda: st.load_project("x.json", assets=1), UsageTypeError, "assets must be a path"),
    (lambda: st.Project("x"), UsageTypeError, "Project passes item must be a Pass"),
    (lambda: st.Pass.image("code"), UsageTypeError, "Pass source must be a ShaderSource"),
    (lambda: st.compare(1, 2), UsageTypeError, "image must be a path"),
    (lambda: st.compare(ZEROS, ZEROS, tolerance="2"), UsageTypeError, "tolerance must be a whole number"),
    (lambda: st.compare(ZEROS, ZEROS, tolerance=300), UsageError, "tolerance must be a whole number from 0 to 255"),
    (lambda: st.compare(ZEROS, ZEROS, max_fraction=-1), UsageError, "max_fraction must be from 0 to 1"),
    (lambda: st.compare(np.zeros(5), np.zeros(5)), UsageError, "an image array must be (h, w)"),
    (lambda: st.compare(np.zeros((2, 2, 5), np.uint8), ZEROS), UsageError, "1 to 4 channels"),
    (lambda: st.compare(np.zeros((2, 2), np.int64), ZEROS), UsageTypeError, "uint8, uint16 or float (0-1)"),
    (lambda: load_scene(1), UsageTypeError, "path must be a path"),
    (lambda: compile_scene("x"), UsageTypeError, "scene must be a Scene"),
])
def test_api_wrong_arguments_name_the_parameter(call, error, needle):
    with pytest.raises(error) as info:
        call()
    assert needle in str(info.value)
    assert isinstance(info.value, st.ShadertoyLocalError)
    assert isinstance(info.value, TypeError if error is UsageTypeError else ValueError)


def test_renderers_check_their_inputs(ctx):
    with pytest.raises(UsageTypeError, match="source must be an AssembledSource"):
        st.ImageRenderer(ctx, "code")
    with pytest.raises(UsageTypeError, match="project must be a Project"):
        st.ProjectRenderer(ctx, "code")


def test_include_dirs_as_one_string_is_one_folder(tmp_path, ctx):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "shade.glsl").write_text("vec4 shade() { return vec4(0.25, 0.5, 0.75, 1.0); }\n")
    code = "#include <shade.glsl>\nvoid mainImage(out vec4 c, in vec2 p) { c = shade(); }\n"
    for dirs in (str(lib), lib):
        img = st.render(code, STATE, include_dirs=dirs, target="rgba32f", ctx=ctx)
        np.testing.assert_allclose(img[0, 0], [0.25, 0.5, 0.75, 1.0])
    src = st.assemble_image_pass(st.ShaderSource(code), include_dirs=str(lib))
    assert str((lib / "shade.glsl").resolve()) in {str(p) for p in src.dependencies}


def test_number_defines_are_written_as_glsl_reads_them(ctx):
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(float(A), B, 0.0, 1.0); }"
    img = st.render(code, STATE, defines={"A": 3, "B": 0.5}, target="rgba32f", ctx=ctx)
    np.testing.assert_allclose(img[0, 0, :2], [3.0, 0.5])


# ---- compare tells the truth ----------------------------------------------------------------------------------------

def save16(path: Path, rgb16: np.ndarray) -> Path:
    """A 16-bit PNG: grey through Pillow (mode I;16), colour through PyAV (rgb48/rgba64, which Pillow cannot write)."""
    if rgb16.ndim == 2:
        Image.fromarray(rgb16).save(path)
        return path
    import av

    fmt = "rgb48le" if rgb16.shape[-1] == 3 else "rgba64le"
    frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb16), format=fmt)
    with av.open(str(path), "w", format="image2") as out:
        stream = out.add_stream("png", rate=1)
        codec = stream.codec_context   # PyAV 19 deprecates the stream's own passthroughs
        codec.pix_fmt = "rgb48be" if rgb16.shape[-1] == 3 else "rgba64be"
        codec.width, codec.height = rgb16.shape[1], rgb16.shape[0]
        for packet in [*stream.encode(frame), *stream.encode()]:
            out.mux(packet)
    return path


def test_16bit_grey_pngs_compare_at_16_bits(tmp_path, capsys):
    a = save16(tmp_path / "a.png", np.full((4, 4), 1000, np.uint16))
    b = save16(tmp_path / "b.png", np.full((4, 4), 60000, np.uint16))
    code, out, _ = run_main(["compare", str(a), str(b)], capsys)
    assert code == 1 and out.startswith("differ: max difference 59000/65535 (229.6/255)"), out
    assert run_main(["compare", str(a), str(a)], capsys)[0] == 0


def test_16bit_colour_pngs_are_read_with_all_their_bits(tmp_path):
    rgb = np.zeros((2, 3, 3), np.uint16)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 1000, 60000, 12345
    path = save16(tmp_path / "c.png", rgb)
    img = load_image(path)
    assert img.dtype == np.uint16 and img.shape == (2, 3, 4)
    assert img[0, 0].tolist() == [1000, 60000, 12345, 65535]
    # 100/65535 is below one 8-bit step: an 8-bit read would call these equal; at tolerance 0 they differ
    other = save16(tmp_path / "d.png", rgb + 100)
    r = compare(path, other, tolerance=0, max_fraction=0.0)
    assert not r.passed and r.max_diff == 100 and r.scale == 65535
    assert compare(path, other, tolerance=1, max_fraction=0.0).passed  # 100 < 257, one 8-bit step


def test_uint16_arrays_compare_at_16_bits():
    a, b = np.full((2, 2, 3), 1000, np.uint16), np.full((2, 2, 3), 60000, np.uint16)
    r = compare(a, b)
    assert not r.passed and r.max_diff == 59000 and r.scale == 65535
    # an 8-bit image beside a 16-bit one is widened exactly (x257)
    assert compare(np.full((2, 2, 3), 10, np.uint8), np.full((2, 2, 3), 2570, np.uint16), tolerance=0).passed


def test_alpha_is_compared_unless_ignored(tmp_path, capsys):
    clear, opaque = np.zeros((2, 2, 4), np.uint8), np.zeros((2, 2, 4), np.uint8)
    opaque[..., 3] = 255
    r = compare(clear, opaque)
    assert not r.passed and r.max_diff == 255 and r.alpha and "(RGBA)" in r.summary()
    assert compare(clear, opaque, ignore_alpha=True).passed
    assert compare(opaque, opaque[..., :3]).passed  # no alpha channel reads as opaque
    Image.fromarray(clear).save(tmp_path / "clear.png")
    Image.fromarray(opaque).save(tmp_path / "opaque.png")
    code, out, _ = run_main(["compare", str(tmp_path / "clear.png"), str(tmp_path / "opaque.png")], capsys)
    assert code == 1 and "max difference 255/255 (RGBA)" in out
    code, out, _ = run_main(["compare", str(tmp_path / "clear.png"), str(tmp_path / "opaque.png"),
                             "--ignore-alpha"], capsys)
    assert code == 0 and out.startswith("match")


@pytest.mark.parametrize(("args", "needle"), [
    (["--max-fraction", "-1"], "argument --max-fraction: expected a share of the pixels from 0 to 1"),
    (["--max-fraction", "1.5"], "expected a share of the pixels from 0 to 1"),
    (["--tolerance", "256"], "argument --tolerance: expected a whole number from 0 to 255"),
])
def test_compare_thresholds_out_of_range(tmp_path, capsys, args, needle):
    p = tmp_path / "a.png"
    Image.fromarray(ZEROS).save(p)
    code, _, err = run_main(["compare", str(p), str(p), *args], capsys)
    assert_one_line(code, err, needle)


@pytest.mark.parametrize("which", ["expected", "actual"])
def test_compare_diff_onto_an_input_is_refused(tmp_path, capsys, monkeypatch, which):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    Image.fromarray(ZEROS).save(a)
    Image.fromarray(ZEROS + 40).save(b)
    before = {p: p.read_bytes() for p in (a, b)}
    target = a if which == "expected" else b
    monkeypatch.chdir(tmp_path)  # the same file under another spelling
    code, _, err = run_main(["compare", str(a), str(b), "--diff", f"./{target.name}"], capsys)
    assert_one_line(code, err, f"is the input image {target}")
    assert {p: p.read_bytes() for p in (a, b)} == before


# ---- scene files ----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("old", "new", "needle"), [
    ("args = [1.0]", "args = [nan]", "scene.toml:9: objects[0].args[0]: expected a finite number, got nan"),
    ("args = [1.0]", "args = [-inf]", "scene.toml:9: objects[0].args[0]: expected a finite number, got -inf"),
    ("focal_length = 2.0", "focal_length = inf", "scene.toml:4: camera.focal_length: expected a finite number, "
                                                 "got inf"),
    ("max_steps = 50", "max_steps = 50\n[defines]\nRM_EPS = nan", "scene.toml:8: defines.RM_EPS: expected a finite "
                                                                   "number, got nan"),
    ('name = "t"', 'name = "a\\nb"', "scene.toml:1: name: must be one line of printable text"),
    ('name = "t"', 'name = "a\\u0000b"', "scene.toml:1: name: must be one line of printable text"),
    ("max_steps = 50", "max_steps = 50\nomegaa = 1.2",
     "did you mean omega?); allowed here: bounds, budget, epsilon, far_from, far_plane, max_distance, max_steps, "
     "omega, step_scale"),
])
def test_scene_values_that_compiled_into_broken_glsl(tmp_path, capsys, old, new, needle):
    path = write_scene(tmp_path, SCENE.replace(old, new))
    code, _, err = run_main(["scene", "compile", str(path)], capsys)
    assert_one_line(code, err, needle)
    assert "expected a number, got a number" not in err


def test_scene_json_nan_is_refused_with_its_line(tmp_path, capsys):
    path = write_scene(tmp_path, '{"objects": [\n  {"shape": "sphere",\n   "args": [NaN]}]}\n', "scene.json")
    code, _, err = run_main(["scene", "compile", str(path)], capsys)
    assert_one_line(code, err, "scene.json:3: objects[0].args[0]: expected a finite number, got nan")


def test_scene_name_from_the_api_is_escaped_in_the_header(tmp_path):
    import dataclasses

    scene = dataclasses.replace(load_scene(write_scene(tmp_path, SCENE)), name="evil\n#error broken\x00")
    glsl = compile_scene(scene)
    assert glsl.splitlines()[0].startswith("// evil\\n#error broken\\x00: compiled by shadertoy-local")
    assert "\x00" not in glsl and "\n#error" not in glsl
    bad = dataclasses.replace(scene, output=dataclasses.replace(scene.output, gamma=float("nan")))
    with pytest.raises(ProjectError, match="has no GLSL literal"):
        compile_scene(bad)


# ---- bench ----------------------------------------------------------------------------------------------------------

def test_timer_queries_are_read_as_64_bits(ctx):
    # A GPU timestamp is nanoseconds of a running clock, far above 2^32 on any machine up for more than 4.3 s:
    # a 32-bit read (as moderngl's Query.elapsed does) would wrap it below 2^32.
    from shadertoy_local.gl.raw import TimerQuery

    query = TimerQuery()
    try:
        query.timestamp()
        first = query.result_ns
        time.sleep(0.05)
        query.timestamp()
        second = query.result_ns
    finally:
        query.release()
    assert first > 2**32
    assert 0.03e9 < second - first < 2e9


def test_the_bench_table_keeps_columns_apart_at_10000_ms_and_more():
    result = BenchResult("p", "GPU", "v", "4.6", "300es", (8, 8), 3, 1, 0.0, (), 1, "default", 1.0, 1.0,
                         (8019.5, 12345.678, 4294.967295), (123456.789, 8019.0, 99999.999), 0, False)
    lines = format_table(result).splitlines()
    gpu = next(line for line in lines if line.startswith("GPU ms"))
    host = next(line for line in lines if line.startswith("host ms"))
    assert gpu.split()[2:5] == ["8019.500", "12345.678", "4294.967"]
    assert host.split()[2:5] == ["99999.999", "123456.789", "8019.000"]
    head = next(line for line in lines if line.strip().startswith("median"))
    assert head.index("median") + len("median") == gpu.index("8019.500") + len("8019.500")  # right-aligned
