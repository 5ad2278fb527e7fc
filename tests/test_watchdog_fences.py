"""The watchdog fences each pass instead of waiting for it (gl/watchdog.py): the main thread waits only where it
needs the GPU's results, fence by fence, so a pass that overruns is still named while later frames are in flight,
fences do not pile up, and record keeps its ring of readbacks. Real frames on this renderer; the fence-only way,
which GPUs take, is chosen explicitly (wait_each_pass=False), since a CPU renderer waits for each pass."""

from __future__ import annotations

import io
import math
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from shadertoy_local import FrameState
from shadertoy_local.gl.context import is_cpu_renderer
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.gl.watchdog import MAX_FRAMES_IN_FLIGHT, Watchdog
from shadertoy_local.output.headless import as_project
from shadertoy_local.output.record import RING, FrameSource, RecordOptions
from shadertoy_local.project.model import Project

ROOT = Path(__file__).resolve().parent.parent
SIZE = (32, 18)
MAX_SIDE = 1024   # the largest square a slow pass is grown to
# A pass of int(iTime) dependent sin evaluations per pixel: its cost is chosen by the frame's time, so one program
# serves every length (llvmpipe ends an invocation after 65,535 iterations: the lengths stay below that there).
SLOW = """
void mainImage(out vec4 c, in vec2 p) {
    int n = iFrame == SLOW_FRAME || SLOW_FRAME < 0 ? int(iTime) : 1;
    float s = p.x;
    for (int i = 0; i < n; i++) s += sin(s + float(i));
    c = vec4(vec3(fract(s)), 1.0);
}
"""
CHEAP = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, fract(iTime), 1.0); }"


def slow_source(frame: int) -> str:
    return SLOW.replace("SLOW_FRAME", str(frame))


def guarded(renderer: ProjectRenderer, **kwargs) -> Watchdog:
    dog = Watchdog("test", err=io.StringIO(), **kwargs)
    dog.attach(renderer)
    return dog


class SlowPass(NamedTuple):
    n: float                 # the frame's iTime: SLOW's iterations per pixel
    seconds: float           # how long the pass takes at that time and size
    size: tuple[int, int]


def _measure_slow_pass(ctx, pipeline: str) -> SlowPass:
    """The iterations (then, at 2^24, the size) grown until SLOW's pass takes 0.3 s or more."""
    renderer = ProjectRenderer(ctx, as_project(slow_source(-1)), glsl_version="300es", pipeline=pipeline)
    try:
        # One draw first: NVIDIA finishes a program's build at its first draw (about 0.3 s here), which is not
        # the pass's own time and made a pass of 2000 iterations (a millisecond there) look slow.
        renderer.draw(FrameState(size=(64, 64), time=1.0))
        ctx.finish()
        n, seconds, side = 2000.0, 0.0, 64
        for _ in range(8):
            began = time.monotonic()   # before the draw: a CPU renderer runs a compute pass inside its dispatch
            renderer.draw(FrameState(size=(side, side), time=n))
            ctx.finish()
            seconds = time.monotonic() - began
            if seconds >= 0.3 or side >= MAX_SIDE:
                break
            grow = min(0.5 / max(seconds, 1e-4), 64.0)
            if n < 2.0 ** 24:
                n = min(2.0 ** 24, n * grow)  # float32 counts exactly up to 2^24
            else:   # a GPU's compute pass: more pixels
                side = min(MAX_SIDE, side * max(2, math.ceil(math.sqrt(grow))))
    finally:
        renderer.release()
    if seconds < 0.3:
        pytest.skip(f"a pass of {n:g} iterations at {side}x{side} takes {seconds:.3f} s here under the {pipeline} "
                    "pipeline: too short to overrun measurably")
    return SlowPass(n, seconds, (side, side))


@pytest.fixture(scope="module")
def slow_pass(session_ctx):
    """slow_pass(pipeline="fragment"): a SlowPass, the time and size at which SLOW's pass takes 0.3-1 s on this
    renderer under that pipeline (a GPU runs compute 18-40x faster than fragment), measured once."""
    found: dict[str, SlowPass] = {}

    def make(pipeline: str = "fragment") -> SlowPass:
        if pipeline not in found:
            found[pipeline] = _measure_slow_pass(session_ctx, pipeline)
        return found[pipeline]

    return make


def project_in(folder: Path, manifest: str, files: dict[str, str]) -> Project:
    for name, text in files.items():
        (folder / name).write_text(text)
    (folder / "shadertoy.toml").write_text(manifest)
    return as_project(str(folder))


# ---- what a pass costs now ---------------------------------------------------------------------------------------
def test_a_guarded_draw_fences_its_passes_and_waits_for_none(ctx):
    project = as_project(str(ROOT / "examples" / "multipass"))   # Buffer A and Image
    renderer = ProjectRenderer(ctx, project, glsl_version="300es")
    free = ProjectRenderer(ctx, project, glsl_version="300es")
    try:
        with guarded(renderer, frame_timeout=10.0, wait_each_pass=False) as dog:
            for k in range(MAX_FRAMES_IN_FLIGHT):
                renderer.draw(FrameState(size=SIZE, frame=k, time=k / 60))
                free.draw(FrameState(size=SIZE, frame=k, time=k / 60))
            assert dog.waits == 0   # no wait after any pass: the CPU went on at once
            assert dog.mark() == 2 * MAX_FRAMES_IN_FLIGHT + 1   # a fence per pass (and the mark's own)
            dog.wait()
            assert dog.in_flight == 0
            assert np.array_equal(renderer.read(SIZE), free.read(SIZE))
    finally:
        renderer.release()
        free.release()


def test_the_default_waits_for_each_pass_only_on_a_cpu_renderer(ctx):
    renderer = ProjectRenderer(ctx, as_project(CHEAP), glsl_version="300es")
    try:
        with guarded(renderer) as dog:
            renderer.draw(FrameState(size=SIZE))
            if is_cpu_renderer(ctx.info["GL_RENDERER"]):
                assert dog.in_flight == 0   # llvmpipe's own calls wait for earlier passes holding the GIL
            else:
                assert dog.waits == 0
            dog.wait()
    finally:
        renderer.release()


def test_fences_do_not_pile_up_over_many_frames(ctx):
    renderer = ProjectRenderer(ctx, as_project(str(ROOT / "examples" / "multipass")), glsl_version="300es")
    try:
        with guarded(renderer, frame_timeout=10.0, wait_each_pass=False) as dog:
            most = 0
            for k in range(60):   # as render --frame 59 does: no readback until the end
                renderer.draw(FrameState(size=SIZE, frame=k, time=k / 60))
                most = max(most, dog.in_flight)
            assert most <= MAX_FRAMES_IN_FLIGHT * 2   # two passes a frame
            dog.wait()
            assert dog.in_flight == 0
    finally:
        renderer.release()


# ---- what overruns is named ------------------------------------------------------------------------------------
@pytest.mark.parametrize("pipeline", ["fragment", "compute"])
def test_a_pass_that_overruns_is_named_while_later_frames_are_in_flight(ctx, tmp_path, slow_pass, pipeline, gpu_turn):
    n, seconds, size = slow_pass(pipeline)
    project = project_in(tmp_path, '[buffer.A]\nfile = "buffer.glsl"\n\n[image]\nfile = "image.glsl"\n',
                         {"buffer.glsl": slow_source(2), "image.glsl": CHEAP})
    renderer = ProjectRenderer(ctx, project, glsl_version="300es", pipeline=pipeline)
    assert [p for _, p, _ in renderer.pipelines()] == [pipeline, pipeline]
    said: list[str] = []
    limit = round(seconds / 3, 3)
    # A CPU renderer runs a compute pass inside its dispatch: there the renderer's own way (deadline armed around
    # the submission, then a wait per pass) is the one to test; a GPU's fence-only way otherwise.
    inside = pipeline == "compute" and is_cpu_renderer(ctx.info["GL_RENDERER"])
    try:
        # Frame 0 unguarded: NVIDIA finishes a compute program's build at its first dispatch (frame 0 overran a
        # 0.158 s limit there), which is not the pass's own time.
        renderer.draw(FrameState(size=size, frame=0, time=n))
        ctx.finish()
        with guarded(renderer, frame_timeout=limit, wait_each_pass=None if inside else False) as dog:
            dog.on_timeout = said.append
            for k in range(1, 5):   # frame 2's Buffer A is slow; frames 3 and 4 are submitted behind it
                renderer.draw(FrameState(size=size, frame=k, time=n))
            dog.wait()
    finally:
        renderer.release()
    assert len(said) == 1, said
    assert said[0].endswith(f"buffer.glsl (Buffer A): frame 2 ran longer than {limit:g} s"), said


def test_each_pass_has_its_own_deadline_from_the_fence_before_it(ctx, slow_pass, gpu_turn):
    n, seconds, size = slow_pass()
    renderer = ProjectRenderer(ctx, as_project(slow_source(-1)), glsl_version="300es")
    said: list[str] = []
    try:
        # Each frame takes about `seconds`; the limit leaves a margin for a busy machine, and twice as many frames
        # as may be in flight together run well over it.
        with guarded(renderer, frame_timeout=round(3.5 * seconds, 3), wait_each_pass=False) as dog:
            dog.on_timeout = said.append
            began = time.monotonic()
            for k in range(2 * MAX_FRAMES_IN_FLIGHT):   # every frame slow, as many in flight as allowed
                renderer.draw(FrameState(size=size, frame=k, time=n))
            dog.wait()
            waited = time.monotonic() - began
    finally:
        renderer.release()
    assert waited > dog.frame_timeout   # the frames together ran longer than the limit, each one within it
    assert said == []


# ---- record's ring -----------------------------------------------------------------------------------------------
class BusyWatchdog(Watchdog):
    """A watchdog that notes record's waits (which frame, how many frames drawn by then); `busy` makes its look at
    the fences always say "not yet", as on a GPU that is behind (this renderer's readback finishes at once)."""

    def __init__(self, renderer: ProjectRenderer, *, busy: bool) -> None:
        super().__init__("test", frame_timeout=10.0, wait_each_pass=False)
        self.renderer, self.busy = renderer, busy
        self.frame_of: dict[int, int] = {}
        self.waited: list[tuple[int, int]] = []

    def mark(self) -> int:
        mark = super().mark()
        self.frame_of[mark] = self.renderer.frames_drawn - 1
        return mark

    def done(self, mark: int) -> bool:
        return not self.busy and super().done(mark)

    def wait(self, mark: int | None = None) -> None:
        if mark in self.frame_of:
            self.waited.append((self.frame_of[mark], self.renderer.frames_drawn))
        super().wait(mark)


def recorded_frames(ctx, project: Project, options: RecordOptions, busy: bool | None) -> tuple[list, list]:
    """record's frame loop, unguarded (busy None) or guarded as record() guards it; the frames, and the waits."""
    renderer = ProjectRenderer(ctx, project, glsl_version="300es")
    source = FrameSource(ctx, renderer, options)
    dog = BusyWatchdog(renderer, busy=bool(busy))
    images = []
    try:
        with dog:
            if busy is not None:
                source.guard(dog)
            for index in source.frames(lambda: False):
                images.append(source.arrays[index].copy())
                source.free.put(index)
            assert dog.in_flight == 0
    finally:
        source.release()
        renderer.release()
    return images, dog.waited


def test_record_keeps_several_readbacks_in_flight_while_guarded(ctx):
    frames = 12
    options = RecordOptions(size=SIZE, fps=60.0, frames=frames)
    project = as_project(str(ROOT / "examples" / "multipass"))
    free, _ = recorded_frames(ctx, project, options, busy=None)
    kept, _ = recorded_frames(ctx, project, options, busy=False)
    behind, waited = recorded_frames(ctx, project, options, busy=True)
    # While the GPU is behind, frame k's pixels are waited for once frames k+1 .. k+RING-1 are drawn too.
    assert waited == [(k, min(k + RING, frames)) for k in range(frames)]
    assert len(free) == len(kept) == len(behind) == frames
    assert all(np.array_equal(a, b) and np.array_equal(a, c) for a, b, c in zip(free, kept, behind, strict=True))
