"""The GPU time in the window's title (gl/raw.TimerRing, 64-bit timer queries): the time of the frame two back,
read without a stall, and whole above 2^32 ns (4.29 s), where a 32-bit read (moderngl's Query.elapsed) wraps."""

from __future__ import annotations

import math
import time

import pytest

from shadertoy_local import FrameState
from shadertoy_local.gl.context import is_cpu_renderer
from shadertoy_local.gl.raw import TimerQuery, TimerRing
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.output.headless import as_project

# ROWS x 250 dependent sin evaluations per pixel: GPU work that no compiler folds away.
BUSY = """
void mainImage(out vec4 c, in vec2 p) {
    float s = p.x * 1e-3;
    for (int i = 0; i < ROWS + int(iTime * 0.0); i++)
        for (int j = 0; j < 250; j++) s += sin(s + float(i * j));
    c = vec4(vec3(fract(s)), 1.0);
}
"""
WRAP_MS = 2 ** 32 / 1e6   # 4294.967296 ms: where a 32-bit nanosecond count wraps
TARGET_MS = 6000.0


def test_the_ring_gives_the_time_of_the_frame_two_back(session_ctx):
    ring = TimerRing()
    renderer = ProjectRenderer(session_ctx, as_project(BUSY.replace("ROWS", "2")))
    seen: list[float | None] = []
    try:
        for k in range(6):
            with ring.time():
                renderer.draw(FrameState(size=(64, 36), frame=k))
            seen.append(ring.last_ms)
    finally:
        renderer.release()
        ring.release()
    assert seen[:2] == [None, None], seen          # nothing two frames back yet
    assert all(v is not None and v > 0.0 for v in seen[2:]), seen
    assert ring.count == 6


def test_a_timed_block_over_four_point_three_seconds_reads_whole(session_ctx, gpu_turn):
    """Many short frames in one timed block (no single long frame, which would hold the GPU for every process on
    it), adding up to TARGET_MS of GPU work by this GPU's own measure of ten frames (the margin over 4.3 s
    covers clocks that rise later in the block)."""
    if is_cpu_renderer(session_ctx.info["GL_RENDERER"]):
        pytest.skip("llvmpipe's timer queries count a fraction of the wall time (measured 10-25 %): 4.3 s of it "
                    "would take minutes; this runs on a GPU (the NVIDIA suite)")
    renderer = ProjectRenderer(session_ctx, as_project(BUSY.replace("ROWS", "64")))
    one, ring = TimerQuery(), TimerRing(size=1)    # size 1: the block's own result, read at once
    try:
        state = FrameState(size=(512, 512))
        renderer.draw(state)
        session_ctx.finish()
        with one:
            for _ in range(10):
                renderer.draw(state)
        frame_ms = max(one.result_ns / 1e6 / 10, 1e-3)
        count = math.ceil(TARGET_MS / frame_ms)
        began = time.monotonic()
        with ring.time():
            for _ in range(count):
                renderer.draw(state)
        session_ctx.finish()
        wall_ms = (time.monotonic() - began) * 1e3
        assert ring.last_ms is not None
        assert ring.last_ms > WRAP_MS, (ring.last_ms, count, frame_ms)
        # The GPU's time is at most the wall time (plus a margin for the clocks) and most of it: the block keeps
        # the GPU busy from its first frame to its last.
        assert 0.8 * wall_ms < ring.last_ms < 1.05 * wall_ms, (ring.last_ms, wall_ms)
    finally:
        renderer.release()
        one.release()
        ring.release()
