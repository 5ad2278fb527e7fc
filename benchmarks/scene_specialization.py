"""Benchmark: what specialisation buys. Each course scene compiled to its own shader (scene/glsl.py) against the
generic scene shader (scene/generic.py, one program for all scenes, like the course template's), same run, same
machine, same frames.

    python benchmarks/scene_specialization.py [--size 1920x1080] [--frames 100] [--warmup 10] [--json PATH]
                                              [--scenes DIR_OR_COURSE_JSON] [--ablate]
    python benchmarks/scene_specialization.py --size 320x180 --frames 10 --warmup 2    # on the CPU renderer

Per scene, for both shaders: compile+link (program creation) and the first frame (llvmpipe compiles at the first
draw), each from a cold compile (Mesa's and NVIDIA's disk caches are off and every program gets its own source
text, the generic one too, so it is compiled once per scene like the compiled scene is); then `--warmup` untimed
frames and `--frames` timed frames, compiled and generic alternating frame by frame with the same iTime
(1 + k/60), each timed by a GL timer query (GPU ms) and by the host clock around draw + ctx.finish() (host ms);
median and p95 of each; the PSNR (and largest 8-bit difference) between the two images at iTime 1; and the ratio
generic / compiled of the median frame time. On llvmpipe the timer query does not cover the deferred
rasterisation (BENCHMARKS.md), so there the ratio is of host ms; elsewhere of GPU ms. Headless EGL into an
offscreen framebuffer: no window, no swap, so no vsync.

Scenes: every .toml in --scenes (a folder), or the course's scene list converted in memory (--scenes
path/to/course-scenes.json); by default examples/course/ once it holds the course scenes (main.toml), else
../shared/specs/course-scenes.json beside the checkout. A scene the generic shader cannot hold (fractals) or
that does not load is listed with the reason and left out of the means.

--ablate adds three cut-down generic shaders to the same alternating loop, to show where the generic shader's
time goes (see ABLATIONS below).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
os.environ.setdefault("__GL_SHADER_DISK_CACHE", "0")  # NVIDIA's on-disk cache

import shadertoy_local as st  # noqa: E402
from shadertoy_local.cli import parse_size  # noqa: E402
from shadertoy_local.course.convert import scene_toml, scenes_from_json, slug  # noqa: E402
from shadertoy_local.gl.context import choose_glsl_version  # noqa: E402
from shadertoy_local.gl.generic_scene import apply_uniforms  # noqa: E402
from shadertoy_local.output.comparison import compare  # noqa: E402
from shadertoy_local.scene import SceneError, compile_scene, load_scene, parse_scene_text  # noqa: E402
from shadertoy_local.scene.generic import generic_shader, generic_uniforms  # noqa: E402
from shadertoy_local.source.assembly import bundled_shader_dir  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PSNR_TIME = 1.0


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


# --ablate: where the generic shader's time goes, by taking its per-step work away one piece at a time (each
# variant keeps the ones before it). They time the work only: their images are wrong for scenes that rotate,
# animate or subtract, so no PSNR is taken of them.
_ROTATION = """    vec4 turn = qFromEulerDeg(uRotation[slot] + uTurn[slot].xyz * sin(uTurn[slot].w * iTime));
    q = qRotate(qConjugate(turn), q);
"""
_MOVE = "vec3 q = p - (uPosition[slot] + uMove[slot].xyz * sin(uMove[slot].w * iTime));"
ABLATIONS = ("generic, no per-step rotation", "and no per-step move")


def ablation_texts(defines: tuple[tuple[str, str], ...]) -> dict[str, str]:
    base = generic_shader(defines)
    assert _ROTATION in base and _MOVE in base, "the generic shader changed: update the ablations"
    no_rotation = base.replace(_ROTATION, "")
    no_move = no_rotation.replace(_MOVE, "vec3 q = p - uPosition[slot];")
    return dict(zip(ABLATIONS, (no_rotation, no_move), strict=True))


def default_scenes() -> Path:
    """examples/course/ once it holds the course scenes (main.toml among them), else the course's list."""
    course_dir = ROOT / "examples" / "course"
    if (course_dir / "main.toml").is_file():
        return course_dir
    return ROOT.parent / "shared" / "specs" / "course-scenes.json"


def read_scenes(where: Path) -> list[tuple[str, Any, str | None]]:
    """(name, Scene or None, why it is None) per scene."""
    out: list[tuple[str, Any, str | None]] = []
    if where.is_dir():
        for path in sorted(where.glob("*.toml")):
            try:
                out.append((path.stem, load_scene(path), None))
            except SceneError as exc:
                out.append((path.stem, None, f"does not load: {exc}"))
        return out
    for scene in scenes_from_json(where):
        name, text = scene.name, scene_toml(scene)
        try:
            out.append((name, parse_scene_text(text, f"{slug(name)}.toml", fmt="toml"), None))
        except SceneError as exc:
            out.append((name, None, f"does not load: {exc}"))
    return out


def build(ctx, text: str, name: str, glsl_version: str, size: tuple[int, int], uniforms: dict | None):
    """A cold program: (renderer, compile+link ms, first frame ms)."""
    source = st.assemble_image_pass(st.ShaderSource(text, name, bundled_shader_dir()), glsl_version=glsl_version)
    t0 = time.perf_counter()
    renderer = st.ImageRenderer(ctx, source)
    compile_ms = (time.perf_counter() - t0) * 1e3
    if uniforms is not None:
        apply_uniforms(renderer.program, uniforms)
    t0 = time.perf_counter()
    renderer.draw(st.FrameState(size=size, time=0.0), "rgba8")
    ctx.finish()
    first_ms = (time.perf_counter() - t0) * 1e3
    return renderer, compile_ms, first_ms


def summary(values: list[float]) -> dict[str, float]:
    return {"median": round(statistics.median(values), 3), "p95": round(percentile(values, 0.95), 3),
            "min": round(min(values), 3)}


def bench_scene(ctx, name: str, scene, args, glsl_version: str, run_tag: str) -> dict[str, Any]:
    size = args.size
    uniforms = generic_uniforms(scene)     # ValueError for a scene outside the generic shader
    tag = f"\n// {run_tag} {name} {size[0]}x{size[1]}\n"   # a new text per program: no in-memory cache hit
    # The compiled scene without bounds, as the generic shader marches: this measures specialisation alone
    # (benchmarks/bounded_march.py measures the bounds).
    unbounded = scene.without_bounds()
    texts = {"compiled": compile_scene(unbounded), "generic": generic_shader(scene.defines)}
    if args.ablate:
        texts.update(ablation_texts(scene.defines))
    sides = {side: build(ctx, text + tag, f"{name} ({side})", glsl_version, size,
                         None if side == "compiled" else uniforms) for side, text in texts.items()}
    queries = {side: ctx.query(time=True) for side in sides}
    gpu: dict[str, list[float]] = {side: [] for side in sides}
    host: dict[str, list[float]] = {side: [] for side in sides}
    for k in range(args.warmup + args.frames):
        state = st.FrameState(size=size, time=1.0 + k / 60.0, frame=k + 1)
        for side, (renderer, _, _) in sides.items():
            t0 = time.perf_counter()
            with queries[side]:
                renderer.draw(state, "rgba8")
            ctx.finish()
            host_ms = (time.perf_counter() - t0) * 1e3
            if k >= args.warmup:
                host[side].append(host_ms)
                gpu[side].append(queries[side].elapsed / 1e6)
    images = {side: r.render(st.FrameState(size=size, time=PSNR_TIME)) for side, (r, _, _) in sides.items()}
    agreement = compare(images["compiled"], images["generic"])
    row: dict[str, Any] = {"scene": name, "objects": len(scene.objects)}
    for side, (renderer, compile_ms, first_ms) in sides.items():
        row[side] = {"compile_link_ms": round(compile_ms, 1), "first_frame_ms": round(first_ms, 1),
                     "gpu_ms": summary(gpu[side]), "host_ms": summary(host[side]),
                     "source_lines": texts[side].count("\n")}
        renderer.release()
    row["psnr_db"] = round(agreement.psnr, 2) if math.isfinite(agreement.psnr) else "inf"
    row["max_8bit_diff"] = agreement.max_diff
    row["ratio_gpu"] = round(row["generic"]["gpu_ms"]["median"] / row["compiled"]["gpu_ms"]["median"], 3)
    row["ratio_host"] = round(row["generic"]["host_ms"]["median"] / row["compiled"]["host_ms"]["median"], 3)
    for side in ABLATIONS:
        if side in row:
            row[side]["ratio_gpu"] = round(row[side]["gpu_ms"]["median"] / row["compiled"]["gpu_ms"]["median"], 3)
            row[side]["ratio_host"] = round(row[side]["host_ms"]["median"] / row["compiled"]["host_ms"]["median"], 3)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description="compiled scenes against the generic scene shader")
    parser.add_argument("--size", type=parse_size, default=(1920, 1080), help="WxH (default 1920x1080)")
    parser.add_argument("--frames", type=int, default=100, help="timed frames per shader (default 100)")
    parser.add_argument("--warmup", type=int, default=10, help="untimed frames first (default 10)")
    parser.add_argument("--scenes", type=Path, default=None,
                        help="a folder of scene files or course-scenes.json (default: the course scenes)")
    parser.add_argument("--json", type=Path, default=None, help="also write the results to this JSON file")
    parser.add_argument("--ablate", action="store_true",
                        help="also time three cut-down generic shaders (where its time goes; images not checked)")
    args = parser.parse_args()
    ctx = st.headless_context()
    glsl_version = choose_glsl_version(ctx)
    renderer_name = ctx.info["GL_RENDERER"]
    on_llvmpipe = "llvmpipe" in renderer_name.lower()
    ratio_key = "ratio_host" if on_llvmpipe else "ratio_gpu"
    where = args.scenes or default_scenes()
    run_tag = f"run {time.time_ns()}"
    print(f"renderer: {renderer_name} | {ctx.info['GL_VERSION']} | GLSL {glsl_version} | "
          f"{args.size[0]}x{args.size[1]}, {args.warmup} warm-up + {args.frames} timed frames per shader | "
          f"scenes: {where} | ratio of {'host' if on_llvmpipe else 'GPU'} ms", flush=True)
    rows, left_out = [], []
    for name, scene, why in read_scenes(where):
        if scene is None:
            left_out.append({"scene": name, "why": why})
            continue
        try:
            rows.append(bench_scene(ctx, name, scene, args, glsl_version, run_tag))
        except ValueError as exc:
            left_out.append({"scene": name, "why": f"outside the generic shader: {exc}"})
            continue
        r = rows[-1]
        print(f"  {name}: done (ratio {r[ratio_key]:.2f}x)", file=sys.stderr, flush=True)
    ratios = [r[ratio_key] for r in rows]
    psnrs = [r["psnr_db"] for r in rows]
    result = {
        "renderer": renderer_name, "version": ctx.info["GL_VERSION"], "glsl_version": glsl_version,
        "host": platform.node(), "cpu_count": os.cpu_count(), "size": f"{args.size[0]}x{args.size[1]}",
        "frames": args.frames, "warmup": args.warmup, "scenes_from": str(where), "ratio_of": ratio_key,
        "shader_cache_disabled": os.environ.get("MESA_SHADER_CACHE_DISABLE"),
        "rows": rows, "left_out": left_out,
        "mean_ratio": round(statistics.fmean(ratios), 3) if ratios else None,
        "geomean_ratio": round(statistics.geometric_mean(ratios), 3) if ratios else None,
        "min_ratio": min(ratios) if ratios else None,
        "min_psnr_db": min(psnrs, key=lambda p: math.inf if p == "inf" else p) if psnrs else None,
    }
    print_table(result, on_llvmpipe)
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")


def print_table(result: dict[str, Any], on_llvmpipe: bool) -> None:
    head = ("| scene | objects | compiled GPU ms med / p95 | generic GPU ms med / p95 | compiled host ms | "
            "generic host ms | generic/compiled (GPU) | generic/compiled (host) | compile+link c / g ms | "
            "first frame c / g ms | PSNR dB (max diff) |")
    print(head)
    print("|" + "---|" * head.count(" | ") + "---|")
    for r in result["rows"]:
        c, g = r["compiled"], r["generic"]
        print(f"| {r['scene']} | {r['objects']} | {c['gpu_ms']['median']:.3f} / {c['gpu_ms']['p95']:.3f} | "
              f"{g['gpu_ms']['median']:.3f} / {g['gpu_ms']['p95']:.3f} | {c['host_ms']['median']:.2f} | "
              f"{g['host_ms']['median']:.2f} | {r['ratio_gpu']:.2f}x | {r['ratio_host']:.2f}x | "
              f"{c['compile_link_ms']:.1f} / {g['compile_link_ms']:.1f} | "
              f"{c['first_frame_ms']:.1f} / {g['first_frame_ms']:.1f} | {r['psnr_db']} ({r['max_8bit_diff']}) |")
    for lo in result["left_out"]:
        print(f"left out: {lo['scene']}: {lo['why']}")
    ablated = [r for r in result["rows"] if ABLATIONS[0] in r]
    if ablated:
        key = "ratio_host" if on_llvmpipe else "ratio_gpu"
        print("\n| scene | generic | " + " | ".join(ABLATIONS) + " |  (time / compiled time)")
        print("|---|---|" + "---|" * len(ABLATIONS))
        for r in ablated:
            print(f"| {r['scene']} | {r[key]:.2f}x | " + " | ".join(f"{r[a][key]:.2f}x" for a in ABLATIONS) + " |")
    which = "host ms (llvmpipe's timer queries under-report)" if on_llvmpipe else "GPU ms (timer queries)"
    print(f"mean ratio generic/compiled of {which}: {result['mean_ratio']}x (geometric mean "
          f"{result['geomean_ratio']}x, smallest {result['min_ratio']}x) over {len(result['rows'])} scenes; "
          f"lowest PSNR {result['min_psnr_db']} dB")


if __name__ == "__main__":
    main()
