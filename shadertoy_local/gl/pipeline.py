"""Which pipeline runs a context's passes: `fragment`, `compute`, or `auto`, measured once per GPU and driver.

- fragment: every pass draws a full-screen triangle (the site's way).
- compute: every pass that can runs as a compute shader (gl/passes.py; the others say why they cannot); a context
  without compute is a ContextError naming what it lacks.
- auto: compute where the context has it and a short measurement found it faster without changing the image,
  else fragment. The measurement renders a calibration ray marcher of our own (CALIBRATION_SHADER) at
  CALIBRATION_SIZE under both pipelines, frames alternating, and keeps the best time of each; compute is chosen
  when it is at least SPEEDUP_NEEDED times faster and its image equals the fragment image (IMAGE_TOLERANCE).
  A GPU that runs pixel shaders on a few of its units gains 10-30x; a CPU renderer (llvmpipe) gains nothing and
  keeps the fragment stage. The result is cached per vendor, renderer and driver version (GL_VERSION carries the
  driver's) in `pipeline.json` of the user's cache folder (environment.user_cache_dir) and printed by
  `shadertoy-local info`. Each process logs the choice once (the `shadertoy_local` logger, level INFO); the run
  that measures also says it on stderr, once: a command's own output stays its own on every later run.
  docs/pipelines.md tells the whole story.
"""

from __future__ import annotations

import json
import logging
import os
import tempfile
import time
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shadertoy_local.environment import user_cache_dir
from shadertoy_local.errors import ContextError, RenderError, ShadertoyLocalError

if TYPE_CHECKING:
    import moderngl

_log = logging.getLogger("shadertoy_local")
_logged: set[str] = set()   # the choices this process has logged: once each

PIPELINE_CHOICES = ("auto", "fragment", "compute")
CACHE_FILE = "pipeline.json"
CACHE_VERSION = 1
CALIBRATION_SIZE = (512, 288)
CALIBRATION_FRAMES = 3          # timed frames per pipeline, after one warm-up frame each
SPEEDUP_NEEDED = 1.2            # compute must be this much faster: a tie keeps the site's own stage
# The images are equal when at most this fraction of pixels differs by more than 1/255 in any channel.
IMAGE_TOLERANCE = 0.001

# A small sphere tracer (a union of a sphere, a box and a floor, soft shadow, fog): loops of varying length per
# pixel, as ray marchers have, and no derivatives, discard or textures, so it runs under both pipelines.
CALIBRATION_SHADER = """\
float sdBoxC(vec3 p, vec3 b) { vec3 q = abs(p) - b; return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0); }
float mapC(vec3 p) {
    float d = min(length(p - vec3(-0.8, 0.6, 0.0)) - 0.6, sdBoxC(p - vec3(0.9, 0.5, 0.3), vec3(0.45)));
    return min(d, p.y + 0.1 * sin(3.0 * p.x) * sin(3.0 * p.z));
}
vec3 normalC(vec3 p) {
    vec2 e = vec2(1e-3, 0.0);
    return normalize(vec3(mapC(p + e.xyy) - mapC(p - e.xyy), mapC(p + e.yxy) - mapC(p - e.yxy),
                          mapC(p + e.yyx) - mapC(p - e.yyx)));
}
float shadowC(vec3 o, vec3 d) {
    float k = 1.0, t = 0.02;
    for (int i = 0; i < 64 && t < 20.0; i++) {
        float h = mapC(o + d * t);
        k = min(k, 8.0 * h / t);
        t += clamp(h, 0.01, 0.5);
    }
    return clamp(k, 0.0, 1.0);
}
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec3 ro = vec3(3.0 * sin(0.3 * iTime), 1.6, 3.0 * cos(0.3 * iTime)), ta = vec3(0.0, 0.3, 0.0);
    vec3 w = normalize(ta - ro), u = normalize(cross(w, vec3(0.0, 1.0, 0.0))), v = cross(u, w);
    vec3 rd = normalize(uv.x * u + uv.y * v + 1.6 * w);
    float t = 0.0;
    for (int i = 0; i < 160 && t < 40.0; i++) { float h = mapC(ro + rd * t); if (h < 1e-4 * t) break; t += h; }
    vec3 col = vec3(0.6, 0.75, 0.9) - 0.3 * rd.y;
    if (t < 40.0) {
        vec3 p = ro + rd * t, n = normalC(p), l = normalize(vec3(0.6, 0.8, -0.4));
        col = vec3(0.8, 0.7, 0.6) * (0.15 + max(dot(n, l), 0.0) * shadowC(p + n * 1e-3, l));
        col = mix(col, vec3(0.6, 0.75, 0.9), 1.0 - exp(-0.02 * t * t));
    }
    fragColor = vec4(sqrt(col), 1.0);
}
"""


@dataclass(frozen=True)
class PipelineChoice:
    """What `auto` chose on one context, with its evidence."""

    pipeline: str
    reason: str
    renderer: str = ""
    fragment_ms: float | None = None
    compute_ms: float | None = None
    images_equal: bool | None = None
    measured: str = ""           # when (UTC, ISO 8601); "" when nothing was measured
    cache: str = ""              # the cache file it came from or went to; "" when not cached
    fresh: bool = False          # measured by this call (not read from the cache)

    def line(self) -> str:
        """One line for `info`: the choice, why, and where it is cached."""
        where = f"; cached in {self.cache}" if self.cache else ""
        return f"pipeline (auto): {self.pipeline} ({self.reason}{where})"

    def note(self) -> str:
        """The short line said on stderr when `auto` has just measured."""
        if self.fragment_ms is None or self.compute_ms is None:
            return f"pipeline auto: {self.pipeline} ({self.reason})"
        speed = self.fragment_ms / self.compute_ms if self.compute_ms > 0 else float("inf")
        return f"pipeline auto: {self.pipeline} (compute measured {speed:.2f}x the fragment stage's speed here)"


def resolve_pipeline(ctx: moderngl.Context, requested: str) -> str:
    """'auto' | 'fragment' | 'compute' as the pipeline this context runs ('auto' is logged once per process and
    said on stderr by the run that measures it)."""
    from shadertoy_local.gl.context import compute_missing, say_once

    if requested not in PIPELINE_CHOICES:
        raise ContextError(f"unknown pipeline {requested!r}: expected one of {', '.join(PIPELINE_CHOICES)}")
    if requested == "fragment":
        return "fragment"
    missing = compute_missing(ctx)
    if requested == "compute":
        if missing is not None:
            raise ContextError(f"--pipeline compute: this context ({ctx.info['GL_RENDERER']}) has no {missing}; "
                               "use --pipeline fragment or auto")
        return "compute"
    choice = auto_choice(ctx)
    if choice.renderer not in _logged:
        _logged.add(choice.renderer)
        _log.info(choice.line())
    if choice.fresh:
        where = f", cached in {choice.cache}" if choice.cache else ""
        say_once(f"shadertoy-local: note: {choice.note()}; measured once for this GPU and driver{where}")
    return choice.pipeline


def auto_choice(ctx: moderngl.Context, *, cache_dir: Path | None = None) -> PipelineChoice:
    """What `auto` runs on `ctx`: the cached choice of its renderer and driver, else measured now (and cached)."""
    from shadertoy_local.gl.context import compute_missing

    renderer = renderer_key(ctx)
    missing = compute_missing(ctx)
    if missing is not None:
        return PipelineChoice("fragment", f"this context has no {missing}", renderer)
    path = (cache_dir or user_cache_dir()) / CACHE_FILE
    cached = _read_cache(path).get(renderer)
    if cached is not None:
        return PipelineChoice(**{**cached, "cache": str(path)})
    try:
        frag_ms, comp_ms, equal = measure_pipelines(ctx)
    except ShadertoyLocalError as exc:  # not cached: a later run (another driver state) measures again
        why = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return PipelineChoice("fragment", f"the calibration program did not run under both pipelines here: {why}",
                              renderer)
    pipeline, reason = decide(frag_ms, comp_ms, equal)
    choice = PipelineChoice(pipeline, reason, renderer, frag_ms, comp_ms, equal,
                            datetime.now(timezone.utc).isoformat(timespec="seconds"))
    written = _write_cache(path, choice)
    return PipelineChoice(**{**asdict(choice), "cache": str(path) if written else "", "fresh": True})


def decide(fragment_ms: float, compute_ms: float, images_equal: bool) -> tuple[str, str]:
    """The pipeline a measurement picks, and why: compute only when it gave the same image and was at least
    SPEEDUP_NEEDED times faster."""
    speed = fragment_ms / compute_ms if compute_ms > 0 else float("inf")
    size = f"{CALIBRATION_SIZE[0]}x{CALIBRATION_SIZE[1]}"
    timing = f"calibration at {size}: fragment {fragment_ms:.3g} ms, compute {compute_ms:.3g} ms, {speed:.2f}x"
    if not images_equal:
        return "fragment", f"compute changed the calibration image; {timing}"
    if speed < SPEEDUP_NEEDED:
        return "fragment", f"compute is not {SPEEDUP_NEEDED:g}x faster here; {timing}"
    return "compute", timing


def measure_pipelines(ctx: moderngl.Context) -> tuple[float, float, bool]:
    """(fragment ms, compute ms, images equal) of the calibration program on `ctx`: best of CALIBRATION_FRAMES
    frames each (host time around draw + finish, which every renderer can measure), frames alternating."""
    from shadertoy_local.frame import FrameState
    from shadertoy_local.gl.renderer import ProjectRenderer
    from shadertoy_local.project.model import Pass, Project
    from shadertoy_local.source.assembly import ShaderSource

    project = Project.build(image=Pass.image(ShaderSource(CALIBRATION_SHADER, "<calibration>")))
    renderers: dict[str, ProjectRenderer] = {}
    try:
        for pipeline in ("fragment", "compute"):
            renderers[pipeline] = ProjectRenderer(ctx, project, pipeline=pipeline)
        if renderers["compute"].passes[0].pipeline != "compute":  # a driver refusing the compute shader
            raise RenderError(renderers["compute"].passes[0].runner.reason)
        best = {p: float("inf") for p in renderers}
        images = {}
        for frame in range(CALIBRATION_FRAMES + 1):
            for name, renderer in renderers.items():
                state = FrameState(size=CALIBRATION_SIZE, time=1.0, frame=frame)
                start = time.perf_counter()
                renderer.draw(state)
                ctx.finish()
                if frame:  # frame 0 warms up (llvmpipe generates its code at the first draw)
                    best[name] = min(best[name], (time.perf_counter() - start) * 1e3)
                images[name] = renderer.read(CALIBRATION_SIZE)
        diff = np.abs(images["fragment"].astype(np.int16) - images["compute"].astype(np.int16)).max(axis=2)
        equal = float((diff > 1).mean()) <= IMAGE_TOLERANCE
        return best["fragment"], best["compute"], equal
    finally:
        for renderer in renderers.values():
            renderer.release()


def renderer_key(ctx: moderngl.Context) -> str:
    """The cache key of a context's GPU and driver: vendor | renderer | version (which names the driver's)."""
    info: dict[str, Any] = ctx.info
    return f"{info['GL_VENDOR']} | {info['GL_RENDERER']} | {info['GL_VERSION']}"


_NOT_CACHED = frozenset({"cache", "fresh"})   # what a choice says about where it came from, not what it is


def _read_cache(path: Path) -> dict[str, dict[str, Any]]:
    """The cached choices by renderer key; a missing, unreadable or malformed cache is empty (said once: it is
    measured again and rewritten, and it only ever held measurements)."""
    from shadertoy_local.gl.context import say_once

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except (OSError, ValueError) as exc:
        say_once(f"shadertoy-local: note: {path}: cannot read the pipeline cache ({exc}); measuring again")
        return {}
    entries = data.get("entries") if isinstance(data, dict) and data.get("version") == CACHE_VERSION else None
    fields = set(PipelineChoice.__dataclass_fields__) - _NOT_CACHED
    if not isinstance(entries, dict):
        return {}
    return {k: v for k, v in entries.items()
            if isinstance(v, dict) and set(v) == fields and v.get("pipeline") in ("fragment", "compute")}


def _write_cache(path: Path, choice: PipelineChoice) -> bool:
    """Add `choice` to the cache, written whole to a temporary file and renamed over it (two processes measuring
    at once each write a complete file); False, said once, when the folder is not writable."""
    from shadertoy_local.gl.context import say_once

    entries = _read_cache(path)
    entries[choice.renderer] = {k: v for k, v in asdict(choice).items() if k not in _NOT_CACHED}
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".pipeline-", suffix=".json", dir=path.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump({"version": CACHE_VERSION, "entries": entries}, f, indent=1)
        os.replace(tmp, path)
        return True
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        say_once(f"shadertoy-local: note: cannot write the pipeline cache {path} ({exc.strerror or exc}); "
                 f"auto measures again in every run (set SHADERTOY_LOCAL_CACHE_DIR to a writable folder)")
        return False

