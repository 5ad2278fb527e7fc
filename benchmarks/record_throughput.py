"""Benchmark: recording throughput, render to file, of `record` against three baselines, measured in one run.

    python benchmarks/record_throughput.py [--sizes 1920x1080,640x360] [--frames N] [--shaders cheap,demo]
                                           [--outputs mp4,png] [--repeats 1] [--skip-wgpu] [--json]

Per (shader, size, output) it times, one after the other in the same process:
  candidate  shadertoy_local.output.record.record (ring of pixel buffers, encoder thread);
  (a)        render + synchronous readback into a preallocated array, no encoding (the upper bound);
  (b)        a naive loop in one thread: draw, fbo.read(), flip, write with the same writer (open_writer);
  (c)        wgpu-shadertoy's offscreen snapshot per frame, written with the same writer;
  encode     the writer alone on frames that (a) rendered (is encoding the limit?).
fps = frames / seconds from the first frame drawn to the file closed; shader compile and writer setup are left
out of every method and shown apart (setup_s in the JSON). Frame k has iTime k/60, iFrame k in every method. An
untimed warm-up per shader and size (a 3-frame recording to each output, 2 wgpu-shadertoy frames) fills the
shader cache and lets the driver and the encoders allocate first, so no method pays a cold compile or a first
touch. Outputs go to a temporary folder and are deleted. Needs no display: the GL context is headless EGL.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import shadertoy_local as st
from shadertoy_local.cli import parse_size
from shadertoy_local.gl.context import choose_glsl_version
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.output.headless import as_project, default_demo_path
from shadertoy_local.output.record import RecordOptions, record
from shadertoy_local.output.video import open_writer
from shadertoy_local.project.model import Project

FPS = 60.0
POOL_BYTES = 512 * 2**20  # at most this much of (a)'s frames is kept for the encode-only timing

CHEAP = """// a gradient that moves with iTime: almost no shading work, so readback and encoding dominate
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = vec4(uv, 0.5 + 0.5 * sin(iTime + uv.x * 6.2831), 1.0);
}
"""

METHODS = ("candidate", "a", "b", "c", "encode")


@dataclass
class Timing:
    """One method's run: frames written, seconds of the frame loop (incl. closing the file), setup seconds."""

    frames: int
    seconds: float
    setup: float
    out_bytes: int = 0

    @property
    def fps(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else 0.0

    def as_dict(self) -> dict[str, Any]:
        return {"frames": self.frames, "seconds": round(self.seconds, 4), "setup_s": round(self.setup, 4),
                "fps": round(self.fps, 2), "out_bytes": self.out_bytes}


@dataclass
class Case:
    """Everything measured for one (shader, size, output)."""

    shader: str
    size: tuple[int, int]
    output: str
    frames: int
    timings: dict[str, Timing] = field(default_factory=dict)
    status: dict[str, str] = field(default_factory=dict)  # method -> "ok" | "failed: ..." | "skipped: ..."
    notes: dict[str, Any] = field(default_factory=dict)


# ---- helpers ----------------------------------------------------------------------------------------------------
def output_path(folder: Path, output: str) -> str:
    """The path handed to open_writer/record for an output kind, inside its own (new) folder."""
    folder.mkdir(parents=True, exist_ok=False)
    return str(folder / ("out.mp4" if output == "mp4" else "%05d.png"))


def folder_bytes(folder: Path) -> tuple[int, int]:
    """(files, bytes) under a folder, hidden temporary files excluded."""
    files = [p for p in folder.iterdir() if p.is_file() and not p.name.startswith(".")]
    return len(files), sum(p.stat().st_size for p in files)


def check_written(folder: Path, output: str, frames: int, method: str) -> int:
    """The bytes written; RuntimeError if the output does not hold the expected frames."""
    count, size = folder_bytes(folder)
    expected = frames if output == "png" else 1
    if count != expected or size == 0:
        raise RuntimeError(f"{method}: expected {expected} file(s) in {folder}, found {count} ({size} bytes)")
    return size


def options_for(size: tuple[int, int], frames: int) -> RecordOptions:
    return RecordOptions(size=size, fps=FPS, frames=frames)


def demo_source_expanded() -> str:
    """The default demo with its #includes expanded (wgpu-shadertoy knows no includes)."""
    from shadertoy_local.source.assembly import ShaderSource, expand_includes

    return expand_includes(ShaderSource.from_file(default_demo_path()))


# ---- the methods ------------------------------------------------------------------------------------------------
def run_candidate(ctx: Any, project: Project, glsl: str, size: tuple[int, int], frames: int,
                  folder: Path, output: str) -> Timing:
    """The tool's recorder; its own clock (RecordResult.seconds) starts after compile and writer setup."""
    path = output_path(folder, output)
    t0 = time.perf_counter()
    result = record(ctx, project, path, options_for(size, frames), glsl_version=glsl)
    total = time.perf_counter() - t0
    if result.interrupted or result.frames != frames:
        raise RuntimeError(f"candidate: recorded {result.frames} of {frames} frames (interrupted: "
                           f"{result.interrupted})")
    return Timing(frames, result.seconds, total - result.seconds, check_written(folder, output, frames, "candidate"))


def run_render_only(ctx: Any, project: Project, glsl: str, size: tuple[int, int], frames: int,
                    pool: np.ndarray) -> Timing:
    """(a): draw + synchronous readback into preallocated arrays (frame k into pool[k % len(pool)])."""
    w, h = size
    options = options_for(size, frames)
    t0 = time.perf_counter()
    renderer = ProjectRenderer(ctx, project, glsl_version=glsl)
    try:
        renderer.targets.check_size(size)
        t1 = time.perf_counter()
        for k in range(frames):
            fbo = renderer.draw(options.state(k, (0.0, 0.0, 0.0, 0.0)), "rgba8")
            fbo.read_into(pool[k % len(pool)], components=4, alignment=1)
        t2 = time.perf_counter()
    finally:
        renderer.release()
    assert pool.shape[1:] == (h, w, 4)
    return Timing(frames, t2 - t1, t1 - t0)


def run_naive(ctx: Any, project: Project, glsl: str, size: tuple[int, int], frames: int,
              folder: Path, output: str) -> Timing:
    """(b): one thread, no ring: draw, fbo.read() (a new bytes object per frame), flip, write, in turn."""
    w, h = size
    options = options_for(size, frames)
    path = output_path(folder, output)
    t0 = time.perf_counter()
    renderer = ProjectRenderer(ctx, project, glsl_version=glsl)
    try:
        renderer.targets.check_size(size)
        writer = open_writer(path, size, FPS)
        t1 = time.perf_counter()
        for k in range(frames):
            fbo = renderer.draw(options.state(k, (0.0, 0.0, 0.0, 0.0)), "rgba8")
            data = fbo.read(components=4, alignment=1)
            writer.write(np.frombuffer(data, np.uint8).reshape(h, w, 4)[::-1])  # GL rows are bottom-up
        writer.close()
        t2 = time.perf_counter()
    finally:
        renderer.release()
    return Timing(frames, t2 - t1, t1 - t0, check_written(folder, output, frames, "naive"))


def run_encode_only(pool: np.ndarray, size: tuple[int, int], frames: int, folder: Path, output: str) -> Timing:
    """The writer alone: frame k is (a)'s pool[k % len(pool)], flipped as the recorder hands it over."""
    path = output_path(folder, output)
    t0 = time.perf_counter()
    writer = open_writer(path, size, FPS)
    t1 = time.perf_counter()
    for k in range(frames):
        writer.write(pool[k % len(pool)][::-1])
    writer.close()
    t2 = time.perf_counter()
    return Timing(frames, t2 - t1, t1 - t0, check_written(folder, output, frames, "encode-only"))


def run_wgpu(shadertoy_class: Any, code: str, size: tuple[int, int], frames: int, folder: Path,
             output: str) -> tuple[Timing, np.ndarray]:
    """(c): wgpu-shadertoy offscreen, snapshot(time_float=k/fps, frame=k) per frame, written with open_writer."""
    path = output_path(folder, output)
    t0 = time.perf_counter()
    toy = shadertoy_class(code, resolution=size, offscreen=True)
    writer = open_writer(path, size, FPS)
    t1 = time.perf_counter()
    rgba = np.empty(0, np.uint8)
    for k in range(frames):
        image = toy.snapshot(time_float=k / FPS, time_delta=1.0 / FPS, frame=k, framerate=FPS)
        rgba = np.asarray(image)  # (h, w, 4) RGBA, top row first: what the writers take
        writer.write(rgba)
    writer.close()
    t2 = time.perf_counter()
    return (Timing(frames, t2 - t1, t1 - t0, check_written(folder, output, frames, "wgpu-shadertoy")),
            rgba[..., :3].copy())


# ---- wgpu-shadertoy availability ----------------------------------------------------------------------------------
def load_wgpu() -> tuple[Any, dict[str, str]] | str:
    """(Shadertoy class, adapter description) or the reason it cannot run."""
    try:
        import wgpu
        from wgpu_shadertoy import Shadertoy
    except Exception as exc:  # ImportError, or wgpu-shadertoy 0.2.0 on a wgpu without wgpu.gui (0.29+)
        return f"cannot import wgpu_shadertoy: {type(exc).__name__}: {exc}"
    try:
        adapter = wgpu.utils.get_default_device().adapter
        info = dict(adapter.info)
    except Exception as exc:
        return f"no wgpu adapter/device: {type(exc).__name__}: {exc}"
    from importlib.metadata import version

    described = {"wgpu": version("wgpu"), "wgpu_shadertoy": version("wgpu-shadertoy"),
                 "device": str(info.get("device", "")), "description": str(info.get("description", "")),
                 "adapter_type": str(info.get("adapter_type", "")), "backend": str(info.get("backend_type", ""))}
    return Shadertoy, described


# ---- driver -------------------------------------------------------------------------------------------------------
def default_frames(size: tuple[int, int]) -> int:
    return 20 if size[0] * size[1] > 1280 * 720 else 60


def one_line(exc: BaseException) -> str:
    return f"failed: {type(exc).__name__}: {' '.join(str(exc).split())[:400]}"


@dataclass
class Bench:
    """The run's shared state: GL context, wgpu-shadertoy (or why not), the scratch folder, the settings."""

    ctx: Any
    glsl: str
    root: Path
    repeats: int
    outputs: list[str]
    toy: Any  # wgpu_shadertoy.Shadertoy, or None
    counter: int = 0

    def fresh(self, tag: str) -> Path:
        """A new, not yet created folder under the scratch folder."""
        self.counter += 1
        return self.root / f"{self.counter:03d}-{tag}"

    def gl(self, fn: Callable[[], Timing]) -> Timing:
        """Run GL work with the moderngl context current (wgpu-native's EGL probing can switch it away)."""
        with self.ctx:
            return fn()

    def measure(self, case: Case, key: str, label: str, fn: Callable[[], Timing]) -> None:
        """Best of `repeats` runs of fn into case.timings[key], or the failure into case.status[key]."""
        try:
            runs = [fn() for _ in range(self.repeats)]
        except Exception as exc:
            case.status[key] = one_line(exc)
            print(f"  {label:<12} {case.status[key]}", file=sys.stderr, flush=True)
            return
        chosen = max(runs, key=lambda t: t.fps)
        case.timings[key], case.status[key] = chosen, "ok"
        print(f"  {label:<12} {chosen.fps:8.2f} fps  ({chosen.frames} frames in {chosen.seconds:.3f} s, "
              f"setup {chosen.setup:.3f} s)", file=sys.stderr, flush=True)

    def warm_up(self, project: Project, code: str | None, size: tuple[int, int]) -> str | None:
        """Untimed, at the benchmark's size: fills the shader cache, loads x264 and Pillow and makes the driver
        and encoder allocate for this size; returns why wgpu-shadertoy fails here, if it does."""
        try:
            for output in self.outputs:
                with self.ctx:
                    record(self.ctx, project, output_path(self.fresh("warmup"), output), options_for(size, 3),
                           glsl_version=self.glsl)
            if self.toy is not None and code is not None:
                run_wgpu(self.toy, code, size, 2, self.fresh("warmup-wgpu"), "mp4")
        except Exception as exc:  # a record() failure shows again, in its own row
            return one_line(exc) if self.toy is not None and code is not None else None
        finally:
            for p in list(self.root.iterdir()):
                shutil.rmtree(p)
        return None

    def shader_size(self, shader: str, project: Project, code: str | None, wgpu_status: str | None,
                    size: tuple[int, int], frames: int) -> tuple[list[Case], dict[str, Any] | None]:
        """Every output's case for one shader at one size; (a) runs once and is shared by the outputs."""
        w, h = size
        keep = max(1, min(frames, POOL_BYTES // (w * h * 4)))
        pool = np.empty((keep, h, w, 4), np.uint8)
        pool.fill(0)  # touch every page now, not during (a)'s timing
        ctx, glsl = self.ctx, self.glsl
        print(f"{shader} {w}x{h}, {frames} frames:", file=sys.stderr, flush=True)
        wgpu_status = wgpu_status or self.warm_up(project, code if wgpu_status is None else None, size)
        first = Case(shader, size, self.outputs[0], frames)
        self.measure(first, "a", "(a) render", lambda: self.gl(
            lambda: run_render_only(ctx, project, glsl, size, frames, pool)))
        last_a = pool[(frames - 1) % keep][::-1, :, :3].copy()  # frame frames-1, top row first
        wgpu_last: list[np.ndarray] = []
        cases = []
        for output in self.outputs:
            case = Case(shader, size, output, frames, dict(first.timings), {"a": first.status["a"]},
                        {"encode_frames_distinct": keep})
            print(f" {output}:", file=sys.stderr, flush=True)
            self.measure(case, "encode", "encode only", lambda o=output: run_encode_only(
                pool, size, frames, self.fresh("encode"), o))
            self.measure(case, "b", "(b) naive", lambda o=output: self.gl(lambda: run_naive(
                ctx, project, glsl, size, frames, self.fresh("naive"), o)))
            self.measure(case, "candidate", "candidate", lambda o=output: self.gl(lambda: run_candidate(
                ctx, project, glsl, size, frames, self.fresh("record"), o)))
            if wgpu_status is not None:
                case.status["c"] = wgpu_status
            else:
                def wgpu_run(o: str = output) -> Timing:
                    timing, last = run_wgpu(self.toy, code, size, frames, self.fresh("wgpu"), o)
                    wgpu_last[:] = [last]
                    return timing

                self.measure(case, "c", "(c) wgpu", wgpu_run)
            cases.append(case)
            for p in list(self.root.iterdir()):  # outputs are not needed once timed and checked
                shutil.rmtree(p)
        if not wgpu_last:
            return cases, None
        diff = np.abs(wgpu_last[0].astype(np.int16) - last_a.astype(np.int16))
        return cases, {"shader": shader, "size": f"{w}x{h}", "frame": frames - 1,
                       "mean_abs_diff": round(float(diff.mean()), 3), "max_abs_diff": int(diff.max()),
                       "pixels_over_8": int((diff.max(axis=2) > 8).sum())}


def bench(args: argparse.Namespace) -> dict[str, Any]:
    sizes = [parse_size(s) for s in args.sizes.split(",")]
    shaders = [s.strip() for s in args.shaders.split(",")]
    outputs = [o.strip() for o in args.outputs.split(",")]
    for name in shaders:
        if name not in ("cheap", "demo"):
            raise SystemExit(f"--shaders: unknown shader {name!r}: expected cheap, demo or both (cheap,demo)")
    for name in outputs:
        if name not in ("mp4", "png"):
            raise SystemExit(f"--outputs: unknown output {name!r}: expected mp4, png or both (mp4,png)")
    ctx = st.headless_context()
    glsl = choose_glsl_version(ctx, "auto")
    loaded = "skipped (--skip-wgpu)" if args.skip_wgpu else load_wgpu()
    wgpu_info: dict[str, str] | str
    if isinstance(loaded, str):
        toy, wgpu_info = None, loaded if args.skip_wgpu else f"unavailable: {loaded}"
    else:
        toy, wgpu_info = loaded
    projects = {"cheap": as_project(CHEAP), "demo": as_project(default_demo_path())}
    codes: dict[str, str | None] = {"cheap": CHEAP, "demo": None}
    code_errors: dict[str, str] = {}
    if toy is not None and "demo" in shaders:
        try:
            codes["demo"] = demo_source_expanded()
        except Exception as exc:
            code_errors["demo"] = f"failed: cannot expand the demo's includes: {exc}"

    cases: list[Case] = []
    image_checks: list[dict[str, Any]] = []
    run = Bench(ctx, glsl, Path(tempfile.mkdtemp(prefix="record-throughput-")), args.repeats, outputs, toy)
    try:
        for shader in shaders:
            wgpu_status = wgpu_info if isinstance(wgpu_info, str) else code_errors.get(shader)
            for size in sizes:
                got, check = run.shader_size(shader, projects[shader], codes[shader], wgpu_status, size,
                                             args.frames or default_frames(size))
                cases += got
                if check is not None:
                    image_checks.append(check)
    finally:
        shutil.rmtree(run.root, ignore_errors=True)

    import av
    import moderngl
    import PIL

    return {
        "renderer": ctx.info["GL_RENDERER"], "version": ctx.info["GL_VERSION"], "vendor": ctx.info["GL_VENDOR"],
        "glsl": glsl, "cpus": os.cpu_count(), "python": platform.python_version(),
        "moderngl": moderngl.__version__, "pyav": av.__version__,
        "libavcodec": ".".join(map(str, av.library_versions.get("libavcodec", ()))), "pillow": PIL.__version__,
        "numpy": np.__version__, "fps_timebase": FPS, "repeats": args.repeats, "wgpu_shadertoy": wgpu_info,
        "cases": cases, "image_checks": image_checks,
    }


def ratio(cand: Timing | None, other: Timing | None) -> float | None:
    if cand is None or other is None or other.fps == 0:
        return None
    return cand.fps / other.fps


def case_dict(c: Case) -> dict[str, Any]:
    t = c.timings
    a, e = t.get("a"), t.get("encode")
    row: dict[str, Any] = {"shader": c.shader, "size": f"{c.size[0]}x{c.size[1]}", "output": c.output,
                           "frames": c.frames, "status": c.status, **c.notes}
    for key in METHODS:
        row[key] = t[key].as_dict() if key in t else None
    for key, other in (("b", "b"), ("c", "c"), ("a", "a")):
        r = ratio(t.get("candidate"), t.get(other))
        row[f"candidate_over_{key}"] = round(r, 3) if r is not None else None
    if a is not None and e is not None:
        row["limit"] = "encode" if e.fps < a.fps else "render+readback"
        row["bound_overlapped_fps"] = round(min(a.fps, e.fps), 2)  # render and encode fully in parallel
        row["bound_serial_fps"] = round(1.0 / (1.0 / a.fps + 1.0 / e.fps), 2)  # one after the other
    return row


def print_report(result: dict[str, Any]) -> None:
    print(f"GL renderer: {result['renderer']} | {result['version']} | vendor {result['vendor']} | "
          f"GLSL {result['glsl']} | EGL headless | {result['cpus']} CPUs")
    print(f"python {result['python']}, moderngl {result['moderngl']}, PyAV {result['pyav']} (libavcodec "
          f"{result['libavcodec']}), Pillow {result['pillow']}, numpy {result['numpy']}")
    ws = result["wgpu_shadertoy"]
    if isinstance(ws, dict):
        print(f"(c) wgpu-shadertoy {ws['wgpu_shadertoy']} on wgpu {ws['wgpu']}: adapter {ws['device']} "
              f"({ws['description']}, {ws['adapter_type']}, {ws['backend']})")
    else:
        print(f"(c) wgpu-shadertoy: {ws}")
    print("outputs: mp4 = open_writer defaults (libx264, yuv420p, x264's default preset/crf); png = PNG sequence "
          "(open_writer, Pillow defaults). fps = frames / (first frame drawn .. file closed); compile and writer "
          f"setup excluded; iTime = k/{result['fps_timebase']:g}; best of {result['repeats']} run(s).")
    print("methods: cand = shadertoy_local.output.record.record; (a) render + readback only; (b) naive one-thread "
          "draw/read/flip/write; (c) wgpu-shadertoy snapshot + same writer; enc = writer alone on (a)'s frames")

    def fps(row: dict[str, Any], key: str) -> str:
        return f"{row[key]['fps']:.2f}" if row.get(key) else "-"

    def rat(value: float | None) -> str:
        return f"{value:.2f}x" if value is not None else "-"

    head = (f"{'shader':<6} {'size':>9} {'out':<4} {'frames':>6} {'cand':>8} {'(a)':>8} {'(b)':>8} {'(c)':>8} "
            f"{'enc':>8} {'cand/(b)':>9} {'cand/(c)':>9} {'cand/(a)':>9}  limit (enc vs a)")
    print(head)
    print("-" * len(head))
    notes: list[str] = []
    for row in result["rows"]:
        limit = row.get("limit", "-")
        if "bound_serial_fps" in row:
            limit += f" (serial bound {row['bound_serial_fps']:.2f}, overlapped {row['bound_overlapped_fps']:.2f})"
        print(f"{row['shader']:<6} {row['size']:>9} {row['output']:<4} {row['frames']:>6} {fps(row, 'candidate'):>8} "
              f"{fps(row, 'a'):>8} {fps(row, 'b'):>8} {fps(row, 'c'):>8} {fps(row, 'encode'):>8} "
              f"{rat(row['candidate_over_b']):>9} {rat(row['candidate_over_c']):>9} {rat(row['candidate_over_a']):>9}"
              f"  {limit}")
        for key, status in row["status"].items():
            if status != "ok":
                notes.append(f"{row['shader']} {row['size']} {row['output']} {key}: {status}")
    for note in dict.fromkeys(notes):
        print(f"  note: {note}")
    pools = {(r["size"], r["encode_frames_distinct"], r["frames"]) for r in result["rows"]}
    for size, keep, frames in sorted(pools):
        if keep < frames:
            print(f"  note: encode-only at {size} cycles through {keep} distinct frames of (a) for {frames} frames")
    for check in result["image_checks"]:
        print(f"  image check (c) vs (a), {check['shader']} {check['size']} frame {check['frame']}: mean |diff| "
              f"{check['mean_abs_diff']}/255, max {check['max_abs_diff']}, pixels off by > 8: {check['pixels_over_8']}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="recording throughput: record() against three baselines")
    parser.add_argument("--sizes", default="1920x1080,640x360", help="comma-separated WxH (default %(default)s)")
    parser.add_argument("--frames", type=int, default=None,
                        help="frames per run (default 20 above 1280x720, else 60; e.g. 300 on a GPU)")
    parser.add_argument("--shaders", default="cheap,demo", help="cheap, demo or both (default %(default)s)")
    parser.add_argument("--outputs", default="mp4,png", help="mp4, png or both (default %(default)s)")
    parser.add_argument("--repeats", type=int, default=1, help="runs per method; the best is kept (default 1)")
    parser.add_argument("--skip-wgpu", action="store_true", help="leave out baseline (c), wgpu-shadertoy")
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead of a table")
    args = parser.parse_args(argv)
    if args.frames is not None and args.frames < 1 or args.repeats < 1:
        parser.error(f"--frames {args.frames!r} and --repeats {args.repeats!r} must be at least 1")
    started = time.perf_counter()
    result = bench(args)
    result["rows"] = [case_dict(c) for c in result.pop("cases")]
    result["wall_s"] = round(time.perf_counter() - started, 1)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print_report(result)
        print(f"total wall time {result['wall_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
