"""Recording: decoded outputs have the right frames, rate, duration and size; timing is exact; nothing is lost."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import av
import numpy as np
import pytest
from PIL import Image

from shadertoy_local import Input, Pass, Project, ShaderSource
from shadertoy_local.errors import OutputError
from shadertoy_local.output.record import RecordOptions, iter_frames, record

# Pixel x = 0: iTime * 1000 and iFrame in two bytes each (exact in a lossless video); elsewhere a moving gradient.
TIMING = """
vec3 enc(float v) { return vec3(floor(v / 256.0), mod(v, 256.0), 0.0) / 255.0; }
void mainImage(out vec4 c, in vec2 p) {
    if (p.x < 1.0) { c = vec4(enc(floor(iTime * 1000.0 + 0.5)), 1.0); return; }
    if (p.x < 2.0) { c = vec4(enc(float(iFrame)), 1.0); return; }
    c = vec4(p / iResolution.xy, 0.5 + 0.5 * sin(iTime * 3.0), 1.0);
}
"""


def decode(arr: np.ndarray, x: int) -> int:
    r, g = int(arr[-1, x, 0]), int(arr[-1, x, 1])  # bottom row
    return r * 256 + g


def project(code: str = TIMING) -> Project:
    return Project.build(image=Pass.image(ShaderSource(code, "timing.glsl")))


def cli(*args: str, cwd: Path, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *args], capture_output=True, cwd=cwd,
                          timeout=300, **kw)


class StreamInfo:
    def __init__(self, stream) -> None:
        codec = stream.codec_context   # the stream's own width and height are deprecated in PyAV 19
        self.width, self.height, self.average_rate = codec.width, codec.height, stream.average_rate


def video_frames(path: Path) -> tuple[list[np.ndarray], StreamInfo, float]:
    with av.open(str(path)) as c:
        s = c.streams.video[0]
        frames = [f.to_ndarray(format="rgb24") for f in c.decode(s)]
        return frames, StreamInfo(s), float(c.duration or 0) / 1e6


@pytest.mark.parametrize("suffix", [".mp4", ".webm", ".mov", ".mkv"])
def test_video_frame_count_rate_duration_and_size(ctx, tmp_path, suffix):
    out = tmp_path / f"v{suffix}"
    result = record(ctx, project(), str(out), RecordOptions(size=(64, 36), fps=30.0, frames=45))
    assert result.frames == 45 and not result.interrupted
    frames, stream, duration = video_frames(out)
    assert len(frames) == 45 and (stream.width, stream.height) == (64, 36)
    assert stream.average_rate == 30
    assert duration == pytest.approx(1.5, abs=0.04)


def test_ten_seconds_at_sixty_fps_is_600_frames_that_play_for_ten_seconds(tmp_path):
    (tmp_path / "s.glsl").write_text(TIMING)
    proc = cli("record", "s.glsl", "-o", "ten.mp4", "--size", "32x18", "--duration", "10", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    frames, stream, duration = video_frames(tmp_path / "ten.mp4")
    assert len(frames) == 600 and stream.average_rate == 60 and duration == pytest.approx(10.0, abs=0.02)


def test_exact_time_frame_and_warmup_in_a_lossless_video(ctx, tmp_path):
    out = tmp_path / "exact.mp4"
    opts = RecordOptions(size=(64, 36), fps=25.0, frames=20, start=1.5, warmup=7, lossless=True)
    record(ctx, project(), str(out), opts)
    frames, stream, _ = video_frames(out)
    for k, frame in enumerate(frames):
        assert decode(frame, 0) == round((1.5 + k / 25.0) * 1000) and decode(frame, 1) == 7 + k
    # The lossless mode matches the recorder's own frames within 1/255.
    reference = list(iter_frames(ctx, project(), opts))
    assert max(int(np.abs(a.astype(int) - b.astype(int)).max()) for a, b in zip(frames, reference, strict=True)) <= 1


@pytest.mark.parametrize("suffix", [".gif", ".webp", ".apng"])
def test_animated_images_have_the_right_durations(ctx, tmp_path, suffix):
    out = tmp_path / f"a{suffix}"
    record(ctx, project(), str(out), RecordOptions(size=(32, 18), fps=30.0, frames=12))
    with Image.open(out) as im:
        assert im.n_frames == 12 and im.size == (32, 18)
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            im.load()  # WebP fills in the duration when the frame is loaded
            durations.append(im.info["duration"])
    assert sum(durations) == pytest.approx(400.0, abs=1.0)  # 12 frames at 30 fps
    if suffix == ".gif":
        assert set(durations) <= {30, 40}  # whole centiseconds whose sum keeps the pace


def test_png_sequence_is_byte_identical_to_render(tmp_path):
    demo = tmp_path / "demo.glsl"
    demo.write_text(TIMING)
    proc = cli("record", "demo.glsl", "-o", "seq/%04d.png", "--size", "48x27", "--frames", "4", "--fps", "20",
               "--date", "2024,0,1,0", cwd=tmp_path, env={**os.environ})
    assert proc.returncode == 2 and b"does not exist" in proc.stderr  # refused before any work
    (tmp_path / "seq").mkdir()
    proc = cli("record", "demo.glsl", "-o", "seq/%04d.png", "--size", "48x27", "--frames", "4", "--fps", "20",
               "--date", "2024,0,1,0", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    for k in range(4):
        single = tmp_path / f"r{k}.png"
        proc = cli("render", "demo.glsl", "-o", str(single), "--size", "48x27", "--frame", str(k), "--fps", "20",
                   "--date", "2024,0,1,0", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr.decode()
        assert (tmp_path / "seq" / f"{k:04d}.png").read_bytes() == single.read_bytes(), k


def test_frame_range_parts_join_to_the_single_run(tmp_path):
    (tmp_path / "s.glsl").write_text(TIMING)
    common = ["--size", "64x36", "--frames", "30", "--fps", "30", "--lossless", "--date", "2024,0,1,0"]
    assert cli("record", "s.glsl", "-o", "whole.mp4", *common, cwd=tmp_path).returncode == 0
    assert cli("record", "s.glsl", "-o", "p1.mp4", "--frame-range", "0:12", *common, cwd=tmp_path).returncode == 0
    assert cli("record", "s.glsl", "-o", "p2.mp4", "--frame-range", "12:30", *common, cwd=tmp_path).returncode == 0
    proc = cli("concat", "p1.mp4", "p2.mp4", "-o", "joined.mp4", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    whole, s1, d1 = video_frames(tmp_path / "whole.mp4")
    joined, s2, d2 = video_frames(tmp_path / "joined.mp4")
    assert len(whole) == len(joined) == 30 and d1 == pytest.approx(d2, abs=1e-3)
    for a, b in zip(whole, joined, strict=True):
        np.testing.assert_array_equal(a, b)


def test_buffers_are_warmed_up_to_the_start_of_a_frame_range(ctx, tmp_path):
    counter = "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0) + vec4(1.0 / 255.0); }"
    show = "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0); }"
    prog = Project.build(buffers=[Pass.buffer("A", ShaderSource(counter), [Input.buffer(0, "A")])],
                         image=Pass.image(ShaderSource(show), [Input.buffer(0, "A")]))
    opts = RecordOptions(size=(16, 16), fps=30.0, frames=20, warmup=5, frame_range=(10, 13))
    frames = list(iter_frames(ctx, prog, opts))
    assert [int(f[0, 0, 0]) for f in frames] == [16, 17, 18]  # 5 warm-up frames + frames 0..k of the recording


def test_ssaa_keeps_the_size_and_smooths_edges(ctx, tmp_path):
    edge = "void mainImage(out vec4 c, in vec2 p) { c = vec4(vec3(step(p.y, p.x * 0.37 + 3.0)), 1.0); }"
    levels = {}
    for k in (1, 4):
        frames = list(iter_frames(ctx, project(edge), RecordOptions(size=(64, 36), frames=1, ssaa=k)))
        assert frames[0].shape == (36, 64, 3)
        levels[k] = len(np.unique(frames[0][..., 0]))
    assert levels[1] == 2 and levels[4] > 8


def test_overwrite_refusal_and_unwritable_paths(ctx, tmp_path):
    out = tmp_path / "x.mp4"
    out.write_bytes(b"precious")
    with pytest.raises(OutputError, match="already exists: pass --force"):
        record(ctx, project(), str(out), RecordOptions(size=(32, 18), frames=2))
    assert out.read_bytes() == b"precious"
    record(ctx, project(), str(out), RecordOptions(size=(32, 18), frames=2, force=True))
    assert out.read_bytes() != b"precious"
    with pytest.raises(OutputError, match="does not exist"):
        record(ctx, project(), str(tmp_path / "no" / "x.mp4"), RecordOptions(size=(32, 18), frames=2))
    with pytest.raises(OutputError, match="not writable"):
        record(ctx, project(), "/proc/x.mp4", RecordOptions(size=(32, 18), frames=2))
    with pytest.raises(OutputError, match="unknown output type"):
        record(ctx, project(), str(tmp_path / "x.avi"), RecordOptions(size=(32, 18), frames=2))
    with pytest.raises(OutputError, match="odd side"):
        record(ctx, project(), str(tmp_path / "odd.mp4"), RecordOptions(size=(33, 18), frames=2))


def test_cli_refuses_to_overwrite_with_one_clear_line(tmp_path):
    (tmp_path / "s.glsl").write_text(TIMING)
    (tmp_path / "x.gif").write_bytes(b"old")
    proc = cli("record", "s.glsl", "-o", "x.gif", "--size", "16x16", "--frames", "2", cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and "already exists" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / "x.gif").read_bytes() == b"old"


def test_raw_frames_on_stdout(tmp_path):
    (tmp_path / "s.glsl").write_text(TIMING)
    proc = cli("record", "s.glsl", "-o", "-", "--raw", "--size", "16x8", "--frames", "5", cwd=tmp_path)
    assert proc.returncode == 0 and len(proc.stdout) == 5 * 16 * 8 * 3
    assert cli("record", "s.glsl", "-o", "-", "--frames", "1", cwd=tmp_path).returncode == 2


def test_sigint_leaves_a_decodable_file_with_the_frames_so_far(tmp_path):
    slow = ("void mainImage(out vec4 c, in vec2 p) { float s = 0.0;"
            " for (int i = 0; i < 400; i++) s += sin(p.x * 0.01 + float(i) + iTime); c = vec4(vec3(s * 0.001), 1.0); }")
    (tmp_path / "slow.glsl").write_text(slow)
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", "record", "slow.glsl", "-o", "cut.mp4",
                             "--size", "320x180", "--frames", "100000", "--events"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    said = int(err.split("holds the ")[1].split(" frames")[0])
    frames, stream, duration = video_frames(tmp_path / "cut.mp4")
    assert said > 0 and len(frames) == said and duration == pytest.approx(said / 60, abs=0.05)
    assert '"event": "stopped"' in out
