"""`shadertoy-local run`: the live-coding window (glfw), one more driver of the renderer.

The loop: apply a pending reload (compiled off the loop first: live/background_compile.py), take the next
frame's time from the Clock and its input from MouseState/KeyboardState, draw into the renderer's RGBA8 target,
copy it to the window, swap.
While paused or iconified it waits for events instead of spinning. While paused, input is collected but no frame
is drawn until a step or resume (as on the site); reloads, resizes, exposes and seeks redraw the current frame.

The tool's own keys all need Ctrl, so that shaders reading the keyboard keep every plain key (letters, arrows,
space, escape, F-keys); CONTROLS below lists them (docs/controls.md the same; a start prints only KEYS_HINT). A
key pressed with Ctrl that is one of these bindings does not reach the shader's keyboard state; every other key does.

The panel (live/panel.py, drawn by live/imgui_gl.py when imgui-bundle is installed) is shown by default for scene
files and for shaders with `#iUniform` controls. Mouse presses that land on it, and keys while one of its text
fields has the focus, go to the panel only; all others reach the shader as before. For scene files the camera is
flown (live/camera.py: left drag orbits, the course's WASD/QE and arrow keys fly) and edits go through a
SceneSession (live/scene_session.py): values as uniforms while a control is dragged, constants once it is let go.
The panel's input is routed in live/input_routing.py (each event as it comes); undo, the question on quit and
`#iUniform` write-back are live/edit_history.py's.

The window's shell (live/shell.py) runs the loop, the signals, the file watcher, the Ctrl+key table, screenshots,
recordings and events, and says how window coordinates relate to pixels (HiDPI, `pixel_scale`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from shadertoy_local.environment import read_environment
from shadertoy_local.errors import ShadertoyLocalError
from shadertoy_local.frame import Clock, FrameState, Tick, idate_now
from shadertoy_local.gl import raw as glraw
from shadertoy_local.input import GLFW_TO_KEYCODE, KeyboardState, MouseState
from shadertoy_local.live.background_compile import BackgroundBuilds
from shadertoy_local.live.edit_history import PanelEdits
from shadertoy_local.live.events import diagnostics_json
from shadertoy_local.live.frame_rate import FrameRate
from shadertoy_local.live.input_routing import PanelInput
from shadertoy_local.live.overlay import ErrorOverlay
from shadertoy_local.live.recorder import WindowRecording
from shadertoy_local.live.reload import ProgramReloader, ReloadResult
from shadertoy_local.live.resolution import Resolution
from shadertoy_local.live.run_options import RunOptions, first_scene, scene_folder
from shadertoy_local.live.session_record import SessionRecorder
from shadertoy_local.live.shell import WindowShell, native_window_id
from shadertoy_local.project.loaders import is_scene_file
from shadertoy_local.source.diagnostics import Diagnostic

if TYPE_CHECKING:
    from shadertoy_local.live.panel import PanelRequests, PanelView
    from shadertoy_local.live.scene_session import SceneSession

CONTROLS = """\
controls (Ctrl + key, so that shaders keep every plain key):
  Ctrl+P  pause / resume        Ctrl+R  reset (iTime 0, iFrame 0)
  Ctrl+.  step one frame        Ctrl+Left / Ctrl+Right  seek -1 s / +1 s
  Ctrl+S  screenshot (PNG)      Ctrl+F  fullscreen on/off
  Ctrl+G  panel on/off          Ctrl+Q  quit (or close the window)
  Ctrl+E  error overlay on/off
  Ctrl+M  start / stop recording a video in real time (its time follows iTime)
  Ctrl+Z  undo a panel edit     Ctrl+Y / Ctrl+Shift+Z  redo it
  Ctrl+H  resolution 1 -> 1/2 -> 1/4 of the window (iResolution: the drawn size)
mouse: left button drives iMouse as on shadertoy.com
scene files: left drag orbits the camera; W/S A/D Q/E move the eye, arrows and Z/X the target"""
# What each start prints of CONTROLS: one line (the full list is `run --help` and docs/controls.md).
KEYS_HINT = "keys: Ctrl+G panel, Ctrl+P pause, Ctrl+Q quit; all of them: shadertoy-local run --help"

TITLE_INTERVAL_S = 0.5
PANEL_CHOICES = ("auto", "on", "off")   # RunOptions.panel
CAMERA_KEYS = ("W", "A", "S", "D", "Q", "E", "Z", "X", "LEFT", "RIGHT", "UP", "DOWN")


def _scalar(value: Any, pick: Any) -> float | None:
    """A control's limit for one slider: a vector's limits are shared by its components (the widest)."""
    if value is None:
        return None
    return float(pick(value)) if isinstance(value, tuple) else float(value)


class LiveWindow(WindowShell):
    """A window that shows a shader and reloads it on every save."""

    def __init__(self, options: RunOptions, *, out: TextIO | None = None, err: TextIO | None = None) -> None:
        self.options = options
        scale = options.pixel_scale if options.pixel_scale is not None else read_environment().pixel_scale
        super().__init__("shadertoy-local run", events=options.events, out=out or sys.stdout, err=err or sys.stderr,
                         screenshot_dir=options.screenshot_dir, fps=options.fps, quit_after=options.quit_after,
                         force_polling=options.force_polling, frame_timeout=options.frame_timeout, pixel_scale=scale)
        self.clock = Clock()
        self.recording = WindowRecording(options.screenshot_dir, self.clock, self._say, self.events.emit)
        self.mouse = MouseState()
        self.keyboard = KeyboardState()
        self.resolution = Resolution(options.scale, options.target_fps)
        self._redraw = True
        self._iconified = False
        self._gpu_timer: Any = None    # gl/raw.TimerRing: the title's GPU ms, 64-bit
        self._gpu_ms = 0.0
        self.rate = FrameRate(TITLE_INTERVAL_S)   # the title's and the panel's fps, one measurement
        self._last_size = options.size
        self.scenes = scene_folder(options.shader)
        self.path = first_scene(self.scenes) if self.scenes else options.shader   # the project shown now
        self.name = self.path.name
        self.layer: Any = None          # live/imgui_gl.ImGuiLayer when the panel can be shown
        self.panel: Any = None          # live/panel.Panel
        self.panel_shown = False
        self.panel_missing: str | None = None
        self.input = PanelInput(self)
        self.edits = PanelEdits(self)
        self.session: SceneSession | None = None
        self.control_values: dict[str, Any] = {}   # #iUniform values set in the panel
        self._control_kinds: dict[str, str] = {}   # each control's kind when its value was set
        self.diagnostics: list[Diagnostic] = []
        self.message = ""
        self._draw_ms = 0.0   # the last frame's (the panel's graph)
        self._camera_dragging = False
        self._step_wanted = False
        self._panel_toggled = False   # Ctrl+G decided whether the panel shows
        self._shapes: list[str] = []
        self._scene_view: tuple[Any, list[Any], dict[str, Any]] | None = None   # (scene, fields, values)

    # ---- setup (the shell's hooks) --------------------------------------------------------------------------
    def run(self) -> int:
        if self.options.panel != "off":
            from shadertoy_local.live.imgui_gl import panel_available

            self.panel_missing = panel_available()  # imports imgui-bundle (imgui_gl imports glfw first: one libglfw)
        return self._run_window(f"{self.name} - shadertoy-local", self.options.size, vsync=self.options.vsync)

    def _setup(self) -> None:
        self.build = self.options.build.for_context(self.ctx)
        self.reloader = ProgramReloader(self.ctx, self.path, options=self.build, keyboard=self.keyboard)
        self._gpu_timer = glraw.TimerRing()
        self.session_record = None if self.options.session_record is None else \
            SessionRecorder(self.options.session_record, self.path, self.build, self.ctx.info["GL_RENDERER"], self._say)
        self.overlay = ErrorOverlay(self.ctx, self.events)   # the errors in the picture, the red border
        glfw, w = self.glfw, self.window
        self.background = BackgroundBuilds(self)   # after the context, before the first load
        glfw.set_key_callback(w, self._on_key)
        glfw.set_mouse_button_callback(w, self._on_mouse_button)
        glfw.set_cursor_pos_callback(w, self._on_cursor)
        glfw.set_framebuffer_size_callback(w, self._on_framebuffer_size)
        glfw.set_window_iconify_callback(w, self._on_iconify)
        glfw.set_window_refresh_callback(w, lambda _w: self._want_redraw())
        glfw.set_scroll_callback(w, lambda _w, dx, dy: self.input.scroll(dx, dy))   # the panel's only
        glfw.set_char_callback(w, lambda _w, c: self.input.char(c))
        glfw.set_window_focus_callback(w, self._on_focus)
        glfw.set_window_close_callback(w, lambda _w: self.edits.request_quit())
        glfw.set_cursor_enter_callback(w, lambda _w, entered: self.input.left() if not entered else None)
        self._start_panel()

    def _begin(self) -> None:
        fb = self.glfw.get_framebuffer_size(self.window)
        glsl_version = self.build.glsl_version
        self.messages.say(f"shadertoy-local run: {self.path} ({fb[0]}x{fb[1]}, GLSL {glsl_version}, "
                          f"{self.ctx.info['GL_RENDERER']}; watching files: {self.watcher.mode})\n{KEYS_HINT}")
        if self.panel_missing and self.options.panel != "off":
            self.messages.say(f"no panel: {self.panel_missing}")
        self.events.emit("start", file=str(self.path), width=fb[0], height=fb[1],
                         renderer=self.ctx.info["GL_RENDERER"], glsl_version=glsl_version,
                         watcher=self.watcher.mode, window_id=native_window_id(self.glfw, self.window),
                         panel=self.layer is not None, scenes=[str(p) for p in self.scenes])
        self._open(self.path)

    def _cleanup(self) -> None:
        self.recording.stop()
        if self.session_record is not None and (said := self.session_record.close()):
            self._say(said)
        self.background.close()
        self.reloader.release()
        self.overlay.release()
        if self.layer is not None:
            self.layer.release()

    def _start_panel(self) -> None:
        """The ImGui layer and panel, when imgui-bundle imports and the panel is wanted."""
        if self.panel_missing is not None or self.options.panel == "off":
            return
        from shadertoy_local.live.imgui_gl import ImGuiLayer
        from shadertoy_local.live.panel import Panel

        self.layer = ImGuiLayer(self.ctx)
        self.panel = Panel(self.layer.imgui, font_size=self.layer.font_size)

    def _open(self, path: Path) -> None:
        """Show the project at path (at start, or a scene picked from the folder's list)."""
        from shadertoy_local.live.scene_session import SceneSession

        if path != self.reloader.path:
            self.reloader.release()
            self.reloader = ProgramReloader(self.ctx, path, options=self.build, keyboard=self.keyboard)
        self.path, self.name = path, path.name
        self.session = SceneSession(path) if path.suffix.lower() in (".toml", ".json") and is_scene_file(path) \
            else None
        self.diagnostics, self.message = [], ""
        self._panel_toggled = False
        self.edits.opened()
        if self.layer is not None:
            self.panel_shown = self.options.panel == "on" or self.session is not None or bool(self.scenes)
        self._apply(self.reloader.load())
        self.watcher.set_files(self.reloader.dependencies)
        self._set_title()

    def _auto_panel(self) -> None:
        """--panel auto: show the panel once the program has controls, or when it failed before any good load
        (its diagnostics are there), unless Ctrl+G has decided."""
        if self.layer is None or self.options.panel != "auto" or self._panel_toggled or self.panel_shown:
            return
        renderer = self.reloader.renderer
        if (renderer is not None and renderer.controls) or (renderer is None and self.reloader.failed):
            self.panel_shown = True

    # ---- callbacks (main thread, from poll/wait_events) -------------------------------------------------------
    def _want_redraw(self) -> None:
        self._redraw = True

    def _on_mouse_button(self, window: Any, button: int, action: int, mods: int) -> None:
        glfw = self.glfw
        pressed = action == glfw.PRESS
        if self.panel_shown and self.input.mouse_button(button, pressed):
            return
        if button != glfw.MOUSE_BUTTON_LEFT:
            return
        camera = self.session.camera if self.session is not None else None
        if camera is not None:  # scene files ignore iMouse: a left drag orbits the camera
            if pressed:
                camera.drag_start(*self._cursor_pos())
                self._camera_dragging = True
            else:
                camera.drag_end()
                self._camera_dragging = False
            return
        if pressed:
            self.mouse.press(*self._fb_pixels(*self._cursor_pos()))
        elif action == glfw.RELEASE:
            self.mouse.release()

    def _on_cursor(self, window: Any, x: float, y: float) -> None:
        x, y = self._cursor(x, y)
        if self.panel_shown:
            self.input.cursor(x, y)
        if self._camera_dragging and self.session is not None and self.session.camera is not None:
            w, h = self._window_size()
            if self.session.camera.drag_to(x, y, w, h):
                self.session.camera_moved()
                self._want_redraw()
        elif self.mouse.down:
            self.mouse.move(*self._fb_pixels(x, y))

    def _on_focus(self, window: Any, focused: int) -> None:
        if self.layer is not None:
            self.layer.focus(bool(focused))
        if not focused and self.session is not None and self.session.camera is not None:
            self.session.camera.release_all()  # a key released in another window never comes back here

    def _on_framebuffer_size(self, window: Any, width: int, height: int) -> None:
        if width > 0 and height > 0:
            self.events.emit("resized", width=width, height=height)
            self._want_redraw()

    def _on_iconify(self, window: Any, iconified: int) -> None:
        self._iconified = bool(iconified)
        self._want_redraw()

    def _on_key(self, window: Any, key: int, scancode: int, action: int, mods: int) -> None:
        glfw = self.glfw
        if action == glfw.PRESS and mods & glfw.MOD_CONTROL and self._binding(key):
            return
        if self.panel_shown and self.input.key(key, action != glfw.RELEASE, mods):  # typing into a panel field
            return
        camera = self.session.camera if self.session is not None else None
        if camera is not None and action != glfw.REPEAT:  # scene files: the keys fly the camera
            name = self._camera_key_name(key)
            if name is not None and camera.key(name, action == glfw.PRESS, time.perf_counter()):
                self._want_redraw()
                return
        code = GLFW_TO_KEYCODE.get(key)
        if code is None:
            return
        if action == glfw.PRESS:
            self.keyboard.press(code)
        elif action == glfw.RELEASE:
            self.keyboard.release(code)
        # auto-repeat (glfw.REPEAT) changes nothing, as on the site

    def _camera_key_name(self, key: int) -> str | None:
        glfw = self.glfw
        for name in CAMERA_KEYS:
            if key == getattr(glfw, f"KEY_{name}"):
                return name
        return None

    def _key_bindings(self) -> dict[int, Callable[[], object]]:
        """The tool's Ctrl+key table; each binding but the step redraws the frame after it."""
        glfw, clock = self.glfw, self.clock
        table: dict[int, Callable[[], object]] = {
            glfw.KEY_P: self._toggle_pause, glfw.KEY_R: self._reset, glfw.KEY_LEFT: lambda: clock.seek(-1.0),
            glfw.KEY_RIGHT: lambda: clock.seek(1.0), glfw.KEY_S: self._screenshot, glfw.KEY_F: self._toggle_fullscreen,
            glfw.KEY_G: self._toggle_panel, glfw.KEY_Q: self.edits.request_quit, glfw.KEY_Z: self.edits.undo_or_redo,
            glfw.KEY_Y: self.edits.redo, glfw.KEY_H: lambda: self._say(self.resolution.cycle())}
        table[glfw.KEY_E] = lambda: self.messages.say(self.overlay.toggle())
        table[glfw.KEY_M] = lambda: self.recording.toggle(self.reloader.renderer, self._last_size, self.path,
                                                          self.options.build, self.control_values, self.session)
        bindings: dict[int, Callable[[], object]] = {key: self._then_redraw(action) for key, action in table.items()}
        bindings[glfw.KEY_PERIOD] = self._step
        return bindings

    def _then_redraw(self, action: Callable[[], object]) -> Callable[[], None]:
        def bound() -> None:   # the action, then the frame drawn again (paused too)
            action()
            self._want_redraw()
        return bound

    # ---- actions --------------------------------------------------------------------------------------------
    def _toggle_pause(self) -> None:
        clock = self.clock
        if clock.paused:
            clock.resume()
            self.rate.restart()  # measure fps afresh: the pause is no frame time
            self.messages.say("resumed")
        else:
            clock.pause()
            shown = clock.last  # the frame on screen (clock.frame is the next one), what Ctrl+S writes
            time_shown, frame_shown = (shown.time, shown.frame) if shown else (clock.time, clock.frame)
            self.messages.say(f"paused at iTime {time_shown:.3f}, iFrame {frame_shown}")
        self._set_title()

    def _reset(self) -> None:
        self.clock.reset()
        self.messages.say("reset: iTime 0, iFrame 0")

    def _step(self) -> None:
        self.clock.pause()
        self._render(self.clock.step())

    def _toggle_panel(self) -> None:
        if self.layer is None:
            self.messages.say(f"no panel: {self.panel_missing or 'turned off with --panel off'}")
        else:
            self.panel_shown = not self.panel_shown
            self._panel_toggled = True
            self.input.has_mouse = False

    def _screenshot(self) -> None:
        from shadertoy_local.errors import RenderError

        renderer = self.reloader.renderer
        tick = self.clock.last
        if renderer is None or tick is None:
            self.messages.say("screenshot: nothing drawn yet")
            return
        try:
            image = renderer.read(self._last_size, "rgba8")  # exactly the frame on screen
        except RenderError as exc:
            self.messages.say(f"screenshot: {exc}")
            return
        self._save_screenshot(image, f"{self.options.shader.stem}_{tick.frame:05d}", frame=tick.frame)

    def _apply(self, result: ReloadResult) -> None:
        """Report a reload result; swap state that depends on it."""
        file = str(self.reloader.main_file())  # a folder's shadertoy.toml, the file an editor has open
        if result.kind == "reloaded":
            if self.options.reset_on_reload:
                self.clock.reset()
            self.messages.clear()
            for warning in result.warnings:
                self.messages.say(f"warning: {warning}")
            self.messages.say(f"reloaded {file} in {result.ms:.0f} ms")
            self.events.emit("reloaded", file=file, ms=round(result.ms, 2))
            self.diagnostics, self.message = [], f"reloaded {Path(file).name} in {result.ms:.0f} ms"
            self._keep_control_values()
            if self.session is not None:
                dropped = self.session.load_from_file()
                if dropped:
                    self._say(dropped)
        elif result.kind == "error":
            self.messages.say(result.message)
            self.events.emit("error", file=file, diagnostics=diagnostics_json(result.diagnostics))
            self.diagnostics, self.message = list(result.diagnostics), result.message.splitlines()[0]
        elif result.kind == "unreadable":
            self.messages.say(f"warning: {result.message}")
            self.events.emit("warning", file=file, message=result.message)
            self.message = result.message
        self._auto_panel()
        self._want_redraw()

    def _keep_control_values(self) -> None:
        """After a reload: keep the panel's #iUniform values whose control is still there with the same kind."""
        renderer = self.reloader.renderer
        kinds = {c.name: c.kind for c in renderer.controls} if renderer is not None else {}
        self.control_values = {name: v for name, v in self.control_values.items()
                               if kinds.get(name) is not None and kinds.get(name) == self._control_kinds.get(name)}
        self._control_kinds = kinds

    def _say(self, text: str) -> None:
        """A message for the terminal, the events and the panel."""
        self.message = text
        super()._say(text)

    # ---- the loop (the shell's hooks) -----------------------------------------------------------------------
    def _files_saved(self) -> None:
        if not self.background.reload_ready(self.reloader):   # compiling off this thread: the old program draws on
            self.events.emit("compiling", file=str(self.path))
            return
        self._apply(self.reloader.load())
        self.watcher.set_files(self.reloader.dependencies)

    def _frame(self) -> bool:
        session = self.session
        if session is not None and (session.pending or (session.camera is not None and session.camera.moving)):
            self._redraw = True   # paused too: the camera flies, and an edit's constant compile comes due
        if self._step_wanted:   # the panel's step button
            self._step_wanted = False
            tick = self.clock.step()
        elif self._iconified or (self.clock.paused and not self._redraw):
            self.glfw.wait_events_timeout(0.1)  # no busy loop; the timeout lets a stop signal through
            return False
        else:
            tick = self.clock.redraw() if self.clock.paused else self.clock.advance()
        self._redraw = False
        try:
            self._render(tick)
        except ShadertoyLocalError as exc:  # e.g. a fullscreen size the GL cannot render
            self.messages.say_once(type(exc).__name__, f"error: {exc}")
            self.glfw.wait_events_timeout(0.1)
        return True

    def _frame_state(self, tick: Tick, size: tuple[int, int]) -> FrameState:
        """The frame at the drawn size (live/resolution.py) of a window of `size` pixels."""
        return FrameState(size=self.resolution.drawn_size(size), time=tick.time, frame=tick.frame,
                          time_delta=tick.delta, frame_rate=tick.rate, date=idate_now(),
                          mouse=self.resolution.mouse(self.mouse.frame_value(), size),
                          uniforms=self._uniforms())

    def _uniforms(self) -> tuple[tuple[str, Any], ...]:
        """The program's own uniforms: the panel's #iUniform values, and a live scene's values."""
        values = tuple(self.control_values.items())
        session = self.session
        if session is not None and session.mode == "live" and session.scene is not None:
            from shadertoy_local.scene.glsl import live_values

            values += tuple(live_values(session.scene))
        return values

    def _render(self, tick: Tick) -> None:
        glfw, ctx = self.glfw, self.ctx
        size = glfw.get_framebuffer_size(self.window)
        if size[0] <= 0 or size[1] <= 0:
            return
        started = time.perf_counter()
        if self.session is not None and self.session.camera is not None and self.session.camera.advance(started):
            self.session.camera_moved()
        state = self._frame_state(tick, size)
        self._last_size = state.size
        screen = ctx.screen
        screen.use()
        ctx.viewport = (0, 0, size[0], size[1])
        renderer = self.reloader.renderer
        target = None
        if renderer is None:
            screen.clear(0.0, 0.0, 0.0, 1.0)
        else:
            if renderer.after_pass is None:  # a new program: fence each pass for the watchdog
                self.watchdog.attach(renderer)
            with self._gpu_timer.time():
                target = renderer.draw(state, "rgba8")
            self.resolution.stretch(screen, target, size)
            if self.session_record is not None:   # what this frame's shader saw, for `replay`
                self.session_record.frame(renderer, state, self.keyboard)
            self._gpu_ms = self._gpu_timer.last_ms or 0.0
        if renderer is not None and (self.recording.active or self.options.trace_pixels):
            self.watchdog.wait()  # the readbacks below wait for the GPU holding the GIL: the watchdog's wait first
            self.recording.add(renderer, state.size, tick)
        trace = self._trace(tick, state, target) if self.options.trace_pixels and renderer else None
        panel = self.panel.layout.get("panel") if self.panel_shown else None   # the overlay goes beside it
        self.overlay.draw(screen, size, self._window_size(), self.reloader.failed or renderer is None,
                          self.diagnostics, self.message, panel)
        requests = self.input.draw(size) if self.panel_shown else None
        if trace is not None:  # what the window shows at its bottom-left corner (the error border lands there)
            trace["screen_corner"] = list(screen.read(viewport=(0, 0, 1, 1), components=3))
        self.watchdog.wait()  # the frame's passes under the frame limit before the swap, which may wait for them
        glfw.swap_buffers(self.window)
        presented = time.perf_counter()
        self._draw_ms = (presented - started) * 1e3
        self.resolution.observe(self._gpu_ms or self._draw_ms)
        if trace is not None:  # after the swap: this frame has been presented
            self.events.emit("frame", **trace, draw_ms=round(self._draw_ms, 3))
        self.keyboard.end_frame()
        self.frames_drawn += 1
        self._update_title(presented)
        if requests is not None:
            self._handle(requests)
        if self.session is not None:
            self.background.update_scene(self, requests)

    # ---- the panel ------------------------------------------------------------------------------------------
    def _panel_view(self) -> PanelView:
        from shadertoy_local.live.panel import ControlView, PanelView, field_id

        renderer = self.reloader.renderer
        if renderer is None:
            state = "no program"
        elif self.background.waiting:
            state = "compiling"   # the program on screen draws on meanwhile
        elif self.reloader.failed:
            state = "error (showing the last good program)"
        elif self.session is not None and self.session.mode == "live":
            state = "live"
        else:
            state = "ok"
        shown = self.clock.last
        view = PanelView(title=self.name, fps=None if self.clock.paused else self.rate.fps,
                         draw_ms=self.rate.draw_ms, last_draw_ms=self._draw_ms, gpu_ms=self._gpu_ms,
                         time=shown.time if shown else self.clock.time,
                         frame=shown.frame if shown else self.clock.frame, paused=self.clock.paused,
                         compile_state=state, diagnostics=self.diagnostics, message=self.message,
                         recording=self.recording.path,
                         scenes=self.scenes, current_scene=self.path, scale=self.resolution.scale)
        if renderer is not None and renderer.controls:
            start = renderer.control_values()   # the --set value or the default of each control
            for c in renderer.controls:
                view.controls.append(ControlView(c.name, c.kind, self.control_values.get(c.name, start[c.name]),
                                                 _scalar(c.minimum, min), _scalar(c.maximum, max),
                                                 _scalar(c.step, min)))
        session = self.session
        if session is not None and session.document is not None and session.camera is not None:
            from shadertoy_local.scene.catalog import primitives

            document = session.document
            cached = self._scene_view
            if cached is None or cached[0] is not document.scene:   # 3 ms for 140 fields: only after a change
                scene_fields = document.fields()
                cached = self._scene_view = (document.scene, scene_fields,
                                             {field_id(f.path): document.value(f.path) for f in scene_fields})
            view.scene_fields, view.scene_values = cached[1], cached[2]
            self._shapes = self._shapes or sorted({p.name for p in primitives().values()})
            view.shapes = self._shapes
            view.scene_dirty = document.dirty
            view.has_camera = True
            view.camera_speed = session.camera.speed
        self.edits.fill(view)
        return view

    def _handle(self, req: PanelRequests) -> None:
        """Carry out what the user asked for in the panel."""
        self.edits.handle(req)   # first: the state before the changes below, for undo
        clock = self.clock
        if req.toggle_pause:
            self._binding(self.glfw.KEY_P)
        if req.step:
            clock.pause()
            self._want_redraw()
            self._step_wanted = True
        if req.reset:
            self._binding(self.glfw.KEY_R)
        if req.seek_to is not None:
            clock.seek(req.seek_to - clock.time)
            self._want_redraw()
        if req.screenshot:
            self._screenshot()
        if req.toggle_recording:
            self._binding(self.glfw.KEY_M)
        if req.scale is not None:
            self._say(self.resolution.set(req.scale))
        if req.copy is not None:
            self.glfw.set_clipboard_string(self.window, req.copy)
            self._say(f"copied {req.copy}")
        for name, value in req.control_values.items():
            self.control_values[name] = value
            self.events.emit("control", name=name, value=value)
            self._want_redraw()
        if req.switch_scene is not None:
            self.recording.stop()
            self._open(req.switch_scene)
            self.events.emit("switched", file=str(req.switch_scene))
        session = self.session
        if session is None:
            return
        for path, value, structural in req.edits:
            error = session.edit(path, value, structural=structural)
            if error:
                self._say(error)
            else:
                self.events.emit("edit", path=list(path), value=value)
        for op, arg in req.object_ops:
            error = session.object_op(op, arg)
            self._say(error or f"{op} object: {arg}")
        if req.camera_speed is not None and session.camera is not None:
            session.camera.speed = req.camera_speed
        if req.reset_camera:
            session.reset_camera()
        try:
            if req.save_camera:
                self._say(session.save_camera())
            if req.save_scene:
                self._say(session.save())
            document = session.document
            if (req.save_scene or req.save_camera) and document is not None and not document.dirty \
                    and session.mode == "constant" and not session.pending and not self.reloader.failed \
                    and session.scene is document.scene:   # the camera on screen is the file's too
                # What is on screen is the constant compile of what was just written: the watcher's reload of the
                # saved file has nothing to build (a compile saved: 0.3-1.5 s).
                from shadertoy_local.gl.build import load

                self.reloader.showing(load(self.path, self.build))
        except ShadertoyLocalError as exc:   # written, but the saved file does not build
            self._say(f"saved, but it does not load: {exc}")
        self._want_redraw()


    def _trace(self, tick: Tick, state: FrameState, target: Any) -> dict[str, Any]:
        n = min(self.options.trace_pixels, state.size[0])
        data = target.read(viewport=(0, 0, n, 1), components=4)
        out = {"frame": tick.frame, "time": round(tick.time, 6), "width": state.size[0],
               "height": state.size[1], "mouse": list(state.mouse), "keys": self.keyboard.summary(),
               "pixels": [list(data[i * 4:i * 4 + 3]) for i in range(n)],
               "uniforms": {name: list(v) if isinstance(v, tuple) else v for name, v in state.uniforms}}
        session = self.session
        if session is not None and session.camera is not None:
            out["camera"] = {"position": list(session.camera.eye), "target": list(session.camera.target),
                             "held": sorted(session.camera.held)}
            out["mode"] = session.mode
        return out

    def _update_title(self, presented: float) -> None:
        """After each drawn frame: the fps measured over the last half second (live/frame_rate.py); while
        paused, no fps at all."""
        if self.clock.paused:
            self._set_title()  # a step or a redraw: the frame number changed, or [ERROR] came or went
            return
        if self.rate.presented(presented, self._draw_ms):
            self._set_title(self.rate.fps)

    def _set_title(self, fps: float | None = None) -> None:
        """`name [ERROR] - 60 fps, 0.12 ms GPU`, or `name [paused at iFrame 63]`; no fps until one is measured."""
        marks = " [ERROR]" if self.reloader.failed or self.reloader.renderer is None else ""
        if self.clock.paused:
            shown = self.clock.last
            marks += f" [paused at iFrame {shown.frame if shown else self.clock.frame}]"
        elif fps is not None:
            marks += f" - {fps:.0f} fps, {self._gpu_ms:.2f} ms GPU"
        self.glfw.set_window_title(self.window, f"{self.name}{marks} - shadertoy-local")
