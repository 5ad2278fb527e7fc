"""Benchmark: hot-reload latency of `shadertoy-local run`, from the write of a file to the first presented frame
drawn by the new program.

    python benchmarks/reload_latency.py [--reloads 20] [--json]

For a small shader and the bundled default demo, with native file events and with polling, it saves the shader
N times (a changed comment each time, 0.35 s apart) and reads the window's --events stream: the `reloaded` event
gives the compile+link time, the next `frame` event (sent after the buffer swap) gives the presentation time and
that frame's draw time (on llvmpipe the shader is really compiled at its first draw). Needs a display: uses
$DISPLAY, else starts Xvfb. Mesa's shader cache is disabled so that every compile is cold.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from shadertoy_local.output.headless import default_demo_path
from shadertoy_local.testing.windows import LiveProcess, start_xvfb

SMALL = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5, 1.0); }\n"


def pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def measure(display: str, text: str, reloads: int, polling: bool, fps: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        shader = Path(tmp) / "scene.glsl"
        shader.write_text(text)
        args = ["--fps", str(fps), "--size", "640x360", "--trace-pixels", "1"] + (["--poll"] if polling else [])
        proc = LiveProcess(display, shader, *args, cwd=Path(tmp))
        try:
            proc.wait_for(lambda e: e["event"] == "frame", timeout=60)
            time.sleep(1.0)
            steady = [e["received"] for e in proc.since(0, "frame")][-20:]
            interval_ms = statistics.median(b - a for a, b in zip(steady, steady[1:], strict=False)) * 1e3
            rows = []
            for k in range(reloads):
                time.sleep(0.35)
                mark = proc.mark()
                written = time.monotonic()
                with open(shader, "w") as f:  # a new comment: new content, same picture
                    f.write(text + f"// save {k}\n")
                reloaded = proc.wait_for(lambda e: e["event"] == "reloaded", timeout=30, since=mark)
                index = proc.events.index(reloaded)
                frame = proc.wait_for(lambda e: e["event"] == "frame", timeout=30, since=index + 1)
                rows.append({"latency_ms": (frame["received"] - written) * 1e3, "compile_ms": reloaded["ms"],
                             "first_draw_ms": frame["draw_ms"]})
        finally:
            proc.stop()
    lat = [r["latency_ms"] for r in rows]
    # The target: compile (compile+link and the first draw, where llvmpipe really compiles) + one frame interval
    # (a save may land just as a frame starts: the new program draws the frame after it) + 30 ms.
    comp = [r["compile_ms"] + r["first_draw_ms"] for r in rows]
    budget = [c + interval_ms + 30.0 for c in comp]
    return {
        "reloads": reloads, "watcher": "polling" if polling else "native",
        "latency_ms_p50": round(statistics.median(lat), 1), "latency_ms_p95": round(pct(lat, 0.95), 1),
        "compile_link_ms_p50": round(statistics.median(r["compile_ms"] for r in rows), 1),
        "first_draw_ms_p50": round(statistics.median(r["first_draw_ms"] for r in rows), 1),
        "frame_interval_ms": round(interval_ms, 1),
        "target_ms_p50": round(statistics.median(budget), 1),
        "within_target": sum(r_lat <= b for r_lat, b in zip(lat, budget, strict=True)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description="hot-reload latency")
    parser.add_argument("--reloads", type=int, default=20)
    parser.add_argument("--fps", type=float, default=60.0, help="the window's --fps cap (default 60)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"
    xvfb = None
    display = os.environ.get("DISPLAY")
    if not display:
        xvfb, display = start_xvfb()
    try:
        import shadertoy_local as st

        renderer = st.headless_context().info["GL_RENDERER"]
        demo = Path(default_demo_path()).read_text()
        demo = demo.replace('#include <sdf.glsl>', f'#include "{Path(default_demo_path()).parent.parent}/sdf.glsl"')
        results = {}
        for name, text in (("small", SMALL), ("default demo", demo)):
            for polling in (False, True):
                results[f"{name}, {'polling' if polling else 'native'}"] = measure(display, text, args.reloads,
                                                                                  polling, args.fps)
    finally:
        if xvfb is not None:
            xvfb.terminate()
    if args.json:
        print(json.dumps({"renderer": renderer, "fps": args.fps, "size": "640x360", "results": results}, indent=2))
        return
    print(f"renderer: {renderer} | window 640x360 at --fps {args.fps:g} | shader cache disabled")
    for name, r in results.items():
        print(f"{name:>24}: latency p50 {r['latency_ms_p50']} ms, p95 {r['latency_ms_p95']} ms | compile+link "
              f"{r['compile_link_ms_p50']} ms + first draw {r['first_draw_ms_p50']} ms | frame interval "
              f"{r['frame_interval_ms']} ms | target p50 {r['target_ms_p50']} ms | "
              f"within target {r['within_target']}/{r['reloads']}")


if __name__ == "__main__":
    main()
