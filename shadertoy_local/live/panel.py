"""The window's Dear ImGui panel: what it shows (PanelView, a snapshot the window fills each frame) and what the
user asked for (PanelRequests, which the window carries out). No GL, file or clock here: live/imgui_gl.py draws,
live/window.py acts.

Sections: playback (fps, frame-time graph, iTime scrub, pause/step/reset, screenshot, recording), the compile
state and the last diagnostics (a click copies `file:line:col`), `#iUniform` controls, and for scene files the scene
list, the camera and every value of the scene (scene/fields.fields), with add / remove / duplicate object and save.

Every control's rectangle (window coordinates) is kept in `layout` under its id (a field's dotted path, or a
button's name) so that tests and tools can find it: the window reports it with `--events`.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shadertoy_local.errors import UsageError
from shadertoy_local.live.frame_rate import rate_text
from shadertoy_local.live.imgui_gl import DEFAULT_FONT_SIZE
from shadertoy_local.live.resolution import SCALE_NAMES
from shadertoy_local.source.diagnostics import Diagnostic
from shadertoy_local.source.iuniform import snap_to_step

Rect = tuple[float, float, float, float]
PANEL_SHARE = 1 / 3      # the most of the window's width the panel takes, docked or floating
DESIGN_WIDTH = 380.0     # the width the panel's layout was made for at the layer's default font size
FONT_SCALES = (0.6, 1.25)   # the font follows the panel's width within these factors of the default size
DOCKS = ("left", "right", "float")   # where the panel sits; "float": movable, semi-transparent
FLOAT_ALPHA = 0.6        # a floating panel's background opacity: the picture shows through
HISTORY = 120            # frames in the frame-time graph
SCRUB_MIN_S = 10.0       # the iTime slider reaches at least this far
LABEL_SHARE = 0.4        # of a row's width kept for a control's label


def panel_geometry(window: tuple[float, float], dock: str) -> tuple[float, float, float, float, float]:
    """(x, y, width, height, font scale) of the panel in a window of this size (window coordinates): docked full
    height at a side, or (floating) its starting place; never wider than PANEL_SHARE of the window, and the font
    scaled with that width, so the panel keeps its proportions at any window size."""
    w, h = float(window[0]), float(window[1])
    width = float(math.floor(min(w * PANEL_SHARE, DESIGN_WIDTH * FONT_SCALES[1])))   # whole: ImGui rounds places
    scale = min(max(width / DESIGN_WIDTH, FONT_SCALES[0]), FONT_SCALES[1])
    if dock == "float":
        return 8.0, 8.0, width, max(1.0, h * 0.6), scale
    return (w - width if dock == "right" else 0.0), 0.0, width, h, scale


def _one_line(text: str, width: float, measure: Any) -> str:
    """The first line of `text`, cut with "..." to fit `width` as `measure` (ImGui's calc_text_size) sizes it."""
    line = text.splitlines()[0] if text else ""
    if not line or measure(line).x <= width:
        return line
    while line and measure(line + "...").x > width:
        line = line[:-1]
    return line + "..."


def field_id(path: tuple[Any, ...]) -> str:
    """A field's path as one id: ("objects", 2, "position") -> "objects.2.position"."""
    return ".".join(str(p) for p in path)


@dataclass
class ControlView:
    """One `#iUniform` control and its current value."""

    name: str
    kind: str                      # float, int, bool, vec2, vec3, vec4, color3, color4
    value: Any
    minimum: float | None = None
    maximum: float | None = None
    step: float | None = None


def scrub_range(current: float, time: float) -> float:
    """The iTime slider's end for `time`: `current` (at least SCRUB_MIN_S), doubled until `time` fits. A range that
    grew with time itself would keep the handle at one place; this one lets it travel and jump back when it grows."""
    end = max(current, SCRUB_MIN_S)
    while math.isfinite(time) and time > end:
        end *= 2.0
    return end


@dataclass
class PanelView:
    """What the panel shows this frame (filled by the window)."""

    title: str
    fps: float | None                        # presented frames per second (live/frame_rate.py), None while paused
    draw_ms: float                           # the mean draw time of the frames that gave fps
    last_draw_ms: float                      # the last frame's draw time (the frame-time graph's samples)
    gpu_ms: float
    time: float
    frame: int
    paused: bool
    compile_state: str                       # "ok", "error", "live" (values as uniforms), "compiling", "no program"
    diagnostics: list[Diagnostic] = field(default_factory=list)
    message: str = ""                        # the last action's outcome ("saved union.toml", an error line)
    recording: str | None = None             # the file being recorded
    controls: list[ControlView] = field(default_factory=list)
    scene_fields: list[Any] = field(default_factory=list)       # scene.edit.Field, with values below
    scene_values: dict[str, Any] = field(default_factory=dict)  # field_id -> value
    shapes: list[str] = field(default_factory=list)             # what "add object" offers
    scene_dirty: bool = False
    scenes: list[Path] = field(default_factory=list)            # a folder's scene files
    current_scene: Path | None = None
    scale: float = 1.0                                          # the drawing scale (live/resolution.py)
    camera_speed: float = 5.0
    has_camera: bool = False
    can_undo: bool = False
    can_redo: bool = False
    quit_question: bool = False                 # quitting waits for save / discard / cancel
    conflict: str | None = None                 # the file was saved over the panel's unsaved edits: which to keep
    controls_writable: bool = False             # the #iUniform controls are the shown file's own (write-back)


@dataclass
class PanelRequests:
    """What the user asked for in one frame of the panel."""

    toggle_pause: bool = False
    step: bool = False
    reset: bool = False
    seek_to: float | None = None
    screenshot: bool = False
    toggle_recording: bool = False
    copy: str | None = None
    scale: float | None = None           # a drawing scale picked
    control_values: dict[str, Any] = field(default_factory=dict)       # #iUniform name -> new value
    edits: list[tuple[tuple[Any, ...], Any, bool]] = field(default_factory=list)  # (path, value, structural)
    editing: bool = False              # a value control is held (a drag in progress)
    edit_done: bool = False            # a value control was let go after a change
    object_ops: list[tuple[str, Any]] = field(default_factory=list)  # ("add", shape), ("remove", i), ("duplicate", i)
    save_scene: bool = False
    switch_scene: Path | None = None
    camera_speed: float | None = None
    reset_camera: bool = False
    save_camera: bool = False
    undo: bool = False
    redo: bool = False
    quit_choice: str | None = None      # "save", "discard" or "cancel"
    conflict_choice: str | None = None  # "mine" (the panel's edits) or "file" (the file's content)
    write_controls: bool = False        # write the #iUniform values into the shader as its defaults
    copy_set: bool = False              # copy the #iUniform values as --set arguments


def _clamped(f: Any, value: Any) -> Any:
    """A scene value brought into its field's allowed range (a drag can go past what the loader takes)."""
    if f.kind in ("float", "vec2", "vec3", "vec4", "color"):
        return tuple(f.clamp(float(x)) for x in value) if isinstance(value, tuple) else f.clamp(float(value))
    if f.kind == "int":
        return int(round(f.clamp(float(value))))
    return value


class Panel:
    """Builds the panel's widgets each frame (imgui calls between ImGuiLayer.new_frame and render)."""

    def __init__(self, imgui: Any, *, font_size: float = DEFAULT_FONT_SIZE, dock: str = "left") -> None:
        """imgui: the imgui module, from ImGuiLayer.imgui (imported there, in the order glfw needs); font_size: the
        layer's, at DESIGN_WIDTH; dock: one of DOCKS."""
        if dock not in DOCKS:
            raise UsageError(f"dock must be one of {', '.join(DOCKS)}, got {dock!r}")
        self.imgui = imgui
        self.font_size = float(font_size)
        self.dock = dock
        self.draw_history: deque[float] = deque(maxlen=HISTORY)
        self.layout: dict[str, Rect] = {}
        self._add_shape = 0
        self._scrub_max = SCRUB_MIN_S
        self.sections_open: bool | None = None   # True/False: open/close every scene section in the next frame
        self.popup_open = False                    # a popup of the panel was open in the last frame
        self._force: bool | None = None

    def _keep(self, key: str) -> None:
        """Record the last item's rectangle under key: the part of it inside the panel's window (a long label, such
        as a diagnostic's, lays its item out wider than the window shows)."""
        imgui = self.imgui
        a, b = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        p, s = imgui.get_window_pos(), imgui.get_window_size()
        x0, y0 = max(a.x, p.x), max(a.y, p.y)
        x1, y1 = min(b.x, p.x + s.x), min(b.y, p.y + s.y)
        self.layout[key] = (round(x0, 1), round(y0, 1), round(max(x0, x1), 1), round(max(y0, y1), 1))

    def _button(self, label: str, key: str, *, same_line: bool = False, small: bool = False,
                tip: str | None = None) -> bool:
        """A button, its rectangle kept under key; True in the frame it is clicked."""
        imgui = self.imgui
        if same_line:
            imgui.same_line()
        clicked = bool(imgui.small_button(label) if small else imgui.button(label))
        self._keep(key)
        if tip is not None and imgui.is_item_hovered():
            imgui.set_tooltip(tip)
        return clicked

    def draw(self, view: PanelView, size: tuple[int, int], *, drawn: bool = True) -> PanelRequests:
        """The panel for one frame; `size` is the window's size in window coordinates. drawn=False: a pass that
        only takes input between two drawn frames (live/input_routing.py), left out of the frame-time graph."""
        imgui = self.imgui
        req = PanelRequests()
        self.layout = {}
        if drawn:
            self.draw_history.append(view.last_draw_ms)
        x, y, width, height, scale = panel_geometry(size, self.dock)
        flags = 0
        if self.dock == "float":
            imgui.set_next_window_pos((x, y), imgui.Cond_.appearing)
            imgui.set_next_window_size((width, height), imgui.Cond_.appearing)
            imgui.set_next_window_size_constraints((min(120.0, width), 60.0), (width, float(size[1])))
            imgui.set_next_window_bg_alpha(FLOAT_ALPHA)
        else:   # docked: full height at a side, moved and sized with the window
            imgui.set_next_window_pos((x, y), imgui.Cond_.always)
            imgui.set_next_window_size((width, height), imgui.Cond_.always)
            flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | imgui.WindowFlags_.no_collapse
        imgui.push_font(None, self.font_size * scale)
        imgui.begin(f"{view.title}###panel{self.dock}", None, flags)
        imgui.push_item_width(imgui.get_content_region_avail().x * (1.0 - LABEL_SHARE))
        self._questions(view, req)
        self._playback(view, req)
        self._diagnostics(view, req)
        if view.controls:
            self._controls(view, req)
        if view.scenes:
            self._scene_list(view, req)
        if view.has_camera:
            self._camera(view, req)
        if view.scene_fields:
            self._scene(view, req)
        imgui.pop_item_width()
        # A combo's list or a colour picker is a popup that can reach past the panel's window.
        self.popup_open = bool(imgui.is_popup_open("", imgui.PopupFlags_.any_popup))
        win_pos, win_size = imgui.get_window_pos(), imgui.get_window_size()
        self.layout["panel"] = (round(win_pos.x, 1), round(win_pos.y, 1), round(win_pos.x + win_size.x, 1),
                                round(win_pos.y + win_size.y, 1))
        imgui.end()
        imgui.pop_font()
        return req

    def _questions(self, view: PanelView, req: PanelRequests) -> None:
        """What the panel asks before it goes on: quit with unsaved edits, a file saved over the panel's edits."""
        imgui = self.imgui
        warn = (1.0, 0.75, 0.3, 1.0)
        imgui.push_text_wrap_pos(0.0)   # the questions wrap at the panel's edge
        if view.quit_question:
            imgui.text_colored(warn, "unsaved edits: save them before quitting?")
            for choice in ("save", "discard", "cancel"):
                if self._button(choice, f"quit.{choice}", same_line=choice != "save"):
                    req.quit_choice = choice
            imgui.separator()
        if view.conflict:
            imgui.text_colored(warn, view.conflict)
            self._keep("conflict")
            if self._button("keep mine", "conflict.mine", tip="keep the panel's edits on view (save writes them)"):
                req.conflict_choice = "mine"
            if self._button("take the file's", "conflict.file", same_line=True):
                req.conflict_choice = "file"
            imgui.separator()
        imgui.pop_text_wrap_pos()
        imgui.begin_disabled(not view.can_undo)
        req.undo = self._button("undo", "undo", small=True, tip="Ctrl+Z")
        imgui.end_disabled()
        imgui.begin_disabled(not view.can_redo)
        req.redo = self._button("redo", "redo", same_line=True, small=True, tip="Ctrl+Y / Ctrl+Shift+Z")
        imgui.end_disabled()
        self.dock = self._dock_choice()

    def _dock_choice(self) -> str:
        imgui = self.imgui
        imgui.same_line()
        imgui.set_next_item_width(imgui.calc_text_size("float").x * 2.5)
        index = DOCKS.index(self.dock)
        _, index = imgui.combo("##dock", index, list(DOCKS))
        self._keep("dock")
        if imgui.is_item_hovered():
            imgui.set_tooltip("where the panel sits: docked left or right, or floating over the picture")
        return DOCKS[index]

    # ---- sections -------------------------------------------------------------------------------------------
    def _playback(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        imgui.text(rate_text(view.fps, view.draw_ms, view.gpu_ms))
        import numpy as np

        history = np.asarray(self.draw_history, dtype=np.float32)
        top = max(16.7, float(history.max()) * 1.1) if history.size else 16.7
        imgui.plot_lines("##draw_ms", history, scale_min=0.0, scale_max=top, graph_size=(-1.0, 40.0))
        self._keep("frame_graph")
        self._scrub_max = scrub_range(self._scrub_max, view.time)
        changed, t = imgui.slider_float("iTime", float(view.time), 0.0, float(self._scrub_max), "%.2f s")
        self._keep("itime")
        if changed:
            req.seek_to = max(0.0, float(t))
        imgui.text(f"iFrame {view.frame}")
        req.toggle_pause = self._button("resume" if view.paused else "pause", "pause")
        req.step = self._button("step", "step", same_line=True)
        req.reset = self._button("reset", "reset", same_line=True)
        req.screenshot = self._button("screenshot", "screenshot", same_line=True)
        req.toggle_recording = self._button("stop recording" if view.recording else "record", "record")
        if view.recording:
            imgui.same_line()
            imgui.text_colored((1.0, 0.35, 0.3, 1.0), f"recording {Path(view.recording).name}")
        imgui.text("resolution")
        for scale, name in SCALE_NAMES.items():   # radio buttons: one click picks, no popup to open first
            imgui.same_line()
            if imgui.radio_button(name, view.scale == scale):
                req.scale = scale
            self._keep(f"scale.{name}")

    def _diagnostics(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        colour = {"ok": (0.45, 0.9, 0.45, 1.0), "live": (0.45, 0.75, 1.0, 1.0), "compiling": (1.0, 0.8, 0.3, 1.0)}.get(
            view.compile_state, (1.0, 0.35, 0.3, 1.0))
        imgui.text_colored(colour, f"compile: {view.compile_state}")
        self._keep("compile_state")
        # One line whatever the message (the whole of it in a tooltip), so that the controls below keep their place.
        imgui.text(_one_line(view.message, imgui.get_content_region_avail().x, imgui.calc_text_size))
        self._keep("message")
        if view.message and imgui.is_item_hovered():
            imgui.set_tooltip(view.message)
        for i, d in enumerate(view.diagnostics[:20]):
            where = d.location()   # file:line:col, the form editors open; empty for a driver line with no place
            imgui.push_id(f"diag{i}")
            if imgui.selectable(d.format(with_source=False), False)[0] and where:
                req.copy = where
            self._keep(f"diagnostic.{i}")
            if imgui.is_item_hovered():
                imgui.set_tooltip(f"{d.format()}\n\nclick: copy {where} to the clipboard" if where else d.format())
            imgui.pop_id()

    def _controls(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("controls (#iUniform)", imgui.TreeNodeFlags_.default_open):
            return
        for c in view.controls:
            changed, value = self._value_widget(c.name, c.kind, c.value, c.minimum, c.maximum, c.step)
            self._keep(f"control.{c.name}")
            if changed:
                # ImGui's sliders have no step: the directive's `step S` is kept here, as the shader is told
                req.control_values[c.name] = value if c.step is None else snap_to_step(value, c.step, c.minimum,
                                                                                         c.maximum)
            if imgui.is_item_deactivated_after_edit():
                req.edit_done = True
        if view.controls_writable:
            req.write_controls = self._button("write into shader", "write_controls",
                                              tip="the values become the #iUniform defaults in the file")
        req.copy_set = self._button("copy --set", "copy_set", same_line=view.controls_writable,
                                    tip="copy the values as --set arguments for render and record")

    def _scene_list(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("scenes", imgui.TreeNodeFlags_.default_open):
            return
        for path in view.scenes:
            if imgui.selectable(path.name, path == view.current_scene)[0] and path != view.current_scene:
                req.switch_scene = path
            self._keep(f"scene.{path.name}")

    def _camera(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("camera controls", imgui.TreeNodeFlags_.default_open):
            return
        imgui.text_wrapped("left drag: orbit   W/S A/D Q/E: move the eye   arrows, Z/X: move the target")
        changed, speed = imgui.slider_float("speed", float(view.camera_speed), 0.1, 50.0, "%.2f",
                                            imgui.SliderFlags_.logarithmic)
        self._keep("camera_speed")
        if changed:
            req.camera_speed = float(speed)
        req.reset_camera = self._button("reset camera", "reset_camera")
        req.save_camera = self._button("save camera", "save_camera", same_line=True)

    def _header(self, label: str, key: str) -> bool:
        """A scene section's collapsing header (opened or closed by "expand all" / "collapse all")."""
        imgui = self.imgui
        if self._force is not None:
            imgui.set_next_item_open(self._force, imgui.Cond_.always)
        is_open = bool(imgui.collapsing_header(f"{label}###{key}"))
        self._keep(f"section.{key}")
        return is_open

    def _scene(self, view: PanelView, req: PanelRequests) -> None:
        imgui = self.imgui
        self._force, self.sections_open = self.sections_open, None
        req.save_scene = self._button("save" + (" *" if view.scene_dirty else ""), "save",
                                      tip="write the edited values into the scene file (comments and order kept)")
        if self._button("expand all", "expand_all", same_line=True, small=True):
            self.sections_open = True
        if self._button("collapse all", "collapse_all", same_line=True, small=True):
            self.sections_open = False
        section = None
        open_section = True
        for f in view.scene_fields:
            path = tuple(f.path)
            if f.group != section:   # a new section: "camera", "sky", "objects[2] sdSphere", ...
                section = f.group
                if path[0] == "objects":
                    i = int(path[1])
                    open_section = self._header(f.group, f"objects.{i}")
                    if open_section:
                        self._object_buttons(i, req)
                else:
                    open_section = self._header(f.group, f.group)
            if not open_section:
                continue
            key = field_id(path)
            imgui.push_id(key)
            value = view.scene_values.get(key)
            changed, new = self._value_widget(f.label, f.kind, value, f.minimum, f.maximum, f.speed,
                                              choices=f.choices)
            self._keep(key)
            if changed:
                req.edits.append((path, _clamped(f, new), bool(f.structural)))
            if imgui.is_item_active() and not f.structural:
                req.editing = True
            if imgui.is_item_deactivated_after_edit():
                req.edit_done = True
            imgui.pop_id()
        if view.shapes:
            imgui.separator()
            self._add_shape = min(self._add_shape, len(view.shapes) - 1)
            _, self._add_shape = imgui.combo("##shape", self._add_shape, view.shapes)
            self._keep("add_shape")
            if self._button("add object", "add_object", same_line=True):
                req.object_ops.append(("add", view.shapes[self._add_shape]))

    def _object_buttons(self, i: int, req: PanelRequests) -> None:
        imgui = self.imgui
        imgui.push_id(f"ops{i}")
        if self._button("duplicate", f"duplicate.{i}", small=True):
            req.object_ops.append(("duplicate", i))
        if self._button("remove", f"remove.{i}", same_line=True, small=True):
            req.object_ops.append(("remove", i))
        imgui.pop_id()

    # ---- one value ------------------------------------------------------------------------------------------
    def _value_widget(self, label: str, kind: str, value: Any, minimum: float | None, maximum: float | None,
                      speed: float | None, *, choices: tuple[str, ...] | list[str] | None = None) -> tuple[bool, Any]:
        """The widget for a value of this kind; (changed, new value). Sliders where both limits are known and
        finite, drags otherwise (a drag's speed: `speed`, or 1 % of the value's size)."""
        imgui = self.imgui
        bounded = minimum is not None and maximum is not None and math.isfinite(minimum) and math.isfinite(maximum)
        lo = float(minimum) if minimum is not None and math.isfinite(minimum) else 0.0
        hi = float(maximum) if maximum is not None and math.isfinite(maximum) else 0.0
        if kind == "bool":
            return imgui.checkbox(label, bool(value))
        if kind == "choice":
            options = list(choices or [])
            index = options.index(value) if value in options else 0
            changed, index = imgui.combo(label, index, options)
            return changed, options[index] if options else value
        if kind == "int":
            if bounded:
                return imgui.slider_int(label, int(value), int(lo), int(hi))
            changed, v = imgui.drag_int(label, int(value), float(speed or 1.0), int(lo), int(hi))
            return changed, v
        if kind in ("color", "color3"):
            changed, c = imgui.color_edit3(label, [float(x) for x in value], imgui.ColorEditFlags_.float)
            return changed, tuple(max(0.0, float(x)) for x in c)
        if kind == "color4":
            changed, c = imgui.color_edit4(label, [float(x) for x in value], imgui.ColorEditFlags_.float)
            return changed, tuple(max(0.0, float(x)) for x in c)
        if kind in ("vec2", "vec3", "vec4"):
            values = [float(x) for x in value]
            drag = {"vec2": imgui.drag_float2, "vec3": imgui.drag_float3, "vec4": imgui.drag_float4}[kind]
            step = float(speed) if speed else max(0.01, 0.01 * max(abs(x) for x in values))
            changed, v = drag(label, values, step, lo, hi, "%.3f")
            return changed, tuple(float(x) for x in v)
        if bounded:
            changed, x = imgui.slider_float(label, float(value), lo, hi, "%.3f")
            return changed, float(x)
        step = float(speed) if speed else max(0.001, 0.01 * abs(float(value)))
        changed, x = imgui.drag_float(label, float(value), step, lo, hi, "%.3f")
        return changed, float(x)
