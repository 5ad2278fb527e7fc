"""The course template's scene list (course-scenes.json beside specs/course-scenes.md) converted to scene files.

The mapping (also in docs/scenes.md):
- type sphere -> shape "sphere", args [size.w]; box -> "box", args [size.xyz], round = size.w (the template's
  rounded box grows the box by the rounding, like the lecture: sdBox(p, b) - r); torus -> "torus", args
  [[size.x, size.y]].
- op.x < 1 union, < 2 subtraction, else intersection. op.y is the template's smoothing k (at least 1e-4, so every op
  is smooth); the template's polynomial smooth minimum with k is the library's quadratic form with k / 4 (the same
  function), so smooth = max(op.y, 1e-4) / 4. op.z > 1: repetition with period op.w.
- Order: unions, then subtractions, then intersections; within each, spheres, boxes, tori (the template's three
  buffers), each in list order.
- animate_position / animate_rotation: amplitude xyz, speed w, value = base + amplitude * sin(speed * t). The
  template's rotation amplitudes are read as radians (an amplitude of 1 is a visible wobble; in degrees nothing
  would move) and written in degrees.
- Settings: backgroundColor 1/2/3 -> sky color / horizon / ground; sunColor, sun_position -> [sun];
  maxMarchingSteps, epsilon, marchingStep, farPlane, MAX_DIST -> [march]; softShadowK (a penumbra width: 0.001
  is the hard-shadow scene), softShadowMin/Max -> [shadows]; showFloor -> [floor]; outlinePostProcess,
  outlineWidth -> [outline]; gamma -> [output]; the camera's focal length f (uv = (fragCoord - 0.5 res) / res.y)
  is 2 f in this tool's convention (uv in [-1, 1] vertically).
- mandelbulb = 1 adds an sdMandelbulb at (0, 1, 0); weirdScene = 1 the sdApollonian fractal (it fills space), offset
  by (0.3, 0.45, 0.1): at the origin the course camera (0, 1, -6) sits on one of its planes.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

from .model import parse_scene_text

TYPE_ORDER = ("sphere", "box", "torus")


def _n(x: float) -> str:
    """The shortest text that reads back as the same float (the data's 5/255 colours stay exact)."""
    text = repr(float(x))
    return text if re.search(r"[.e]", text) else text + ".0"


def _v(values: Any) -> str:
    return "[" + ", ".join(_n(x) for x in values) + "]"


def _op(x: float) -> str:
    return "union" if x < 1.0 else "subtraction" if x < 2.0 else "intersection"


def _object_lines(shape: dict[str, Any]) -> list[str]:
    kind = shape["type"]
    size = shape["size"]
    lines = ["[[objects]]"]
    if kind == "sphere":
        lines += ['shape = "sphere"', f"args = [{_n(size[3])}]"]
    elif kind == "box":
        lines += ['shape = "box"', f"args = [{_v(size[:3])}]"]
        if size[3]:
            lines.append(f"round = {_n(size[3])}")
    elif kind == "torus":
        lines += ['shape = "torus"', f"args = [{_v(size[:2])}]"]
    else:
        raise ValueError(f"unknown course shape type {kind!r} (expected sphere, box or torus)")
    lines.append(f"position = {_v(shape['position'][:3])}")
    if any(shape["rotation_deg"][:3]):
        lines.append(f"rotation = {_v(shape['rotation_deg'][:3])}")
    lines.append(f"color = {_v(shape['color'][:3])}")
    op = shape["op"]
    lines += [f'op = "{_op(op[0])}"', f"smooth = {_n(max(op[1], 1e-4) / 4.0)}"]
    if op[2] > 1.0:
        lines.append(f"repeat = {_n(op[3])}")
    ap, ar = shape["animate_position"], shape["animate_rotation"]
    if ap[3] and any(ap[:3]):
        lines.append(f"animate_position = {{ amplitude = {_v(ap[:3])}, speed = {_n(ap[3])} }}")
    if ar[3] and any(ar[:3]):
        lines.append(f"animate_rotation = {{ amplitude = {_v([math.degrees(a) for a in ar[:3]])}, "
                     f"speed = {_n(ar[3])} }}")
    return lines + [""]


def course_scene_toml(name: str, scene: dict[str, Any], defaults: dict[str, Any]) -> str:
    """One course scene as scene-file TOML text."""
    st = scene["settings"]
    cam = {**defaults["camera"], **scene.get("camera", {})}
    shapes = sorted(scene["shapes"], key=lambda s: (("union", "subtraction", "intersection").index(_op(s["op"][0])),
                                                     TYPE_ORDER.index(s["type"])))
    out = [f"# The course scene {name!r}, converted by shadertoy-local scene import-course (mapping: docs/scenes.md).",
           f'name = "{name}"', "",
           "[camera]", f"position = {_v(cam['position'])}", f"target = {_v(cam['target'])}",
           f"roll = {_n(cam['roll'])}", f"focal_length = {_n(2.0 * cam['focal_length'])}", "",
           "[sun]", f"direction = {_v(scene.get('sun_position', defaults['sun_position']))}",
           f"color = {_v(st['sunColor'])}", "",
           "[sky]", f"color = {_v(st['backgroundColor'])}", f"horizon = {_v(st['backgroundColor2'])}",
           f"ground = {_v(st['backgroundColor3'])}", "",
           "[march]", f"max_steps = {int(st['maxMarchingSteps'])}", f"epsilon = {_n(defaults['epsilon'])}",
           f"step_scale = {_n(st['marchingStep'])}", f"far_plane = {_n(st['farPlane'])}",
           f"max_distance = {_n(defaults['MAX_DIST'])}", "",
           "[shadows]", f"width = {_n(st['softShadowK'])}", f"tmin = {_n(defaults['softShadowMin'])}",
           f"tmax = {_n(defaults['softShadowMax'])}", ""]
    if st["showFloor"]:
        out += ["[floor]", "height = 0.0", ""]
    if st["outlinePostProcess"]:
        out += ["[outline]", f"width = {_n(st['outlineWidth'])}", ""]
    out += ["[output]", f"gamma = {_n(defaults['gamma'])}", ""]
    if st.get("mandelbulb"):
        out += ["[[objects]]", 'shape = "sdMandelbulb"', "position = [0.0, 1.0, 0.0]", "color = [0.9, 0.6, 0.3]",
                "trap_color = [0.2, 0.4, 0.9]", ""]
    if st.get("weirdScene"):
        out += ["[[objects]]", 'shape = "sdApollonian"', "position = [0.3, 0.45, 0.1]", "color = [0.85, 0.8, 0.7]",
                "trap_color = [0.3, 0.5, 0.8]", ""]
    for shape in shapes:
        out += _object_lines(shape)
    return "\n".join(out).rstrip() + "\n"


def slug(name: str) -> str:
    return re.sub(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", name).lower()


def import_course(json_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write one scene file per course scene into out_dir; returns the files written. Each is parsed back
    before it is written, so a scene that would not load is an error here, not later."""
    src = Path(json_path)
    try:
        data = json.loads(src.read_text(encoding="utf-8"))
        defaults, scenes = data["_defaults"], data["scenes"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        from .model import SceneError

        raise SceneError(f"{src}: not a course scene list (a JSON object with _defaults and scenes): {exc}") from None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, scene in scenes.items():
        text = course_scene_toml(name, scene, defaults)
        target = out / f"{slug(name)}.toml"
        parse_scene_text(text, str(target), fmt="toml", path=target)
        target.write_text(text, encoding="utf-8")
        written.append(target)
    return written
