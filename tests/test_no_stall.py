"""No stall: a scene's constant compile after a slider is let go, and a hot reload of a heavier shader, are compiled
off the window's thread (live/background_compile.py) while the window keeps drawing what it has.

Each test gives the window process a shader cache of its own, empty at the start (MESA_SHADER_CACHE_DIR, and
NVIDIA's __GL_SHADER_DISK_CACHE_PATH), so every compile here is a cold one: a shader compiled in an earlier run
must not make the old, stalling path look fast.

The limit on a frame comes from the run itself: the gaps between frame events (as this process received them)
may not exceed max(100 ms, 3 x the median frame of the same run's slower program). On a GPU and on an idle
machine that is 100 ms; on a 2-core machine under load a plain frame can take longer than 100 ms, and the limit
follows it. The stall this prevents is 0.6-7 s of no frames (llvmpipe, cold), several times any plain frame.
"""

from __future__ import annotations

import shutil
import statistics
import time
from pathlib import Path

import pytest

from shadertoy_local.testing.windows import LiveProcess

ROOT = Path(__file__).resolve().parent.parent
GAP_FLOOR_MS = 100.0   # the frame time the window must never exceed where plain frames are faster
GAP_FACTOR = 3.0       # ... or this many median frames, where they are not (a loaded CPU renderer)


def gap_limit_ms(gaps: list[float]) -> float:
    return max(GAP_FLOOR_MS, GAP_FACTOR * statistics.median(gaps))


def frame_gaps_ms(frames: list[dict]) -> list[float]:
    times = [f["received"] for f in frames]
    return [(b - a) * 1e3 for a, b in zip(times, times[1:], strict=False)]


@pytest.fixture
def cold_cache(tmp_path, monkeypatch):
    """A shader cache of the window process's own, empty at the start (the LiveProcess inherits the env)."""
    cache = tmp_path / "shader-cache"
    cache.mkdir()
    monkeypatch.setenv("MESA_SHADER_CACHE_DIR", str(cache))
    monkeypatch.setenv("__GL_SHADER_DISK_CACHE_PATH", str(cache))
    monkeypatch.delenv("MESA_SHADER_CACHE_DISABLE", raising=False)
    return cache


@pytest.fixture
def started(xvfb):
    procs: list[LiveProcess] = []
    yield procs
    for proc in procs:
        assert proc.stop() == 0, "".join(proc.stderr)
        assert "Traceback" not in "".join(proc.stderr)


def test_a_slider_drag_and_release_keeps_the_window_drawing(xvfb, started, cold_cache, tmp_path):
    pytest.importorskip("imgui_bundle")
    scene = tmp_path / "main.toml"
    shutil.copy(ROOT / "examples" / "course" / "main.toml", scene)
    proc = LiveProcess(xvfb, scene, "--trace-pixels", "1", "--size", "420x660", cwd=tmp_path)
    started.append(proc)
    proc.wait_for(lambda e: e["event"] == "frame", timeout=60)
    section = proc.panel_rect("section.sky", timeout=20.0)
    proc.click((section[0] + section[2]) / 2, (section[1] + section[3]) / 2)
    ground = proc.panel_rect("sky.ground", timeout=20.0)
    # The live program is compiled ahead in the background (cold: 0.5-3 s on llvmpipe), so the drag shows it.
    proc.wait_for(lambda e: e["event"] == "prepared" and e["mode"] == "live", timeout=60)
    time.sleep(0.3)
    mark = proc.mark()
    y = (ground[1] + ground[3]) / 2
    proc.drag(ground[0] + 20, y, ground[0] + 80, y, steps=16, pause=0.15)   # long enough for the live compile
    done = proc.wait_for(lambda e: e["event"] == "compiled" and e["mode"] == "constant", since=mark, timeout=60)
    assert done["background_ms"] > 0, done   # compiled off the window's thread first
    after = proc.mark()
    proc.wait_for(lambda e: e["event"] == "frame" and e.get("mode") == "constant", since=after, timeout=20)
    for _ in range(5):   # a few frames of the constant program after the swap
        proc.frame_after(proc.mark(), timeout=20)
    modes = [e["mode"] for e in proc.since(mark, "compiled")]
    assert modes[0] == "live" and modes[-1] == "constant", modes
    frames = proc.since(mark, "frame")
    gaps = frame_gaps_ms(frames)
    # The live program (values as uniforms) draws slower than the constant one: the limit follows the slower of
    # the two programs' median frames (each gap counted for the program of the frame that ends it).
    by_mode: dict[str, list[float]] = {}
    for gap, frame in zip(gaps, frames[1:], strict=True):
        by_mode.setdefault(frame["mode"], []).append(gap)
    limit = max(gap_limit_ms(g) for g in by_mode.values())
    assert max(gaps) <= limit, (f"a frame took {max(gaps):.0f} ms (limit {limit:.0f} ms: 3 x the slower "
                                f"program's median frame, at least {GAP_FLOOR_MS:.0f}); gaps {gaps}")


CHEAP = "void mainImage(out vec4 c, in vec2 p) { c = vec4(fract(iTime), p / iResolution.xy, 1.0); }\n"


@pytest.mark.parametrize("pipeline", ["fragment", "compute"])
def test_a_hot_reload_of_a_heavier_shader_keeps_frames_coming_while_it_compiles(xvfb, started, cold_cache,
                                                                                   tmp_path, pipeline):
    """Under the compute pipeline the worker compiles the pass's fragment program and its compute shader."""
    shader = tmp_path / "live.glsl"
    shader.write_text(CHEAP)
    # 400x225: the swap's own frame builds the program (assembly and a link read from the cache: 0.1-0.3 s), so
    # the new program's frames are made big enough that 3 of them leave room for that; the stall it replaces is
    # 2-7 s (llvmpipe, cold).
    proc = LiveProcess(xvfb, shader, "--trace-pixels", "1", "--size", "400x225", "--fps", "60", "--panel", "off",
                       "--pipeline", pipeline, cwd=tmp_path)
    started.append(proc)
    proc.wait_for(lambda e: e["event"] == "reloaded", timeout=60)
    proc.frame_after(proc.mark(), timeout=20)
    time.sleep(0.5)
    mark = proc.mark()
    shader.write_text((ROOT / "examples" / "gallery.glsl").read_text())
    proc.wait_for(lambda e: e["event"] == "reloaded", since=mark, timeout=120)
    swapped = proc.mark()
    said = [e["event"] for e in list(proc.events[mark:]) if e["event"] in ("compiling", "reloaded")]
    assert said[:2] == ["compiling", "reloaded"], said   # the panel said "compiling" until the swap
    for _ in range(6):
        proc.frame_after(proc.mark(), timeout=30)
    frames = proc.since(mark, "frame")
    new = proc.since(swapped, "frame")
    old = frames[: len(frames) - len(new)]
    assert len(old) >= 5, f"only {len(old)} frames of the old program while the new one compiled"
    # The old program's frames cost next to nothing: the limit comes from the new program's own frames.
    limit = gap_limit_ms(frame_gaps_ms(new))
    gaps = frame_gaps_ms(frames)
    assert max(gaps) <= limit, (f"a frame took {max(gaps):.0f} ms (limit {limit:.0f} ms: 3 x the new program's "
                                f"median frame, at least {GAP_FLOOR_MS:.0f}); gaps {gaps}")
    # Back to the cheap shader before the stop: a SIGTERM that lands in a 1 s frame of a loaded llvmpipe ends the
    # process with 130 (gl/watchdog), which is not what this test is about.
    mark = proc.mark()
    shader.write_text(CHEAP)
    proc.wait_for(lambda e: e["event"] == "reloaded", since=mark, timeout=60)


def test_quitting_while_a_reload_compiles_ends_cleanly(xvfb, cold_cache, tmp_path):
    """The compile cannot be interrupted: the window hides, and the process ends after it, with exit code 0 (a
    glfw.terminate under the worker's compile crashed the process)."""
    shader = tmp_path / "live.glsl"
    shader.write_text(CHEAP)
    proc = LiveProcess(xvfb, shader, "--size", "160x90", "--panel", "off", cwd=tmp_path)
    proc.wait_for(lambda e: e["event"] == "reloaded", timeout=60)
    mark = proc.mark()
    shader.write_text((ROOT / "examples" / "gallery.glsl").read_text())   # 2-6 s of compiling on llvmpipe
    time.sleep(0.5)
    assert proc.stop() == 0, "".join(proc.stderr)
    assert not proc.since(mark, "reloaded"), "the reload had not been compiled yet: the test shows nothing"
    assert "Traceback" not in "".join(proc.stderr) and "Fatal" not in "".join(proc.stderr)
