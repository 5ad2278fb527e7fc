"""A runaway frame for the tests of the frame limit: a pass whose length is measured on this renderer, never a fixed
loop count (a GPU runs in milliseconds what takes llvmpipe seconds, and a fixed count long enough for a GPU would
hold it for minutes, for every process on it, after the watchdog has ended the test's process).

The `slow` fixture (conftest.py) measures it once per test process, and holds the GPU turn (`gpu_turn`)
for the test."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from shadertoy_local import FrameState
from shadertoy_local.gl.context import is_cpu_renderer
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.output.headless import as_project
from shadertoy_local.source.checks import LLVMPIPE_LOOP_LIMIT

# Frames 0-2 are instant; from frame 3 on each frame runs ROWS rows of 250 dependent sin evaluations per pixel.
# `slow` measures ROWS on this renderer for a frame of SLOW_SECONDS (CPU renderer) or GPU_SLOW_SECONDS, within
# llvmpipe's loop limit (262 rows: about 3.5 s on two cores, the length these tests were written for). A GPU pass
# cannot be cut short and holds the GPU for every process on it: with frames of up to 6 s, suite runs on an H200 and
# an H100 failed in many unrelated tests and did not finish in 8 minutes; an H200 run failed in 37 unrelated tests
# (zeros and NaNs read back) while one test drew a fixed 2,000,000-iteration loop at 640x360 (minutes of GPU work;
# llvmpipe stops such a loop at 65,535).
# On an H100 (14 test workers, 2026-12-25) frames measured at 1 s (and 2 s) ran 4-6 times faster in the tests' own
# processes a few seconds later, under their limit of a quarter, and three runaway tests failed. The likely cause
# (not shown by a run yet): the measurements were made while other workers' runaway frames shared the GPU, since
# several test processes measure at once when a run starts. So the tests that draw runaway frames take turns
# (conftest.py's gpu_turn), the measurement keeps the fastest of four frames, and the limit is LIMIT_FRACTION of it.
SLOW_FROM_FRAME_3 = """
void mainImage(out vec4 c, in vec2 p) {
    int n = iFrame < 3 ? 1 : ROWS + int(iTime * 0.0);
    float s = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 250; j++) s += sin(s + float(i * j));
    c = vec4(vec3(fract(s)), 1.0);
}
"""
SLOW_SIZE = (192, 192)
SLOW_SIZE_ARG = f"{SLOW_SIZE[0]}x{SLOW_SIZE[1]}"
SLOW_SECONDS = 3.5
GPU_SLOW_SECONDS = 1.0
LIMIT_FRACTION = 1 / 8   # the frame limit a test sets, as a share of the measured frame (at most 1 s)


@dataclass(frozen=True)
class Slow:
    """SLOW_FROM_FRAME_3 for one pipeline here: its text, how long its frame 3 takes, and the limit to set."""

    shader: str
    seconds: float

    @property
    def limit(self) -> str:   # as --frame-timeout takes it and the messages print it
        return f"{min(1.0, round(self.seconds * LIMIT_FRACTION, 2)):g}"


def measure_slow(ctx, pipeline: str, gpu_seconds: float = GPU_SLOW_SECONDS) -> Slow:
    """Slow for `pipeline` on this renderer: ROWS grown until a frame 3 is measurable, then scaled to the target
    (SLOW_SECONDS on a CPU renderer, `gpu_seconds` on a GPU)."""
    cpu = is_cpu_renderer(ctx.info["GL_RENDERER"])
    cap = LLVMPIPE_LOOP_LIMIT // 250 if "llvmpipe" in ctx.info["GL_RENDERER"] else 2 ** 24 // 250
    rows, seconds = 4, 0.0
    while True:
        renderer = ProjectRenderer(ctx, as_project(SLOW_FROM_FRAME_3.replace("ROWS", str(rows))), pipeline=pipeline)
        try:
            renderer.draw(FrameState(size=SLOW_SIZE, frame=2))   # built and run once: what is timed is the loop
            ctx.finish()
            times = []
            for frame in (3, 4, 5, 6):   # the fastest: a slow frame may carry one-time work, or share the GPU
                began = time.monotonic()
                renderer.draw(FrameState(size=SLOW_SIZE, frame=frame))
                ctx.finish()
                times.append(time.monotonic() - began)
            seconds = min(times)
        finally:
            renderer.release()
        if seconds >= 0.1 or rows >= cap:
            break
        rows = min(cap, rows * 16)
    per_row = max(seconds, 1e-4) / rows
    rows = min(cap, math.ceil((SLOW_SECONDS if cpu else gpu_seconds) / per_row))
    return Slow(SLOW_FROM_FRAME_3.replace("ROWS", str(rows)), rows * per_row)
