"""Speed against error on the benchmark scenes: the library's defaults, the classic baseline and a sweep of the
hit threshold and over-relaxation, per scene, with shadertoy_local.measure.accuracy (each scene file against its float64
twin; .glsl shaders against themselves at extreme settings). Writes each scene's report.md, results.csv/json and
pareto.png under --out, prints a summary table, and the averages of the defaults against the classic baseline.

Every configuration uses the library's pixel-footprint hit test: RM_EPS_MIN is set to its library value, so a
course scene's own absolute epsilon (0.01) does not mask the threshold being measured.

    python benchmarks/accuracy_sweep.py --size 320x180 --out benchmarks/results/accuracy
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SCENES = [
    "examples/course/main.toml", "examples/gallery.glsl", "benchmarks/scenes/organic.toml", "examples/course/mod.toml",
    "examples/course/fractal.toml", "benchmarks/scenes/grazing.toml", "benchmarks/scenes/near_miss.toml",
    "benchmarks/scenes/thin_plate.toml", "benchmarks/scenes/inside_room.toml",
]
SWEEP = ("eps=0.05,0.1,0.25,0.5", "omega=1.0,1.2,1.5")


def library_defaults() -> dict[str, str]:
    from shadertoy_local.scene.catalog import march_defaults

    return march_defaults(("RM_MAX_STEPS", "RM_EPS_PIXELS", "RM_EPS_MIN", "RM_OMEGA", "RM_STEP_SCALE"))


def main() -> int:
    from shadertoy_local.cli import parse_size
    from shadertoy_local.gl.context import headless_context
    from shadertoy_local.measure.accuracy import CLASSIC, config_label, parse_sweep, run_accuracy, write_outputs

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=parse_size, default=(320, 180))
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--frames", type=int, default=5, help="timed frames per configuration")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "accuracy")
    ap.add_argument("--scenes", nargs="*", default=SCENES)
    ap.add_argument("--json", type=Path, help="also write the summary here")
    args = ap.parse_args()

    ctx = headless_context()
    defaults = library_defaults()
    floor = {"RM_EPS_MIN": defaults["RM_EPS_MIN"], "RM_MAX_STEPS": defaults["RM_MAX_STEPS"]}
    configs = [dict(defaults)] + [{**floor, **c} for c in parse_sweep(SWEEP)]
    summary = []
    started = time.perf_counter()
    for scene in args.scenes:
        t0 = time.perf_counter()
        report = run_accuracy(ROOT / scene, configs=configs, size=args.size, time=args.time, ctx=ctx,
                              timing_frames=args.frames)
        rows = {r.config: r for r in report.rows}
        base = rows["classic baseline"].values
        ours = rows[config_label(dict(defaults))].values
        out = args.out / Path(scene).stem
        write_outputs(report, out)
        best = report.cheapest_meeting()
        summary.append({"scene": scene, "reference": report.reference, "seconds": round(time.perf_counter() - t0, 1),
                        "classic": base, "defaults": ours, "cheapest_meeting_target": best.config if best else None,
                        "evals_ratio": base["evals_per_pixel"] / ours["evals_per_pixel"],
                        "gpu_ratio": base["gpu_ms"] / max(ours["gpu_ms"], 1e-9),
                        "host_ratio": base["host_ms"] / max(ours["host_ms"], 1e-9)})
        s = summary[-1]
        print(f"{scene}: {report.reference}; classic {base['evals_per_pixel']:.1f} evals/px, error "
              f"{base['error_score']:.3g}; defaults {ours['evals_per_pixel']:.1f} evals/px, error "
              f"{ours['error_score']:.3g} (meets: {ours['meets_target']}); evals ratio {s['evals_ratio']:.2f}x, "
              f"GPU ms ratio {s['gpu_ratio']:.2f}x, host ms ratio {s['host_ratio']:.2f}x; cheapest meeting the "
              f"target: {s['cheapest_meeting_target']} ({s['seconds']} s)", flush=True)
    print(f"renderer: {ctx.info['GL_RENDERER']}; size {args.size[0]}x{args.size[1]}; iTime {args.time:g}; "
          f"{len(configs) + 1} configurations per scene; {time.perf_counter() - started:.0f} s")
    for key in ("evals_ratio", "gpu_ratio", "host_ratio"):
        values = [s[key] for s in summary]
        print(f"mean {key} classic/defaults: {statistics.mean(values):.2f}x "
              f"(geometric {statistics.geometric_mean(values):.2f}x)")
    print("defaults meet the target on", sum(s["defaults"]["meets_target"] for s in summary), "of", len(summary),
          "scenes; classic on", sum(s["classic"]["meets_target"] for s in summary))
    if args.json:
        args.json.write_text(json.dumps({"renderer": ctx.info["GL_RENDERER"], "size": list(args.size),
                                         "time": args.time, "defaults": defaults, "classic": CLASSIC,
                                         "scenes": summary}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
