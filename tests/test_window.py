"""The live window for real: glfw on Xvfb, real files saved in every style, real pointer and keys via xdotool.

A probe shader writes iMouse, iResolution and a version number into the first pixels of the bottom row, as
whole numbers in two bytes each, and `--trace-pixels` reports those bytes for every frame, so each assertion
is about what the shader itself saw.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from PIL import Image

from shadertoy_local.testing.windows import (
    SAVE_STYLES,
    LiveProcess,
    save_by_rename,
    save_in_place,
)

PROBE = """\
vec3 enc(float v) {{ float u = v + 32768.0; return vec3(floor(u / 256.0), mod(u, 256.0), 0.0) / 255.0; }}
{extra}
void mainImage(out vec4 c, in vec2 p) {{
    int i = int(p.x);
    float v = i < 4 ? iMouse[i] : i == 4 ? iResolution.x : i == 5 ? iResolution.y : float({version});
    c = vec4(enc(v), 1.0);
}}
"""
SIZE = ("--size", "200x120")


def probe(version: object, extra: str = "") -> str:
    return PROBE.format(version=version, extra=extra)


def decode(frame: dict) -> list[int]:
    return [r * 256 + g - 32768 for r, g, _ in frame["pixels"]]


def shows(version: int):
    return lambda e: e["event"] == "frame" and decode(e)[6] == version


@pytest.fixture
def live(xvfb, tmp_path):
    started: list[LiveProcess] = []

    def _start(text: str, *args: str, name: str = "probe.glsl") -> LiveProcess:
        shader = tmp_path / name
        if not shader.exists():
            shader.write_text(text)
        proc = LiveProcess(xvfb, shader, "--fps", "30", "--trace-pixels", "7", *SIZE, *args, cwd=tmp_path)
        started.append(proc)
        proc.wait_for(lambda e: e["event"] == "reloaded")
        proc.wait_for(lambda e: e["event"] == "frame")
        return proc

    yield _start
    for proc in started:
        assert proc.stop() == 0, "".join(proc.stderr)
        assert "Traceback" not in "".join(proc.stderr)


def test_every_save_style_reloads_and_time_keeps_running(live, tmp_path):
    proc = live(probe(0))
    shader = tmp_path / "probe.glsl"
    for version, save in enumerate([*SAVE_STYLES, save_in_place], start=1):
        mark = proc.mark()
        save(shader, probe(version))
        proc.wait_for(lambda e: e["event"] == "reloaded", since=mark)
        frame = proc.wait_for(shows(version), since=mark)
        assert frame["frame"] > 0, "iFrame keeps counting across reloads"
        time.sleep(0.15)
    assert len(proc.since(0, "error")) == 0


def test_included_file_and_newly_added_include(live, tmp_path):
    (tmp_path / "inc.glsl").write_text("const float VERSION = 1.0;\n")
    proc = live('#include "inc.glsl"\n' + probe("VERSION"))
    proc.wait_for(shows(1))
    mark = proc.mark()
    save_by_rename(tmp_path / "inc.glsl", "const float VERSION = 2.0;\n")
    proc.wait_for(shows(2), since=mark)

    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "extra.glsl").write_text("const float EXTRA = 10.0;\n")
    mark = proc.mark()
    both = '#include "inc.glsl"\n#include "lib/extra.glsl"\n'
    save_in_place(tmp_path / "probe.glsl", both + probe("VERSION + EXTRA"))
    proc.wait_for(shows(12), since=mark)
    time.sleep(0.15)
    mark = proc.mark()
    save_in_place(tmp_path / "lib" / "extra.glsl", "const float EXTRA = 20.0;\n")  # watched at once
    proc.wait_for(shows(22), since=mark)


def test_burst_of_saves_gives_one_reload_per_distinct_content_and_unchanged_saves_none(live, tmp_path):
    proc = live(probe(0))
    shader = tmp_path / "probe.glsl"
    time.sleep(0.3)
    mark = proc.mark()
    for version in range(1, 6):
        save_in_place(shader, probe(version))
        time.sleep(0.004)
    proc.wait_for(shows(5), since=mark)
    time.sleep(0.5)
    reloads = proc.since(mark, "reloaded")
    assert 1 <= len(reloads) <= 5
    seen = [decode(e)[6] for e in proc.since(mark, "frame")]
    assert seen[-1] == 5 and seen == sorted(seen), "never an older content after a newer one"

    mark = proc.mark()
    save_in_place(shader, probe(5))  # same content
    os.utime(shader)  # a touch
    save_by_rename(shader, probe(5))
    time.sleep(0.6)
    assert proc.since(mark, "reloaded") == [] and proc.since(mark, "error") == []


def test_broken_save_keeps_last_good_program_and_reports_the_right_line(live, tmp_path):
    (tmp_path / "inc.glsl").write_text("// fine\n")
    proc = live('#include "inc.glsl"\n' + probe(1))
    shader = tmp_path / "probe.glsl"
    mark = proc.mark()
    save_in_place(shader, '#include "inc.glsl"\n' + probe(2).replace("int(p.x);", "int(p.x) + undefined_q;"))
    error = proc.wait_for(lambda e: e["event"] == "error", since=mark)
    first = error["diagnostics"][0]
    assert Path(first["file"]).name == "probe.glsl" and first["line"] == 5, first
    time.sleep(0.3)
    assert decode(proc.frame_after(proc.mark()))[6] == 1, "the last good program keeps drawing"

    mark = proc.mark()
    save_in_place(tmp_path / "inc.glsl", "// fine\n\nfloat bad = 1;\n")  # an error inside the include, line 3
    save_in_place(shader, '#include "inc.glsl"\n' + probe(3))
    error = proc.wait_for(lambda e: e["event"] == "error" and Path(e["diagnostics"][0]["file"]).name == "inc.glsl",
                          since=mark)
    assert error["diagnostics"][0]["line"] == 3

    bordered = proc.frame_after(proc.mark())
    assert bordered["screen_corner"] == [230, 26, 26], "the thin red border while the last reload failed"
    time.sleep(0.6)  # the title is refreshed twice a second
    title = subprocess.run(["xdotool", "getwindowname", proc.window_id], capture_output=True, text=True,
                           env={**os.environ, "DISPLAY": proc.display}, check=True).stdout
    assert "[ERROR]" in title

    mark = proc.mark()
    save_in_place(tmp_path / "inc.glsl", "// fixed\n")
    fixed = proc.wait_for(shows(3), since=mark)
    assert fixed["screen_corner"] != [230, 26, 26], "the border goes with the error"
    assert proc.proc.poll() is None


def test_broken_at_start_then_fixed(xvfb, tmp_path):
    shader = tmp_path / "broken.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(oops);\n}\n")
    proc = LiveProcess(xvfb, shader, "--fps", "30", "--trace-pixels", "7", *SIZE, cwd=tmp_path)
    try:
        error = proc.wait_for(lambda e: e["event"] == "error")
        assert error["diagnostics"][0]["line"] == 2
        save_in_place(shader, probe(4))
        proc.wait_for(shows(4))
    finally:
        assert proc.stop() == 0


def test_reset_on_reload(live, tmp_path):
    proc = live(probe(1), "--reset-on-reload")
    proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] > 20)
    mark = proc.mark()
    save_in_place(tmp_path / "probe.glsl", probe(2))
    first_new = proc.wait_for(shows(2), since=mark)
    assert first_new["frame"] == 0 and first_new["time"] == 0.0


def test_deleted_file_keeps_drawing_and_resumes(live, tmp_path):
    proc = live(probe(1))
    shader = tmp_path / "probe.glsl"
    mark = proc.mark()
    shader.unlink()
    proc.wait_for(lambda e: e["event"] == "warning", since=mark)
    assert decode(proc.frame_after(proc.mark()))[6] == 1
    mark = proc.mark()
    shader.write_text(probe(2))
    proc.wait_for(shows(2), since=mark)


def test_imouse_press_drag_release_as_the_shader_sees_it(live):
    proc = live(probe(0))
    proc.focus()
    proc.xdotool("mousemove", "--window", proc.window_id, "50", "30")
    time.sleep(0.2)
    mark = proc.mark()
    proc.xdotool("mousedown", "1")
    pressed = proc.wait_for(lambda e: e["event"] == "frame" and decode(e)[2] > 0, since=mark)
    # Window (50, 30) from the top-left is framebuffer pixel (50, 120 - 30) from the bottom-left.
    assert decode(pressed)[:4] == [50, 90, 50, 90], "w > 0 on the first frame after the press"
    after = proc.frame_after(proc.mark())
    assert decode(after)[:4] == [50, 90, 50, -90], "w < 0 on every later frame"

    proc.xdotool("mousemove", "--window", proc.window_id, "80", "60")
    proc.wait_for(lambda e: e["event"] == "frame" and decode(e)[:2] == [80, 60], since=mark)
    mark = proc.mark()
    proc.xdotool("mouseup", "1")
    released = proc.wait_for(lambda e: e["event"] == "frame" and decode(e)[2] < 0, since=mark)
    assert decode(released)[:4] == [80, 60, -50, -90]
    proc.xdotool("mousemove", "--window", proc.window_id, "10", "10")  # motion with the button up: nothing
    time.sleep(0.3)
    assert decode(proc.frame_after(proc.mark()))[:4] == [80, 60, -50, -90]
    # Every frame's host value agrees with what the shader saw.
    for e in proc.since(0, "frame"):
        assert decode(e)[:4] == [int(v) for v in e["mouse"]]


def test_keyboard_rows_and_tool_bindings(live):
    proc = live(probe(0))
    proc.focus()
    mark = proc.mark()
    proc.xdotool("keydown", "a")
    down = proc.wait_for(lambda e: e["event"] == "frame" and 65 in e["keys"]["down"], since=mark)
    assert down["keys"]["pressed"] == [65] and down["keys"]["toggled"] == [65]
    later = proc.frame_after(proc.mark())
    assert later["keys"]["down"] == [65] and later["keys"]["pressed"] == [], "pressed lasts one frame"
    mark = proc.mark()
    proc.xdotool("keyup", "a")
    up = proc.wait_for(lambda e: e["event"] == "frame" and e["keys"]["down"] == [], since=mark)
    assert up["keys"]["toggled"] == [65]
    proc.xdotool("key", "Left", "space")
    proc.wait_for(lambda e: e["event"] == "frame" and e["keys"]["toggled"] == [32, 37, 65], since=mark)

    proc.xdotool("key", "ctrl+p")  # pause: no more frames, and P never reaches the shader
    time.sleep(0.3)
    mark = proc.mark()
    time.sleep(0.5)
    assert proc.since(mark, "frame") == []
    last = max(e["frame"] for e in proc.since(0, "frame"))
    proc.xdotool("key", "ctrl+period")  # step one frame
    stepped = proc.frame_after(mark)
    assert stepped["frame"] == last + 1 and 80 not in stepped["keys"]["toggled"]
    time.sleep(0.3)
    assert len(proc.since(mark, "frame")) == 1
    mark = proc.mark()
    proc.xdotool("key", "ctrl+Right")  # seek +1 s: the same frame again, one second later
    seeked = proc.frame_after(mark)
    assert seeked["frame"] == stepped["frame"] and seeked["time"] == pytest.approx(stepped["time"] + 1.0)
    proc.xdotool("key", "ctrl+p")
    proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] > last + 3, since=mark)


def test_resize_follows_the_framebuffer(live):
    proc = live(probe(0))
    mark = proc.mark()
    proc.xdotool("windowsize", proc.window_id, "300", "170")
    resized = proc.wait_for(lambda e: e["event"] == "resized", since=mark)
    assert (resized["width"], resized["height"]) == (300, 170)
    frame = proc.wait_for(lambda e: e["event"] == "frame" and e["width"] == 300, since=mark)
    assert decode(frame)[4:6] == [300, 170] and frame["height"] == 170


def test_screenshot_and_quit_key(live, tmp_path):
    proc = live(probe(7), "--screenshot-dir", str(tmp_path))
    proc.focus()
    proc.xdotool("key", "ctrl+s")
    shot = proc.wait_for(lambda e: e["event"] == "screenshot")
    image = Image.open(shot["path"])
    assert Path(shot["path"]).parent == tmp_path and Path(shot["path"]).name.startswith("probe_")
    assert image.size == (200, 120)
    r, g, _ = image.getpixel((6, 119))  # bottom row, pixel 6 holds the version
    assert r * 256 + g - 32768 == 7
    proc.xdotool("key", "ctrl+q")
    assert proc.proc.wait(timeout=10) == 0
    proc.wait_for(lambda e: e["event"] == "quit")


def test_the_window_shows_compute_passes_and_reloads_them(live, tmp_path):
    """--pipeline compute: each pass is a compute shader writing the window's texture, which the window shows;
    a save reloads it as one (docs/pipelines.md), and an error line is the fragment compile's."""
    proc = live(probe(7), "--pipeline", "compute")
    frame = proc.wait_for(shows(7))
    assert decode(frame)[4:6] == [200, 120]
    assert frame["screen_corner"] == [128, 0, 0], "the screen shows the pass's pixel (0, 0): iMouse.x = 0"
    mark = proc.mark()
    save_in_place(tmp_path / "probe.glsl", probe(8).replace("int(p.x);", "int(p.x) + bad_name;"))
    error = proc.wait_for(lambda e: e["event"] == "error", since=mark)
    assert error["diagnostics"][0]["line"] == 4
    mark = proc.mark()
    save_in_place(tmp_path / "probe.glsl", probe(9))
    proc.wait_for(shows(9), since=mark)
    assert "runs in the fragment stage" not in "".join(proc.stderr)


def test_missing_shader_is_a_usage_error(xvfb, tmp_path):
    result = subprocess.run([sys.executable, "-m", "shadertoy_local", "run", str(tmp_path / "nope.glsl")],
                            capture_output=True, text=True, env={**os.environ, "DISPLAY": xvfb}, timeout=60)
    assert result.returncode == 2 and "no such file" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.skipif(sys.platform in ("darwin", "win32"), reason="macOS and Windows need no DISPLAY to open a window")
def test_no_display_is_one_clear_message(tmp_path):
    (tmp_path / "s.glsl").write_text(probe(0))
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "shadertoy_local", "run", str(tmp_path / "s.glsl")],
                            capture_output=True, text=True, env=env, timeout=60)
    assert result.returncode == 2 and "cannot open a window" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


MANIFEST = """\
[image]
file = "image.glsl"
channel0 = {{ buffer = "A" }}
channel1 = {{ keyboard = true }}
channel2 = {{ texture = "tex.png", filter = "nearest" }}

[buffer.A]
file = "a.glsl"
channel0 = {{ buffer = "A" }}
{extra}
"""
# Pixel 0: frames counted in Buffer A; pixel 1: key A down; pixel 2: the texture's red; pixel 6: a version.
IMAGE = """\
vec3 enc(float v) {{ float u = v + 32768.0; return vec3(floor(u / 256.0), mod(u, 256.0), 0.0) / 255.0; }}
void mainImage(out vec4 c, in vec2 p) {{
    int i = int(p.x);
    float v = i == 0 ? texelFetch(iChannel0, ivec2(0), 0).r
            : i == 1 ? texelFetch(iChannel1, ivec2(65, 0), 0).x
            : i == 2 ? floor(texture(iChannel2, vec2(0.5)).r * 255.0 + 0.5)
            : float({version});
    c = vec4(enc(v), 1.0);
}}
"""


def test_multipass_project_live_buffers_keyboard_and_reload_of_manifest_and_texture(xvfb, tmp_path):
    (tmp_path / "a.glsl").write_text(
        "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0) + vec4(1.0); }\n")
    (tmp_path / "image.glsl").write_text(IMAGE.format(version=1))
    Image.new("RGB", (2, 2), (40, 0, 0)).save(tmp_path / "tex.png")
    (tmp_path / "shadertoy.toml").write_text(MANIFEST.format(extra=""))
    proc = LiveProcess(xvfb, tmp_path, "--fps", "30", "--trace-pixels", "7", *SIZE, cwd=tmp_path)
    try:
        frame = proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] >= 5)
        assert decode(frame)[0] == frame["frame"] + 1, "Buffer A counts frames"
        assert decode(frame)[2] == 40

        proc.focus()
        mark = proc.mark()
        proc.xdotool("keydown", "a")
        proc.wait_for(lambda e: e["event"] == "frame" and decode(e)[1] == 1, since=mark)
        proc.xdotool("keyup", "a")

        mark = proc.mark()
        save_by_rename(tmp_path / "image.glsl", IMAGE.format(version=2))  # a pass file
        frame = proc.wait_for(shows(2), since=mark)
        assert decode(frame)[0] == frame["frame"] + 1, "buffers keep their content across a reload"

        mark = proc.mark()
        Image.new("RGB", (2, 2), (90, 0, 0)).save(tmp_path / "tex.png")  # a texture
        proc.wait_for(lambda e: e["event"] == "frame" and decode(e)[2] == 90, since=mark)

        mark = proc.mark()
        save_in_place(tmp_path / "shadertoy.toml", MANIFEST.format(extra="bogus = 1\n"))  # a broken manifest
        error = proc.wait_for(lambda e: e["event"] == "error", since=mark)
        assert "bogus" in error["diagnostics"][0]["message"]
        mark = proc.mark()
        save_in_place(tmp_path / "shadertoy.toml", MANIFEST.format(extra=""))
        proc.wait_for(lambda e: e["event"] == "reloaded", since=mark)
    finally:
        assert proc.stop() == 0
