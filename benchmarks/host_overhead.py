"""Benchmark: CPU time the live window spends per frame beyond a minimal glfw + moderngl loop.

    python benchmarks/host_overhead.py [--frames 3000] [--json]

Both loops draw the same trivial shader at 64x36 into an offscreen target, copy it to the window and swap, with
vsync off. Each runs twice (N/6 and N frames) as a separate process; the difference of the two runs' CPU time
(user + sys) divided by the difference of frames removes start-up and compile costs. The tool's overhead is its
per-frame CPU time minus the minimal loop's, measured side by side in one run. Needs a display: uses $DISPLAY,
else starts Xvfb.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from shadertoy_local.testing.windows import start_xvfb

SHADER = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, fract(iTime), 1.0); }\n"

# The baseline: the least a Python program must do per frame to show a shader in a window.
MINIMAL_LOOP = """
import sys, glfw, moderngl
frames = int(sys.argv[1])
glfw.init()
glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3); glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE); glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
w = glfw.create_window(64, 36, "baseline", None, None); glfw.make_context_current(w); glfw.swap_interval(0)
ctx = moderngl.create_context(require=330)
prog = ctx.program(vertex_shader='''#version 330 core
void main() { vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }''', fragment_shader='''#version 330 core
uniform vec3 iResolution; uniform float iTime; out vec4 o;
void main() { o = vec4(gl_FragCoord.xy / iResolution.xy, fract(iTime), 1.0); }''')
vao = ctx.vertex_array(prog, [])
fbo = ctx.framebuffer([ctx.texture((64, 36), 4)])
for i in range(frames):
    fbo.use(); prog['iResolution'].value = (64.0, 36.0, 1.0); prog['iTime'].value = i / 60.0
    vao.render(vertices=3); ctx.copy_framebuffer(ctx.screen, fbo); glfw.swap_buffers(w); glfw.poll_events()
glfw.terminate()
"""


def cpu_seconds(cmd: list[str], env: dict) -> tuple[float, float]:
    """(user + sys CPU seconds, wall seconds) of a child process."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{cmd[:4]} failed: {proc.stderr.read().decode() if proc.stderr else ''}")
    return usage.ru_utime + usage.ru_stime, wall


def per_frame(make_cmd, frames: int, env: dict) -> dict:
    few = max(100, frames // 6)
    cpu_few, wall_few = cpu_seconds(make_cmd(few), env)
    cpu_many, wall_many = cpu_seconds(make_cmd(frames), env)
    return {"cpu_ms_per_frame": (cpu_many - cpu_few) / (frames - few) * 1e3,
            "wall_ms_per_frame": (wall_many - wall_few) / (frames - few) * 1e3}


def main() -> None:
    parser = argparse.ArgumentParser(description="host overhead per frame of the live window")
    parser.add_argument("--frames", type=int, default=3000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    xvfb = None
    display = os.environ.get("DISPLAY")
    if not display:
        xvfb, display = start_xvfb()
    env = {**os.environ, "DISPLAY": display}
    try:
        import shadertoy_local as st

        renderer = st.headless_context().info["GL_RENDERER"]
        with tempfile.TemporaryDirectory() as tmp:
            shader = Path(tmp) / "trivial.glsl"
            shader.write_text(SHADER)
            baseline = per_frame(lambda n: [sys.executable, "-c", MINIMAL_LOOP, str(n)], args.frames, env)
            tool = per_frame(lambda n: [sys.executable, "-m", "shadertoy_local", "run", str(shader), "--no-vsync",
                                        "--size", "64x36", "--quit-after", str(n)], args.frames, env)
    finally:
        if xvfb is not None:
            xvfb.terminate()
    overhead = tool["cpu_ms_per_frame"] - baseline["cpu_ms_per_frame"]
    result = {"renderer": renderer, "size": "64x36", "frames": args.frames, "baseline": baseline, "tool": tool,
              "overhead_cpu_ms_per_frame": overhead,
              "cpu_ratio_tool_over_baseline": tool["cpu_ms_per_frame"] / baseline["cpu_ms_per_frame"]}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"renderer: {renderer} | 64x36, vsync off, trivial shader | frames {args.frames} (minus {args.frames // 6})")
    print(f"  minimal glfw+moderngl loop: {baseline['cpu_ms_per_frame']:.3f} ms CPU/frame, "
          f"{baseline['wall_ms_per_frame']:.3f} ms wall/frame")
    print(f"  shadertoy-local run:        {tool['cpu_ms_per_frame']:.3f} ms CPU/frame, "
          f"{tool['wall_ms_per_frame']:.3f} ms wall/frame")
    print(f"  overhead: {overhead:.3f} ms CPU/frame (ratio {result['cpu_ratio_tool_over_baseline']:.2f}x)")


if __name__ == "__main__":
    main()
