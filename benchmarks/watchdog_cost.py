"""Benchmark: what the watchdog costs a recording's render + readback loop.

    python benchmarks/watchdog_cost.py [--sizes 1920x1080,640x360] [--frames 240] [--repeats 2] [--json]

The watchdog (shadertoy_local/gl/watchdog.py) puts a fence behind each pass and makes the main thread wait for
those fences, through a GIL-releasing glClientWaitSync, only before it reads a frame's pixels, so that a frame over
--frame-timeout or an unanswered Ctrl-C can end the process while record keeps its ring of readbacks in flight.
This measures, side by side in one process, per (shader, size), the frames per second of record's frame loop
(shadertoy_local.output.record.FrameSource: draw, readback into a pixel buffer, copy into an array; no encoding,
which runs in its own thread and is measured by record_throughput.py):
  free     no watchdog: no fences, three readbacks in flight;
  guarded  a Watchdog guarding the source as record() does (FrameSource.guard, default --frame-timeout).
The guarded rows also give the main thread's fence waits per frame (`waits/frame`: polls are not counted).
Shaders: a cheap gradient (readback-bound), the bundled demo (one ray-marched pass) and examples/multipass (a
buffer and an image: two fences per frame). Frame k has iTime k/60. Methods alternate, `--repeats` times each, after
an untimed warm-up of 10 frames per method; the best run of each is reported, and the ratio guarded/free.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import shadertoy_local as st
from shadertoy_local.cli import parse_size
from shadertoy_local.gl.context import choose_glsl_version
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.gl.watchdog import DEFAULT_FRAME_TIMEOUT_S, Watchdog
from shadertoy_local.output.headless import as_project, default_demo_path
from shadertoy_local.output.record import FrameSource, RecordOptions
from shadertoy_local.project.model import Project

ROOT = Path(__file__).resolve().parent.parent
CHEAP = """// a gradient that moves with iTime: almost no shading work, so readback dominates
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = vec4(uv, 0.5 + 0.5 * sin(iTime + uv.x * 6.2831), 1.0);
}
"""


def shaders() -> dict[str, Project]:
    return {"cheap": as_project(CHEAP), "demo": as_project(default_demo_path()),
            "multipass": as_project(str(ROOT / "examples" / "multipass"))}


def run_loop(ctx, project: Project, size: tuple[int, int], frames: int, version: str, guarded: bool, *,
             pipeline: str = "fragment") -> tuple[float, int, list[tuple[str, str, str]]]:
    """Seconds for `frames` frames of record's frame loop, after a 10-frame warm-up (not timed), the fence waits
    of the timed frames (0 when free), and how each pass ran under `pipeline` (renderer.pipelines())."""
    renderer = ProjectRenderer(ctx, project, glsl_version=version, pipeline=pipeline)
    dog = Watchdog("benchmark", frame_timeout=DEFAULT_FRAME_TIMEOUT_S) if guarded else None
    try:
        if dog is not None:
            dog.__enter__()
        for count, timed in ((10, False), (frames, True)):
            source = FrameSource(ctx, renderer, RecordOptions(size=size, fps=60.0, frames=count))
            try:
                if dog is not None:
                    source.guard(dog)  # as record() does
                waits = dog.waits if dog is not None else 0
                started = time.perf_counter()
                for index in source.frames(lambda: False):
                    source.free.put(index)  # what the encoder does once it has the frame
                ctx.finish()
                seconds = time.perf_counter() - started
                waits = (dog.waits if dog is not None else 0) - waits
            finally:
                source.release()
            if timed:
                return seconds, waits, renderer.pipelines()
        raise AssertionError("unreachable")
    finally:
        if dog is not None:
            dog.close()
        renderer.release()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="1920x1080,640x360")
    parser.add_argument("--frames", type=int, default=240)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--shaders", default="cheap,demo,multipass")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    ctx = st.headless_context()
    version = choose_glsl_version(ctx, "auto")
    renderer_string = f"{ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']})"
    print(f"renderer: {renderer_string}; GLSL {version}; {platform.node()}; Python {platform.python_version()}",
          file=sys.stderr)
    rows = []
    projects = shaders()
    for name in args.shaders.split(","):
        for size in (parse_size(s) for s in args.sizes.split(",")):
            best = {"free": float("inf"), "guarded": float("inf")}
            waits = 0
            for _ in range(args.repeats):
                for method in ("free", "guarded"):
                    seconds, count, _ = run_loop(ctx, projects[name], size, args.frames, version,
                                                 method == "guarded")
                    best[method] = min(best[method], seconds)
                    waits = max(waits, count)
            row = {"shader": name, "size": f"{size[0]}x{size[1]}", "frames": args.frames,
                   "free_fps": args.frames / best["free"], "guarded_fps": args.frames / best["guarded"],
                   "waits_per_frame": waits / args.frames}
            row["ratio"] = row["guarded_fps"] / row["free_fps"]
            rows.append(row)
            print(f"{name:10} {row['size']:>9}  free {row['free_fps']:8.1f} fps  guarded {row['guarded_fps']:8.1f} "
                  f"fps  guarded/free {row['ratio']:.3f}  waits/frame {row['waits_per_frame']:.2f}",
                  file=sys.stderr)
    if args.json:
        print(json.dumps({"renderer": renderer_string, "glsl": version, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
