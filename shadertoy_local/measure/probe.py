"""Per-pixel march data from any shader that marches with the library's raymarch.glsl, read as float32.

The shader is rendered once per raw debug output (raymarch/debug.glsl: RM_OUT_MARCH, RM_OUT_NORMAL,
RM_OUT_STATE) and once as it is (the colour), with `defines` on top (RM_MAX_STEPS, RM_OMEGA, ...). What it
reports is the first march and the first normal each pixel computed, and every map() call the library made.
Accuracy tests and the accuracy command compare these arrays with float64 references.

Supersampled colour (`samples` = S > 1): the colour is the mean of S x S renders at the image's own size, each
with fragCoord moved to one point of a regular S x S grid inside the pixel (offsets (i + 0.5) / S - 0.5), so it
approximates the pixel's area average instead of the value at its centre. The render size stays the same because
the library's hit threshold is measured in pixel footprints of iResolution: a render S times larger would be
another configuration. The Image pass's `void mainImage(out vec4 c, ...)` is renamed and made `inout` (so it
still starts from the zero colour the site gives it), and a new mainImage calls it at fragCoord plus the uniform
SUBPIXEL_UNIFORM; one program is compiled and only that uniform changes between the S x S draws. The debug
outputs (hit, t, normal, ...) stay at the pixel centres.

Example:
    >>> from shadertoy_local.measure.probe import probe_march  # doctest: +SKIP
    >>> m = probe_march("scene.glsl", (320, 180), defines={"RM_MAX_STEPS": "64"})  # doctest: +SKIP
    >>> m.hit.mean(), m.steps.max()  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shadertoy_local import validate
from shadertoy_local.errors import ProjectError
from shadertoy_local.frame import FrameState
from shadertoy_local.gl.build import BuildOptions, build_renderer, load
from shadertoy_local.gl.context import headless_context
from shadertoy_local.output.headless import render, run_to_frame
from shadertoy_local.project.model import Project
from shadertoy_local.source.assembly import ShaderSource

if TYPE_CHECKING:
    import moderngl


@dataclass(frozen=True)
class MarchProbe:
    """Arrays of shape (h, w) (normal and color (h, w, 3)), row 0 the top row."""

    hit: np.ndarray
    t: np.ndarray          # distance of the hit along the ray; nan where the ray missed
    steps: np.ndarray      # map() calls of the first march
    evals: np.ndarray      # all map() calls the library made in the pixel (march, normal, shadows, AO)
    normal: np.ndarray     # the first normal computed (zero if none)
    d: np.ndarray          # map() where the first march stopped
    exhausted: np.ndarray  # the first march ran out of steps
    inside: np.ndarray     # the first march started inside a solid
    closest: np.ndarray    # the smallest map() the first march saw: how near a miss came
    color: np.ndarray      # the shader's own image, unclamped (the mean of samples x samples renders)
    samples: int = 1       # the colour's sub-samples per pixel along each axis

    def nonfinite(self) -> int:
        """Non-finite values in any output (t is nan on a miss by design and is not counted there)."""
        arrays = [np.where(self.hit, self.t, 0.0), self.normal, self.d, self.color]
        return int(sum(np.count_nonzero(~np.isfinite(a)) for a in arrays))


SUBPIXEL_UNIFORM = "shadertoyLocalSubPixel"
_USER_IMAGE = "shadertoyLocalSubPixelImage"
_MAIN_IMAGE = re.compile(r"\bvoid\s+mainImage\s*\(\s*out\b")
_SUBPIXEL_ENTRY = f"""
uniform vec2 {SUBPIXEL_UNIFORM};
void mainImage(out vec4 fragColor, in vec2 fragCoord) {{ {_USER_IMAGE}(fragColor, fragCoord + {SUBPIXEL_UNIFORM}); }}
"""


def subpixel_offsets(samples: int) -> list[tuple[float, float]]:
    """The S x S sample points of a pixel as offsets from its centre, (i + 0.5) / S - 0.5 on each axis."""
    samples = validate.whole("samples", samples, minimum=1, maximum=64)
    steps = [(i + 0.5) / samples - 0.5 for i in range(samples)]
    return [(x, y) for y in steps for x in steps]


def with_subpixel_offset(project: Project) -> Project:
    """The project with its Image pass's mainImage called at fragCoord + SUBPIXEL_UNIFORM (see the module doc)."""
    image = project.image
    text, found = _MAIN_IMAGE.subn(f"void {_USER_IMAGE}(inout", image.source.text)
    if not found:
        raise ProjectError(f"{image.source.path}: no `void mainImage(out vec4 ..., in vec2 ...)` in the Image "
                           "pass's own code, so its colour cannot be supersampled: define mainImage there, or "
                           "measure with one sample per pixel (--samples 1)")
    source = ShaderSource(text + _SUBPIXEL_ENTRY, image.source.path, image.source.base_dir)
    passes = tuple(dataclasses.replace(p, source=source) if p is image else p for p in project.passes)
    return dataclasses.replace(project, passes=passes)


def supersampled_color(shader: str | os.PathLike[str] | ShaderSource | Project, state: FrameState, *,
                       samples: int = 4, ctx: moderngl.Context | None = None,
                       options: BuildOptions | None = None) -> np.ndarray:
    """The mean of samples x samples float renders of the Image pass, each at one sub-pixel offset, at
    `state.size`: (h, w, 3), row 0 on top. One program serves every sub-sample (see the module doc)."""
    offsets = subpixel_offsets(samples)
    options = options or BuildOptions()
    project = with_subpixel_offset(load(shader, options))
    gl = ctx or headless_context()
    try:
        renderer = build_renderer(gl, project, options)
        try:
            total = np.zeros((state.size[1], state.size[0], 3), np.float64)
            for offset in offsets:
                renderer.set_extra_uniform(SUBPIXEL_UNIFORM, offset)  # draw() sets only Shadertoy's: it stays
                last = run_to_frame(renderer, frame=state.frame, size=state.size, fps=state.frame_rate,
                                    time=state.time, mouse=state.mouse, date=state.date, target="rgba32f")
                total += renderer.read(last.size, "rgba32f")[..., :3]
            return (total / len(offsets)).astype(np.float32)
        finally:
            renderer.release()
    finally:
        if ctx is None:
            gl.release()


def probe_march(shader: str | os.PathLike[str] | ShaderSource | Project, size: tuple[int, int], *,
                defines: Mapping[str, str] | None = None, state: FrameState | None = None,
                ctx: moderngl.Context | None = None, glsl_version: str = "auto",
                options: BuildOptions | None = None, samples: int = 1) -> MarchProbe:
    """Render the shader's raw march outputs and its colour at `size` (see the module doc); `options` (instead
    of `glsl_version`) give include dirs, defines under `defines`, time wrap; `samples` > 1 supersamples the
    colour (samples x samples sub-pixel renders)."""
    samples = validate.whole("samples", samples, minimum=1, maximum=64)
    options = options or BuildOptions(glsl_version=glsl_version)
    project = load(shader, options)
    state = state or FrameState(size=size)
    if state.size != size:
        state = FrameState(size=size, time=state.time, frame=state.frame, time_delta=state.time_delta,
                           frame_rate=state.frame_rate, mouse=state.mouse, date=state.date)
    base = {**options.defines, **(defines or {})}
    base.pop("RM_DEBUG", None)  # the probe sets it per output
    options = dataclasses.replace(options, defines={})

    own_ctx = ctx is None
    gl = ctx or headless_context()

    def output(mode: str | None) -> np.ndarray:
        d = dict(base, RM_DEBUG=mode) if mode else base
        return render(project, state, target="rgba32f", ctx=gl, options=options.with_defines(d))[..., :3]

    try:
        march, normal, st = (output(m) for m in ("RM_OUT_MARCH", "RM_OUT_NORMAL", "RM_OUT_STATE"))
        color = output(None) if samples == 1 else supersampled_color(
            project, state, samples=samples, ctx=gl, options=options.with_defines(base))
    finally:
        if own_ctx:
            gl.release()
    hit = march[..., 0] >= 0.0
    return MarchProbe(hit=hit, t=np.where(hit, march[..., 0], np.nan), steps=march[..., 1].astype(np.int64),
                      evals=march[..., 2].astype(np.int64), normal=normal, d=st[..., 0],
                      exhausted=(st[..., 1].astype(np.int64) & 1) > 0, inside=(st[..., 1].astype(np.int64) & 2) > 0,
                      closest=st[..., 2], color=color, samples=samples)
