"""record --cluster on a real Ray cluster started on this machine (`ray start --head` on 127.0.0.1, two CPUs):
parts joined equal to one `record` frame for frame (lossless), a feedback-buffer program, a killed worker, a stop,
refused inputs; and the pure pieces (part planning, what carries state, the stateless frame-range skip)."""

from __future__ import annotations

import http.server
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import av
import numpy as np
import pytest

from shadertoy_local import Input, Pass, Project, ShaderSource
from shadertoy_local.errors import UsageError
from shadertoy_local.output.cluster import ClusterOptions, default_parts, plan_parts
from shadertoy_local.output.ray_connect import HEAD_WAIT_S, use_token_auth_when_a_token_is_here
from shadertoy_local.output.record import RecordOptions, iter_frames
from shadertoy_local.testing.ray_head import ray_head

ray = pytest.importorskip("ray", reason="the cluster extra (pip install 'shadertoy-local[cluster]') is missing")

# Pixel x = 0: iTime * 1000, x = 1: iFrame, in two bytes each (exact in a lossless video); elsewhere a moving
# pattern with some work per pixel, so that a part takes long enough to be killed while it runs.
TIMING = """
vec3 enc(float v) { return vec3(floor(v / 256.0), mod(v, 256.0), 0.0) / 255.0; }
void mainImage(out vec4 c, in vec2 p) {
    if (p.x < 1.0) { c = vec4(enc(floor(iTime * 1000.0 + 0.5)), 1.0); return; }
    if (p.x < 2.0) { c = vec4(enc(float(iFrame)), 1.0); return; }
    vec2 uv = p / iResolution.xy;
    float s = 0.0;
    for (int i = 0; i < 40; i++) s += sin(uv.x * float(i) + iTime * 2.0) * cos(uv.y * float(i));
    c = vec4(uv, 0.5 + 0.02 * s, 1.0);
}
"""

# Buffer A counts frames per pixel (its own previous frame + 1/255): a program whose state never settles.
COUNTER = """
void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0) + vec4(1.0 / 255.0, 0.0, 0.0, 0.0); }
"""
SHOW = "void mainImage(out vec4 c, in vec2 p) { c = vec4(texelFetch(iChannel0, ivec2(p), 0).rgb, 1.0); }"
MANIFEST = """
[buffer.A]
file = "counter.glsl"
channel0 = { buffer = "A" }

[image]
file = "show.glsl"
channel0 = { buffer = "A" }
"""

COMMON = ["--size", "64x36", "--fps", "30", "--lossless", "--date", "2024,0,1,0"]


def cli(*args: str, cwd: Path, timeout: float = 240, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *args], capture_output=True, cwd=cwd,
                          timeout=timeout, **kw)


def video(path: Path) -> tuple[list[np.ndarray], list[int], tuple]:
    with av.open(str(path)) as c:
        s = c.streams.video[0]
        decoded = list(c.decode(s))
        return ([f.to_ndarray(format="rgb24") for f in decoded], [int(f.pts) for f in decoded],
                (s.average_rate, s.time_base, s.codec_context.width, s.codec_context.height,
                 round(float(c.duration or 0) / 1e6, 3)))


def assert_same_video(a: Path, b: Path, frames: int | None = None) -> None:
    fa, pa, ia = video(a)
    fb, pb, ib = video(b)
    if frames is not None:
        fa, pa = fa[:frames], pa[:frames]
        assert len(fb) == frames
    assert len(fa) == len(fb) and pa == pb
    if frames is None:
        assert ia == ib
    for k, (x, y) in enumerate(zip(fa, fb, strict=True)):
        assert np.array_equal(x, y), f"frame {k} differs"


@pytest.fixture(scope="module", autouse=True)
def ray_token(tmp_path_factory):
    """Ray's token authentication (on by default) with a token of this module's own: `ray start --head` refuses to
    start without one, and the user's ~/.ray is left alone. Subprocesses inherit the variable."""
    token = tmp_path_factory.mktemp("ray-token") / "auth_token"
    token.write_text(secrets.token_hex(32))
    saved = {k: os.environ.get(k) for k in ("RAY_AUTH_TOKEN_PATH", "RAY_USAGE_STATS_ENABLED")}
    os.environ.update({"RAY_AUTH_TOKEN_PATH": str(token), "RAY_USAGE_STATS_ENABLED": "0"})
    yield token
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, ray_token):
    """A real Ray head on 127.0.0.1 with two CPUs, ended with its workers after the module (testing.ray_head)."""
    temp = tmp_path_factory.mktemp("ray")
    try:
        with ray_head(temp, extra=("--num-cpus=2", "--num-gpus=0")) as address:
            yield address
    finally:
        shutil.rmtree(temp, ignore_errors=True)


def events_of(stdout: bytes) -> list[dict]:
    return [json.loads(line) for line in stdout.decode().splitlines() if line.startswith("{")]


# ---- pure pieces -----------------------------------------------------------------------------------------------

def test_parts_cover_the_recorded_frames_once_in_order():
    assert plan_parts(range(0, 10), 3) == [(0, 3), (3, 6), (6, 10)]
    assert plan_parts(range(5, 8), 10) == [(5, 6), (6, 7), (7, 8)]   # never an empty part
    for n, parts in ((1, 1), (599, 8), (600, 32), (7, 4)):
        spans = plan_parts(range(n), parts)
        assert [a for a, _ in spans][1:] == [b for _, b in spans][:-1] and spans[0][0] == 0 and spans[-1][1] == n
        sizes = [b - a for a, b in spans]
        assert max(sizes) - min(sizes) <= 1
    assert default_parts(600, 4, stateful=False) == 16
    assert default_parts(60, 4, stateful=False) == 4        # 30-frame parts would be 2: every worker still gets one
    assert default_parts(600, 4, stateful=True) == 4        # each part replays the frames before it
    with pytest.raises(UsageError, match="workers must be a whole number >= 1"):
        ClusterOptions(workers=0)


def test_an_explicit_address_gets_token_auth_where_a_token_is(tmp_path, monkeypatch):
    """Ray 2.60.1 sends no token to HOST:PORT unless RAY_AUTH_MODE says token: set where Ray would find one."""
    token = tmp_path / "auth_token"
    monkeypatch.setenv("HOME", str(tmp_path))            # no ~/.ray/auth_token
    monkeypatch.delenv("RAY_AUTH_TOKEN", raising=False)
    for content, user_mode, expected in (("abc", None, "token"), ("", None, None), (None, None, None),
                                         ("abc", "disabled", "disabled")):
        if content is None:
            token.unlink(missing_ok=True)
        else:
            token.write_text(content)
        monkeypatch.setenv("RAY_AUTH_TOKEN_PATH", str(token))
        if user_mode is None:
            monkeypatch.delenv("RAY_AUTH_MODE", raising=False)
        else:
            monkeypatch.setenv("RAY_AUTH_MODE", user_mode)
        use_token_auth_when_a_token_is_here()
        assert os.environ.get("RAY_AUTH_MODE") == expected, (content, user_mode)
    monkeypatch.delenv("RAY_AUTH_MODE")
    monkeypatch.delenv("RAY_AUTH_TOKEN_PATH")
    monkeypatch.setenv("RAY_AUTH_TOKEN", "abc")
    use_token_auth_when_a_token_is_here()
    assert os.environ.get("RAY_AUTH_MODE") == "token"


def _project(buffers, image_inputs=(), image_code=SHOW):
    return Project.build(buffers=buffers, image=Pass.image(ShaderSource(image_code), image_inputs))


def test_what_carries_state_across_frames():
    code = ShaderSource(COUNTER)
    plain = ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }")
    assert Project((Pass.image(plain),)).carried_state() == ()
    own = _project([Pass.buffer("A", code, [Input.buffer(0, "A")])], [Input.buffer(0, "A")])
    assert own.carried_state() == ("Buffer A reads its own previous frame (channel 0)",)
    earlier = _project([Pass.buffer("A", plain), Pass.buffer("B", code, [Input.buffer(1, "A")])],
                       [Input.buffer(0, "B")])
    assert earlier.carried_state() == ()        # B reads A's current frame
    later = _project([Pass.buffer("A", code, [Input.buffer(2, "B")]), Pass.buffer("B", plain)],
                     [Input.buffer(0, "A")])
    assert later.carried_state() == ("Buffer A reads Buffer B's previous frame (channel 2)",)
    discarding = ShaderSource("void mainImage(out vec4 c, in vec2 p) { if (p.x > 3.0) discard; c = vec4(1.0); }")
    assert _project([Pass.buffer("A", discarding)], [Input.buffer(0, "A")]).carried_state() == (
        "Buffer A may discard, keeping an earlier frame's pixels",)


def test_a_stateless_range_draws_only_its_frames_and_equals_the_whole(ctx):
    proj = Project((Pass.image(ShaderSource(TIMING)),))
    whole = list(iter_frames(ctx, proj, RecordOptions(size=(32, 18), fps=30.0, frames=12, warmup=3)))
    drawn = []
    from shadertoy_local.gl import renderer as renderer_module

    original = renderer_module.ProjectRenderer.draw

    def counting(self, state, *args, **kw):
        drawn.append(state.frame)
        return original(self, state, *args, **kw)

    renderer_module.ProjectRenderer.draw = counting
    try:
        part = list(iter_frames(ctx, proj, RecordOptions(size=(32, 18), fps=30.0, frames=12, warmup=3,
                                                         frame_range=(8, 12))))
    finally:
        renderer_module.ProjectRenderer.draw = original
    assert drawn == [11, 12, 13, 14]  # iFrame = warmup + k for k = 8..11, and nothing before them
    for a, b in zip(whole[8:], part, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_stateless_range_steps_the_key_timeline_through_the_frames_it_skips(ctx):
    from shadertoy_local.input import KeyTimeline

    # Row 2 of the keyboard texture toggles at each press of A (65): a state the skipped frames must carry.
    toggle = ("void mainImage(out vec4 c, in vec2 p) { c = vec4(texelFetch(iChannel0, ivec2(65, 2), 0).x, "
              "texelFetch(iChannel0, ivec2(65, 0), 0).x, 0.0, 1.0); }")
    proj = Project((Pass.image(ShaderSource(toggle), [Input.keyboard(0)]),))
    keys = KeyTimeline.parse("A@2-3,A@6")
    whole = list(iter_frames(ctx, proj, RecordOptions(size=(8, 8), frames=12, keys=keys)))
    part = list(iter_frames(ctx, proj, RecordOptions(size=(8, 8), frames=12, keys=KeyTimeline.parse("A@2-3,A@6"),
                                                     frame_range=(5, 12))))
    assert [int(f[0, 0, 0]) for f in whole] == [0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 0, 0]
    for a, b in zip(whole[5:], part, strict=True):
        np.testing.assert_array_equal(a, b)


# ---- on a real Ray cluster -------------------------------------------------------------------------------------

def test_parts_on_the_cluster_join_to_the_single_recording(tmp_path, cluster):
    (tmp_path / "s.glsl").write_text(TIMING)
    single = cli("record", "s.glsl", "-o", "single.mp4", "--frames", "45", *COMMON, cwd=tmp_path)
    assert single.returncode == 0, single.stderr.decode()
    proc = cli("record", "s.glsl", "-o", "farm.mp4", "--frames", "45", *COMMON, "--cluster", cluster,
               "--workers", "2", "--parts", "3", "--events", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    events = events_of(proc.stdout)
    job = next(e for e in events if e["event"] == "cluster")
    assert job["spans"] == [[0, 15], [15, 30], [30, 45]] and job["workers"] == 2 and job["state"] == []
    assert sorted(e["part"] for e in events if e["event"] == "part-done") == [0, 1, 2]
    assert {k: v for k, v in events[-1].items() if k != "t"} == {"event": "done", "file": "farm.mp4", "frames": 45,
                                                                  "seconds": 1.5}
    times = [e["t"] for e in events]
    assert times == sorted(times) and times[0] >= 0
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4")
    assert not list(tmp_path.glob(".farm.mp4.parts-*"))   # the parts' folder is gone


def test_a_feedback_buffer_program_replays_the_frames_before_each_part(tmp_path, cluster):
    (tmp_path / "counter.glsl").write_text(COUNTER)
    (tmp_path / "show.glsl").write_text(SHOW)
    (tmp_path / "shadertoy.toml").write_text(MANIFEST)
    args = ["--frames", "40", "--warmup", "3", *COMMON]
    assert cli("record", ".", "-o", "single.mp4", *args, cwd=tmp_path).returncode == 0
    proc = cli("record", ".", "-o", "farm.mp4", *args, "--cluster", cluster, "--workers", "2", "--events",
               cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    job = next(e for e in events_of(proc.stdout) if e["event"] == "cluster")
    assert job["state"] == ["Buffer A reads its own previous frame (channel 0)"] and len(job["spans"]) == 2
    assert "each part draws the frames before it again (66 frames drawn for 40 recorded)" in proc.stderr.decode()
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4")
    frames, _, _ = video(tmp_path / "farm.mp4")
    assert [int(f[0, 0, 0]) for f in frames[:3]] == [4, 5, 6]   # 3 warm-up frames, then frame 0 counts 4


def start_farm(tmp_path: Path, *args: str) -> subprocess.Popen:
    """`record s.glsl -o farm.mp4 ARGS --events` running, its events readable line by line from stdout."""
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", "record", "s.glsl", "-o", "farm.mp4", *args,
                             "--events"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None
    return proc


def test_workers_get_the_includes_and_media_from_the_job(ctx, tmp_path, cluster):
    from PIL import Image

    from shadertoy_local.gl.build import BuildOptions, load
    from shadertoy_local.output.cluster import bundle_project

    checker = (np.indices((16, 16)).sum(0) % 2 * 255).astype(np.uint8)
    Image.fromarray(np.stack([checker, checker // 2, 255 - checker], -1)).save(tmp_path / "checker.png")
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "tint.glsl").write_text("vec3 tint(vec3 c) { return c * vec3(1.0, 0.8, 0.6); }\n")
    (tmp_path / "img.glsl").write_text('#include "lib/tint.glsl"\nvoid mainImage(out vec4 c, in vec2 p) '
                                       '{ c = vec4(tint(texture(iChannel0, p / iResolution.xy + iTime).rgb), 1.0); }\n')
    (tmp_path / "shadertoy.toml").write_text('[image]\nfile = "img.glsl"\nchannel0 = { texture = "checker.png" }\n')
    bundle = bundle_project(load(tmp_path, BuildOptions()), tmp_path, BuildOptions())
    assert {Path(p).name for p in bundle.files} == {"shadertoy.toml", "img.glsl", "tint.glsl", "checker.png"}
    # What a worker on another machine does: the bundle written under a root of its own loads without this folder.
    from shadertoy_local.output.cluster import _materialise, _mirror
    from shadertoy_local.output.headless import render_frame

    before, _ = render_frame(ctx, load(tmp_path, BuildOptions()), frame=0, size=(32, 18), time=0.5)
    folder = _materialise(bundle)
    moved = tmp_path.with_name(tmp_path.name + "-gone")
    tmp_path.rename(moved)
    try:
        after, _ = render_frame(ctx, load(_mirror(folder / "files", str(tmp_path)), BuildOptions()), frame=0,
                                size=(32, 18), time=0.5)
    finally:
        moved.rename(tmp_path)
        shutil.rmtree(folder)
    np.testing.assert_array_equal(before, after)
    args = ["--frames", "20", *COMMON]
    assert cli("record", ".", "-o", "single.mp4", *args, cwd=tmp_path).returncode == 0
    proc = cli("record", ".", "-o", "farm.mp4", *args, "--cluster", cluster, "--workers", "2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr.decode()
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4")


def test_a_killed_worker_has_its_part_run_again(tmp_path, cluster):
    (tmp_path / "s.glsl").write_text(TIMING)
    args = ["--frames", "600", *COMMON]   # parts of 300 frames: each runs for a while after its start is seen
    assert cli("record", "s.glsl", "-o", "single.mp4", *args, cwd=tmp_path).returncode == 0
    proc = start_farm(tmp_path, *args, "--cluster", cluster, "--workers", "2", "--parts", "2")
    killed = None
    lines = []
    for raw in proc.stdout:
        event = json.loads(raw)
        lines.append(event)
        if event["event"] == "part" and killed is None:
            killed = event
            os.kill(event["pid"], signal.SIGKILL)
    _, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err.decode()
    assert killed is not None
    retries = [e for e in lines if e["event"] == "part" and e["part"] == killed["part"]]
    assert [e["attempt"] for e in retries] == [1, 2] and retries[1]["pid"] != killed["pid"]
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4")


def test_a_stop_keeps_the_finished_prefix_as_a_valid_file(tmp_path, cluster):
    (tmp_path / "s.glsl").write_text(TIMING)
    args = ["--frames", "240", *COMMON]
    assert cli("record", "s.glsl", "-o", "single.mp4", *args, cwd=tmp_path).returncode == 0
    # One worker, eight parts: parts finish one after another, so a stop after the first leaves a prefix.
    proc = start_farm(tmp_path, *args, "--cluster", cluster, "--workers", "1", "--parts", "8")
    for raw in proc.stdout:
        if json.loads(raw)["event"] == "part-done":
            proc.send_signal(signal.SIGINT)
            break
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    last = events_of(out)[-1]
    assert last["event"] == "stopped" and last["frames"] % 30 == 0 and 30 <= last["frames"] < 240
    assert f"farm.mp4 holds the {last['frames']} frames" in err.decode() and "Traceback" not in err.decode()
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4", frames=last["frames"])
    assert not list(tmp_path.glob(".farm.mp4.parts-*"))


def test_a_worker_error_is_the_usual_one_line_message(tmp_path, cluster):
    (tmp_path / "bad.glsl").write_text("void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(nope);\n}\n")
    proc = cli("record", "bad.glsl", "-o", "farm.mp4", "--frames", "20", *COMMON, "--cluster", cluster,
               cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 1, err
    assert f"{tmp_path / 'bad.glsl'}:2:" in err and "nope" in err       # the user's path, not the worker's copy
    assert "shadertoy-local-part-" not in err and "Traceback" not in err
    assert not (tmp_path / "farm.mp4").exists()
    (tmp_path / "t.glsl").write_text(TIMING)
    proc = cli("record", "t.glsl", "-o", "x.gif", "--frames", "20", "--cluster", cluster, cwd=tmp_path)
    assert proc.returncode == 2 and "--cluster joins video parts" in proc.stderr.decode()
    proc = cli("record", "t.glsl", "-o", "x.mp4", "--frames", "20", "--cluster", "127.0.0.1:1", cwd=tmp_path)
    assert proc.returncode == 2 and "cannot connect to the Ray cluster at 127.0.0.1:1" in proc.stderr.decode()
    assert len(proc.stderr.decode().strip().splitlines()) == 1


def _one_line_refusal(proc: subprocess.CompletedProcess, tmp_path: Path, before: set[str]) -> str:
    """The refusal's one line, checked to be exit 2 and to leave the folder as it was."""
    err = proc.stderr.decode()
    assert proc.returncode == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert {p.name for p in tmp_path.iterdir()} == before, "a file was left behind"
    return err


@pytest.fixture
def not_ray_servers():
    """Three listeners on 127.0.0.1 that are not Ray: one that accepts and says nothing, one that greets like
    SSH, one HTTP/1 server. Yields their ports."""
    socks, held = [], []

    def listener() -> socket.socket:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        s.listen()
        socks.append(s)
        return s

    def serve(s: socket.socket, greeting: bytes) -> None:
        while True:
            try:
                conn, _ = s.accept()
            except OSError:
                return
            held.append(conn)
            if greeting:
                conn.sendall(greeting)

    silent, ssh = listener(), listener()
    for s, greeting in ((silent, b""), (ssh, b"SSH-2.0-OpenSSH_9.2p1\r\n")):
        threading.Thread(target=serve, args=(s, greeting), daemon=True).start()
    web = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=web.serve_forever, daemon=True).start()
    yield silent.getsockname()[1], ssh.getsockname()[1], web.server_address[1]
    web.shutdown()
    web.server_close()
    for c in (*socks, *held):
        c.close()


def test_a_port_that_is_not_a_ray_head_is_one_line_in_bounded_time(tmp_path, not_ray_servers):
    """Something answers TCP but is not Ray: one line saying what answered, within the head wait, nothing left."""
    (tmp_path / "t.glsl").write_text(TIMING)
    before = {p.name for p in tmp_path.iterdir()}
    silent, ssh, web = not_ray_servers
    # The web server's page begins `<!DOCTYPE HTML>` (Python 3.11+) or `<!DOCTYPE HTML PUBLIC ...` (3.10).
    for port, said in ((ssh, "it said 'SSH-2.0-OpenSSH_9.2p1'"), (web, "it said '<!DOCTYPE HTML"),
                       (silent, f"it said nothing within {HEAD_WAIT_S:g} s")):
        started = time.monotonic()
        proc = cli("record", "t.glsl", "-o", "x.mp4", "--frames", "20", "--cluster", f"127.0.0.1:{port}",
                   cwd=tmp_path, timeout=120)
        err = _one_line_refusal(proc, tmp_path, before)
        assert f"127.0.0.1:{port} accepts connections but is not a Ray head ({said}" in err, err
        assert "`ray start --head` printed on the head" in err
        # The wait is HEAD_WAIT_S; the rest is Python's and the project's start (no Ray retries: over 150 s).
        assert time.monotonic() - started < HEAD_WAIT_S + 50


def test_a_wrong_or_missing_token_is_one_line_with_the_fix(tmp_path, cluster):
    (tmp_path / "t.glsl").write_text(TIMING)
    (tmp_path / "home").mkdir()
    wrong = tmp_path / "home" / "wrong_token"
    wrong.write_text(secrets.token_hex(32))
    before = {p.name for p in tmp_path.iterdir()}
    args = ("record", "t.glsl", "-o", "x.mp4", "--frames", "20", "--cluster", cluster)
    env = {**os.environ, "RAY_AUTH_TOKEN_PATH": str(wrong)}
    err = _one_line_refusal(cli(*args, cwd=tmp_path, env=env), tmp_path, before)
    assert f"the Ray cluster at {cluster} refused this machine's token (from {wrong}): put the head's token " \
           "(`ray get-auth-token` there) in that file" in err, err
    env = {**os.environ, "RAY_AUTH_TOKEN": "not-the-token"}
    err = _one_line_refusal(cli(*args, cwd=tmp_path, env=env), tmp_path, before)
    assert "refused this machine's token (from RAY_AUTH_TOKEN): set it to the head's token" in err, err
    env = {k: v for k, v in os.environ.items() if k != "RAY_AUTH_TOKEN_PATH"} | {"HOME": str(tmp_path / "home")}
    err = _one_line_refusal(cli(*args, cwd=tmp_path, env=env), tmp_path, before)
    assert f"the Ray cluster at {cluster} requires a token and this machine has none: copy the head's token " \
           "(`ray get-auth-token` there) to ~/.ray/auth_token here" in err, err
    assert sorted(p.name for p in (tmp_path / "home").iterdir()) == ["wrong_token"]   # no ~/.ray made


# From frame 12 on, every pixel runs nearly llvmpipe's whole loop budget: several seconds a frame at 320x180.
RUNAWAY = """
void mainImage(out vec4 c, in vec2 p) {
    float s = 0.0;
    if (iFrame >= 12) for (int i = 0; i < 60000; i++) s += sin(float(i) * p.x * 1e-3);
    c = vec4(p / iResolution.xy, fract(s), 1.0);
}
"""


def test_a_runaway_frame_on_a_worker_ends_the_job_with_exit_3(tmp_path, cluster):
    (tmp_path / "slow.glsl").write_text(RUNAWAY)
    started = time.monotonic()
    proc = cli("record", "slow.glsl", "-o", "farm.mp4", "--frames", "40", "--size", "320x180", "--cluster", cluster,
               "--workers", "1", "--parts", "1", "--frame-timeout", "1", cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 3, err
    assert "part 0 (frames 0:40) on worker " in err and "--frame-timeout SECONDS" in err
    assert f"{tmp_path / 'slow.glsl'} (Image): frame 12 ran longer than 1 s" in err   # the user's path
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "farm.mp4").exists()
    assert time.monotonic() - started < 60


def test_without_ray_the_message_names_the_install(tmp_path):
    (tmp_path / "t.glsl").write_text(TIMING)
    code = ("import sys; sys.modules['ray'] = None\n"
            "from shadertoy_local.cli import main\n"
            "sys.exit(main(['record', 't.glsl', '-o', 'x.mp4', '--frames', '5', '--workers', '2']))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, timeout=120)
    assert proc.returncode == 2
    assert "pip install 'shadertoy-local[cluster]'" in proc.stderr.decode()
    assert not (tmp_path / "x.mp4").exists()


def _listening(root: int) -> set[str]:
    """The addresses (hex, as /proc/net/tcp* writes them) that `root` and its descendants listen on (Linux)."""
    children: dict[int, list[int]] = {}
    for d in filter(str.isdigit, os.listdir("/proc")):
        try:
            ppid = int(Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError):
            continue
        children.setdefault(ppid, []).append(int(d))
    inodes, todo = set(), [root]
    while todo:
        pid = todo.pop()
        todo += children.get(pid, [])
        try:
            links = [os.readlink(f"/proc/{pid}/fd/{fd}") for fd in os.listdir(f"/proc/{pid}/fd")]
        except OSError:
            continue
        inodes |= {link[8:-1] for link in links if link.startswith("socket:[")}
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for row in Path(table).read_text().splitlines()[1:]:
            cols = row.split()
            if cols[3] == "0A" and cols[9] in inodes:        # LISTEN
                found.add(cols[1].rsplit(":", 1)[0])
    return found


LOOPBACK = {"0100007F", "0000000000000000FFFF00000100007F", "00000000000000000000000001000000"}


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads listening sockets from /proc (Linux)")
def test_workers_alone_start_and_stop_a_local_ray_instance(tmp_path):
    """The private instance: joins as one recording does, listens on loopback only, and writes no token into the
    home folder (this test's HOME, with no token anywhere)."""
    (tmp_path / "s.glsl").write_text(TIMING)
    (tmp_path / "home").mkdir()
    assert cli("record", "s.glsl", "-o", "single.mp4", "--frames", "30", *COMMON, cwd=tmp_path).returncode == 0
    env = {k: v for k, v in os.environ.items() if k not in ("RAY_AUTH_TOKEN_PATH", "RAY_AUTH_TOKEN")}
    env["HOME"] = str(tmp_path / "home")
    started = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", "record", "s.glsl", "-o", "farm.mp4",
                             "--frames", "30", *COMMON, "--workers", "2"], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen: set[str] = set()
    while proc.poll() is None:
        seen |= _listening(proc.pid)
        time.sleep(0.2)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err.decode()
    assert "wrote farm.mp4: 30 frames" in err.decode()
    assert seen and seen <= LOOPBACK, f"listening beyond loopback: {seen - LOOPBACK}"
    assert not list((tmp_path / "home").iterdir()), "a token was written into the home folder"
    assert_same_video(tmp_path / "single.mp4", tmp_path / "farm.mp4")
    assert time.monotonic() - started < 120


def _fake_grpc(block: bytes) -> tuple[socket.socket, threading.Thread]:
    """A listener that answers one connection as an HTTP/2 server: SETTINGS, then `block` as the header block of
    stream 1's only frame (END_STREAM: a trailers-only gRPC answer)."""
    from shadertoy_local.output.ray_connect import _frame

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()

    def serve() -> None:
        conn, _ = listener.accept()
        with conn:
            conn.recv(65536)
            conn.sendall(_frame(4, 0, 0) + _frame(1, 0x4 | 0x1, 1, block))
            conn.recv(65536)   # until the client closes

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    return listener, thread


def test_the_head_check_reads_a_grpc_status_and_leaves_what_it_cannot_read_to_ray():
    """Without Ray: a gRPC server that says UNIMPLEMENTED (a Ray port that is not the head's, say) is refused in
    one line; an answer whose status is coded in a way this reader does not decode is left to Ray."""
    from shadertoy_local.errors import ShadertoyLocalError
    from shadertoy_local.output.ray_connect import check_head

    plain = b"\x40\x0bgrpc-status\x0212" + b"\x40\x0cgrpc-message\x0fno such service"
    listener, thread = _fake_grpc(plain)
    address = f"127.0.0.1:{listener.getsockname()[1]}"
    with pytest.raises(ShadertoyLocalError) as info:
        check_head(address)
    assert str(info.value) == (f"{address} answers gRPC but not as a Ray head (gRPC status 12: no such service): "
                               "give the address `ray start --head` printed on the head (its GCS port, 6379 by "
                               "default)")
    thread.join(5)
    listener.close()
    huffman = b"\x40\x8bgrpc-status\x82\x08\x01"   # a value with the Huffman bit set: not read here
    listener, thread = _fake_grpc(huffman)
    check_head(f"127.0.0.1:{listener.getsockname()[1]}")
    thread.join(5)
    listener.close()
