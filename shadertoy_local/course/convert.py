"""The course template's scenes as scene files, read the way the template's code reads them.

Every reading is listed in docs/scenes.md (field -> meaning -> where in the template's code it comes from); the
ones that decide how an image looks:
- rotation: the template passes the Euler numbers unconverted (radians) to `quaternion_from_euler` (XYZ order) and
  samples a shape at `rotate_vector(p - position, q)` = R (p - position). The library samples at
  R_lib^-1 (p - position) with R_lib = Rz Ry Rx of Euler degrees, so the same turn is the negated angles in degrees
  (R_lib(-a)^-1 = Rx(a) Ry(a) Rz(a) = R); animated rotation amplitudes are negated the same way.
- order: the shapes of the three buffers (spheres, boxes, tori) concatenated and stable-sorted by the raw op value
  (main.js writeBuffers), each combined with everything before it; the floor (y = 0, white) starts the distance.
- op.x < 1 union, < 2 subtraction, else intersection; op.y is the smoothing k, guarded to 1e-4 (every op is smooth):
  the template's polynomial smooth minimum with k is the library's quadratic one with k / 4.
- shading: the ambient is the sky colour along the view ray (`get_ambient_light(..., rd)`), the sun is the point
  `light_position` (surfaces lit from normalize(light_position - p)), a hit with |p| > farPlane + camera.z shows the
  sky, a ray that runs out of steps is a miss, outlines are white (main.js's GUI colour #FFFFFF), marching is classic
  (no over-relaxation), and the template's pixel (x, y from the top) is the ray through fragCoord + (-0.5, 0.5).
- the students' own choices (implementations disagree; ours): position/rotation animation base + amplitude *
  sin(speed * t); a box's size.w rounds it by growing it (sdBox(p, b) - r); the Mandelbulb at (0, 1, 0); the weird
  fractal at the origin with s = 1.0.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..scene.model import SceneError, parse_scene_text
from .host import UNIFORM_DEFAULTS
from .scenes_js import TemplateScene, TemplateShape, read_scenes

Vec3 = tuple[float, float, float]


_U = UNIFORM_DEFAULTS     # main.js's uniforms table (host.py; tests/test_course.py reads it out of main.js)


@dataclass(frozen=True)
class TemplateDefaults:
    """What main.js sets before any scene: its uniforms table and the constants of raymarcher.wgsl."""

    camera: Vec3 = (_U["camerax"], _U["cameray"], _U["cameraz"])
    target: Vec3 = (_U["lookatx"], _U["lookaty"], _U["lookatz"])
    sun: Vec3 = (_U["sunx"], _U["suny"], _U["sunz"])
    epsilon: float = _U["epsilon"]
    shadow_min: float = _U["softShadowMin"]
    shadow_max: float = _U["softShadowMax"]
    max_dist: float = 1000.0                   # raymarcher.wgsl MAX_DIST
    gamma: float = 0.4545                      # utils.wgsl linear_to_gamma_channel
    outline_color: Vec3 = (1.0, 1.0, 1.0)      # main.js outlineColor '#FFFFFF'
    floor_color: Vec3 = (1.0, 1.0, 1.0)        # raymarcher.wgsl scene(): vec4f(vec3f(1.0), d)
    pixel_offset: tuple[float, float] = (-0.5, 0.5)   # render(): fragCoord = id.xy, uv.y = -uv.y


TEMPLATE = TemplateDefaults()


def _n(x: float) -> str:
    """The shortest text that reads back as the same float (the data's 5/255 colours stay exact)."""
    text = repr(float(x))
    return text if re.search(r"[.e]", text) else text + ".0"


def _v(values: Any) -> str:
    return "[" + ", ".join(_n(x) for x in values) + "]"


def _op(x: float) -> str:
    return "union" if x < 1.0 else "subtraction" if x < 2.0 else "intersection"


def template_order(scene: TemplateScene) -> list[TemplateShape]:
    """The shapes in the order the template applies them: the three lists concatenated, stable-sorted by op.x."""
    shapes = [*scene.spheres, *scene.boxes, *scene.toruses]
    return sorted(shapes, key=lambda s: s.op[0])     # Python's sort is stable, as JavaScript's is since ES2019


def library_rotation(radians: Any) -> list[float]:
    """The template's Euler numbers (radians, sampled at R (p - position)) as the library's Euler degrees."""
    return [math.remainder(-math.degrees(a), 360.0) + 0.0 for a in radians]   # + 0.0: no "-0.0" in the file


def _object_lines(shape: TemplateShape) -> list[str]:
    size = shape.radius
    lines = ["[[objects]]"]
    if shape.kind == "Sphere":
        lines += ['shape = "sphere"', f"args = [{_n(size[3])}]"]
    elif shape.kind == "Box":
        lines += ['shape = "box"', f"args = [{_v(size[:3])}]"]
        if size[3]:
            lines.append(f"round = {_n(size[3])}")
    else:
        lines += ['shape = "torus"', f"args = [{_v(size[:2])}]"]
    lines.append(f"position = {_v(shape.transform[:3])}")
    if any(shape.rotation[:3]):
        lines.append(f"rotation = {_v(library_rotation(shape.rotation[:3]))}   "
                     f"# the course's {_v(shape.rotation[:3])}")
    lines.append(f"color = {_v(shape.color[:3])}")
    op = shape.op
    lines += [f'op = "{_op(op[0])}"', f"smooth = {_n(max(op[1], 1e-4) / 4.0)}"]
    if op[2] > 1.0:
        lines.append(f"repeat = {_n(op[3])}")
    ap, ar = shape.animate_transform, shape.animate_rotation
    if ap[3] and any(ap[:3]):
        lines.append(f"animate_position = {{ amplitude = {_v(ap[:3])}, speed = {_n(ap[3])} }}")
    if ar[3] and any(ar[:3]):
        amplitude = [-math.degrees(a) + 0.0 for a in ar[:3]]
        lines.append(f"animate_rotation = {{ amplitude = {_v(amplitude)}, speed = {_n(ar[3])} }}")
    return lines + [""]


def scene_toml(scene: TemplateScene, defaults: TemplateDefaults = TEMPLATE) -> str:
    """One template scene as scene-file TOML text, with the course's readings written out."""
    d = defaults
    out = [f"# The course scene {scene.name!r}, converted by shadertoy-local scene import-course with the template's",
           "# readings (docs/scenes.md, \"The course's readings\").",
           f'name = "{scene.name}"', "",
           "[camera]", f"position = {_v(d.camera)}", f"target = {_v(d.target)}", "roll = 0.0",
           "focal_length = 2.0            # the template's uv = (fragCoord - 0.5 res) / res.y with focal length 1",
           f"pixel_offset = {_v(d.pixel_offset)}   # its pixel centres: id.xy, rows from the top", "",
           "[sun]", f"position = {_v(d.sun)}   # light_position: a point, surfaces lit from its direction",
           f"color = {_v(scene.color('sunColor'))}", "",
           "[sky]", f"color = {_v(scene.color('backgroundColor'))}", f"horizon = {_v(scene.color('backgroundColor2'))}",
           f"ground = {_v(scene.color('backgroundColor3'))}",
           'ambient = 1.0', 'ambient_from = "view"         # get_ambient_light(..., rd)', "",
           "[march]", f"max_steps = {int(scene.number('maxMarchingSteps'))}", f"epsilon = {_n(d.epsilon)}",
           f"step_scale = {_n(scene.number('marchingStep'))}", "omega = 1.0",
           f"far_plane = {_n(scene.number('farPlane') + d.camera[2])}   # farPlane + camera.z, as get_light tests it",
           'far_from = "origin"', f"max_distance = {_n(d.max_dist)}",
           'budget = "miss"               # the template\'s loop: no hit within max_steps is a miss', "",
           "[shadows]", f"width = {_n(scene.number('softShadowK'))}", f"tmin = {_n(d.shadow_min)}",
           f"tmax = {_n(d.shadow_max)}", ""]
    if scene.number("showFloor"):
        out += ["[floor]", "height = 0.0", f"color = {_v(d.floor_color)}", ""]
    if scene.number("outlinePostProcess"):
        out += ["[outline]", f"width = {_n(scene.number('outlineWidth'))}", f"color = {_v(d.outline_color)}", ""]
    out += ["[output]", f"gamma = {_n(d.gamma)}", ""]
    out += ["[defines]", "RM_REFINE = 0                  # the template's march: the hit is the sample below epsilon",
            "RM_NORMAL = 1                  # RM_NORMAL_CENTRAL: central differences 0.001 apart (the lecture's)",
            "RM_NORMAL_EPS = 0.001"]
    if scene.number("mandelbulb"):
        out.append("MANDELBULB_FAR_BOUND = 0       # the template's sdf_mandelbulb: the estimate everywhere")
    if scene.number("weirdScene"):
        out.append("APOLLONIAN_S = 1.0             # the s the completed templates pass")
    out.append("")
    if scene.number("mandelbulb"):
        out += ["[[objects]]", 'shape = "sdMandelbulb"', "position = [0.0, 1.0, 0.0]", "color = [0.9, 0.6, 0.3]",
                "trap_color = [0.2, 0.4, 0.9]", ""]
    if scene.number("weirdScene"):
        out += ["[[objects]]", 'shape = "sdApollonian"', "position = [0.0, 0.0, 0.0]", "color = [0.85, 0.8, 0.7]", ""]
    for shape in template_order(scene):
        out += _object_lines(shape)
    return "\n".join(out).rstrip() + "\n"


# ---- the course's scene list as JSON (specs/course-scenes.json) -------------------------------------------------

_JSON_KINDS = {"sphere": "Sphere", "box": "Box", "torus": "Torus"}
_JSON_SETTINGS = ("backgroundColor", "maxMarchingSteps", "showFloor", "mandelbulb", "weirdScene", "farPlane",
                  "softShadowK", "marchingStep", "outlinePostProcess", "outlineWidth", "sunColor", "backgroundColor2",
                  "backgroundColor3")


def _shape_from_json(raw: dict[str, Any]) -> TemplateShape:
    def four(key: str, zero_w: bool = False) -> tuple[float, float, float, float]:
        v = [float(x) for x in raw[key]] + [0.0] * (4 - len(raw[key]))
        return (v[0], v[1], v[2], 0.0 if zero_w else v[3])

    kind = _JSON_KINDS.get(raw["type"])
    if kind is None:
        raise ValueError(f"unknown shape type {raw['type']!r} (expected sphere, box or torus)")
    return TemplateShape(kind, four("position", True), four("size"), four("rotation_deg", True), four("op"),
                         four("color", True), four("animate_position"), four("animate_rotation"))


def scenes_from_json(path: str | Path) -> list[TemplateScene]:
    """The scene list of a course-scenes.json file (the template's scene list transcribed as data)."""
    src = Path(path)
    try:
        data = json.loads(src.read_text(encoding="utf-8"))
        scenes = []
        for index, (name, raw) in enumerate(data["scenes"].items()):
            shapes = [_shape_from_json(s) for s in raw["shapes"]]
            settings: dict[str, float | tuple[float, ...]] = {}
            for key in _JSON_SETTINGS:
                value = raw["settings"][key]
                settings[key] = tuple(float(x) for x in value) if isinstance(value, list) else float(value)
            scenes.append(TemplateScene(name, index, tuple(s for s in shapes if s.kind == "Sphere"),
                                        tuple(s for s in shapes if s.kind == "Box"),
                                        tuple(s for s in shapes if s.kind == "Torus"), settings))
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{src}: cannot read the course scene list: {exc}") from None
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise SceneError(f"{src}: not a course scene list (a JSON object whose 'scenes' hold shapes and settings, "
                         f"as specs/course-scenes.json): {exc!r}") from None
    return scenes


def slug(name: str) -> str:
    """CamelCase scene names as file names: SkyAndHS -> sky_and_hs."""
    return re.sub(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", name).lower()


def load_template_scenes(source: str | Path) -> list[TemplateScene]:
    """The scenes of a template checkout (its src/scenes.js) or of a course-scenes.json file."""
    src = Path(source)
    if src.is_dir():
        return read_scenes(src)
    if not src.exists():
        raise SceneError(f"{src}: no such file or folder (give a course template checkout or a course-scenes.json)")
    return scenes_from_json(src)


def import_course(source: str | Path, out_dir: str | Path) -> list[Path]:
    """Write one scene file per course scene into out_dir; returns the files written. Each is parsed back before
    it is written, so a scene that would not load is an error here, not later."""
    scenes = load_template_scenes(source)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for scene in scenes:
        text = scene_toml(scene)
        target = out / f"{slug(scene.name)}.toml"
        parse_scene_text(text, str(target), fmt="toml", path=target)
        target.write_text(text, encoding="utf-8")
        written.append(target)
    return written
