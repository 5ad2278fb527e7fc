"""The one place that creates OpenGL contexts (headless through EGL here; the window's comes from glfw).

It says which it chose and why (`ContextInfo.reason`), and a failure lists what was tried and what to install.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from shadertoy_local.errors import ContextError

if TYPE_CHECKING:
    import moderngl

_INSTALL_HINT = (
    "install EGL and Mesa's drivers (Debian/Ubuntu: sudo apt-get install libegl1 libegl-mesa0 "
    "libgl1-mesa-dri), or on an NVIDIA machine the driver's EGL vendor file "
    "(__EGL_VENDOR_LIBRARY_FILENAMES=.../10_nvidia.json)"
)


def headless_context() -> moderngl.Context:
    """An OpenGL 3.3+ core context with no window, through EGL.

    Example:
        >>> ctx = headless_context()
        >>> ctx.version_code >= 330
        True
    """
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - a broken install
        raise ContextError(f"cannot import moderngl ({exc}): pip install moderngl") from None
    try:
        # moderngl's stubs type **settings as one dict; backend is a keyword setting.
        return moderngl.create_standalone_context(backend="egl", require=330)  # type: ignore[arg-type]
    except Exception as exc:  # glcontext raises plain Exceptions with the loader's words
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise ContextError(
            f"no headless OpenGL 3.3 context: tried EGL through moderngl (backend='egl') and it failed: "
            f"{detail}; {_INSTALL_HINT}"
        ) from None


def supports_es3(ctx: moderngl.Context) -> bool:
    """Whether `#version 300 es` compiles here: desktop GL 4.3+ or GL_ARB_ES3_compatibility."""
    return ctx.version_code >= 430 or "GL_ARB_ES3_compatibility" in ctx.extensions


def auto_glsl_version(ctx: moderngl.Context) -> tuple[str, str]:
    """The GLSL version 'auto' picks and why: WebGL2's 300 es where possible, else 330 core."""
    if supports_es3(ctx):
        why = "GL 4.3+" if ctx.version_code >= 430 else "GL_ARB_ES3_compatibility"
        return "300es", f"#version 300 es ({why}: WebGL2's rules, as on shadertoy.com)"
    return "330", "#version 330 core (this context has no OpenGL ES 3.0 compatibility)"


def choose_glsl_version(ctx: moderngl.Context, requested: str = "auto") -> str:
    """Resolve 'auto' | '300es' | '330' against what the context supports."""
    if requested == "auto":
        return auto_glsl_version(ctx)[0]
    if requested == "300es" and not supports_es3(ctx):
        raise ContextError(
            "--glsl-version 300es: this OpenGL context cannot compile GLSL ES 3.00 "
            f"({ctx.info['GL_RENDERER']}, GL {ctx.version_code}); use --glsl-version 330 or auto"
        )
    if requested not in ("300es", "330"):
        raise ContextError(f"unknown GLSL version {requested!r}: expected auto, 300es or 330")
    return requested


@dataclass(frozen=True)
class ContextInfo:
    """What a context is and can do, for `shadertoy-local info` and for benchmark records."""

    backend: str
    vendor: str
    renderer: str
    version: str
    version_code: int
    glsl_auto: str
    glsl_reason: str
    es3_compatibility: bool
    float64: bool
    timer_query: bool
    max_texture_size: int
    max_viewport: tuple[int, int]
    max_samples: int

    def lines(self) -> list[str]:
        """Human-readable `key: value` lines."""
        yes = {True: "yes", False: "no"}
        return [
            f"backend: {self.backend}",
            f"vendor: {self.vendor}",
            f"renderer: {self.renderer}",
            f"version: {self.version}",
            f"GLSL (auto): {self.glsl_reason}",
            f"ES3 compatibility: {yes[self.es3_compatibility]}",
            f"float64 (GL_ARB_gpu_shader_fp64): {yes[self.float64]}",
            f"timer queries: {yes[self.timer_query]}",
            f"max texture size: {self.max_texture_size}",
            f"max viewport: {self.max_viewport[0]}x{self.max_viewport[1]}",
            f"max samples: {self.max_samples}",
        ]


def describe(ctx: moderngl.Context, backend: str = "EGL (headless)") -> ContextInfo:
    """Collect a ContextInfo from a live context."""
    info: dict[str, Any] = ctx.info
    glsl, why = auto_glsl_version(ctx)
    viewport = info.get("GL_MAX_VIEWPORT_DIMS", (0, 0))
    return ContextInfo(
        backend=backend,
        vendor=str(info["GL_VENDOR"]),
        renderer=str(info["GL_RENDERER"]),
        version=str(info["GL_VERSION"]),
        version_code=ctx.version_code,
        glsl_auto=glsl,
        glsl_reason=why,
        es3_compatibility=supports_es3(ctx),
        float64=ctx.version_code >= 400 or "GL_ARB_gpu_shader_fp64" in ctx.extensions,
        timer_query=ctx.version_code >= 330 or "GL_ARB_timer_query" in ctx.extensions,
        max_texture_size=int(info["GL_MAX_TEXTURE_SIZE"]),
        max_viewport=(int(viewport[0]), int(viewport[1])),
        max_samples=int(info.get("GL_MAX_SAMPLES", 0)),
    )



def window_context(title: str, size: tuple[int, int], *, vsync: bool = True) -> tuple[Any, moderngl.Context]:
    """A resizable glfw window with an OpenGL 3.3 core context made current; returns (window, ctx).

    The caller owns the window: glfw.terminate() ends it.
    """
    try:
        import glfw
        import moderngl
    except ImportError as exc:  # pragma: no cover - a broken install
        raise ContextError(f"cannot import glfw/moderngl ({exc}): pip install glfw moderngl") from None
    errors: list[str] = []
    glfw.set_error_callback(lambda code, text: errors.append(text.decode() if isinstance(text, bytes) else text))
    if not glfw.init():
        detail = "; ".join(errors) or "no reason given"
        raise ContextError(
            f"cannot open a window: glfw could not initialise ({detail}). A window needs a display: set DISPLAY, "
            "or run under Xvfb (xvfb-run shadertoy-local run ...); for images without a window use "
            "`shadertoy-local render`")
    glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
    glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
    glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
    glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
    glfw.window_hint(glfw.RESIZABLE, True)
    glfw.window_hint(glfw.SCALE_TO_MONITOR, True)  # HiDPI: ask for a framebuffer in device pixels
    window = glfw.create_window(size[0], size[1], title, None, None)
    if not window:
        detail = "; ".join(errors) or "no reason given"
        glfw.terminate()
        raise ContextError(f"cannot create an OpenGL 3.3 core window ({detail}); update the GPU driver or Mesa "
                           "(Debian/Ubuntu: libgl1-mesa-dri)")
    glfw.make_context_current(window)
    glfw.swap_interval(1 if vsync else 0)
    try:
        ctx = moderngl.create_context(require=330)
    except Exception as exc:
        glfw.terminate()
        raise ContextError(f"the window's OpenGL context is unusable: {exc}") from None
    return window, ctx
