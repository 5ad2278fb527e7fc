"""Benchmark: the bundled default demo through the headless renderer (compile, first frame, steady frames).

    python benchmarks/render_demo.py [--sizes 640x360,320x180] [--frames 30] [--json]

Prints the GL renderer string next to every figure. Compiles are cold: the script disables Mesa's and NVIDIA's
disk caches (unless set otherwise) and gives each size its own source text. Runs unchanged on CPU and GPU.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
os.environ.setdefault("__GL_SHADER_DISK_CACHE", "0")  # NVIDIA's on-disk cache

import shadertoy_local as st  # noqa: E402
from shadertoy_local.cli import parse_size  # noqa: E402
from shadertoy_local.output.headless import default_demo_path  # noqa: E402


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def bench_size(ctx, size: tuple[int, int], frames: int) -> dict:
    text = Path(default_demo_path()).read_text() + f"\n// {size[0]}x{size[1]}\n"  # new text: no in-memory cache hit
    source = st.assemble_image_pass(st.ShaderSource(text, "default.glsl", Path(default_demo_path()).parent))
    t0 = time.perf_counter()
    renderer = st.ImageRenderer(ctx, source)
    compile_ms = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    renderer.render(st.FrameState(size=size), "rgba8")  # llvmpipe compiles for real at the first draw
    first_ms = (time.perf_counter() - t0) * 1e3
    gpu_ms, host_ms = [], []
    query = ctx.query(time=True)
    for k in range(frames):
        state = st.FrameState(size=size, time=1.0 + k / 60.0, frame=60 + k)
        t0 = time.perf_counter()
        with query:
            renderer.draw(state, "rgba8")
        ctx.finish()
        host_ms.append((time.perf_counter() - t0) * 1e3)
        gpu_ms.append(query.elapsed / 1e6)
    renderer.release()
    return {
        "size": f"{size[0]}x{size[1]}", "frames": frames, "compile_link_ms": round(compile_ms, 1),
        "first_frame_ms": round(first_ms, 1),
        "gpu_ms_median": round(statistics.median(gpu_ms), 2), "gpu_ms_p95": round(percentile(gpu_ms, 0.95), 2),
        "host_ms_median": round(statistics.median(host_ms), 2), "host_ms_min": round(min(host_ms), 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description="benchmark the default demo")
    parser.add_argument("--sizes", default="640x360,320x180")
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    ctx = st.headless_context()
    renderer_name = ctx.info["GL_RENDERER"]
    rows = [bench_size(ctx, parse_size(s), args.frames) for s in args.sizes.split(",")]
    if args.json:
        print(json.dumps({"renderer": renderer_name, "version": ctx.info["GL_VERSION"], "rows": rows}, indent=2))
        return
    print(f"renderer: {renderer_name} | {ctx.info['GL_VERSION']} | shader cache disabled: "
          f"{os.environ.get('MESA_SHADER_CACHE_DISABLE')}")
    for r in rows:
        print(f"{r['size']:>9}  frames {r['frames']}  compile+link {r['compile_link_ms']} ms  "
              f"first frame {r['first_frame_ms']} ms  GPU median {r['gpu_ms_median']} ms (p95 {r['gpu_ms_p95']})  "
              f"host median {r['host_ms_median']} ms")


if __name__ == "__main__":
    main()
