"""Benchmark: speed at equal error of the bounded march (docs/scenes.md, "Bounded march"). Every course scene
(examples/course/*.toml, original.toml among them) and the benchmark scenes (benchmarks/scenes/*.toml), each in
three configurations measured side by side in one run:

- classic: classic sphere tracing (shadertoy_local.measure.accuracy.CLASSIC: omega 1, hit at 1e-4 t, 128 steps,
  no refinement, a miss when the budget runs out), every ray marched whole (RM_BOUNDS 0);
- unbounded: the compiled scene with RM_BOUNDS 0 and the library's march settings (footprint hit test,
  over-relaxation, refinement, 256 steps: library_march() says why); the floor stays in closed form where a ray
  has left every bound ([floor] closed_form), as the bounds-off image the bounds must not change;
- bounded: the same with RM_BOUNDS 1, as scenes compile (the scene's own bounds choice, scene/plan.py);
- bounded_classic: classic's settings with RM_BOUNDS 1: the bounds alone, at classic's own hit threshold, so that
  the comparison with classic is at equal threshold as well as at the quality target.

Per scene and configuration: map() evaluations per pixel over the whole shading (march, normal, shadow, AO; the
probe of shadertoy_local.measure.probe), the frame time (GPU ms by timer query and host ms around draw + finish;
the three configurations alternate round by round, `--rounds` rounds of `--frames` frames), and the error against
the scene's float64 twin (shadertoy_local.measure.accuracy: holes, false hits, depth, normals, supersampled PSNR,
and the error score, 1 = the quality target). Then: the largest 8-bit difference between the bounded and the
unbounded image, and the share of pixels that differ by more than 1/255, over the pixels where the unbounded one is
right (its hit agrees with the twin's); and the floor of the cost: the evaluations per pixel of the same scene with
every object removed (the floor and the sky only), bounded and classic.

    python benchmarks/bounded_march.py --size 320x180             # llvmpipe (host ms is the figure to read)
    python benchmarks/bounded_march.py --size 1920x1080 --json r.json   # a GPU (GPU ms)
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CONFIGS = ("classic", "unbounded", "bounded", "bounded_classic")


def scene_paths(names: list[str] | None) -> list[Path]:
    if names:
        return [Path(n) for n in names]
    course = sorted((ROOT / "examples" / "course").glob("*.toml"))
    return course + sorted((ROOT / "benchmarks" / "scenes").glob("*.toml"))


def library_march() -> dict[str, str]:
    """The library's own march settings (raymarch/config.glsl, march.glsl), for the unbounded and bounded
    configurations: a course scene's loose absolute threshold (0.01, with no refinement and 100 steps) would
    otherwise decide its error, not the march, and make "equal error" against classic unreachable for both."""
    import re

    from shadertoy_local.scene.catalog import march_defaults, shaders_dir

    out = march_defaults(("RM_MAX_STEPS", "RM_EPS_PIXELS", "RM_EPS_MIN", "RM_OMEGA", "RM_BUDGET_POLICY"))
    march = (shaders_dir() / "raymarch" / "march.glsl").read_text(encoding="utf-8")
    refine = re.search(r"^#define RM_REFINE (\S+)\s*$", march, re.M)
    assert refine, "raymarch/march.glsl has no RM_REFINE default"
    out["RM_REFINE"] = refine.group(1)
    return out


def defines_for(config: str) -> dict[str, str]:
    from shadertoy_local.measure.accuracy import CLASSIC

    table = {"classic": {**CLASSIC, "RM_BOUNDS": "0"}, "unbounded": {**library_march(), "RM_BOUNDS": "0"},
             "bounded": {**library_march(), "RM_BOUNDS": "1"}, "bounded_classic": {**CLASSIC, "RM_BOUNDS": "1"}}
    return table[config]


def to_8bit(color: np.ndarray) -> np.ndarray:
    return np.round(np.clip(np.nan_to_num(color, nan=0.0), 0.0, 1.0) * 255.0).astype(np.int32)


def empty_scene_cost(path: Path, size: tuple[int, int], state: Any, ctx: Any) -> dict[str, float]:
    """Evaluations per pixel of the scene with every object removed: the floor and the sky, nothing else."""
    from shadertoy_local.measure.probe import probe_march
    from shadertoy_local.scene import compile_scene, load_scene
    from shadertoy_local.source.assembly import ShaderSource, bundled_shader_dir

    empty = dataclasses.replace(load_scene(path), objects=())
    source = ShaderSource(compile_scene(empty), f"{path.stem} without objects", bundled_shader_dir())
    return {config: float(probe_march(source, size, defines=defines_for(config), state=state, ctx=ctx).evals.mean())
            for config in ("classic", "bounded")}


def time_configs(ctx: Any, path: Path, size: tuple[int, int], at: float, frames: int, rounds: int
                 ) -> dict[str, Any]:
    """Median GPU and host ms per configuration, the configurations alternating round by round."""
    from shadertoy_local.gl.build import BuildOptions, load
    from shadertoy_local.measure.bench import bench

    project = load(str(path))
    gpu: dict[str, list[float]] = {c: [] for c in CONFIGS}
    host: dict[str, list[float]] = {c: [] for c in CONFIGS}
    for _ in range(rounds):
        for config in CONFIGS:
            result = bench(ctx, project, size=size, frames=frames, warmup=1, time=at,
                           options=BuildOptions().with_defines(defines_for(config)))
            gpu[config].append(result.gpu_ms.median)
            host[config].append(result.host_ms.median)
    return {c: {"gpu_ms": statistics.median(gpu[c]), "host_ms": statistics.median(host[c])} for c in CONFIGS}


def bench_scene(ctx: Any, path: Path, args: argparse.Namespace) -> dict[str, Any]:
    from shadertoy_local.frame import FrameState
    from shadertoy_local.gl.build import BuildOptions
    from shadertoy_local.measure.accuracy import QualityTarget, error_score, measure, reference_for
    from shadertoy_local.measure.probe import probe_march
    from shadertoy_local.output.headless import render

    state = FrameState(size=args.size, time=args.time)
    if args.timing_only:
        return cost_only(ctx, path, state, args)
    ref = reference_for(str(path), args.size, state, ctx, samples=args.samples)
    where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    row: dict[str, Any] = {"scene": path.stem, "file": str(where), "reference": ref.kind}
    probes = {}
    for config in CONFIGS:
        probe = probe_march(str(path), args.size, defines=defines_for(config), state=state, ctx=ctx,
                            samples=args.samples)
        probes[config] = probe
        values = measure(probe, ref)
        values["error_score"] = error_score(values, QualityTarget())
        row[config] = {k: (round(v, 4) if isinstance(v, float) and math.isfinite(v) else v) for k, v in values.items()}
    timing = time_configs(ctx, path, args.timing_size or args.size, args.time, args.frames, args.rounds)
    for config in CONFIGS:
        row[config].update(timing[config])
    # The images as rendered (one sample per pixel), judged where the unbounded march is right: its hit agrees
    # with the twin's and, on a hit, within half a footprint of its depth.
    unbounded = probes["unbounded"]
    footprint = np.where(ref.hit, ref.t, 1.0) * ref.pixel_angle
    with np.errstate(invalid="ignore"):
        depth_ok = ~ref.hit | (np.abs(np.nan_to_num(unbounded.t) - np.where(ref.hit, ref.t, 0.0)) < 0.5 * footprint)
    right = (unbounded.hit == ref.hit) & depth_ok & ~unbounded.exhausted
    images = {c: render(str(path), state, target="rgba32f", ctx=ctx,
                        options=BuildOptions().with_defines(defines_for(c)))[..., :3] for c in ("unbounded", "bounded")}
    diff = np.abs(to_8bit(images["bounded"]) - to_8bit(images["unbounded"])).max(axis=-1)
    row["agreement"] = {"pixels_judged_pct": round(100.0 * float(right.mean()), 3),
                        "max_8bit_diff": int(diff[right].max()) if right.any() else 0,
                        "over_1_pct": round(100.0 * float((diff[right] > 1).mean()), 4) if right.any() else 0.0,
                        "max_8bit_diff_all": int(diff.max())}
    row["empty"] = empty_scene_cost(path, args.size, state, ctx)
    add_ratios(row)
    row["unbounded_over_bounded_evals"] = round(row["unbounded"]["evals_per_pixel"]
                                                / max(row["bounded"]["evals_per_pixel"], 1e-9), 3)
    return row


def add_ratios(row: dict[str, Any]) -> None:
    """classic over bounded (and over bounded at classic's threshold) of evaluations, host ms and GPU ms."""
    c = row["classic"]
    for suffix, other in (("", row["bounded"]), ("_equal_threshold", row["bounded_classic"])):
        for key, value in (("evals", "evals_per_pixel"), ("host", "host_ms"), ("gpu", "gpu_ms")):
            row[f"{key}_ratio{suffix}"] = round(c[value] / max(other[value], 1e-9), 3)


def cost_only(ctx: Any, path: Path, state: Any, args: argparse.Namespace) -> dict[str, Any]:
    """--timing-only: map() evaluations and frame times, no reference and no errors (a GPU run; the errors are the
    CPU run's, from the same shaders)."""
    from shadertoy_local.measure.probe import probe_march

    where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    row: dict[str, Any] = {"scene": path.stem, "file": str(where)}
    for config in CONFIGS:
        probe = probe_march(str(path), args.size, defines=defines_for(config), state=state, ctx=ctx)
        row[config] = {"evals_per_pixel": round(float(probe.evals.mean()), 4), "error_score": math.nan}
    timing = time_configs(ctx, path, args.timing_size or args.size, args.time, args.frames, args.rounds)
    for config in CONFIGS:
        row[config].update(timing[config])
    row["agreement"] = {"pixels_judged_pct": math.nan, "max_8bit_diff": -1, "over_1_pct": math.nan}
    row["empty"] = empty_scene_cost(path, args.size, state, ctx)
    add_ratios(row)
    return row


def mean(values: list[float]) -> float:
    return round(statistics.fmean(values), 3) if values else math.nan


def main() -> int:
    from shadertoy_local.cli import parse_size
    from shadertoy_local.gl.context import headless_context

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=parse_size, default=(320, 180))
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--timing-size", type=parse_size, default=None,
                    help="WxH for the frame times (default: --size); errors are always measured at --size")
    ap.add_argument("--samples", type=int, default=4, help="sub-samples per pixel side for the image error")
    ap.add_argument("--frames", type=int, default=3, help="timed frames per configuration per round")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of alternating timing")
    ap.add_argument("--scenes", nargs="*", default=None, help="scene files (default: the course and benchmark scenes)")
    ap.add_argument("--timing-only", action="store_true",
                    help="evaluations and frame times only, no reference or errors (for a GPU run)")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    ctx = headless_context()
    renderer = ctx.info["GL_RENDERER"]
    on_cpu = "llvmpipe" in renderer.lower()
    started = time.perf_counter()
    rows = []
    for path in scene_paths(args.scenes):
        t0 = time.perf_counter()
        rows.append(bench_scene(ctx, path.resolve(), args))
        r = rows[-1]
        ms = "host_ms" if on_cpu else "gpu_ms"
        print(f"{r['scene']}: evals/px classic {r['classic']['evals_per_pixel']:.1f}, unbounded "
              f"{r['unbounded']['evals_per_pixel']:.1f}, bounded {r['bounded']['evals_per_pixel']:.1f} "
              f"(empty scene: classic {r['empty']['classic']:.1f}, bounded {r['empty']['bounded']:.1f}); error "
              f"{r['classic']['error_score']:.3g} / {r['unbounded']['error_score']:.3g} / "
              f"{r['bounded']['error_score']:.3g}; {'host' if on_cpu else 'GPU'} ms "
              f"{r['classic'][ms]:.2f} / {r['unbounded'][ms]:.2f} / {r['bounded'][ms]:.2f}; "
              "bounded vs unbounded max diff "
              f"{r['agreement']['max_8bit_diff']} ({r['agreement']['over_1_pct']} % > 1) "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    course = [r for r in rows if r["file"].startswith("examples/course/") and r["scene"] != "original"]
    summary = {
        "renderer": renderer, "size": list(args.size), "timing_size": list(args.timing_size or args.size),
        "samples": args.samples, "time": args.time, "frames": args.frames,
        "rounds": args.rounds, "seconds": round(time.perf_counter() - started),
        "course_scenes": len(course),
        "mean_evals_ratio_course": mean([r["evals_ratio"] for r in course]),
        "mean_host_ratio_course": mean([r["host_ratio"] for r in course]),
        "mean_gpu_ratio_course": mean([r["gpu_ratio"] for r in course]),
        "geomean_evals_ratio_course": round(statistics.geometric_mean([r["evals_ratio"] for r in course]), 3)
        if course else math.nan,
        "mean_evals_ratio_equal_threshold_course": mean([r["evals_ratio_equal_threshold"] for r in course]),
        "mean_host_ratio_equal_threshold_course": mean([r["host_ratio_equal_threshold"] for r in course]),
        "mean_gpu_ratio_equal_threshold_course": mean([r["gpu_ratio_equal_threshold"] for r in course]),
        "error_not_worse_equal_threshold_course": sum(
            r["bounded_classic"]["error_score"] <= r["classic"]["error_score"] * 1.0001 + 1e-9 for r in course),
        "meets_target_course": {c: sum(r[c]["error_score"] <= 1.0 for r in course) for c in CONFIGS},
        "error_not_worse_course": sum(r["bounded"]["error_score"] <= r["classic"]["error_score"] * 1.0001 + 1e-9
                                      for r in course),
        "rows": rows,
    }
    print_table(summary, on_cpu)
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1, allow_nan=True) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def print_table(summary: dict[str, Any], on_cpu: bool) -> None:
    ms = "host_ms" if on_cpu else "gpu_ms"
    print(f"\nrenderer: {summary['renderer']}; errors and evaluations at {summary['size'][0]}x{summary['size'][1]} "
          f"({summary['samples']}x{summary['samples']} samples for the image error), frame times at "
          f"{summary['timing_size'][0]}x{summary['timing_size'][1]}, iTime {summary['time']:g}; "
          f"{summary['rounds']} rounds x {summary['frames']} frames per configuration; {summary['seconds']} s")
    print("| scene | evals/px classic / unbounded / bounded (empty scene: classic, bounded) "
          f"| evals ratio classic/bounded | {'host' if on_cpu else 'GPU'} ms classic / unbounded / bounded | ms ratio "
          "| error score classic / unbounded / bounded | worst metric (bounded) "
          "| bounded vs unbounded: max 8-bit diff, % > 1 | bounded at classic's threshold: evals/px, ms, error, "
          "evals and ms ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in summary["rows"]:
        c, u, b = r["classic"], r["unbounded"], r["bounded"]
        print(f"| {r['scene']} | {c['evals_per_pixel']:.1f} / {u['evals_per_pixel']:.1f} / {b['evals_per_pixel']:.1f} "
              f"({r['empty']['classic']:.1f}, {r['empty']['bounded']:.1f}) | {r['evals_ratio']:.2f}x | "
              f"{c[ms]:.2f} / {u[ms]:.2f} / {b[ms]:.2f} | {r['host_ratio' if on_cpu else 'gpu_ratio']:.2f}x | "
              f"{c['error_score']:.3g} / {u['error_score']:.3g} / {b['error_score']:.3g} | {worst(b)} | "
              f"{r['agreement']['max_8bit_diff']}, {r['agreement']['over_1_pct']} % | "
              f"{r['bounded_classic']['evals_per_pixel']:.1f}, {r['bounded_classic'][ms]:.2f}, "
              f"{r['bounded_classic']['error_score']:.3g}, {r['evals_ratio_equal_threshold']:.2f}x, "
              f"{r['host_ratio_equal_threshold' if on_cpu else 'gpu_ratio_equal_threshold']:.2f}x |")
    print(f"\nmean over the {summary['course_scenes']} course scenes (original.toml aside): "
          f"{summary['mean_evals_ratio_course']}x fewer map() evaluations than classic (geometric "
          f"{summary['geomean_evals_ratio_course']}x), {summary['mean_host_ratio_course']}x host ms, "
          f"{summary['mean_gpu_ratio_course']}x GPU ms; bounded error score not above classic's on "
          f"{summary['error_not_worse_course']} of {summary['course_scenes']}; meeting the quality target: "
          f"{summary['meets_target_course']}. At classic's own threshold (bounded_classic): "
          f"{summary['mean_evals_ratio_equal_threshold_course']}x fewer evaluations, "
          f"{summary['mean_host_ratio_equal_threshold_course']}x host ms, "
          f"{summary['mean_gpu_ratio_equal_threshold_course']}x GPU ms; error score not above classic's on "
          f"{summary['error_not_worse_equal_threshold_course']} of {summary['course_scenes']}")


def worst(values: dict[str, Any]) -> str:
    from shadertoy_local.measure.accuracy import QualityTarget

    t = QualityTarget()
    if "holes_pct" not in values:
        return "-"
    parts = {"holes": values["holes_pct"] / t.holes_pct, "false hits": values["false_hits_pct"] / t.false_hits_pct,
             "depth p99": values["depth_err_px_p99"] / t.depth_err_px_p99,
             "normal p95": values["normal_err_deg_p95"] / t.normal_err_deg_p95,
             "PSNR": 10.0 ** ((t.psnr_db - values["psnr_db"]) / 20.0)}
    name = max(parts, key=lambda k: parts[k])
    return name


if __name__ == "__main__":
    sys.exit(main())
