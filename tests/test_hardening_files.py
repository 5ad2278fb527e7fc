"""Recordings and files lose nothing, and bad record/sound settings are one line.

- the last step of a recording never replaces a file it did not check (no-replace commit; the new file is kept);
- temporary files a killed recording left are removed by the next run to the same name;
- scene import-course writes only inside -o, never overwrites without --force, and every malformed JSON is one line;
- a PNG sequence that cannot write a frame stops there with no later frame after the gap;
- a sequence pattern must end in .png; a frame rate, encoder or pixel format the format cannot hold is refused;
- a GIF above 50 fps is resampled to 50 fps (20 ms delays, the shortest browsers honour) and says so.
"""

from __future__ import annotations

import copy
import errno
import json
import os
import re
import resource
import subprocess
import sys
import time
import wave
from pathlib import Path
from typing import Any

import av
import numpy as np
import pytest
from PIL import Image

from shadertoy_local import Pass, Project, ShaderSource
from shadertoy_local.cli import main
from shadertoy_local.errors import OutputError, ShadertoyLocalError
from shadertoy_local.output.files import atomic_write
from shadertoy_local.output.record import RecordOptions, record
from shadertoy_local.output.sound import render_sound, sound_blocks, write_wav
from shadertoy_local.output.video import check_destination, gif_plan, open_writer

PY = [sys.executable, "-m", "shadertoy_local"]
GRADIENT = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, fract(iTime), 1.0); }"
# Each frame one grey level, 8 * iFrame: exact through a GIF's palette, so a GIF frame names its recorded frame.
FRAME_GREY = "void mainImage(out vec4 c, in vec2 p) { c = vec4(vec3(float(iFrame) * 8.0 / 255.0), 1.0); }"
SLOW = ("void mainImage(out vec4 c, in vec2 p) { float s = 0.0;"
        " for (int i = 0; i < 400; i++) s += sin(p.x * 0.01 + float(i) + iTime); c = vec4(vec3(s * 0.001), 1.0); }")


def project(code: str = GRADIENT) -> Project:
    return Project.build(image=Pass.image(ShaderSource(code, "t.glsl")))


def cli(*args: str, cwd: Path, **kw: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*PY, *args], capture_output=True, text=True, cwd=cwd, timeout=120, **kw)


def one_line_error(proc: subprocess.CompletedProcess[str]) -> str:
    """The single stderr line of a usage error (exit 2, no traceback)."""
    err = proc.stderr.strip()
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    return err


def decoded_frames(path: Path) -> list[float]:
    """The presentation times of the frames a video decodes to."""
    with av.open(str(path)) as c:
        return [float(f.time) for f in c.decode(c.streams.video[0])]


def frame(k: int, size: tuple[int, int] = (16, 16)) -> np.ndarray:
    rgba = np.zeros((size[1], size[0], 4), np.uint8)
    rgba[..., 0], rgba[..., 3] = 10 * k, 255
    rgba[:, : k + 1, 1] = 200
    return rgba


# ---- 1. the final step refuses to replace what it did not check ---------------------------------------------------

@pytest.mark.parametrize("name", ["x.mp4", "x.gif"])
def test_a_file_that_appears_during_a_recording_is_kept_and_so_is_the_recording(tmp_path, name):
    out = tmp_path / name
    writer = open_writer(str(out), (16, 16), 30.0)
    for k in range(3):
        writer.write(frame(k))
    out.write_bytes(b"theirs")  # another program writes the path after our check, before our commit
    with pytest.raises(OutputError, match=r"appeared while this was being written .* the new file is .*x\.new\."):
        writer.close()
    assert out.read_bytes() == b"theirs"
    kept = tmp_path / f"x.new{out.suffix}"
    if name.endswith(".mp4"):
        assert len(decoded_frames(kept)) == 3
    else:
        with Image.open(kept) as im:
            assert im.n_frames == 3
    assert not [p for p in tmp_path.iterdir() if ".part" in p.name]
    # With force the finished file replaces what is there, as before.
    forced = open_writer(str(out), (16, 16), 30.0, force=True)
    forced.write(frame(0))
    forced.close()
    assert out.read_bytes() != b"theirs"


def test_a_frame_file_that_appears_stops_the_sequence_with_nothing_after_it(tmp_path):
    (tmp_path / "0002.png").write_bytes(b"theirs")
    writer = open_writer(str(tmp_path / "%04d.png"), (16, 16), 30.0)
    with pytest.raises(OutputError, match=r"0002\.png: frame 2: .*0002\.new\.png.*frames 0\.\.1 are complete"):
        for k in range(6):
            writer.write(frame(k))
        writer.close()
    writer.close()  # closing after the failure cleans up and raises nothing more
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["0000.png", "0001.png", "0002.new.png", "0002.png"], names
    assert (tmp_path / "0002.png").read_bytes() == b"theirs"


def test_without_hard_links_the_name_is_reserved_with_o_excl(tmp_path, monkeypatch):
    """Where os.link is refused (FAT, some network shares) the no-replace rule still holds."""
    def no_links(src: object, dst: object) -> None:
        raise OSError(errno.EPERM, "Operation not permitted")

    monkeypatch.setattr(os, "link", no_links)
    data = b"new"
    atomic_write(tmp_path / "a.txt", lambda f: f.write(data), replace=False)
    assert (tmp_path / "a.txt").read_bytes() == b"new"
    with pytest.raises(OutputError, match=r"a\.txt appeared while .* the new file is .*a\.new\.txt"):
        atomic_write(tmp_path / "a.txt", lambda f: f.write(b"second"), replace=False)
    assert (tmp_path / "a.txt").read_bytes() == b"new" and (tmp_path / "a.new.txt").read_bytes() == b"second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.new.txt", "a.txt"]


def test_two_recordings_to_one_path_never_lose_one(tmp_path):
    (tmp_path / "s.glsl").write_text(SLOW)
    args = [*PY, "record", "s.glsl", "-o", "x.mp4", "--size", "64x36", "--frames", "40", "--events"]
    procs = [subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    results = [(p.communicate(timeout=120)[1], p.returncode) for p in procs]
    codes = sorted(code for _, code in results)
    assert codes == [0, 2], results
    failed = next(err for err, code in results if code == 2)
    # One error line; a "note:" may say that the other run's temporary file was found (and left alone).
    errors = [line for line in failed.strip().splitlines() if not line.startswith("note: ")]
    assert "Traceback" not in failed and len(errors) == 1, failed
    assert len(decoded_frames(tmp_path / "x.mp4")) == 40
    if "appeared while" in failed:  # both passed the check: the second one's recording is kept beside
        assert "x.new.mp4" in failed and len(decoded_frames(tmp_path / "x.new.mp4")) == 40
    else:  # the second one started after the first had finished
        assert "already exists" in failed


def test_cli_keeps_a_file_written_at_the_output_during_the_recording(tmp_path):
    (tmp_path / "s.glsl").write_text(SLOW)
    proc = subprocess.Popen([*PY, "record", "s.glsl", "-o", "x.webm", "--size", "64x36", "--frames", "60",
                             "--events"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60  # the temporary file exists: every check is done, rendering has begun
    while not list(tmp_path.glob(f".x.webm.{proc.pid}-*.part.webm")) and time.monotonic() < deadline:
        time.sleep(0.02)
    (tmp_path / "x.webm").write_bytes(b"precious")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    assert "x.webm appeared while" in err and "x.new.webm" in err and len(err.strip().splitlines()) == 1, err
    assert (tmp_path / "x.webm").read_bytes() == b"precious"
    assert len(decoded_frames(tmp_path / "x.new.webm")) == 60


# ---- 2. temporary files of a killed recording ----------------------------------------------------------------------

def test_the_next_run_removes_what_a_killed_recording_left(tmp_path):
    (tmp_path / "s.glsl").write_text(SLOW)
    proc = subprocess.Popen([*PY, "record", "s.glsl", "-o", "k.mp4", "--size", "160x90", "--frames", "100000",
                             "--events"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and '"event": "start"' in proc.stdout.readline()
    pattern = re.compile(rf"\.k\.mp4\.{proc.pid}-[a-z0-9_]+\.part\.mp4")
    deadline = time.monotonic() + 60
    while not [p for p in tmp_path.iterdir() if pattern.fullmatch(p.name)] and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.kill()
    proc.communicate(timeout=30)
    left = [p for p in tmp_path.iterdir() if pattern.fullmatch(p.name)]
    assert len(left) == 1, sorted(p.name for p in tmp_path.iterdir())
    # A part file of a process that still runs (this one) is left alone and named.
    live = tmp_path / f".k.mp4.{os.getpid()}-abc123.part.mp4"
    live.write_bytes(b"in progress")
    again = cli("record", "s.glsl", "-o", "k.mp4", "--size", "16x16", "--frames", "2", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert f"note: removed {left[0].name}" in again.stderr and "interrupted recording" in again.stderr
    assert f"belongs to process {os.getpid()}, which still runs" in again.stderr
    assert not left[0].exists() and live.exists() and len(decoded_frames(tmp_path / "k.mp4")) == 2


def test_stale_frame_parts_of_a_sequence_are_found_by_its_pattern(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)  # a process that has exited
    stale = tmp_path / f".0003.png.{pid}-x1y2.part.png"
    other = tmp_path / f".0003.png.{pid}-x1y2.part.mp4"  # not a part of this sequence's frames
    foreign = tmp_path / f".notes.txt.{pid}-x1y2.part.txt"
    for f in (stale, other, foreign):
        f.write_bytes(b"x")
    notes = check_destination(str(tmp_path / "%04d.png"), force=False, indices=range(5))
    assert notes == [f"removed {stale}, left by an interrupted recording (its process no longer exists)"]
    assert not stale.exists() and other.exists() and foreign.exists()


# ---- 3. scene import-course ----------------------------------------------------------------------------------------

SETTINGS = {"backgroundColor": [0.1, 0.5, 0.9], "maxMarchingSteps": 100, "showFloor": 1, "mandelbulb": 0,
            "weirdScene": 0, "farPlane": 100, "softShadowK": 0.24, "marchingStep": 1, "outlinePostProcess": 0,
            "outlineWidth": 0.04, "sunColor": [0.9, 1, 0.7], "backgroundColor2": [0.7, 0.75, 0.85],
            "backgroundColor3": [0.1, 0.1, 0.1]}
SPHERE = {"type": "sphere", "position": [0.5, 2, -1.2, 0], "size": [1, 1, 1, 0.43], "rotation_deg": [0, 0, 0, 0],
          "op": [0.09, 0.2, 0.0, 0.0], "color": [0, 1, 0.5, 0], "animate_position": [0, 0, 0, 0],
          "animate_rotation": [0, 0, 0, 0]}


def course(**scenes: Any) -> dict[str, Any]:
    return {"scenes": scenes or {"Main": {"shapes": [copy.deepcopy(SPHERE)], "settings": copy.deepcopy(SETTINGS)}}}


def test_import_course_names_stay_inside_the_output_folder(tmp_path, capsys):
    out = tmp_path / "a" / "b" / "out"
    names = ("../../escaped", "/tmp/absolute", "sub/dir", ".hidden", "new\nline", "x" * 65, "")
    for i, name in enumerate(names):
        src = tmp_path / f"c{i}.json"
        src.write_text(json.dumps(course(**{name: course()["scenes"]["Main"]})))
        if i == 0:  # the issue's example as a real process, the others through main() in-process
            err = one_line_error(cli("scene", "import-course", str(src), "-o", str(out), cwd=tmp_path))
        else:
            assert main(["scene", "import-course", str(src), "-o", str(out)]) == 2
            err = capsys.readouterr().err.strip()
        assert "is not a plain name" in err and len(err.splitlines()) == 1, err
    files = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert files == [f"c{i}.json" for i in range(len(names))], files  # nothing written, inside -o or outside it
    src = tmp_path / "c.json"
    # Two names that give one file (on a case-insensitive disk too) are refused, not one lost.
    src.write_text(json.dumps(course(Union=course()["scenes"]["Main"], union=course()["scenes"]["Main"])))
    assert "would both be written as union.toml" in one_line_error(
        cli("scene", "import-course", str(src), "-o", str(out), cwd=tmp_path))


def test_import_course_never_overwrites_without_force(tmp_path):
    src = tmp_path / "c.json"
    src.write_text(json.dumps(course(Main=course()["scenes"]["Main"], Sphere=course()["scenes"]["Main"])))
    out = tmp_path / "out"
    assert cli("scene", "import-course", str(src), "-o", str(out), cwd=tmp_path).returncode == 0
    (out / "sphere.toml").write_text("# my edits\n")
    (out / "main.toml").unlink()
    err = one_line_error(cli("scene", "import-course", str(src), "-o", str(out), cwd=tmp_path))
    assert "sphere.toml already exists: pass --force" in err and "nothing was written" in err
    assert (out / "sphere.toml").read_text() == "# my edits\n" and not (out / "main.toml").exists()
    proc = cli("scene", "import-course", str(src), "-o", str(out), "--force", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (out / "sphere.toml").read_text().startswith("# The course scene 'Sphere'") and (out / "main.toml").exists()


def _malformed() -> list[tuple[str, Any]]:
    """(label, JSON value) for wrong types at every level, missing keys, nulls, huge numbers and NaN."""
    cases: list[tuple[str, Any]] = [("top level a list", [1, 2]), ("top level null", None), ("top level a number", 3),
                                    ("no scenes", {}), ("scenes a list", {"scenes": [1]}),
                                    ("scenes null", {"scenes": None}), ("scene a string", {"scenes": {"Main": "x"}}),
                                    ("nested too deep", "DEEP")]
    wrong = [None, "1", [], {}, 1e400, float("nan"), 10**400, [[1]]]  # true/false count as 1/0, as JS

    def variant(label: str, edit: Any) -> None:
        doc = course()
        edit(doc["scenes"]["Main"])
        cases.append((label, doc))

    for key in ("shapes", "settings"):
        variant(f"scene without {key}", lambda s, k=key: s.pop(k))
        for bad in (None, "x", 7, [1] if key == "settings" else {"a": 1}):
            variant(f"{key} = {bad!r}", lambda s, k=key, b=bad: s.__setitem__(k, b))
    variant("shape a number", lambda s: s["shapes"].__setitem__(0, 5))
    variant("shape null", lambda s: s["shapes"].__setitem__(0, None))
    for field in ("type", "position", "size", "op", "color", "animate_rotation"):
        variant(f"shape without {field}", lambda s, f=field: s["shapes"][0].pop(f))
    for field in ("position", "op", "animate_position"):
        for bad in wrong[:4] + [[1, 2, 3, 4, 5]]:
            variant(f"{field} = {bad!r}", lambda s, f=field, b=bad: s["shapes"][0].__setitem__(f, b))
        for bad in (None, "1", 1e400, float("nan"), float("-inf"), 10**400, 1e39, [1]):
            variant(f"{field}[1] = {bad!r}", lambda s, f=field, b=bad: s["shapes"][0][f].__setitem__(1, b))
    for bad in (None, 3, "cone", ["sphere"]):
        variant(f"type = {bad!r}", lambda s, b=bad: s["shapes"][0].__setitem__("type", b))
    for key in ("maxMarchingSteps", "farPlane", "sunColor"):
        variant(f"settings without {key}", lambda s, k=key: s["settings"].pop(k))
        for bad in wrong:
            variant(f"{key} = {bad!r}", lambda s, k=key, b=bad: s["settings"].__setitem__(k, b))
    variant("maxMarchingSteps huge", lambda s: s["settings"].__setitem__("maxMarchingSteps", 1e30))
    variant("sunColor[0] = nan", lambda s: s["settings"]["sunColor"].__setitem__(0, float("nan")))
    return cases


MALFORMED = _malformed()


def test_a_valid_minimal_course_imports(tmp_path):
    """The fuzz below starts from this document: it must import, so every failure there is the mutation's."""
    (tmp_path / "c.json").write_text(json.dumps(course()))
    assert main(["scene", "import-course", str(tmp_path / "c.json"), "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "main.toml").is_file()


def test_every_malformed_course_json_is_one_line(tmp_path, capsys):
    """Through the CLI's main() in-process (a subprocess each would take a minute); a few run as real processes
    below."""
    assert len(MALFORMED) > 90
    for i, (label, doc) in enumerate(MALFORMED):
        src = tmp_path / f"bad{i}.json"
        src.write_text("[" * 100_000 + "]" * 100_000 if doc == "DEEP" else json.dumps(doc))
        code = main(["scene", "import-course", str(src), "-o", str(tmp_path / f"out{i}")])
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1 and f"bad{i}.json" in err, (label, code, err)
        assert "Traceback" not in err and "Error(" not in err, (label, err)  # no exception reprs either
        assert not (tmp_path / f"out{i}").exists(), label


def test_malformed_course_json_as_a_real_process(tmp_path):
    picks = {"scenes a list": "'scenes': expected scenes by name", "position[1] = None":
             "scenes.Main.shapes[0].position[1]: expected a number, got null",
             "op[1] = nan": "scenes.Main.shapes[0].op[1]: NaN is not a finite number",
             "maxMarchingSteps = inf": "maxMarchingSteps: Infinity is not a finite number",
             "nested too deep": "nested too deeply"}
    for label, doc in MALFORMED:
        if label in picks:
            src = tmp_path / "bad.json"
            src.write_text("[" * 100_000 + "]" * 100_000 if doc == "DEEP" else json.dumps(doc))
            err = one_line_error(cli("scene", "import-course", str(src), "-o", str(tmp_path / "o"), cwd=tmp_path))
            assert picks.pop(label).replace("'scenes'", "scenes") in err.replace("'scenes'", "scenes"), (label, err)
    assert not picks


# ---- 4. PNG sequences on a full disk, patterns, frame rates --------------------------------------------------------

def test_a_sequence_that_cannot_write_a_frame_stops_there_with_no_gap(tmp_path):
    """Frame 3 is noise (a PNG of ~12 KB), the others one colour (~100 bytes); RLIMIT_FSIZE of 4 KB makes writing
    frame 3 fail with EFBIG, as a disk that fills there, while frames 4.. would fit again."""
    (tmp_path / "s.glsl").write_text(
        "void mainImage(out vec4 c, in vec2 p) { float n = fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453);"
        " c = iFrame == 3 ? vec4(vec3(n), 1.0) : vec4(0.2, 0.4, 0.6, 1.0); }")
    (tmp_path / "seq").mkdir()

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    proc = cli("record", "s.glsl", "-o", "seq/%04d.png", "--size", "64x64", "--frames", "12", cwd=tmp_path,
               preexec_fn=limit, env={**os.environ, "MESA_SHADER_CACHE_DISABLE": "true"})
    err = one_line_error(proc)
    assert "seq/0003.png: frame 3: cannot write it: File too large" in err and "frames 0..2 are complete" in err, err
    assert sorted(p.name for p in (tmp_path / "seq").iterdir()) == ["0000.png", "0001.png", "0002.png"]


def test_a_sequence_pattern_must_end_in_png(tmp_path):
    (tmp_path / "s.glsl").write_text(GRADIENT)
    err = one_line_error(cli("record", "s.glsl", "-o", "x%03d.mp4", "--size", "16x16", "--frames", "3",
                             cwd=tmp_path))
    assert "must end in .png" in err and "x%03d.png" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.glsl"]


@pytest.mark.parametrize("suffix", [".mp4", ".mov", ".mkv", ".webm"])
def test_the_fastest_rate_a_video_takes_decodes_every_frame(ctx, tmp_path, suffix):
    """1000 fps (the limit: timestamps are milliseconds) still decodes all frames at distinct times; three
    frames at 5000 fps in an .mp4 decoded as none before the limit."""
    out = tmp_path / f"v{suffix}"
    record(ctx, project(), str(out), RecordOptions(size=(16, 16), fps=1000.0, frames=3))
    times = decoded_frames(out)
    assert len(times) == 3 and times == sorted(set(times)), times
    with pytest.raises(OutputError, match=r"1e\+06 fps is more than this format can hold .* 0\.001 to 1000"):
        record(ctx, project(), str(tmp_path / f"w{suffix}"), RecordOptions(size=(16, 16), fps=1e6, frames=3))
    assert not (tmp_path / f"w{suffix}").exists()


# ---- 5. GIF delays a browser honours -------------------------------------------------------------------------------

def test_a_gif_above_50_fps_plays_at_50_with_20_ms_delays(tmp_path):
    (tmp_path / "g.glsl").write_text(FRAME_GREY)
    proc = cli("record", "g.glsl", "-o", "g.gif", "--size", "8x8", "--frames", "30", "--fps", "60", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "note: g.gif plays at 50 fps: 25 of the 30 frames, 20 ms each" in proc.stderr
    with Image.open(tmp_path / "g.gif") as im:
        delays, greys = [], []
        for j in range(im.n_frames):
            im.seek(j)
            delays.append(im.info["duration"])
            greys.append(int(np.asarray(im.convert("RGB"))[0, 0, 0]))
    assert delays == [20] * 25 and sum(delays) == 500  # 30 frames at 60 fps: 0.5 s
    # GIF frame j shows the recorded frame nearest to j/50 s: round(1.2 j).
    assert greys == [8 * min(29, round(1.2 * j)) for j in range(25)]
    assert gif_plan(3, 1e6) == ([0], [2]) and gif_plan(4, 30.0) == ([0, 1, 2, 3], [3, 4, 3, 3])


# ---- 6. record and sound settings: one line, exit 2, before any work -----------------------------------------------

BAD_COMMANDS = {  # the issue's list, each as a real process
    "record --fps 1e-320": (["record", "s.glsl", "-o", "a.mp4", "--fps", "1e-320"], "--fps"),
    "record --fps 1e308": (["record", "s.glsl", "-o", "a.mp4", "--fps", "1e308"], "--fps"),
    "record --fps 1e6": (["record", "s.glsl", "-o", "a.mp4", "--fps", "1000000", "--frames", "3"], "1000"),
    "record --duration 1e308": (["record", "s.glsl", "-o", "a.mp4", "--duration", "1e308"], "--duration"),
    "record --codec bogus": (["record", "s.glsl", "-o", "a.mp4", "--codec", "bogus"], "not an encoder"),
    "record --pix-fmt bogus": (["record", "s.glsl", "-o", "a.mp4", "--pix-fmt", "bogus"], "not a pixel format"),
    "record x.mkv --codec png": (["record", "s.glsl", "-o", "x.mkv", "--codec", "png"], "cannot hold png"),
    "record --codec aac": (["record", "s.glsl", "-o", "a.mp4", "--codec", "aac"], "audio encoder"),
    "sound --duration 1e308": (["sound", "snd.glsl", "-o", "a.wav", "--duration", "1e308"], "--duration"),
    "sound --duration 86400": (["sound", "snd.glsl", "-o", "a.wav", "--duration", "86400"], "24347 s"),
}
BAD_IN_PROCESS = {  # more of the same kind, through main() (the CLI in-process)
    "record --duration 1e30": (["record", "s.glsl", "-o", "a.mp4", "--duration", "1e30"], "32-bit"),
    "record --frames 2**31": (["record", "s.glsl", "-o", "a.mp4", "--frames", "2147483648"], "--frames"),
    "record --pix-fmt rgb24": (["record", "s.glsl", "-o", "a.mp4", "--pix-fmt", "rgb24"], "does not take"),
    "record x.gif --codec": (["record", "s.glsl", "-o", "x.gif", "--codec", "libx264"], "videos"),
    "record x.webp --fps 2000": (["record", "s.glsl", "-o", "x.webp", "--fps", "2000"], "whole milliseconds"),
    "record x.gif --fps 0.001": (["record", "s.glsl", "-o", "x.gif", "--fps", "0.001"], "655.35 s"),
    "record --duration 1e-9": (["record", "s.glsl", "-o", "a.mp4", "--duration", "1e-9"], "less than one frame"),
}


def test_bad_record_and_sound_settings_are_one_line_before_any_work(tmp_path):
    (tmp_path / "s.glsl").write_text(GRADIENT)
    (tmp_path / "snd.glsl").write_text("vec2 mainSound(in int s, float t) { return vec2(sin(6.2831 * 440.0 * t)); }")
    procs = {label: subprocess.Popen([*PY, *args], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True) for label, (args, _) in BAD_COMMANDS.items()}
    for label, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        err = one_line_error(subprocess.CompletedProcess(proc.args, proc.returncode, out, err))
        assert BAD_COMMANDS[label][1] in err, (label, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.glsl", "snd.glsl"]  # nothing written, no part files


def test_more_bad_record_settings_in_process(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.glsl").write_text(GRADIENT)
    for label, (args, expected) in BAD_IN_PROCESS.items():
        try:
            code = main(args)
        except SystemExit as exc:  # argparse's refusals
            code = int(exc.code or 0)
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1 and expected in err, (label, code, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.glsl"]


@pytest.mark.parametrize(("kwargs", "named"), [
    ({"fps": float("nan")}, "fps"), ({"fps": 0.0}, "fps"), ({"fps": 1e-320}, "fps"), ({"frames": 2.5}, "frames"),
    ({"frames": 0}, "frames"), ({"size": "16x16"}, "size"), ({"size": (16, -1)}, "size height"),
    ({"start": float("inf")}, "start"), ({"warmup": -1}, "warmup"), ({"ssaa": 9}, "ssaa"),
    ({"frame_range": "0:3"}, "frame_range"), ({"date": (1, 2)}, "date"), ({"codec": 5}, "codec"),
    ({"crf": 2.5}, "crf"), ({"lossless": "yes"}, "lossless"), ({"keys": "A@1"}, "keys"),
])
def test_record_options_refuse_bad_values_at_construction_naming_them(kwargs, named):
    with pytest.raises(ShadertoyLocalError, match=f"RecordOptions {named}"):
        RecordOptions(**kwargs)


def test_record_options_from_the_issue():
    with pytest.raises(ShadertoyLocalError, match="RecordOptions fps .* got nan"):
        RecordOptions(fps=float("nan"), frames=2, size=(16, 16))
    with pytest.raises(ShadertoyLocalError, match="RecordOptions frames must be a whole number, got float 2.5"):
        RecordOptions(fps=30.0, frames=2.5, size=(16, 16))  # type: ignore[arg-type]
    with pytest.raises(ShadertoyLocalError, match="RecordOptions size must be"):
        RecordOptions(fps=30.0, frames=2, size="16x16")  # type: ignore[arg-type]
    assert RecordOptions(size=[16, 16], fps=30).size == (16, 16)  # type: ignore[arg-type]


def test_sound_streams_to_the_wav_block_by_block(ctx, tmp_path):
    """write_wav of the blocks as they come equals write_wav of the whole array (13 s: three blocks)."""
    code = "vec2 mainSound(in int samp, float time) { return vec2(sin(float(samp) * 0.01), fract(time)); }"
    prog = Project.build(image=Pass.image(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.0); }")),
                         sound=Pass.sound(ShaderSource(code, "s.glsl")))
    whole = write_wav(tmp_path / "whole.wav", render_sound(ctx, prog, duration=13.0))
    streamed = write_wav(tmp_path / "streamed.wav", sound_blocks(ctx, prog, duration=13.0))
    assert whole.read_bytes() == streamed.read_bytes()
    with wave.open(str(streamed)) as w:
        assert w.getnframes() == 13 * 44100

