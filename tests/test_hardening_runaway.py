"""Runaway shaders and odd files: nothing hangs (and signals during a save).

Real subprocesses, real signals, real frames that take seconds on this renderer (a loop whose bound depends on a
uniform, so the compiler cannot fold it; its length measured here, since a GPU runs in milliseconds what takes
llvmpipe seconds, and kept under llvmpipe's 65,535-iteration limit there).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import av
import pytest
from PIL import Image
from runaway import SLOW_SIZE, SLOW_SIZE_ARG

from shadertoy_local import FrameState, ShaderSource, assemble_image_pass
from shadertoy_local.errors import ProjectError
from shadertoy_local.gl.textures import read_image, read_volume
from shadertoy_local.gl.watchdog import EXIT_INTERRUPTED, EXIT_TIMEOUT, SIGNAL_GRACE_S
from shadertoy_local.output.headless import render
from shadertoy_local.source.checks import loop_warnings
from shadertoy_local.testing.windows import LiveProcess

# Every frame differs (frame number in red and green), so a GIF keeps each one.
COUNTER = """
void mainImage(out vec4 c, in vec2 p) {
    c = vec4(mod(float(iFrame), 256.0) / 255.0, floor(float(iFrame) / 256.0) / 255.0, p.x / iResolution.x, 1.0);
}
"""


def start(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "shadertoy_local", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def cli(*args: str, cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shadertoy_local", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# ---- the frame limit --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("pipeline", ["fragment", "compute"])
def test_a_frame_over_the_limit_ends_with_a_message_naming_the_pass_and_exit_code_3(tmp_path, slow, pipeline):
    frame = slow(pipeline)
    (tmp_path / "slow.glsl").write_text(frame.shader)
    began = time.monotonic()
    proc = cli("render", "slow.glsl", "-o", "out.png", "--size", SLOW_SIZE_ARG, "--frame", "3",
               "--frame-timeout", frame.limit, "--pipeline", pipeline, cwd=tmp_path)
    elapsed = time.monotonic() - began
    line = one_line(proc.stderr)
    assert proc.returncode == EXIT_TIMEOUT == 3, proc.stderr
    assert line.startswith(f"shadertoy-local render: slow.glsl (Image): frame 3 ran longer than {frame.limit} s")
    assert "--frame-timeout SECONDS" in line
    assert not (tmp_path / "out.png").exists()
    assert elapsed < 6.0  # nothing waits for the GPU: a process start, three quick frames and the limit


def test_bench_and_record_take_the_frame_limit_too(tmp_path, slow):
    frame = slow()
    (tmp_path / "slow.glsl").write_text(frame.shader)
    bench = cli("bench", "slow.glsl", "--size", SLOW_SIZE_ARG, "--frames", "2", "--warmup", "3",
                "--frame-timeout", frame.limit, cwd=tmp_path)
    said = f"frame 3 ran longer than {frame.limit} s"
    assert bench.returncode == EXIT_TIMEOUT and f"slow.glsl (Image): {said}" in bench.stderr, bench
    rec = cli("record", "slow.glsl", "-o", "r.mp4", "--size", SLOW_SIZE_ARG, "--frames", "10",
              "--frame-timeout", frame.limit, cwd=tmp_path)
    assert rec.returncode == EXIT_TIMEOUT, rec.stderr
    assert said in rec.stderr and "r.mp4 holds the 3 frames recorded so far" in rec.stderr
    assert decoded_frames(tmp_path / "r.mp4") == 3
    assert cli("record", "x.glsl", "-o", "y.mp4", "--frame-timeout", "-1", cwd=tmp_path).returncode == 2


@pytest.mark.parametrize("name", ["r.mp4", "r.gif"])
def test_a_recording_stopped_before_its_first_frame_says_nothing_was_written(tmp_path, slow, name):
    frame = slow()
    (tmp_path / "slow.glsl").write_text(frame.shader.replace("iFrame < 3", "iFrame < 0"))   # frame 0 is slow
    rec = cli("record", "slow.glsl", "-o", name, "--size", SLOW_SIZE_ARG, "--frames", "10",
              "--frame-timeout", frame.limit, cwd=tmp_path)
    assert rec.returncode == EXIT_TIMEOUT, rec.stderr
    line = one_line(rec.stderr)
    assert f"frame 0 ran longer than {frame.limit} s" in line and f"no frame was finished: nothing written to {name}" \
        in line and "holds the 0 frames" not in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["slow.glsl"]


def decoded_frames(path: Path) -> int:
    with av.open(str(path)) as container:
        return sum(1 for _ in container.decode(video=0))


# ---- signals while the GPU is busy ------------------------------------------------------------------------------
def test_sigterm_during_a_long_frame_of_record_keeps_the_frames_so_far_and_exits_within_two_seconds(tmp_path, slow):
    (tmp_path / "slow.glsl").write_text(slow().shader)
    proc = start("record", "slow.glsl", "-o", "cut.mp4", "--size", SLOW_SIZE_ARG, "--frames", "50", cwd=tmp_path)
    time.sleep(2.5)  # frames 0-2 are done; every frame from 3 on is slow
    proc.send_signal(signal.SIGTERM)
    sent = time.monotonic()
    _, err = proc.communicate(timeout=30)
    elapsed = time.monotonic() - sent
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert elapsed < 2.0, f"took {elapsed:.2f} s to stop"
    line = one_line(err)
    # Mostly inside frame 3; on a GPU, or on a busy machine, the signal may land in a later slow frame or between two.
    kept = re.search(r"cut\.mp4 holds the (\d+) frames recorded so far", line)
    assert kept and int(kept[1]) >= 3, line
    busy = re.search(r"stopped by SIGTERM while the GPU was still busy \(slow\.glsl \(Image\): frame (\d+)\)", line)
    assert busy is None or busy[1] == kept[1], line
    assert decoded_frames(tmp_path / "cut.mp4") == int(kept[1])


def test_sigterm_during_a_long_frame_of_run_exits_within_two_seconds(xvfb, tmp_path, slow):
    shader = tmp_path / "slow.glsl"
    shader.write_text(slow().shader.replace("iFrame < 3", "iFrame < 0"))  # every frame is slow
    live = LiveProcess(xvfb, shader, "--size", SLOW_SIZE_ARG, cwd=tmp_path)
    time.sleep(0.5)  # the first frame is being drawn
    live.proc.send_signal(signal.SIGTERM)
    sent = time.monotonic()
    code = live.proc.wait(timeout=30)
    elapsed = time.monotonic() - sent
    time.sleep(0.1)  # let the reader thread take the last stderr line
    assert code == EXIT_INTERRUPTED and elapsed < 2.0, (code, elapsed, "".join(live.stderr))
    said = "".join(live.stderr)
    assert "stopped by SIGTERM while the GPU was still busy (" in said and "slow.glsl (Image): frame 0)" in said
    last = live.events[-1]   # --events ends with the forced stop too
    assert last["event"] == "stopped" and last["exit_code"] == EXIT_INTERRUPTED, live.events
    assert last["message"] in said


# ---- signals during the save of a GIF ---------------------------------------------------------------------------
def wait_for_save(folder: Path, name: str, proc: subprocess.Popen) -> None:
    """Wait until the writer's temporary file appears: Pillow is writing the GIF."""
    deadline = time.monotonic() + 30
    while not list(folder.glob(f".{name}.*")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the save never started"
        time.sleep(0.005)


def test_ctrl_c_during_a_gif_save_is_deferred_and_the_gif_keeps_every_frame(tmp_path):
    (tmp_path / "count.glsl").write_text(COUNTER)
    proc = start("record", "count.glsl", "-o", "g.gif", "--size", "64x36", "--frames", "400", "--fps", "25",
                 cwd=tmp_path)
    wait_for_save(tmp_path, "g.gif", proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "saving 400 frames to g.gif, please wait (Ctrl-C again within 3 s to abort" in err, err
    assert proc.returncode == 0, err
    with Image.open(tmp_path / "g.gif") as gif:
        assert gif.n_frames == 400


def test_a_second_ctrl_c_during_the_save_aborts_and_says_the_frames_are_lost(tmp_path):
    (tmp_path / "count.glsl").write_text(COUNTER)
    # 2000 frames: the save takes over a second, so the second Ctrl-C lands in it even on a fast or idle machine
    # (400 frames saved in 0.33 s once, before the second signal came).
    proc = start("record", "count.glsl", "-o", "g.gif", "--size", "64x36", "--frames", "2000", "--fps", "25",
                 cwd=tmp_path)
    wait_for_save(tmp_path, "g.gif", proc)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "aborted during the save: g.gif was not written: the 2000 frames recorded are lost" in err
    assert not (tmp_path / "g.gif").exists()


ONE_SIGNAL_THEN_A_SAVE = """
import signal, sys, time
from shadertoy_local.gl.watchdog import Keeper, Watchdog
second = sys.argv[1] == "2"
def until(done):
    deadline = time.monotonic() + 20
    while not done() and time.monotonic() < deadline:
        time.sleep(0.01)

with Watchdog("test") as dog:
    def save():
        until(lambda: dog._thread_signals >= 1)   # the watchdog's thread has read the first signal's wakeup byte
        if second:
            signal.raise_signal(signal.SIGINT)   # a Ctrl-C during the save
            until(lambda: dog._thread_signals >= 2)
        time.sleep(0.2)   # what the thread says about it is written
        return "x.gif holds the 3 frames recorded so far"
    keep = dog.keep(Keeper(save=save, saving=lambda: "saving 3 frames to x.gif", lost=lambda: "x.gif is lost"))
    dog.on_stop = lambda signum: print(keep(), flush=True)
    signal.raise_signal(signal.SIGINT)   # between two frames: the main thread answers it and starts the save
print("done")
"""


@pytest.mark.parametrize("signals", [1, 2])
def test_the_signal_that_starts_a_save_is_not_also_a_signal_during_it(tmp_path, signals):
    """Each signal reaches the main thread's handler and the watchdog's thread (a byte on its wakeup socket). One
    Ctrl-C between two frames starts the save on the main thread; the thread, reading its byte after that, must
    not take it for a second Ctrl-C during the save (seen on NVIDIA, where frames are short: a stray "please
    wait" line, and a real second Ctrl-C would then have aborted the save)."""
    proc = subprocess.run([sys.executable, "-c", ONE_SIGNAL_THEN_A_SAVE, str(signals)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.split("\n")[:2] == ["x.gif holds the 3 frames recorded so far",
                                                                     "done"], proc
    said = [line for line in proc.stderr.splitlines() if line.strip()]
    if signals == 1:
        assert said == [], said
    else:
        assert said == ["test: saving 3 frames to x.gif, please wait (Ctrl-C again within 3 s to abort: the file "
                        "will be lost)"], said


# ---- llvmpipe's loop limit --------------------------------------------------------------------------------------
def count_iterations(ctx, loop: str) -> int:
    code = ("void mainImage(out vec4 c, in vec2 p) { int n = 0; " + loop + " c = vec4(float(n & 255), "
            "float((n >> 8) & 255), float((n >> 16) & 255), 255.0) / 255.0; }")
    r, g, b = (int(v) for v in render(code, FrameState(size=(1, 1)), ctx=ctx)[0, 0, :3])
    return r + 256 * g + 65536 * b


def test_llvmpipe_stops_every_invocation_after_65535_loop_iterations(ctx):
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the limit is llvmpipe's")
    assert count_iterations(ctx, "for (int i = 0; i < 160000 + int(iTime); i++) n++;") == 65535
    assert count_iterations(ctx, "for (int i = 0; i < 40000 + int(iTime); i++) n++;") == 40000
    # a loop that only a far-away break would end: cut off too (so `for(;;){}` renders instead of hanging)
    assert count_iterations(ctx, "for (;;) { n++; if (n >= 100000 + int(iTime)) break; }") in (65535, 65536)


LOOPS = ("void mainImage(out vec4 c, in vec2 p) {\n"
         "    float s = 0.0;\n"
         "    for (int i = 0; i < 160000; i++) s += 1.0;\n"
         "    for (;;) { s += 1.0; }\n"
         "    while (true) { s += 1.0; if (s > 9.0) break; }\n"
         "    for (int i = 0; i < 60000; i++) s += 1.0;\n"
         "    while (true) s += 2.0;\n"
         "    c = vec4(s);\n"
         "}\n")


def test_loop_warnings_are_for_llvmpipe_only():
    """Other renderers run a loop's full count (and a loop without an exit may hang a GPU: it is not drawn here)."""
    source = assemble_image_pass(ShaderSource(LOOPS, "loops.glsl"))
    assert [w.split(": warning:")[0] for w in loop_warnings("llvmpipe (LLVM 15.0.6, 256 bits)", [source])] == \
        ["loops.glsl:3", "loops.glsl:4", "loops.glsl:7"]
    assert loop_warnings("NVIDIA H100 80GB HBM3/PCIe/SSE2", [source]) == []


def test_loops_llvmpipe_cuts_short_get_a_warning_with_file_and_line(ctx, tmp_path):
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the loop limit is llvmpipe's; this shader's endless loops would hang a GPU")
    (tmp_path / "loops.glsl").write_text(LOOPS)
    proc = cli("render", "loops.glsl", "-o", "l.png", "--size", "4x4", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if ": warning: " in line]
    assert [w.split(": warning:")[0] for w in warnings] == ["loops.glsl:3", "loops.glsl:4", "loops.glsl:7"]
    assert "160,000 times" in warnings[0] and "65,535" in warnings[0] and "site's GPU runs the full count" \
        in warnings[0]
    assert "no exit" in warnings[1] and "hangs" in warnings[1]


# ---- odd files --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", [["render", "{}", "-o", "x.png"], ["record", "{}", "-o", "x.mp4"],
                                     ["bench", "{}"], ["compare", "{}", "ok.png"], ["compare", "ok.png", "{}"]])
@pytest.mark.parametrize("kind", ["fifo", "dev-zero"])
def test_a_fifo_or_a_link_to_dev_zero_is_one_line_exit_2_at_once(tmp_path, command, kind):
    suffix = ".png" if command[0] == "compare" else ".glsl"
    odd = tmp_path / f"odd{suffix}"
    if kind == "fifo":
        os.mkfifo(odd)
    else:
        odd.symlink_to("/dev/zero")
    Image.new("RGB", (2, 2)).save(tmp_path / "ok.png")
    began = time.monotonic()
    proc = cli(*[odd.name if a == "{}" else a for a in command], cwd=tmp_path, timeout=20)
    elapsed = time.monotonic() - began
    line = one_line(proc.stderr)
    assert proc.returncode == 2, proc.stderr
    assert odd.name in line and ("named pipe" in line if kind == "fifo" else "is a device" in line)
    assert elapsed < 3.0  # interpreter start-up included; reading itself returns at once


@pytest.mark.parametrize("name", ["shadertoy.toml", "shader.json", "scene.toml"])
def test_project_documents_and_textures_must_be_regular_files(tmp_path, name):
    os.mkfifo(tmp_path / name)
    proc = cli("render", name, "-o", "x.png", cwd=tmp_path, timeout=20)
    assert proc.returncode == 2 and "named pipe" in one_line(proc.stderr)
    (tmp_path / "tex.png").symlink_to("/dev/zero")
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, "
                                               "p); }")
    (tmp_path / "m" / "shadertoy.toml").write_text('[image]\nfile = "image.glsl"\n'
                                                    'channel0 = { texture = "../tex.png" }\n')
    proc = cli("render", "m", "-o", "x.png", cwd=tmp_path, timeout=20)
    assert proc.returncode == 2 and "tex.png" in one_line(proc.stderr)  # the manifest counts it as missing
    # the texture readers themselves refuse them too (a file replaced between the manifest's check and the load)
    os.mkfifo(tmp_path / "fifo.png")
    with pytest.raises(ProjectError, match="fifo.png: is a named pipe"):
        read_image(tmp_path / "fifo.png", vflip=False)
    with pytest.raises(ProjectError, match="tex.png: is a device"):
        read_volume(tmp_path / "tex.png")


def test_a_huge_file_is_refused_by_its_size_before_it_is_read(tmp_path):
    big = tmp_path / "big.glsl"
    with open(big, "wb") as f:
        f.truncate(5 * 1024 * 1024)  # sparse: costs no disk
    proc = cli("render", "big.glsl", "-o", "x.png", cwd=tmp_path, timeout=20)
    assert proc.returncode == 2 and "too large for a shader (the limit is 4 MiB)" in one_line(proc.stderr)


# ---- pathological compiles --------------------------------------------------------------------------------------
def test_an_array_too_long_to_compile_is_refused_with_file_and_line(tmp_path):
    n = 5000
    (tmp_path / "arr.glsl").write_text(
        f"// data\nconst float A[{n}] = float[{n}]({', '.join('1.0' for _ in range(n))});\n"
        "void mainImage(out vec4 c, in vec2 p) { c = vec4(A[int(p.x)]); }\n")
    began = time.monotonic()
    proc = cli("render", "arr.glsl", "-o", "x.png", "--size", "4x4", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "arr.glsl:2: error: an array of 5,000 elements: at most 4,096" in proc.stderr
    assert time.monotonic() - began < 5.0  # Mesa itself would take about 10 s for this one


# ---- --events when the watchdog ends the process -----------------------------------------------------------------
def test_a_forced_stop_still_ends_the_events_with_a_stopped_event(tmp_path, slow):
    """The watchdog ends the process from its own thread (a frame over the limit; a signal while the GPU is busy):
    --events still ends with `stopped`, the frames kept, the exit code and the line said on stderr."""
    import json

    frame = slow()
    (tmp_path / "slow.glsl").write_text(frame.shader)
    rec = cli("record", "slow.glsl", "-o", "r.mp4", "--size", SLOW_SIZE_ARG, "--frames", "10", "--events",
              "--frame-timeout", frame.limit, cwd=tmp_path)
    assert rec.returncode == EXIT_TIMEOUT, rec.stderr
    line = one_line(rec.stderr)
    last = json.loads(rec.stdout.splitlines()[-1])
    assert last == {"event": "stopped", "file": "r.mp4", "frames": 3, "seconds": 0.05, "exit_code": EXIT_TIMEOUT,
                    "message": line.removeprefix("shadertoy-local record: ")}, rec.stdout
    assert decoded_frames(tmp_path / "r.mp4") == 3
    proc = start("record", "slow.glsl", "-o", "cut.mp4", "--size", SLOW_SIZE_ARG, "--frames", "50", "--events",
                 cwd=tmp_path)
    time.sleep(2.5)  # frames 0-2 are done; every frame from 3 on is slow
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == EXIT_INTERRUPTED, err
    line = one_line(err)
    last = json.loads(out.splitlines()[-1])
    kept = re.search(r"cut\.mp4 holds the (\d+) frames recorded so far", line)
    assert kept and last["event"] == "stopped" and last["frames"] == int(kept[1]), (out, line)
    if "while the GPU was still busy" in line:    # forced; a signal between two frames stops the usual way
        assert last["exit_code"] == EXIT_INTERRUPTED and last["message"] in line


# ---- iter_frames, the Python API's frame loop ----------------------------------------------------------------------
ITER_FRAMES = f"""
import sys
from shadertoy_local import RecordOptions, headless_context, iter_frames, load_project
from shadertoy_local.gl.watchdog import Watchdog
limit = float(sys.argv[1])
project = load_project("slow.glsl")
options = RecordOptions(size=({SLOW_SIZE[0]}, {SLOW_SIZE[1]}), frames=50)
if limit:
    with Watchdog("my-script", frame_timeout=limit) as dog:
        for k, _ in enumerate(iter_frames(headless_context(), project, options, watchdog=dog)):
            print(k, flush=True)
else:
    for k, _ in enumerate(iter_frames(headless_context(), project, options)):
        print(k, flush=True)
"""


def test_iter_frames_takes_a_watchdog_and_answers_signals_without_one(tmp_path, slow):
    """With the caller's watchdog, a frame over its limit ends the script naming the pass; without one, Ctrl-C
    during a long frame still ends it within two seconds (before, the loop ran the frame to its end unheard).
    The frame outlasts the signal by more than SIGNAL_GRACE_S, the wait before the watchdog's thread acts (a GPU
    that finishes sooner lets the loop raise KeyboardInterrupt instead, as it does between frames)."""
    frame = slow(gpu_seconds=SIGNAL_GRACE_S + 1.0)   # the signal comes 0.5 s in
    (tmp_path / "slow.glsl").write_text(frame.shader)
    (tmp_path / "loop.py").write_text(ITER_FRAMES)
    run = subprocess.run([sys.executable, "loop.py", frame.limit], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == EXIT_TIMEOUT, run.stderr
    assert f"my-script: slow.glsl (Image): frame 3 ran longer than {frame.limit} s" in one_line(run.stderr)
    assert run.stdout.split() == ["0", "1", "2"] and "Traceback" not in run.stderr
    proc = subprocess.Popen([sys.executable, "loop.py", "0"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert [proc.stdout.readline() for _ in range(3)] == ["0\n", "1\n", "2\n"]
    time.sleep(0.5)   # inside frame 3 (or a later slow one, on a busy machine)
    proc.send_signal(signal.SIGINT)   # Python's own handler would wait for the frame to end
    sent = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == EXIT_INTERRUPTED and time.monotonic() - sent < 2.0, err
    assert "shadertoy-local iter_frames: stopped by SIGINT while the GPU was still busy" in one_line(err)
