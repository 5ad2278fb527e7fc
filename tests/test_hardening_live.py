"""What a new user hit in the live window and around it.

Real `run --events` windows on Xvfb: manifest and scene-file errors carry their file, line and column as numbers
(TOML syntax errors in the clickable `file:line:col: error:` form), a deleted file is named for what it is, and
a paused window says so in its title and reports the frame on screen, the one Ctrl+S writes. Plus the help
texts and the README's snapshot section.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from PIL import Image

from shadertoy_local.cli import main
from shadertoy_local.live.reload import ProgramReloader
from shadertoy_local.testing.windows import LiveProcess, save_in_place

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
IMAGE = '#include "inc.glsl"\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5, 1.0); }\n'
MANIFEST = '[image]\nfile = "image.glsl"\n'
SCENE = '[camera]\nposition = [0, 1, -5]\n\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n'
# iFrame in the first two bytes of every pixel, so the frame shown can be read from a screenshot
FRAME_PROBE = """\
void mainImage(out vec4 c, in vec2 p) {
    float f = float(iFrame);
    c = vec4(floor(f / 256.0) / 255.0, mod(f, 256.0) / 255.0, 0.0, 1.0);
}
"""


@pytest.fixture
def start(xvfb: str, tmp_path: Path) -> Iterator:
    started: list[LiveProcess] = []

    def _start(project: Path, *args: str) -> LiveProcess:
        proc = LiveProcess(xvfb, project, "--size", "48x27", "--fps", "30", *args, cwd=tmp_path)
        started.append(proc)
        proc.wait_for(lambda e: e["event"] == "reloaded")
        return proc

    yield _start
    for proc in started:
        assert proc.stop() == 0, "".join(proc.stderr)
        assert "Traceback" not in "".join(proc.stderr)


def after(proc: LiveProcess, change, *names: str) -> dict:
    """Make a change to the files and return the next event of one of these kinds."""
    mark = proc.mark()
    change()
    return proc.wait_for(lambda e: e["event"] in names, since=mark)


def error_after(proc: LiveProcess, path: Path, text: str) -> tuple[dict, dict]:
    event = after(proc, lambda: save_in_place(path, text), "error")
    assert len(event["diagnostics"]) == 1, event
    return event, event["diagnostics"][0]


def title(proc: LiveProcess) -> str:
    return subprocess.run(["xdotool", "getwindowname", proc.window_id], capture_output=True, text=True, check=True,
                          env={**os.environ, "DISPLAY": proc.display}, timeout=30).stdout.strip()


def test_manifest_errors_carry_the_toml_file_line_and_column(start, tmp_path):
    folder = tmp_path / "proj"
    folder.mkdir()
    manifest = folder / "shadertoy.toml"
    manifest.write_text(MANIFEST)
    (folder / "image.glsl").write_text(IMAGE)
    (folder / "inc.glsl").write_text("// nothing yet\n")
    proc = start(folder)  # the folder, as users give it: events name its shadertoy.toml
    assert proc.wait_for(lambda e: e["event"] == "reloaded")["file"] == str(manifest)

    event, syntax = error_after(proc, manifest, MANIFEST + "[oops\n")
    assert event["file"] == str(manifest)
    assert syntax == {"file": str(manifest), "line": 3, "column": 6, "severity": "error",
                      "message": "not valid TOML: Expected ']' at the end of a table declaration"}
    proc.wait_for(lambda e: any(f"{manifest}:3:6: error: not valid TOML: Expected ']'" in line
                                for line in proc.stderr), timeout=5)

    _, semantic = error_after(proc, manifest, MANIFEST + '  channel0 = { buffer = "A" }\n')
    assert (semantic["file"], semantic["line"], semantic["column"]) == (str(manifest), 3, 3), semantic
    assert semantic["message"] == "image.channel0.buffer: reads Buffer A, which no [buffer.A] table writes"

    after(proc, lambda: save_in_place(manifest, MANIFEST), "reloaded")
    for path, words in ((folder / "inc.glsl", "the include file was deleted"),
                        (folder / "image.glsl", "the shader was deleted"),
                        (manifest, "the shadertoy.toml manifest was deleted")):
        text = path.read_text()
        warning = after(proc, path.unlink, "warning", "error")
        assert warning["event"] == "warning" and warning["message"].startswith(f"{path}: {words}"), warning
        assert "keeping the last good program" in warning["message"]
        after(proc, lambda p=path, t=text: p.write_text(t), "reloaded")
    reports = [e for e in proc.events if e["event"] in ("reloaded", "error", "warning")]
    assert [e["event"] for e in reports].count("warning") == 3 and len(proc.since(0, "error")) == 2
    assert all(e["file"] == str(manifest) for e in reports), reports


def test_scene_file_errors_carry_line_and_column_and_deletion_names_a_scene_file(start, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    proc = start(scene)

    event, syntax = error_after(proc, scene, SCENE + "\n[[objects]\n")
    assert event["file"] == str(scene)
    assert syntax == {"file": str(scene), "line": 8, "column": 10, "severity": "error",
                      "message": "not valid TOML: Expected ']]' at the end of an array declaration"}
    proc.wait_for(lambda e: any(f"{scene}:8:10: error: not valid TOML" in line for line in proc.stderr), timeout=5)

    _, semantic = error_after(proc, scene, SCENE.replace('shape = "sphere"', 'shape = "sdSpere"'))
    assert (semantic["file"], semantic["line"], semantic["column"]) == (str(scene), 5, 1), semantic
    assert semantic["message"].startswith("objects[0].shape: unknown primitive 'sdSpere'"), semantic

    _, inline = error_after(proc, scene, SCENE + 'animate_position = { amplitude = [1, 2, 0], speed = "fast" }\n')
    assert (inline["line"], inline["column"]) == (7, 45), inline  # the key inside the inline table

    after(proc, lambda: save_in_place(scene, SCENE), "reloaded")
    warning = after(proc, scene.unlink, "warning", "error")
    assert warning["event"] == "warning", warning
    assert warning["message"].startswith(f"{scene}: the scene file was deleted"), warning
    assert "manifest" not in warning["message"]
    after(proc, lambda: scene.write_text(SCENE), "reloaded")


def test_scene_json_errors_carry_line_and_column(start, tmp_path):
    scene = tmp_path / "scene.json"
    good = '{"objects": [\n  {"shape": "sphere", "args": [1.0]}\n]}\n'
    scene.write_text(good)
    proc = start(scene)
    _, syntax = error_after(proc, scene, good.replace("[1.0]", "[1.0,]"))
    assert (syntax["file"], syntax["line"], syntax["column"]) == (str(scene), 2, 36), syntax
    assert syntax["message"].startswith("not valid JSON: Expecting value"), syntax
    _, semantic = error_after(proc, scene, good.replace('"sphere"', '"cube"'))
    assert (semantic["line"], semantic["column"]) == (2, 4), semantic  # the "shape" key


def test_reloader_names_a_deleted_include_once_and_still_reports_a_new_failure(ctx, tmp_path):
    main, inc = tmp_path / "main.glsl", tmp_path / "inc.glsl"
    body = "void mainImage(out vec4 c, in vec2 p) { c = vec4(f()); }\n"
    inc.write_text("float f() { return 0.5; }\n")
    main.write_text('#include "inc.glsl"\n' + body)
    reloader = ProgramReloader(ctx, main, glsl_version="300es")
    try:
        assert reloader.load().kind == "reloaded"
        inc.unlink()
        gone = reloader.load()
        assert gone.kind == "unreadable", gone
        assert gone.message.startswith(f"{inc.resolve()}: the include file was deleted or renamed away"), gone
        assert reloader.load().kind == "unchanged", "said once"
        main.write_text('#include "other.glsl"\n#include "inc.glsl"\n' + body)  # another failure meanwhile
        other = reloader.load()
        assert other.kind == "error" and "'other.glsl'" in other.diagnostics[0].message, other
        assert reloader.load().kind == "unchanged"
        main.write_text('#include "inc.glsl"\n' + body)
        inc.write_text("float f() { return 0.5; }\n")
        assert reloader.load().kind == "reloaded", "back: the same content as before reloads"
    finally:
        reloader.release()


def test_reloader_does_not_report_a_file_read_in_mid_save(ctx, tmp_path, monkeypatch):
    """A look that reads a file its editor has just truncated sees an empty file; by the time the error would be
    reported the file is whole again. That is a save in progress, not an error: its own report looks again."""
    import shadertoy_local.project.loaders as loaders

    shader = tmp_path / "main.glsl"
    good = "void mainImage(out vec4 c, in vec2 p) { c = vec4(0.25); }\n"
    shader.write_text(good)
    reloader = ProgramReloader(ctx, shader, glsl_version="300es")
    real = loaders.load_project

    def read_while_the_editor_writes(*args, **kwargs):
        try:
            return real(*args, **kwargs)
        finally:
            shader.write_text(good.replace("0.25", "0.5"))  # the rest of the save lands meanwhile

    try:
        assert reloader.load().kind == "reloaded"
        shader.write_text("")  # the editor truncated the file
        monkeypatch.setattr(loaders, "load_project", read_while_the_editor_writes)
        assert reloader.load().kind == "unchanged", "no error, no warning for a half-saved file"
        monkeypatch.setattr(loaders, "load_project", real)
        assert reloader.load().kind == "reloaded" and not reloader.failed  # the save's own report
    finally:
        reloader.release()


def test_paused_title_and_frame_number_match_the_frame_on_screen(start, tmp_path):
    shader = tmp_path / "frames.glsl"
    shader.write_text(FRAME_PROBE)
    proc = start(shader, "--trace-pixels", "1", "--screenshot-dir", str(tmp_path))
    proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] >= 20)
    time.sleep(0.6)
    assert re.search(r" - \d+ fps, [\d.]+ ms GPU - shadertoy-local$", title(proc)), title(proc)

    proc.focus()
    proc.xdotool("key", "ctrl+p")
    proc.wait_for(lambda e: any("paused at" in line for line in proc.stderr), timeout=5)
    said = next(line for line in proc.stderr if "paused at" in line)
    frame = int(re.search(r"iFrame (\d+)", said)[1])  # type: ignore[index]
    time.sleep(0.7)  # longer than the title's refresh interval: a stale fps would have come back by now
    shown = proc.since(0, "frame")[-1]
    r, g, _ = shown["pixels"][0]
    assert shown["frame"] == frame and r * 256 + g == frame, (said, shown)
    name = title(proc)
    assert f"[paused at iFrame {frame}]" in name and "fps" not in name, name

    mark = proc.mark()
    proc.xdotool("key", "ctrl+s")
    shot = proc.wait_for(lambda e: e["event"] == "screenshot", since=mark)
    assert shot["frame"] == frame and Path(shot["path"]).name == f"frames_{frame:05d}.png", shot
    r, g, _ = Image.open(shot["path"]).convert("RGB").getpixel((0, 0))
    assert r * 256 + g == frame, "the screenshot holds the frame the message and the title name"

    proc.xdotool("key", "ctrl+period")  # a step while paused: the title follows the new frame
    stepped = proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] == frame + 1, since=mark)
    assert stepped["frame"] == frame + 1
    time.sleep(0.2)
    assert f"[paused at iFrame {frame + 1}]" in title(proc)

    proc.xdotool("key", "ctrl+p")
    proc.wait_for(lambda e: e["event"] == "frame" and e["frame"] > frame + 10, since=mark)
    time.sleep(0.7)
    name = title(proc)
    assert "paused" not in name and re.search(r" - \d+ fps, ", name), name


def test_help_shows_the_sequence_pattern_and_every_project_form(capsys):
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "record", "--help"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    record = " ".join(proc.stdout.split())  # argparse wraps lines: compare with single spaces
    assert "frames/%05d.png" in record and "%%" not in record
    for command in ("render", "run", "record"):
        if command == "record":
            text = record
        else:  # the same parser in-process, to keep the test fast
            with pytest.raises(SystemExit):
                main([command, "--help"])
            text = " ".join(capsys.readouterr().out.split())
        for form in (".glsl", "Shadertoy .json", "shadertoy.toml manifest", "folder", "scene file (.toml or .json"):
            assert form in text, (command, form)


def test_readme_says_how_to_install_pytest_for_snapshots():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert any(r.startswith("pytest>") for r in extras["test"]), "the [test] extra brings pytest"
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Snapshot tests for your shaders", 1)[1].split("\n## ", 1)[0]
    assert 'pip install "shadertoy-local[test]"' in section and 'pip install "pytest' in section


def test_a_toml_syntax_error_on_the_command_line_is_one_clickable_line(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text("[[objects]\nshape = 1\n")
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(scene), "-o",
                           str(tmp_path / "x.png")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr == f"{scene}:1:10: error: not valid TOML: Expected ']]' at the end of an array declaration\n"
