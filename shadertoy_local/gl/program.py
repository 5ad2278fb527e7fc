"""The GL pieces the renderer (multipass.ProjectRenderer, and ImageRenderer over it) is built from: compiling a
pass, setting uniforms, and the output targets a frame is drawn into and read back from.

Nothing here reads a clock, file or keyboard. Readback flips rows so that row 0 of every returned array is the top
row of the image (fragCoord.y = height - 0.5).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from shadertoy_local.errors import RenderError, ShaderCompileError
from shadertoy_local.frame import FrameState
from shadertoy_local.source.assembly import ENTRY_POINTS, AssembledSource
from shadertoy_local.source.diagnostics import explain_host_errors, map_diagnostics, parse_log

if TYPE_CHECKING:
    import moderngl

Target = Literal["rgba8", "rgba32f"]
_DTYPES: dict[str, tuple[str, type]] = {"rgba8": ("f1", np.uint8), "rgba32f": ("f4", np.float32)}
# Shadertoy's audio rate in Hz: iSampleRate, and the rate of the Sound pass (the one place it is written).
SAMPLE_RATE = 44100


def compile_program(ctx: moderngl.Context, source: AssembledSource) -> moderngl.Program:
    """Compile and link a pass; compiler messages become a ShaderCompileError mapped to the user's files."""
    import moderngl

    try:
        return ctx.program(vertex_shader=source.vertex, fragment_shader=source.fragment)
    except moderngl.Error as exc:
        log = str(exc)
        if "vertex_shader" in log.split("\n=", 1)[0]:
            # Our own vertex shader failed: not the user's fault, so show the driver's words unchanged.
            raise ShaderCompileError(f"internal vertex shader failed to compile on this driver:\n{log}",
                                     [], log) from None
        diags = map_diagnostics(parse_log(log), source.line_map)
        diags = explain_host_errors(diags, source.line_map, source.main_path, ENTRY_POINTS[source.kind],
                                    source.kind)
        errors = sum(d.severity == "error" for d in diags)
        summary = f"{source.main_path}: {errors} error{'s' if errors != 1 else ''}, shader not compiled"
        text = "\n".join(d.format() for d in diags) + "\n" + summary
        raise ShaderCompileError(text, diags, log) from None


def size_limit(ctx: moderngl.Context) -> int:
    """The largest width or height a render target may have on this context."""
    info: dict[str, Any] = ctx.info
    viewport = info.get("GL_MAX_VIEWPORT_DIMS", (1 << 30, 1 << 30))
    return int(min(info["GL_MAX_TEXTURE_SIZE"], viewport[0], viewport[1],
                   info.get("GL_MAX_RENDERBUFFER_SIZE", 1 << 30)))


def set_uniform(program: moderngl.Program, name: str, value: Any) -> None:
    """Set a uniform by name if the program uses it (an optimised-out uniform is not an error).

    Arrays (lists) are written as float32 (int32 for int arrays), shortened to the length the driver kept.
    """
    import moderngl

    uniform = program.get(name, None)
    if not isinstance(uniform, moderngl.Uniform):
        return
    if isinstance(value, list):
        count = max(1, min(len(value), getattr(uniform, "array_length", len(value))))
        dtype = "i4" if getattr(uniform, "gl_type", 0) == 0x1404 else "f4"   # GL_INT
        uniform.write(np.asarray(value[:count], dtype=dtype).tobytes())
    else:
        uniform.value = value


def set_frame_uniforms(program: moderngl.Program, state: FrameState,
                       resolution: tuple[float, float, float] | None = None,
                       channel_resolution: list[tuple[float, float, float]] | None = None) -> None:
    """The Shadertoy uniforms of one frame; iResolution defaults to the frame's size."""
    w, h = state.size
    values: dict[str, Any] = {
        "iResolution": resolution or (float(w), float(h), 1.0),
        "iTime": state.time,
        "iChannelTime": [0.0] * 4,  # playback time of video/audio inputs, which this tool has none of
        "iMouse": state.mouse,
        "iDate": state.date,
        "iSampleRate": float(SAMPLE_RATE),
        "iChannelResolution": channel_resolution or [(0.0, 0.0, 0.0)] * 4,
        "iFrame": state.frame,
        "iTimeDelta": state.time_delta,
        "iFrameRate": state.frame_rate,
    }
    for name, value in values.items():
        set_uniform(program, name, value)
    for unit in range(4):
        set_uniform(program, f"iChannel{unit}", unit)


class OutputTargets:
    """The framebuffers a frame's final image is drawn into: one RGBA8 and/or one RGBA32F of the current size."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._targets: dict[tuple[int, int, str], moderngl.Framebuffer] = {}
        self._limit = size_limit(ctx)
        self._unbound = ctx.detect_framebuffer(0)

    def check_size(self, size: tuple[int, int]) -> None:
        if max(size) > self._limit:
            raise RenderError(f"size {size[0]}x{size[1]} is larger than this GL allows "
                              f"({self._limit} pixels per side on {self.ctx.info['GL_RENDERER']})")

    def get(self, size: tuple[int, int], target: str) -> moderngl.Framebuffer:
        import moderngl

        key = (size[0], size[1], target)
        fbo = self._targets.get(key)
        if fbo is None:
            self.check_size(size)
            try:
                tex = self.ctx.texture(size, 4, dtype=_DTYPES[target][0])
                fbo = self.ctx.framebuffer(color_attachments=[tex])
            except moderngl.Error as exc:
                raise RenderError(f"cannot create a {size[0]}x{size[1]} {target} target: {exc}") from None
            # Keep one size per kind: a renderer that follows a resizing window must not pile up targets.
            for old in [k for k in self._targets if k[2] == target]:
                self.release_framebuffer(self._targets.pop(old))
            self._targets[key] = fbo
        return fbo

    def read(self, size: tuple[int, int], target: str = "rgba8") -> np.ndarray:
        """Read back the last frame drawn at `size` into `target`, row 0 on top."""
        fbo = self._targets.get((size[0], size[1], target))
        if fbo is None:
            raise RenderError(f"nothing was drawn at {size[0]}x{size[1]} into {target}")
        dtype_code, np_type = _DTYPES[target]
        data = fbo.read(components=4, dtype=dtype_code, alignment=1)
        return np.frombuffer(data, dtype=np_type).reshape(size[1], size[0], 4)[::-1].copy()

    def unbind(self) -> None:
        """Bind framebuffer 0: moderngl re-binds the framebuffer it last used, which must not be a deleted one."""
        self._unbound.use()

    def release_framebuffer(self, fbo: moderngl.Framebuffer) -> None:
        """Free a framebuffer and its textures."""
        self.unbind()
        for tex in fbo.color_attachments:
            tex.release()
        fbo.release()

    def release(self) -> None:
        for fbo in self._targets.values():
            self.release_framebuffer(fbo)
        self._targets.clear()

