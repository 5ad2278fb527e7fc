"""Benchmark: how a compiled scene marches, measured where it matters (the GPU), under both pipelines.

Every course scene (examples/course/*.toml) and the benchmark scenes (benchmarks/scenes/*.toml), each compiled in
several march configurations (configs(): the same GLSL with other -D settings) and drawn under the fragment and the
compute pipeline. Each configuration is timed alone (its renderer the only one alive), the order rotating each
round: `--warm` seconds and at least `--warmup` frames untimed, then `--frames` timed frames of the same frame (iTime
--time); GPU ms by timer query around each draw (median), host ms around draw + finish. Then each configuration's
last image (rgba8) against the image with the bounds off: the share of pixels that differ by more than 1/255.

    python benchmarks/gpu_march.py --json r.json                      # a GPU, 1920x1080 (GPU ms)
    python benchmarks/gpu_march.py --size 320x180 --frames 2          # llvmpipe (host ms is the figure to read)
    python benchmarks/gpu_march.py --configs classic,span --scenes examples/course/main.toml
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bounded_march  # noqa: E402
import pipelines  # noqa: E402

from shadertoy_local.frame import FrameState  # noqa: E402
from shadertoy_local.gl.build import BuildOptions, build_renderer, load  # noqa: E402
from shadertoy_local.gl.context import is_cpu_renderer  # noqa: E402

PIPELINES = ("fragment", "compute")


def configs() -> dict[str, dict[str, str]]:
    """Name -> the -D settings on top of the compiled scene (as `scene compile` writes it: bounds "auto"):

    - classic: classic sphere tracing (measure/accuracy.py CLASSIC: omega 1, hit at 1e-4 t, 128 steps, no
      refinement, a miss when the budget runs out), every ray marched whole, the floor too: the baseline;
    - off: the library's march rules (bounded_march.library_march) with the bounds off; the floor in closed form
      where no bound is in the way (the scene's default), so that its image is what the bounds must not change;
    - default: the library's march rules and the scene's own bounds choice (scene/plan.py choose_bounds);
    - default_classic: classic's march rules with the scene's bounds and closed-form floor: the bounds alone;
    - default_omega1, default_steps128: the default with one of the library's rules changed (over-relaxation off;
      half the step budget), to see what each costs on the GPU.
    """
    from shadertoy_local.measure.accuracy import CLASSIC

    lib = bounded_march.library_march()
    return {
        "classic": {**CLASSIC, "RM_BOUNDS": "0"},
        "off": {**lib, "RM_BOUNDS": "0"},
        "default": dict(lib),
        "default_classic": {**CLASSIC, "RM_FLOOR_CLOSED_FORM": "1"},
        "default_omega1": {**lib, "RM_OMEGA": "1.0"},
        "default_steps128": {**lib, "RM_MAX_STEPS": "128"},
    }


def time_scene(ctx: Any, path: Path, table: dict[str, dict[str, str]], pipeline: str, args: argparse.Namespace
               ) -> dict[str, Any]:
    """Each configuration alone (its renderer the only one alive: with a dozen compute programs alive at once, the
    H100 ran some of them 3x slower), in an order that rotates each round."""
    from shadertoy_local.gl import raw as glraw

    project = load(str(path))
    gpu: dict[str, list[float]] = {c: [] for c in table}
    host: dict[str, list[float]] = {c: [] for c in table}
    images: dict[str, np.ndarray] = {}
    ran: set[str] = set()
    state = FrameState(size=args.size, time=args.time, frame=0)
    names = list(table)
    query = glraw.TimerQuery()
    try:
        for k in range(args.rounds):
            for name in names[k % len(names):] + names[:k % len(names)]:
                renderer = build_renderer(ctx, project, BuildOptions(pipeline=pipeline).with_defines(table[name]))
                try:
                    # Warm up for --warm seconds as well as --warmup frames: after a compile the GPU has idled and
                    # its clock is low (the first frames after one ran up to 5x slow on the H200).
                    warm_until = time.perf_counter() + args.warm
                    frame = 0
                    while frame < args.warmup or time.perf_counter() < warm_until:
                        renderer.draw(state)
                        ctx.finish()
                        frame += 1
                    for _ in range(args.frames):
                        t0 = time.perf_counter()
                        with query:
                            renderer.draw(state)
                        ctx.finish()
                        host[name].append((time.perf_counter() - t0) * 1e3)
                        gpu[name].append(query.result_ns / 1e6)
                    images[name] = np.asarray(renderer.read(args.size))[..., :3].astype(np.int32)
                    ran.update(p for _, p, _ in renderer.pipelines())
                finally:
                    renderer.release()
    finally:
        query.release()
    ref = images.get("off")
    out: dict[str, Any] = {"ran": "+".join(sorted(ran))}
    for name in table:
        row = {"gpu_ms": statistics.median(gpu[name]), "host_ms": statistics.median(host[name])}
        if ref is not None:
            diff = np.abs(images[name] - ref).max(axis=-1)
            row["vs_off_over_1_pct"] = round(100.0 * float((diff > 1).mean()), 4)
        out[name] = row
    return out


def error_scores(ctx: Any, path: Path, table: dict[str, dict[str, str]], args: argparse.Namespace) -> dict[str, float]:
    """--errors: each configuration's error score against the scene's float64 twin (measure/accuracy.py; 1 = the
    quality target), at the --errors size with 2x2 colour samples, iTime --time."""
    from shadertoy_local.measure.accuracy import QualityTarget, error_score, measure, reference_for
    from shadertoy_local.measure.probe import probe_march

    state = FrameState(size=args.errors, time=args.time)
    ref = reference_for(str(path), args.errors, state, ctx, samples=2)
    return {name: round(error_score(measure(probe_march(str(path), args.errors, defines=defines, state=state,
                                                         ctx=ctx, samples=2), ref), QualityTarget()), 4)
            for name, defines in table.items()}


def main() -> int:
    from shadertoy_local.cli import parse_size
    from shadertoy_local.gl.context import headless_context

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=parse_size, default=(1920, 1080))
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--frames", type=int, default=3, help="timed frames per configuration per round")
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--warm", type=float, default=0.25, help="seconds of untimed frames before the timed ones")
    ap.add_argument("--rounds", type=int, default=2, help="rounds over the configurations, the order rotating")
    ap.add_argument("--configs", default="", help="comma-separated subset of " + ", ".join(configs()))
    ap.add_argument("--pipelines", default=",".join(PIPELINES))
    ap.add_argument("--scenes", nargs="*", default=None, help="scene files (default: the course and benchmark scenes)")
    ap.add_argument("--course-wgsl", type=parse_size, default=None, metavar="WxH",
                    help="also the course template's WGSL against our compiled scenes (--pipeline auto) at this size "
                         "(benchmarks/pipelines.py, --course-wgsl)")
    ap.add_argument("--template", type=Path, default=ROOT / "tests" / "course_template")
    ap.add_argument("--errors", type=parse_size, default=None, metavar="WxH",
                    help="also each configuration's error score against the float64 twin at this size (320x180)")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    # --pipeline auto measures its choice on this GPU instead of reading a cached one (gl/pipeline.py).
    os.environ.setdefault("SHADERTOY_LOCAL_CACHE_DIR", tempfile.mkdtemp(prefix="shadertoy-local-bench-cache-"))
    table = configs()
    if args.configs:
        wanted = ["classic", *[c for c in args.configs.split(",") if c != "classic"]]
        table = {c: table[c] for c in wanted}
    ctx = headless_context()
    renderer = ctx.info["GL_RENDERER"]
    ms = "host_ms" if is_cpu_renderer(renderer) else "gpu_ms"
    started = time.perf_counter()
    rows = []
    for path in bounded_march.scene_paths(args.scenes):
        path = path.resolve()
        row: dict[str, Any] = {"scene": path.stem, "file": str(path.relative_to(ROOT)) if path.is_relative_to(ROOT)
                               else str(path)}
        for pipeline in args.pipelines.split(","):
            row[pipeline] = time_scene(ctx, path, table, pipeline, args)
            r = row[pipeline]
            print(f"{row['scene']} {pipeline} ({r['ran']}): " + ", ".join(
                f"{c} {r[c][ms]:.3f}" for c in table), file=sys.stderr, flush=True)
        if args.errors:
            row["error_score"] = error_scores(ctx, path, table, args)
        rows.append(row)
    course = [r for r in rows if r["file"].startswith("examples/course/") and r["scene"] != "original"]
    summary: dict[str, Any] = {"renderer": renderer, "version": ctx.info.get("GL_VERSION"), "size": list(args.size),
                               "time": args.time, "frames": args.frames, "ms": ms,
                               "seconds": round(time.perf_counter() - started), "configs": table, "rows": rows,
                               "course": {}}
    for pipeline in args.pipelines.split(","):
        for c in table:
            ratios = [r[pipeline]["classic"][ms] / max(r[pipeline][c][ms], 1e-9) for r in course]
            summary["course"][f"{pipeline}/{c}"] = {"geomean": round(pipelines.geomean(ratios), 3),
                                                    "min": round(min(ratios), 3) if ratios else math.nan,
                                                    "slower_than_0.95": sum(x < 0.95 for x in ratios)}
    if args.course_wgsl:
        wgsl_args = argparse.Namespace(template=args.template, size=args.course_wgsl, frames=10, warmup=2,
                                       time=args.time, only="")
        summary["course_wgsl"] = pipelines.course_wgsl_rows(ctx, wgsl_args)
    print_report(summary)
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1, allow_nan=True) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def print_report(summary: dict[str, Any]) -> None:
    ms = summary["ms"]
    wgsl = summary.get("course_wgsl")
    if wgsl:
        print(f"\ncourse WGSL ({wgsl['adapter']}) against ours ({wgsl['auto']}), {wgsl['side']}x{wgsl['side']}:")
        print("| scene | pipeline | template ms | ours ms | ratio | without readbacks | our GPU ms | PSNR dB |")
        print("|---|---|---|---|---|---|---|---|")
        for r in wgsl["rows"]:
            print(f"| {r['scene']} | {r['pipeline']} | {r['template_ms']:.2f} | {r['ours_ms']:.2f} | {r['ratio']:.2f}x "
                  f"| {r['ratio_without_readback']:.2f}x | {r['gpu_ms']:.3f} | {r['psnr_db']:.1f} |")
        for key in ("ratio", "ratio_without_readback"):
            values = [r[key] for r in wgsl["rows"]]
            print(f"{key}: geomean {pipelines.geomean(values):.2f}x, min {min(values):.2f}x")
    names = list(summary["configs"])
    print(f"\nrenderer: {summary['renderer']} ({summary['version']}); {summary['size'][0]}x{summary['size'][1]}, "
          f"iTime {summary['time']:g}, {summary['frames']} timed rounds; {ms}; {summary['seconds']} s")
    shown = [p for p in PIPELINES if any(p in r for r in summary["rows"])]
    for pipeline in shown:
        print(f"\n{pipeline}: {ms} per configuration (classic/config; % px > 1/255 against off)")
        print("| scene | " + " | ".join(names) + " |")
        print("|---|" + "---|" * len(names))
        for r in summary["rows"]:
            p = r[pipeline]
            cells = []
            for c in names:
                cell = f"{p[c][ms]:.3f} ({p['classic'][ms] / max(p[c][ms], 1e-9):.2f}x"
                if "vs_off_over_1_pct" in p[c]:
                    cell += f"; {p[c]['vs_off_over_1_pct']:g}%"
                cells.append(cell + ")")
            print(f"| {r['scene']} | " + " | ".join(cells) + " |")
        print("| course geomean (min, scenes < 0.95x) | " + " | ".join(
            f"{summary['course'][f'{pipeline}/{c}']['geomean']:.2f}x ({summary['course'][f'{pipeline}/{c}']['min']:.2f}"
            f", {summary['course'][f'{pipeline}/{c}']['slower_than_0.95']})" for c in names) + " |")
    scored = [r for r in summary["rows"] if "error_score" in r]
    if scored:
        print("\nerror score against the float64 twin (1 = the quality target)")
        print("| scene | " + " | ".join(names) + " |")
        print("|---|" + "---|" * len(names))
        for r in scored:
            print(f"| {r['scene']} | " + " | ".join(f"{r['error_score'][c]:.3g}" for c in names) + " |")


if __name__ == "__main__":
    sys.exit(main())
