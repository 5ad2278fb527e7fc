"""Per-pixel march data from any shader that marches with the library's raymarch.glsl, read as float32.

The shader is rendered once per raw debug output (raymarch/debug.glsl: RM_OUT_MARCH, RM_OUT_NORMAL,
RM_OUT_STATE) and once as it is (the colour), with `defines` on top (RM_MAX_STEPS, RM_OMEGA, ...). What it
reports is the first march and the first normal each pixel computed, and every map() call the library made.
Accuracy tests and the accuracy command compare these arrays with float64 references.

Example:
    >>> from shadertoy_local.measure.probe import probe_march  # doctest: +SKIP
    >>> m = probe_march("scene.glsl", (320, 180), defines={"RM_MAX_STEPS": "64"})  # doctest: +SKIP
    >>> m.hit.mean(), m.steps.max()  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shadertoy_local.frame import FrameState
from shadertoy_local.gl.build import BuildOptions, load
from shadertoy_local.gl.context import headless_context
from shadertoy_local.output.headless import render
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
    color: np.ndarray      # the shader's own image, unclamped

    def nonfinite(self) -> int:
        """Non-finite values in any output (t is nan on a miss by design and is not counted there)."""
        arrays = [np.where(self.hit, self.t, 0.0), self.normal, self.d, self.color]
        return int(sum(np.count_nonzero(~np.isfinite(a)) for a in arrays))


def probe_march(shader: str | os.PathLike[str] | ShaderSource | Project, size: tuple[int, int], *,
                defines: Mapping[str, str] | None = None, state: FrameState | None = None,
                ctx: moderngl.Context | None = None, glsl_version: str = "auto",
                options: BuildOptions | None = None) -> MarchProbe:
    """Render the shader's raw march outputs and its colour at `size` (see the module doc); `options` (instead
    of `glsl_version`) give include dirs, defines under `defines`, time wrap."""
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
        march, normal, st, color = (output(m) for m in ("RM_OUT_MARCH", "RM_OUT_NORMAL", "RM_OUT_STATE", None))
    finally:
        if own_ctx:
            gl.release()
    hit = march[..., 0] >= 0.0
    return MarchProbe(hit=hit, t=np.where(hit, march[..., 0], np.nan), steps=march[..., 1].astype(np.int64),
                      evals=march[..., 2].astype(np.int64), normal=normal, d=st[..., 0],
                      exhausted=(st[..., 1].astype(np.int64) & 1) > 0, inside=(st[..., 1].astype(np.int64) & 2) > 0,
                      closest=st[..., 2], color=color)
