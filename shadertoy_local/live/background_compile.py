"""Compiling a new program off the window's thread, so the window keeps drawing the one it has meanwhile.

What takes the time: on llvmpipe the GLSL compile and link (0.1-0.9 s) and the fragment shader's LLVM code, built
at its first draw (0.3-1.5 s); on NVIDIA the link (6.4 s for examples/gallery.glsl on an H200). moderngl holds
Python's GIL through every call, so a moderngl compile on another thread would stop the window's thread all the
same; and a program linked on a second context is no use to the window's moderngl objects (its vertex arrays
refuse a program of another context, and llvmpipe builds a fragment shader's code once per context anyway).

So the worker compiles, links and draws each pass once on a hidden window whose context shares the window's,
through ctypes (which lets go of the GIL while the driver works). That fills the driver's shader cache (Mesa's and
NVIDIA's are on by default), and the window's own build of the same source then reads it back: a scene's constant
compile after a slider is let go went from 0.6 s of no frames to a build of 40-280 ms (llvmpipe, idle to loaded).
Where the cache is off (MESA_SHADER_CACHE_DISABLE) the window's build compiles as it always did: later, never
wrong.

The window asks BackgroundBuilds two things: `scene_ready(project, reloader)` before it builds a scene it edits
(the live program, or the constants once a slider is let go) and `reload_ready(reloader)` before a saved file's
reload. Each says True once the project's programs were compiled in the background, and otherwise queues them
(the latest request replaces one not yet started; the worker assembles them too) and says False: the window keeps
drawing what it has and asks again (a scene each frame; a reload when the worker wakes it, as the file watcher
does). A scene's live program is compiled ahead while nothing is edited (the `prepared` event says when).
A reload is asked for once per save, so its request is kept: a scene's request never replaces it (the scene asks
again at a later frame), or the saved file would wait for a wake-up that never comes.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from shadertoy_local.errors import ShadertoyLocalError
from shadertoy_local.gl.build import BuildOptions, load
from shadertoy_local.gl.raw import gl_function
from shadertoy_local.project.model import Project

if TYPE_CHECKING:
    from shadertoy_local.live.reload import ProgramReloader

GL_FRAGMENT_SHADER = 0x8B30
GL_VERTEX_SHADER = 0x8B31
GL_COMPUTE_SHADER = 0x91B9
GL_LINK_STATUS = 0x8B82
GL_TEXTURE_2D = 0x0DE1
GL_FRAMEBUFFER = 0x8D40
GL_COLOR_ATTACHMENT0 = 0x8CE0
GL_TRIANGLES = 0x0004
CLOSE_WAIT_S = 0.5   # how long quitting waits for a compile in progress
WARM_SIZE = 6   # pixels per side of the warm-up run: not a power of two, as a window rarely is (llvmpipe builds
                # separate code for images of power-of-two sides)
# The internal format, format and type of each pass kind's first target (gl/renderer._IMAGE_FORMATS): a driver's
# fragment code depends on the format it writes.
_FORMATS = {"rgba8": (0x8058, 0x1908, 0x1401), "rgba32f": (0x8814, 0x1908, 0x1406),
            "rgba16f": (0x881A, 0x1908, 0x1406)}


@dataclass(frozen=True)
class WarmProgram:
    """One program to compile: each stage's GL shader type and source (the text exactly as moderngl hands it to
    the driver: the driver's cache is keyed by it), and the format its target has."""

    stages: tuple[tuple[int, str], ...]
    image_format: str = "rgba8"


def project_programs(project: Project, options: BuildOptions, *, derivatives: bool = False) -> list[WarmProgram]:
    """The programs a build of `project` with `options` compiles: each pass's fragment program, and under the
    compute pipeline the compute shader of each pass that can have one (derivatives: the context has compute
    derivatives in quads, gl/context.compute_derivatives). [] for a project that does not assemble (the build
    reports why); a pass the compile limits refuse is left out (the build refuses it without compiling it)."""
    from shadertoy_local.gl.passes import compute_choice
    from shadertoy_local.gl.renderer import assemble_project, pass_setup
    from shadertoy_local.source.checks import check_compile_limits
    from shadertoy_local.source.compute import compute_text

    try:
        assembled = assemble_project(project, glsl_version=options.glsl_version, include_dirs=options.include_dirs,
                                     defines=options.defines)
    except ShadertoyLocalError:
        return []
    out = []
    for spec, source in assembled:
        try:
            check_compile_limits(source)
        except ShadertoyLocalError:
            continue
        pipeline, image_format, mipmapped = pass_setup(spec, options.pipeline)
        # moderngl strips a program's sources, and not a compute shader's
        out.append(WarmProgram(((GL_VERTEX_SHADER, source.vertex.strip()),
                                (GL_FRAGMENT_SHADER, source.fragment.strip())), image_format))
        if pipeline == "compute":
            reason, quads = compute_choice(source, mipmapped=mipmapped, derivatives=derivatives)
            if not reason:
                text = compute_text(source, image_format=image_format, derivatives=quads)
                out.append(WarmProgram(((GL_COMPUTE_SHADER, text),), image_format))
    return out


class _GL:
    """The ctypes entry points the worker calls (each releases the GIL while the driver works)."""

    def __init__(self) -> None:
        u, i, p = ctypes.c_uint, ctypes.c_int, ctypes.c_void_p
        pu, pi = ctypes.POINTER(ctypes.c_uint), ctypes.POINTER(ctypes.c_int)
        self.create_shader = gl_function("glCreateShader", u, restype=u)
        self.shader_source = gl_function("glShaderSource", u, i, ctypes.POINTER(ctypes.c_char_p), pi)
        self.compile_shader = gl_function("glCompileShader", u)
        self.delete_shader = gl_function("glDeleteShader", u)
        self.create_program = gl_function("glCreateProgram", restype=u)
        self.attach_shader = gl_function("glAttachShader", u, u)
        self.link_program = gl_function("glLinkProgram", u)
        self.get_programiv = gl_function("glGetProgramiv", u, u, pi)
        self.use_program = gl_function("glUseProgram", u)
        self.uniform_location = gl_function("glGetUniformLocation", u, ctypes.c_char_p, restype=i)
        self.uniform3f = gl_function("glUniform3f", i, ctypes.c_float, ctypes.c_float, ctypes.c_float)
        self.delete_program = gl_function("glDeleteProgram", u)
        self.gen_textures = gl_function("glGenTextures", i, pu)
        self.bind_texture = gl_function("glBindTexture", u, u)
        self.tex_image = gl_function("glTexImage2D", u, i, i, i, i, i, u, u, p)
        self.delete_textures = gl_function("glDeleteTextures", i, pu)
        self.gen_framebuffers = gl_function("glGenFramebuffers", i, pu)
        self.bind_framebuffer = gl_function("glBindFramebuffer", u, u)
        self.framebuffer_texture = gl_function("glFramebufferTexture2D", u, u, u, u, i)
        self.delete_framebuffers = gl_function("glDeleteFramebuffers", i, pu)
        self.gen_vertex_arrays = gl_function("glGenVertexArrays", i, pu)
        self.bind_vertex_array = gl_function("glBindVertexArray", u)
        self.delete_vertex_arrays = gl_function("glDeleteVertexArrays", i, pu)
        self.viewport = gl_function("glViewport", i, i, i, i)
        self.draw_arrays = gl_function("glDrawArrays", u, i, i)
        self.finish = gl_function("glFinish")


def _shader(gl: _GL, kind: int, text: str) -> int:
    shader = gl.create_shader(kind)
    source = ctypes.c_char_p(text.encode("utf-8"))
    gl.shader_source(shader, 1, ctypes.byref(source), None)
    gl.compile_shader(shader)
    return int(shader)


def warm(gl: _GL, program: WarmProgram) -> bool:
    """Compile and link one program on the current context and run it once over a few pixels (a draw, or a
    dispatch for a compute shader: llvmpipe builds the code there, for the format it writes); whether it linked.
    Nothing is kept: what stays is the driver's cache entry."""
    from shadertoy_local.gl import raw

    shaders = [_shader(gl, kind, text) for kind, text in program.stages]
    handle = gl.create_program()
    for s in shaders:
        gl.attach_shader(handle, s)
    gl.link_program(handle)
    status = ctypes.c_int(0)
    gl.get_programiv(handle, GL_LINK_STATUS, ctypes.byref(status))
    if status.value:
        internal, fmt, kind = _FORMATS.get(program.image_format, _FORMATS["rgba8"])
        tex, fbo, vao = ctypes.c_uint(0), ctypes.c_uint(0), ctypes.c_uint(0)
        gl.gen_textures(1, ctypes.byref(tex))
        gl.bind_texture(GL_TEXTURE_2D, tex)
        gl.tex_image(GL_TEXTURE_2D, 0, internal, WARM_SIZE, WARM_SIZE, 0, fmt, kind, None)
        gl.use_program(handle)
        # The first frame at WARM_SIZE as the window would draw it (the other uniforms are 0, as in frame 0):
        # a size of 0 would make uv NaN, which a march loop may never leave.
        gl.uniform3f(gl.uniform_location(handle, b"iResolution"), float(WARM_SIZE), float(WARM_SIZE), 1.0)
        if program.stages[0][0] == GL_COMPUTE_SHADER:
            raw.bind_image(0, tex.value, program.image_format)
            raw.dispatch_compute(handle, 1, 1)
        else:
            gl.gen_framebuffers(1, ctypes.byref(fbo))
            gl.bind_framebuffer(GL_FRAMEBUFFER, fbo)
            gl.framebuffer_texture(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0)
            gl.gen_vertex_arrays(1, ctypes.byref(vao))
            gl.bind_vertex_array(vao)
            gl.viewport(0, 0, WARM_SIZE, WARM_SIZE)
            gl.draw_arrays(GL_TRIANGLES, 0, 3)
        gl.finish()
        gl.use_program(0)
        gl.bind_vertex_array(0)
        gl.bind_framebuffer(GL_FRAMEBUFFER, 0)
        gl.delete_framebuffers(1, ctypes.byref(fbo))   # 0 (none made) is ignored
        gl.delete_vertex_arrays(1, ctypes.byref(vao))
        gl.delete_textures(1, ctypes.byref(tex))
    gl.delete_program(handle)
    for s in shaders:
        gl.delete_shader(s)
    gl.finish()
    return bool(status.value)


class BackgroundCompiler:
    """A worker thread with a hidden glfw window sharing the window's context; it compiles requests one at a
    time. Made and closed on the window's thread (glfw creates and destroys windows there only)."""

    def __init__(self, glfw: Any, window: Any, on_done: Callable[[str], None] = lambda key: None) -> None:
        from shadertoy_local.gl.context import shared_hidden_window

        self.glfw, self._window = glfw, window
        self._hidden = shared_hidden_window(glfw, window)
        self.available = self._hidden is not None
        self.on_done = on_done
        self._lock = threading.Condition()
        self._pending: tuple[str, Callable[[], Sequence[WarmProgram]], bool] | None = None   # (key, programs, keep)
        self._running: str | None = None
        self._done: set[str] = set()
        self._closing = False
        self._thread: threading.Thread | None = None
        self.last_ms = 0.0   # how long the last request took here

    def ready(self, key: str, programs: Callable[[], Sequence[WarmProgram]], *, keep: bool = False) -> bool:
        """Whether the request `key` was compiled here; queues it when it was not (`programs` is called on the
        worker: assembling a big shader takes 0.1 s of Python, which the window's thread is spared), in place of
        the request not yet started, unless that one was queued with `keep` and this one is not (it is then not
        queued: ask again later). Without a hidden context (glfw refused one) everything is ready: the window
        compiles as before."""
        if not self.available:
            return True
        with self._lock:
            if key in self._done:
                return True
            pending = self._pending
            replaceable = pending is None or keep or not pending[2]
            if key != self._running and (pending is None or pending[0] != key) and replaceable:
                self._pending = (key, programs, keep)
                self._lock.notify()
            if self._thread is None:
                self._thread = threading.Thread(target=self._work, name="shadertoy-local compiler", daemon=True)
                self._thread.start()
        return False

    def _work(self) -> None:
        import time

        self.glfw.make_context_current(self._hidden)
        gl = _GL()
        while True:
            with self._lock:
                while self._pending is None and not self._closing:
                    self._lock.wait()
                if self._closing:
                    break
                assert self._pending is not None
                (key, programs, _), self._pending = self._pending, None
                self._running = key
            started = time.perf_counter()
            try:
                for program in programs():
                    warm(gl, program)
            except Exception as exc:   # never a request left undone: the window's own build reports what is wrong
                import sys

                print(f"shadertoy-local: background compile failed ({type(exc).__name__}: {exc}); the window "
                      "compiles it itself", file=sys.stderr)
            with self._lock:
                self.last_ms = (time.perf_counter() - started) * 1e3
                self._running = None
                self._done = {key} | (self._done if len(self._done) < 16 else set())   # a few, not every edit
            self.on_done(key)
        self.glfw.make_context_current(None)

    def close(self) -> None:
        """Stop the worker and destroy the hidden window. A compile cannot be interrupted, and the contexts must
        outlive it (glfw.terminate under a compile crashes the driver): a worker still compiling after
        CLOSE_WAIT_S hides the window, so that it goes at once, and the process ends when the compile does."""
        with self._lock:
            self._closing = True
            self._lock.notify()
        if self._thread is not None:
            self._thread.join(CLOSE_WAIT_S)
            if self._thread.is_alive():
                self.glfw.hide_window(self._window)
                self._thread.join()
        if self._hidden:
            self.glfw.destroy_window(self._hidden)
            self._hidden = None


class BackgroundBuilds:
    """What the window asks before it builds: whether the project's programs were compiled in the background."""

    def __init__(self, win: Any) -> None:
        """win: the LiveWindow, its GL context made (its build options, and its file watcher's wake-up, called
        from the worker when a saved file's programs are ready, to look at the file again)."""
        from shadertoy_local.gl.context import compute_derivatives

        self.options: BuildOptions = win.build
        self.derivatives = self.options.pipeline == "compute" and compute_derivatives(win.ctx)
        self.wake_reload: Callable[[], None] = win._on_files_changed
        self.compiler = BackgroundCompiler(win.glfw, win.window, on_done=self._done)
        self._reload_key: str | None = None
        self._live_ahead: Any = None   # the live_signature of the live program compiled ahead
        # What the window waits for (the panel says "compiling"): a saved file's programs, a scene edit's compile;
        # not the live program compiled ahead, which nobody asked for yet.
        self._reload_waiting = self._scene_waiting = False
        if not self.compiler.available:
            win.messages.say("note: no second OpenGL context for compiling in the background (the driver "
                             "refused one): a reload stops the window while it compiles")

    def _ready(self, key: str, project: Project, *, keep: bool = False) -> bool:
        options, derivatives = self.options, self.derivatives
        return self.compiler.ready(key, lambda: project_programs(project, options, derivatives=derivatives),
                                   keep=keep)

    def scene_ready(self, project: Project, reloader: ProgramReloader) -> bool:
        """Whether the scene's program (built in memory) can be built now without a stall."""
        return self._ready(reloader.content_key(project), project)

    @property
    def waiting(self) -> bool:
        """Whether the window waits for a compile here (the program on screen draws on meanwhile)."""
        return self._reload_waiting or self._scene_waiting

    def reload_ready(self, reloader: ProgramReloader) -> bool:
        """Whether the reloader's next load() can run now: nothing new to build, or it was compiled here."""
        self._reload_waiting = False
        try:
            project = load(reloader.path, reloader.options)
        except ShadertoyLocalError:
            return True   # the load reports it
        if not reloader.would_build(project):
            return True
        # The key is set before the request is queued: the worker may finish it before ready() returns.
        self._reload_key = reloader.content_key(project)
        ready = self._ready(self._reload_key, project, keep=True)
        self._reload_waiting = not ready
        return ready

    def update_scene(self, win: Any, req: Any) -> None:
        """After a frame of a scene file (win: the LiveWindow; req: the frame's PanelRequests or None): compile the
        scene as constants or live (values as uniforms), as its SceneSession asks, once that compile is ready."""
        from shadertoy_local.project.loaders import project_from_scene
        from shadertoy_local.scene.glsl import live_signature

        self._scene_waiting = False
        session = win.session
        camera_moving = session.camera is not None and session.camera.moving
        editing = camera_moving or (req is not None and req.editing)
        wanted = session.wanted(editing, req is not None and req.edit_done)
        scene = session.scene
        if scene is None:
            return
        if wanted is None:
            if session.mode == "constant" and live_signature(scene) != self._live_ahead:
                # Nothing edited: compile the live program ahead, so that a drag shows it from its start.
                if self.scene_ready(project_from_scene(scene, win.path, live=True), win.reloader):
                    self._live_ahead = live_signature(scene)
                    win.events.emit("prepared", file=str(win.path), mode="live",
                                    background_ms=round(self.compiler.last_ms, 2))
            return
        if wanted == "live" and session.live_signature == live_signature(scene):
            session.shown("live", session.live_signature)   # the live program on screen shows it
            return
        project = project_from_scene(scene, win.path, live=wanted == "live")
        if not self.scene_ready(project, win.reloader):   # compiling in the background: what is on screen draws on
            self._scene_waiting = True
            return
        result = win.reloader.show(project)
        if result.kind == "reloaded":
            session.shown(wanted, live_signature(scene) if wanted == "live" else None)
            win.diagnostics = []
            win.events.emit("compiled", file=str(win.path), mode=wanted, ms=round(result.ms, 2),
                            background_ms=round(self.compiler.last_ms, 2))
        else:
            session.shown("constant")  # nothing better to show: the last good program stays
            win._apply(result)
        win._want_redraw()

    def _done(self, key: str) -> None:
        if key == self._reload_key:
            self.wake_reload()
        else:
            self.compiler.glfw.post_empty_event()   # a scene waits for it: the next frame builds it

    def close(self) -> None:
        self.compiler.close()
