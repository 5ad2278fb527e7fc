"""One build path: BuildOptions from every front end reach the GL call (an -I, a -D and --time-wrap change what
renders), the shared flags are declared once, and one rule for existing outputs holds for every writing command."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import wave
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shadertoy_local import FrameState, RecordOptions, UsageError, iter_frames, render
from shadertoy_local.cli import build_options, build_parser
from shadertoy_local.gl.build import BuildOptions, build_renderer, load

# VALUE comes from -D, incl() from a file found only through -I, the blue channel is iTime / 4: with --time 1.5
# (or --start 1.5) and --time-wrap 1 it is 0.125 (32/255), without the wrap 0.375 (96/255).
SHADER = """#include <val.glsl>
void mainImage(out vec4 c, in vec2 p) { c = vec4(VALUE, incl(), iTime / 4.0, 1.0); }
"""
WRAPPED = (64, 191, 32)   # 0.25, 0.75, 0.125 in 8 bits
SOUND = """#include <val.glsl>
vec2 mainSound(in int samp, float time) { return vec2(VALUE, incl()); }
"""
# bench's image check: NaN pixels while iTime > 1 or VALUE < 0, so the JSON's nonfinite_pixels shows the options.
BENCH_SHADER = """#include <val.glsl>
void mainImage(out vec4 c, in vec2 p) {
    c = (iTime > 1.0 || float(VALUE) < 0.0) ? vec4(uintBitsToFloat(0x7fc00000u)) : vec4(incl());
}
"""


@pytest.fixture
def project(tmp_path: Path) -> tuple[Path, Path]:
    """(shader, include folder) in tmp_path; the include folder holds val.glsl."""
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "val.glsl").write_text("float incl() { return 0.75; }\n")
    shader = tmp_path / "scene.glsl"
    shader.write_text(SHADER)
    return shader, lib


def cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def near(pixel: object, expected: tuple[int, ...]) -> bool:
    return bool(np.all(np.abs(np.asarray(pixel, dtype=int)[:3] - np.asarray(expected)) <= 1))


# ---- the options object ---------------------------------------------------------------------------------------
def test_build_options_are_frozen_validated_and_resolved_once(session_ctx, tmp_path):
    options = BuildOptions(include_dirs=[tmp_path], defines={"N": 3, "X": "1.5"}, time_wrap=2)
    assert options.include_dirs == (tmp_path,) and dict(options.defines) == {"N": "3", "X": "1.5"}
    assert options.time_wrap == 2.0 and hash(options) == hash(BuildOptions(include_dirs=(tmp_path,),
                                                                             defines={"N": "3", "X": "1.5"},
                                                                             time_wrap=2.0))
    with pytest.raises(TypeError):
        options.defines["N"] = "4"  # type: ignore[index]
    resolved = options.for_context(session_ctx)
    assert options.glsl_version == "auto" and resolved.glsl_version in ("300es", "330")
    assert resolved.for_context(session_ctx) == resolved
    assert dict(options.with_defines({"N": "5"}).defines) == {"N": "5", "X": "1.5"}
    for bad, needle in [({"glsl_version": "310"}, "glsl_version"), ({"time_wrap": 0.0}, "time_wrap"),
                        ({"time_wrap": float("nan")}, "time_wrap"), ({"missing_media": "skip"}, "missing_media"),
                        ({"defines": ["A"]}, "defines")]:
        with pytest.raises(UsageError, match=needle):
            BuildOptions(**bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("command", ["render", "sound", "run", "record", "bench", "accuracy"])
def test_shared_flags_are_one_declaration_and_one_mapping(command, tmp_path):
    """-D gathers into one dict (a later -D of a name wins); build_options() turns the flags into BuildOptions."""
    argv = [command, "p.glsl"] + (["-o", "x"] if command in ("render", "sound", "record") else [])
    args = build_parser().parse_args(argv + ["-I", str(tmp_path), "-D", "A=1", "-D", "B", "-D", "A=2",
                                             "--glsl-version", "330", "--missing-media", "black",
                                             "--assets", str(tmp_path)])
    assert args.defines == {"A": "2", "B": "1"} and isinstance(args.defines, dict)
    options = build_options(args)
    assert options == BuildOptions(glsl_version="330", include_dirs=(tmp_path,), defines={"A": "2", "B": "1"},
                                   missing_media="black", assets=tmp_path)
    if command != "sound":  # the Sound pass has no iTime to wrap
        wrapped = build_options(build_parser().parse_args(argv + ["--time-wrap", "2.5"]))
        assert wrapped.time_wrap == 2.5
    assert build_parser().parse_args(argv).defines == {}  # a fresh dict each time, never a shared default


# ---- options reach the GL call from every front end -----------------------------------------------------------
def test_render_command_takes_include_define_and_time_wrap(project, tmp_path):
    shader, lib = project
    out = tmp_path / "o.npy"
    proc = cli("render", shader, "-o", out, "--size", "4x4", "--time", "1.5", "-I", lib, "-D", "VALUE=0.25",
               "--time-wrap", "1")
    assert proc.returncode == 0, proc.stderr
    assert np.allclose(np.load(out)[0, 0], [0.25, 0.75, 0.125, 1.0])
    unwrapped = cli("render", shader, "-o", out, "--size", "4x4", "--time", "1.5", "-I", lib, "-D", "VALUE=0.5",
                    "--force")
    assert unwrapped.returncode == 0, unwrapped.stderr
    assert np.allclose(np.load(out)[0, 0], [0.5, 0.75, 0.375, 1.0])
    no_include = cli("render", shader, "-o", tmp_path / "n.png", "--size", "4x4", "-D", "VALUE=0.25")
    assert no_include.returncode == 1 and "val.glsl" in no_include.stderr


def test_record_command_takes_include_define_and_time_wrap(project, tmp_path):
    shader, lib = project
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "record", str(shader), "-o", "-", "--raw",
                           "--size", "4x2", "--frames", "1", "--start", "1.5", "-I", str(lib), "-D", "VALUE=0.25",
                           "--time-wrap", "1"], capture_output=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rgb = np.frombuffer(proc.stdout, np.uint8).reshape(2, 4, 3)
    assert near(rgb[0, 0], WRAPPED)


def test_sound_command_takes_include_and_define(project, tmp_path):
    shader, lib = project
    shader.write_text(SOUND)
    out = tmp_path / "s.wav"
    proc = cli("sound", shader, "-o", out, "--duration", "0.001", "-I", lib, "-D", "VALUE=0.25")
    assert proc.returncode == 0, proc.stderr
    with wave.open(str(out), "rb") as w:
        pcm = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, 2)
    assert len(pcm) == 44 and (pcm == [8192, 24575]).all()


def test_bench_command_takes_include_define_and_time_wrap(project, tmp_path):
    shader, lib = project
    shader.write_text(BENCH_SHADER)
    common = ["bench", shader, "--size", "4x4", "--frames", "1", "--warmup", "0", "--json", "-I", lib]

    def nonfinite(*extra: str) -> int:
        proc = cli(*common, *extra)
        assert proc.returncode == 0, proc.stderr
        return int(json.loads(proc.stdout)["nonfinite_pixels"])

    assert nonfinite("-D", "VALUE=1", "--time", "0.5") == 0
    assert nonfinite("-D", "VALUE=-1", "--time", "0.5") == 16  # the define reached the shader
    assert nonfinite("-D", "VALUE=1", "--time", "1.5") == 16
    assert nonfinite("-D", "VALUE=1", "--time", "1.5", "--time-wrap", "1") == 0  # iTime uploaded as 0.5


def test_python_api_render_and_iter_frames_take_every_option(session_ctx, project):
    shader, lib = project
    options = BuildOptions(include_dirs=(lib,), defines={"VALUE": "0.25"}, time_wrap=1.0)
    image = render(shader, FrameState(size=(4, 4), time=1.5), target="rgba32f", ctx=session_ctx, options=options)
    assert np.allclose(image[0, 0], [0.25, 0.75, 0.125, 1.0])
    frames = list(iter_frames(session_ctx, load(shader), RecordOptions(size=(4, 2), frames=1, start=1.5),
                              include_dirs=(lib,), defines={"VALUE": "0.25"}, time_wrap=1.0))
    assert near(frames[0][0, 0], WRAPPED)
    same = list(iter_frames(session_ctx, load(shader), RecordOptions(size=(4, 2), frames=1, start=1.5),
                            build=options))
    assert (same[0] == frames[0]).all()
    with pytest.raises(UsageError, match="not both"):
        render(shader, ctx=session_ctx, options=options, defines={"VALUE": "1"})
    renderer = build_renderer(session_ctx, load(shader), options)
    try:
        assert renderer.time_wrap == 1.0 and renderer.defines == {"VALUE": "0.25"}
    finally:
        renderer.release()


def test_run_builds_each_pass_once_with_every_option(ctx, project, monkeypatch):
    """The live reloader (what `run` drives) assembles each pass once per distinct content, inside the build,
    and renders with the options' include dirs, defines and time wrap; an unchanged save builds nothing."""
    import os

    import shadertoy_local.gl.renderer as multipass
    from shadertoy_local.live.reload import ProgramReloader

    shader, lib = project
    calls: list[str] = []
    real = multipass.assemble_pass

    def counted(kind: str, *args: object, **kwargs: object) -> object:
        calls.append(kind)
        return real(kind, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(multipass, "assemble_pass", counted)
    reloader = ProgramReloader(ctx, shader, options=BuildOptions(include_dirs=(lib,), defines={"VALUE": "0.25"},
                                                                 time_wrap=1.0))
    try:
        assert reloader.load().kind == "reloaded" and calls == ["image"]
        assert reloader.renderer is not None
        assert near(reloader.renderer.render(FrameState(size=(4, 4), time=1.5))[0, 0], WRAPPED)
        assert (lib / "val.glsl").absolute() in reloader.dependencies
        os.utime(lib / "val.glsl")  # a touch of an include
        assert reloader.load().kind == "unchanged" and calls == ["image"]
        (lib / "val.glsl").write_text("float incl() { return 0.25; }\n")
        assert reloader.load().kind == "reloaded" and calls == ["image", "image"]
    finally:
        reloader.release()


def test_snapshot_plugin_takes_include_define_and_time_wrap(pytester, project):
    shader, lib = project
    (pytester.path / "scene.glsl").write_text(shader.read_text())
    pytester.makepyfile(test_scene=f"""
def test_scene(shader_snapshot):
    shader_snapshot("scene.glsl", size=(4, 4), time=1.5, include_dirs=[{str(lib)!r}], defines={{"VALUE": "0.25"}},
                    time_wrap=1.0)
""")
    pytester.runpytest("--shader-snapshot-update").assert_outcomes(passed=1)
    golden = pytester.path / "__snapshots__" / "test_scene" / "test_scene.png"
    assert near(np.asarray(Image.open(golden).convert("RGB"))[0, 0], WRAPPED)


def test_accuracy_command_takes_include_and_define(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "ball.glsl").write_text("#include <raymarch.glsl>\n"
                                   "float map(vec3 p) { return length(p - vec3(0.0, 0.0, 4.0)) - RADIUS; }\n")
    target = tmp_path / "ball.glsl"
    target.write_text("""#include <ball.glsl>
void mainImage(out vec4 c, in vec2 p) {
    vec2 uv = (2.0 * p - iResolution.xy) / iResolution.y;
    RMHit h = rmMarch(vec3(0.0), normalize(vec3(uv, 1.5)));
    c = vec4(vec3(h.hit ? 1.0 : 0.0), 1.0);
}
""")
    common = ["accuracy", target, "--sweep", "eps=1.0", "--no-baseline", "--size", "16x9", "--frames", "1"]
    assert cli(*common, "-D", "RADIUS=1.0").returncode == 1  # no -I: ball.glsl is not found
    missing_define = cli(*common, "-I", lib)
    assert missing_define.returncode == 1 and "RADIUS" in missing_define.stderr
    proc = cli(*common, "-I", lib, "-D", "RADIUS=1.0")
    assert proc.returncode == 0, proc.stderr
    assert "eps=1" in proc.stdout


# ---- one rule for existing outputs ----------------------------------------------------------------------------
def tiny_png(path: Path, value: int) -> Path:
    Image.fromarray(np.full((2, 2, 3), value, np.uint8)).save(path)
    return path


def writing_commands(tmp: Path, shader: Path) -> dict[str, tuple[list[str], Path]]:
    """Each writing command with an output that exists: (argv, the existing file)."""
    scene = tmp / "scene.toml"
    scene.write_text('[[objects]]\nshape = "sphere"\nargs = [1.0]\n')
    a, b = tiny_png(tmp / "a.png", 0), tiny_png(tmp / "b.png", 10)
    (tmp / "acc").mkdir()
    (tmp / "compare").mkdir()
    template = Path(__file__).parent / "course_template"
    return {
        "render": (["render", str(shader), "-o", str(tmp / "o.png"), "--size", "4x4"], tmp / "o.png"),
        "sound": (["sound", str(tmp / "sound.glsl"), "-o", str(tmp / "o.wav"), "--duration", "0.001"],
                  tmp / "o.wav"),
        "record": (["record", str(shader), "-o", str(tmp / "o.gif"), "--size", "4x4", "--frames", "1"],
                   tmp / "o.gif"),
        "concat": (["concat", str(tmp / "p1.mp4"), str(tmp / "p2.mp4"), "-o", str(tmp / "o.mp4")], tmp / "o.mp4"),
        "compare --diff": (["compare", str(a), str(b), "--diff", str(tmp / "d.png")], tmp / "d.png"),
        "scene compile": (["scene", "compile", str(scene), "-o", str(tmp / "o.glsl")], tmp / "o.glsl"),
        "accuracy -o": (["accuracy", str(scene), "-o", str(tmp / "acc"), "--size", "8x8"], tmp / "acc" / "report.md"),
        "course render": (["course", "render", str(template), "--scene", "0", "-o", str(tmp / "c.png"),
                           "--engine", "python"], tmp / "c.png"),
        "course compare": (["course", "compare", str(template), "--scene", "0", "-o", str(tmp / "compare"),
                            "--engine", "python"], tmp / "compare" / "summary.json"),
    }


COMMANDS = ["render", "sound", "record", "concat", "compare --diff", "scene compile", "accuracy -o", "course render",
            "course compare"]


@pytest.mark.parametrize("command", COMMANDS)
def test_no_command_replaces_an_existing_file_without_force(command, tmp_path):
    shader = tmp_path / "s.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.5); }\n")
    (tmp_path / "sound.glsl").write_text("vec2 mainSound(in int samp, float time) { return vec2(0.5); }\n")
    argv, existing = writing_commands(tmp_path, shader)[command]
    existing.write_bytes(b"keep me")
    proc = cli(*argv)
    assert proc.returncode == 2, proc.stderr
    assert "already exists" in proc.stderr and "--force" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert existing.read_bytes() == b"keep me"
    assert not [p for p in existing.parent.iterdir() if ".part" in p.name]  # refused before any work


@pytest.mark.parametrize("command", ["render", "sound", "compare --diff", "scene compile"])
def test_force_replaces_the_existing_file(command, tmp_path):
    shader = tmp_path / "s.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.5); }\n")
    (tmp_path / "sound.glsl").write_text("vec2 mainSound(in int samp, float time) { return vec2(0.5); }\n")
    argv, existing = writing_commands(tmp_path, shader)[command]
    existing.write_bytes(b"keep me")
    proc = cli(*argv, "--force")
    assert proc.returncode in (0, 1), proc.stderr  # compare exits 1: the two images differ
    assert existing.read_bytes() != b"keep me" and existing.stat().st_size > 0


def test_force_is_declared_on_every_writing_command():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for path in ("render", "sound", "record", "concat", "compare", "scene compile", "scene import-course",
                 "accuracy", "course render", "course compare"):
        p = sub.choices[path.split()[0]]
        if " " in path:
            nested = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
            p = nested.choices[path.split()[1]]
        assert "--force" in p._option_string_actions, path
