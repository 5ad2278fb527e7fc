"""The GPU time in the window's title (gl/raw.TimerRing, 64-bit timer queries): the time of the frame two back,
read without a stall, and whole above 2^32 ns (4.29 s), where a 32-bit read (moderngl's Query.elapsed) wraps."""

from __future__ import annotations

import time

from shadertoy_local import FrameState
from shadertoy_local.gl.raw import TimerRing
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
IDLE_S = 4.6              # the wait inside the timed block: over WRAP_MS by 7 %
CHEAP = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.0, 1.0); }"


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


def test_a_timed_block_over_four_point_three_seconds_reads_whole(session_ctx):
    """A time-elapsed query's timer runs from the moment the commands before its begin are done to the moment
    those before its end are (the GL spec's definition), idle time included. So a block of two cheap frames with
    IDLE_S of waiting between them is timed above 4.29 s while the GPU does almost nothing.
    This test used to keep the GPU busy for 6 s instead. In two NVIDIA runs of the suite (H200, H100), that block
    failed first (its query read 0.0 on the H200), and then tests in other processes failed together (on the H200
    they had read back zeros, NaNs or denormals)."""
    renderer = ProjectRenderer(session_ctx, as_project(CHEAP))
    ring = TimerRing(size=1)    # size 1: the block's own result, read at once
    state = FrameState(size=(64, 36))
    try:
        renderer.draw(state)
        session_ctx.finish()
        began = time.monotonic()
        with ring.time():
            renderer.draw(state)
            session_ctx.finish()   # the query's begin has reached the GPU before the wait
            time.sleep(IDLE_S)
            renderer.draw(state)
        session_ctx.finish()
        wall_ms = (time.monotonic() - began) * 1e3
        assert ring.last_ms is not None
        assert ring.last_ms > WRAP_MS, (ring.last_ms, wall_ms)
        # The timer spans the block, so it is most of the wall time and never more (plus a margin for the clocks).
        assert 0.9 * wall_ms < ring.last_ms < 1.05 * wall_ms, (ring.last_ms, wall_ms)
    finally:
        renderer.release()
        ring.release()
