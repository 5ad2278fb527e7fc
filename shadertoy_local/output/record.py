"""Recording: frames picked by frame number (never by wall clock), read back through a ring of pixel buffers,
encoded in a worker thread, and a valid file even when interrupted.

Frame k of a recording has iTime = start + k/fps, iTimeDelta = 1/fps, iFrame = warmup + k, iFrameRate = fps.
Warm-up frames j = 0..warmup-1 come first, not recorded, at iTime = start - (warmup - j)/fps. A frame range A:B
renders (and discards) frames 0..A-1 after the warm-up, so frames A..B-1 are exactly those of the whole recording;
a program without state carried across frames (no buffer reading its own or a later pass's previous frame, no
buffer that may discard: Project.carried_state) skips drawing those frames, as they cannot change what follows.

The loop: draw frame k, start its readback into pixel buffer k % R (asynchronous on a GPU), then finish the
readback of frame k-R+1 into a preallocated array and hand it to the encoder thread; arrays return to a free pool
when written, so the loop allocates nothing per frame and waits only when the encoder falls behind. Guarded by a
watchdog (FrameSource.guard, as record() does), the ring stays: the readback of frame k is finished after a wait
for frame k's fences (gl/watchdog), and a frame whose fences have signalled goes to the encoder at once when an
array is free, so a forced stop keeps the frames the GPU has finished.
"""

from __future__ import annotations

import contextlib
import math
import queue
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shadertoy_local.errors import RenderError, UsageError
from shadertoy_local.frame import FrameState, Vec4
from shadertoy_local.gl.build import BuildOptions, build_renderer
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.gl.watchdog import Keeper, Watchdog
from shadertoy_local.input import KeyTimeline, MouseState, MouseTimeline
from shadertoy_local.output.video import FrameWriter, check_destination, open_writer
from shadertoy_local.project.model import Project
from shadertoy_local.source.assembly import vertex_shader

if TYPE_CHECKING:
    import moderngl

# Restores a state into the renderer and the mouse (record --state, cli/state.py); returns its frame N.
Resume = Callable[[ProjectRenderer, MouseState], int]
RING = 3  # readbacks in flight (the watchdog lets as many frames run ahead: MAX_FRAMES_IN_FLIGHT)

_DOWNSAMPLE = """#version 330 core
uniform sampler2D big;
uniform int k;
out vec4 color;
void main() {
    ivec2 base = ivec2(gl_FragCoord.xy) * k;
    vec4 sum = vec4(0.0);
    for (int y = 0; y < k; y++)
        for (int x = 0; x < k; x++)
            sum += texelFetch(big, base + ivec2(x, y), 0);
    color = sum / float(k * k);
}
"""


@dataclass(frozen=True)
class RecordOptions:
    """What to record; see the module docstring for the timing rules."""

    size: tuple[int, int] = (1280, 720)
    fps: float = 60.0
    frames: int = 300
    start: float = 0.0
    warmup: int = 0
    ssaa: int = 1
    frame_range: tuple[int, int] | None = None
    date: Vec4 = (0.0, 0.0, 0.0, 0.0)
    keys: KeyTimeline | None = None
    mouse: MouseTimeline | None = None
    codec: str | None = None
    crf: int | None = None
    pix_fmt: str | None = None
    lossless: bool = False
    force: bool = False

    def __post_init__(self) -> None:
        """Check every field at construction, naming it (UsageError / UsageTypeError), and normalise the types."""
        from shadertoy_local import validate as v
        from shadertoy_local.errors import UsageError, UsageTypeError

        def put(name: str, value: object) -> None:
            object.__setattr__(self, name, value)

        put("size", v.size("RecordOptions size", self.size))
        fps = v.real("RecordOptions fps", self.fps)
        if fps <= 0 or 1.0 / fps > v.FLOAT32_MAX:
            raise UsageError(f"RecordOptions fps must be > 0 with iTimeDelta = 1/fps a float32 number "
                             f"(fps >= 3e-39), got {self.fps!r}")
        put("fps", fps)
        put("warmup", v.whole("RecordOptions warmup", self.warmup))
        # iFrame = warmup + k is a GLSL int: the last frame must still fit 32 bits.
        put("frames", v.whole("RecordOptions frames", self.frames, minimum=1, maximum=v.INT32_MAX - self.warmup))
        put("ssaa", v.whole("RecordOptions ssaa", self.ssaa, minimum=1, maximum=v.SSAA_MAX))
        put("start", v.real("RecordOptions start", self.start))
        put("date", v.vector("RecordOptions date", self.date, 4))
        if self.frame_range is not None:
            if isinstance(self.frame_range, (str, bytes)) or not isinstance(self.frame_range, (tuple, list)) \
                    or len(self.frame_range) != 2:
                raise UsageTypeError(f"RecordOptions frame_range must be (A, B) or None, got {self.frame_range!r}")
            a = v.whole("RecordOptions frame_range start", self.frame_range[0])
            b = v.whole("RecordOptions frame_range end", self.frame_range[1])
            if not 0 <= a < b <= self.frames:
                raise RenderError(f"frame range {a}:{b} is outside the recording's frames 0:{self.frames}: "
                                  "give A:B with 0 <= A < B <= the number of frames")
            put("frame_range", (a, b))
        if self.keys is not None:
            v.instance("RecordOptions keys", self.keys, KeyTimeline, " (KeyTimeline.parse('A@2-5')) or None")
        if self.mouse is not None:
            v.instance("RecordOptions mouse", self.mouse, MouseTimeline, " (MouseTimeline.parse(...)) or None")
        for name in ("codec", "pix_fmt"):
            if getattr(self, name) is not None:
                v.instance(f"RecordOptions {name}", getattr(self, name), str, " (an FFmpeg name) or None")
        if self.crf is not None:
            put("crf", v.whole("RecordOptions crf", self.crf, maximum=v.CRF_MAX))
        for name in ("lossless", "force"):
            v.instance(f"RecordOptions {name}", getattr(self, name), bool)

    @property
    def recorded(self) -> range:
        """The recording's frame indices this run writes."""
        return range(*self.frame_range) if self.frame_range else range(self.frames)

    def state(self, k: int, mouse: Vec4) -> FrameState:
        """The frame state of recording frame k (negative k: warm-up frames)."""
        w, h = self.size
        return FrameState(size=(w * self.ssaa, h * self.ssaa), time=self.start + k / self.fps,
                          frame=self.warmup + k, time_delta=1.0 / self.fps, frame_rate=self.fps,
                          mouse=tuple(v * self.ssaa for v in mouse), date=self.date)  # type: ignore[arg-type]


@dataclass
class RecordResult:
    """How a recording ended."""

    frames: int
    interrupted: bool = False
    seconds: float = 0.0
    path: str = ""


class FrameSource:
    """Draws recording frames and reads them back through a ring of pixel buffers (no per-frame allocation)."""

    def __init__(self, ctx: moderngl.Context, renderer: ProjectRenderer, options: RecordOptions, *,
                 draw_prefix: bool = True, resume: Resume | None = None) -> None:
        self.ctx, self.renderer, self.options = ctx, renderer, options
        self.resume = resume
        # The frames before the recorded ones (warm-up, a range's start) are drawn only for a program that carries
        # state across frames (Project.carried_state); otherwise only the input timelines are stepped through them.
        self.draw_prefix = draw_prefix
        w, h = options.size
        self.mouse = MouseState()
        # RGBA: reading 4 components is the fast path (RGB readback is often converted on the CPU).
        self.pbos = [ctx.buffer(reserve=w * h * 4) for _ in range(RING)]
        self.arrays = [np.empty((h, w, 4), np.uint8) for _ in range(RING + 1)]
        self.free: queue.Queue[int] = queue.Queue()
        for i in range(len(self.arrays)):
            self.free.put(i)
        self._down: tuple[Any, Any, Any] | None = None
        self._dog: Watchdog | None = None
        if options.ssaa > 1:
            import moderngl as mgl

            prog = ctx.program(vertex_shader=vertex_shader("330"), fragment_shader=_DOWNSAMPLE)
            out = ctx.framebuffer([ctx.texture((w, h), 4)])
            self._down = (prog, ctx.vertex_array(prog, []), out)
            self._mgl = mgl

    def guard(self, dog: Watchdog) -> None:
        """Guard the frames with `dog` (entered): its fences after each pass, its waits before each readback."""
        dog.attach(self.renderer)
        self._dog = dog

    def _inputs(self, k: int) -> Vec4:
        index = self.options.warmup + k  # timelines count frames from the first warm-up frame
        if self.options.keys is not None:
            self.options.keys.apply(self.renderer.keyboard, index)
        if self.options.mouse is not None:
            self.options.mouse.apply(self.mouse, index)
        return self.mouse.frame_value()

    def draw(self, k: int) -> Any:
        """Render recording frame k; returns the framebuffer holding the output-size image."""
        state = self.options.state(k, self._inputs(k))
        fbo = self.renderer.draw(state, "rgba8")
        self.renderer.keyboard.end_frame()
        if self._down is None:
            return fbo
        prog, vao, out = self._down
        big: Any = fbo.color_attachments[0]
        big.use(location=0)
        out.use()
        self.ctx.viewport = (0, 0, *self.options.size)
        prog["big"].value = 0
        prog["k"].value = self.options.ssaa
        vao.render(mode=self._mgl.TRIANGLES, vertices=3)
        return out

    def frames(self, stop: Callable[[], bool]) -> Iterator[int]:
        """Yield indices into `arrays` holding recorded frames (RGBA, bottom row first) in order."""
        o = self.options
        # A resumed recording's state file holds frames up to N: restored, not drawn.
        first = -o.warmup if self.resume is None else self.resume(self.renderer, self.mouse) + 1
        for k in range(first, o.recorded.start):
            if self.draw_prefix:
                self.draw(k)
            else:
                self._inputs(k)
                self.renderer.keyboard.end_frame()
        dog = self._dog
        pending: list[tuple[int, int]] = []  # (pbo, watchdog mark of the frame and its readback), readback started
        for k in o.recorded:
            if stop():
                break
            fbo = self.draw(k)
            slot = k % RING
            fbo.read_into(self.pbos[slot], components=4, alignment=1)
            pending.append((slot, dog.mark() if dog is not None else 0))
            # The oldest readback is finished when every pixel buffer is in flight; guarded, also as soon as the
            # GPU has done it and an array is free (no wait): a forced stop keeps the frames handed over.
            while pending and (len(pending) == RING
                               or dog is not None and not self.free.empty() and dog.done(pending[0][1])):
                yield self._finish(*pending.pop(0))
        while pending:
            yield self._finish(*pending.pop(0))

    def _finish(self, slot: int, mark: int) -> int:
        if self._dog is not None:
            self._dog.wait(mark)  # its passes under the frame limit: read_into below waits holding the GIL
        index = self.free.get()  # waits when the encoder holds every array
        self.pbos[slot].read_into(self.arrays[index])
        return index

    def release(self) -> None:
        for b in self.pbos:
            b.release()
        if self._down is not None:
            prog, vao, out = self._down
            self.renderer.targets.unbind()
            vao.release()
            prog.release()
            for t in out.color_attachments:
                t.release()
            out.release()




class _Encoder(threading.Thread):
    """Writes frames handed over by index; returns each array to the pool when done."""

    def __init__(self, writer: FrameWriter, source: FrameSource) -> None:
        super().__init__(name="shadertoy-local-encode", daemon=True)
        self.writer, self.source = writer, source
        self.jobs: queue.Queue[int | None] = queue.Queue()
        self.error: BaseException | None = None
        self.queued = 0   # frames handed over: what the file will hold once the queue is written

    def put(self, index: int) -> None:
        self.queued += 1
        self.jobs.put(index)

    def run(self) -> None:
        while (index := self.jobs.get()) is not None:
            try:
                if self.error is None:
                    self.writer.write(self.source.arrays[index][::-1])  # GL rows are bottom-up
            except BaseException as exc:  # reported by the recording thread
                self.error = exc
            finally:
                self.source.free.put(index)


def record(ctx: moderngl.Context, project: Project, output: str, options: RecordOptions, *,
           glsl_version: str = "300es", include_dirs: tuple[Path, ...] = (),
           defines: Mapping[str, str] | None = None, time_wrap: float | None = None,
           progress: Callable[[int, int, float], None] | None = None,
           watchdog: Watchdog | None = None, build: BuildOptions | None = None,
           resume: Resume | None = None) -> RecordResult:
    """Record `project` to `output` (any format video.open_writer knows); Ctrl-C/SIGTERM keep a valid file.

    A watchdog (shadertoy_local.gl.watchdog) guards the recording: the CLI passes one (entered) with its
    --frame-timeout; without one, a watchdog with no frame limit still answers signals. When a signal comes
    while a frame keeps the GPU busy for more than a second, it saves the frames so far and ends the process
    (exit code 130). `build` (a BuildOptions) replaces the glsl_version, include_dirs, defines and time_wrap
    keywords. `resume` restores frames 0..N from a state file instead of drawing them.

    Example:
        >>> record(ctx, project, "out.mp4", RecordOptions(frames=120))  # doctest: +SKIP
    """
    check_destination(output, force=options.force, indices=options.recorded)
    renderer = build_renderer(ctx, project, _build_options(build, glsl_version, include_dirs, defines, time_wrap))
    try:
        renderer.targets.check_size((options.size[0] * options.ssaa, options.size[1] * options.ssaa))
        source = FrameSource(ctx, renderer, options, draw_prefix=bool(project.carried_state()), resume=resume)
    except BaseException:
        renderer.release()
        raise
    try:
        writer = open_writer(output, options.size, options.fps, codec=options.codec, crf=options.crf,
                             pix_fmt=options.pix_fmt, lossless=options.lossless, first_index=options.recorded.start,
                             force=options.force)
    except BaseException:
        source.release()
        renderer.release()
        raise
    if watchdog is not None:  # the caller's, already watching
        return _record_frames(source, writer, output, options, watchdog, progress)
    with Watchdog("shadertoy-local record") as dog:
        return _record_frames(source, writer, output, options, dog, progress)


def _record_frames(source: FrameSource, writer: FrameWriter, output: str, options: RecordOptions, dog: Watchdog,
                   progress: Callable[[int, int, float], None] | None) -> RecordResult:
    """The frame loop of record(): frames to the encoder thread until done or stopped, then the save."""
    encoder = _Encoder(writer, source)
    stopping = threading.Event()
    dog.on_stop = lambda signum: stopping.set()
    source.guard(dog)
    shown = "stdout" if output == "-" else output

    def finish() -> str:
        encoder.jobs.put(None)
        encoder.join()
        writer.close()
        if writer.frames == 0:   # the writers discard an empty file
            return f"no frame was finished: nothing written to {shown}"
        return f"{shown} holds the {writer.frames} frames recorded so far"

    # Pillow writes GIF, WebP and APNG files whole at close(): saying how many frames it writes helps the wait.
    # The frames handed to the encoder, not those it has written yet: the save writes the rest of its queue.
    save = dog.keep(Keeper(save=finish, saving=lambda: f"saving {encoder.queued} frames to {shown}",
                           lost=lambda: f"{shown} was not written: the {encoder.queued} frames recorded are lost",
                           kept=lambda: writer.frames))
    started = time.perf_counter()
    total = len(options.recorded)
    try:
        encoder.start()
        for done, index in enumerate(source.frames(stopping.is_set), start=1):
            if encoder.error is not None:
                break
            encoder.put(index)
            if progress is not None:
                progress(done, total, time.perf_counter() - started)
    finally:
        try:
            dog.answered()
            save()  # the signal handlers stay installed until the file is complete
        finally:
            source.release()
            source.renderer.release()
    if encoder.error is not None:
        raise encoder.error
    return RecordResult(writer.frames, stopping.is_set(), time.perf_counter() - started, output)


def _build_options(build: BuildOptions | None, glsl_version: str, include_dirs: Sequence[Path],
                   defines: Mapping[str, str] | None, time_wrap: float | None) -> BuildOptions:
    """`build` itself, else the BuildOptions the separate keywords describe; both at once is a UsageError."""
    if build is None:
        return BuildOptions(glsl_version=glsl_version, include_dirs=tuple(include_dirs), defines=defines or {},
                            time_wrap=time_wrap)
    if glsl_version != "300es" or tuple(include_dirs) or defines or time_wrap is not None:
        raise UsageError("give build= or glsl_version/include_dirs/defines/time_wrap, not both "
                         "(put them in the BuildOptions)")
    return build


def iter_frames(ctx: moderngl.Context, project: Project, options: RecordOptions, *,
                glsl_version: str = "300es", include_dirs: Sequence[Path] = (),
                defines: Mapping[str, str] | None = None, time_wrap: float | None = None,
                build: BuildOptions | None = None, watchdog: Watchdog | None = None) -> Iterator[np.ndarray]:
    """The recording's frames as (h, w, 3) uint8 RGB arrays, top row first (each a fresh copy); the build
    options as record()'s.

    A watchdog guards the frames as record()'s does: pass one (entered) with a frame_timeout to limit each
    frame; without one, a watchdog with no frame limit answers signals while the frames are drawn and between
    them (Ctrl-C raises KeyboardInterrupt in the loop, as without it; during a frame that keeps the GPU busy,
    the process ends within a second, with a message). Its handlers are put back when the loop ends or breaks.

    Example:
        >>> for rgb in iter_frames(ctx, project, RecordOptions(frames=10, size=(64, 36))): ...  # doctest: +SKIP
    """
    renderer = build_renderer(ctx, project, _build_options(build, glsl_version, include_dirs, defines, time_wrap))
    source = FrameSource(ctx, renderer, options, draw_prefix=bool(project.carried_state()))
    with contextlib.ExitStack() as stack:
        stack.callback(renderer.release)
        stack.callback(source.release)
        dog = watchdog if watchdog is not None else stack.enter_context(Watchdog("shadertoy-local iter_frames"))
        source.guard(dog)
        for index in source.frames(lambda: False):
            yield source.arrays[index][::-1, :, :3].copy()
            source.free.put(index)


def frames_of_duration(duration: float, fps: float) -> int:
    """A duration of S seconds at F fps: round(S * F) frames, refused when that is no frame or more than iFrame
    holds."""
    from shadertoy_local.validate import INT32_MAX

    count = duration * fps
    if not math.isfinite(count) or count > INT32_MAX:
        raise UsageError(f"--duration {duration:g} at {fps:g} fps is {count:g} frames: a recording has at "
                         f"most {INT32_MAX} (iFrame is a 32-bit int): give a shorter --duration")
    if round(count) < 1:
        raise UsageError(f"--duration {duration:g} at {fps:g} fps is less than one frame: give at least "
                         f"{1 / fps:g} s")
    return round(count)


def start_event(output: str, options: RecordOptions) -> dict[str, Any]:
    """The `record --events` line a recording starts with, in one process or on a cluster."""
    return {"event": "start", "file": output, "frames": len(options.recorded), "fps": options.fps,
            "width": options.size[0], "height": options.size[1]}


def end_event(output: str, result: RecordResult, options: RecordOptions) -> dict[str, Any]:
    """The `record --events` line a recording ends with: done, or stopped with the frames kept."""
    return {"event": "stopped" if result.interrupted else "done", "file": output, "frames": result.frames,
            "seconds": round(result.frames / options.fps, 6)}


def forced_end_event(output: str, code: int, line: str, frames: int | None, options: RecordOptions) -> dict[str, Any]:
    """The `record --events` line of a recording the watchdog ended (a signal while the GPU was busy, a frame over
    the limit): stopped, with the frames kept, the exit code and the line said on stderr."""
    kept = frames or 0
    return {"event": "stopped", "file": output, "frames": kept, "seconds": round(kept / options.fps, 6),
            "exit_code": code, "message": line}


def wrote_line(output: str, result: RecordResult, options: RecordOptions) -> str:
    """What a finished recording says: its frames, its length and the rate it was made at."""
    return (f"wrote {output}: {result.frames} frames, {result.frames / options.fps:g} s at {options.fps:g} fps "
            f"({result.frames / max(result.seconds, 1e-9):.1f} frames/s)")
