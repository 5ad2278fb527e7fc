"""The panel's fields: every editable value of a scene with what its control needs, each from its row of the
settings table (scene/settings.py: kind, choices, limits, drag step, live or structural)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from shadertoy_local.scene.arg_rules import rules_for
from shadertoy_local.scene.locate import Path
from shadertoy_local.scene.model import Scene, SceneObject
from shadertoy_local.scene.settings import SECTIONS, Setting, setting, settings_of

__all__ = ["FIELD_KINDS", "Field", "field_of", "fields"]

FIELD_KINDS = ("float", "int", "vec2", "vec3", "vec4", "color", "bool", "choice")


@dataclass(frozen=True)
class Field:
    """One editable value of a scene and what its control needs.

    minimum and maximum are the loader's limits (per component for vectors and colours; None: no limit);
    above_minimum: the minimum itself is refused (width > 0). speed: a drag's change per pixel. structural: the
    value changes the compiled code's shape (bools, choices, max_steps, defines), not only a constant in it."""

    path: Path
    group: str                # the panel's section: "camera", "lights[0]", "objects[2] sdSphere"
    label: str                # the control's label in it: "position", "r" (an argument's name), "speed"
    kind: str                 # one of FIELD_KINDS
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None
    above_minimum: bool = False
    speed: float = 0.01
    structural: bool = False

    def clamp(self, x: float) -> float:
        """x brought into the allowed range (above an open minimum by a tenth of the drag speed)."""
        if self.minimum is not None:
            x = max(x, self.minimum + (self.speed / 10.0 if self.above_minimum else 0.0))
        if self.maximum is not None:
            x = min(x, self.maximum)
        return x


def field_of(s: Setting, path: Path, group: str, label: str, kind: str | None = None) -> Field:
    """The field of setting `s` at `path` (kind: the control's, where it is not the setting's: an argument's type)."""
    limit = s.limit
    bounds: dict[str, Any] = {} if limit is None else {
        "minimum": limit.minimum, "maximum": limit.maximum, "above_minimum": limit.open}
    return Field(path, group, label, kind or s.kind, s.choices, speed=s.step, structural=not s.live, **bounds)


def _listed(s: Setting, model: Any) -> bool:
    """Whether the panel shows setting s of a section whose model is `model`: a value the model holds (not `fov`,
    held as its focal length: SceneDocument.fields shows the file's), an optional one only where it is set."""
    if s.kind in ("text", "shape", "define") or not hasattr(model, s.key.split(".")[0]):
        return False
    return s.default is not None or s.required or getattr(model, s.key) is not None


def _replaced(settings: tuple[Setting, ...], model: Any) -> set[str]:
    """The keys a given optional value stands in place of (rotation where a quaternion is given)."""
    return {s.instead_of for s in settings if s.instead_of and _listed(s, model)}


def fields(scene: Scene) -> list[Field]:
    """Every editable value of `scene`, in the panel's order: camera, sun, lights, sky, floor, shadows, ao,
    march, outline, output, defines, then each object. Optional values the scene leaves out (sun.position,
    march.epsilon and omega, an object's trap_color) are listed only where it gives them."""
    out: list[Field] = []
    for section in SECTIONS:
        if section in ("", "objects"):
            continue
        if section == "defines":
            out += _define_fields(scene)
            continue
        models: list[tuple[str, Path, Any]] = [(section, (section,), getattr(scene, section))]
        if section == "lights":
            models = [(f"lights[{i}]", ("lights", i), light) for i, light in enumerate(scene.lights)]
        for group, at, model in models:
            out += [field_of(s, (*at, s.key), group, s.key) for s in settings_of(section) if _listed(s, model)]
    for i, obj in enumerate(scene.objects):
        out += _object_fields(i, obj)
    return out


def _define_fields(scene: Scene) -> list[Field]:
    """[defines]: an int or a float by how the value is written (SceneDocument.fields knows the file's bools)."""
    s = setting("defines", "NAME")
    out = []
    for name, text in scene.defines:
        is_float = any(c in text for c in ".eE")
        speed = (abs(float(text)) * 0.01 or 0.01) if is_float else 1.0
        out.append(Field(("defines", name), "defines", name, "float" if is_float else "int", speed=speed,
                         structural=not s.live))
    return out


def _object_fields(i: int, obj: SceneObject) -> list[Field]:
    group = f"objects[{i}] {obj.shape.name}"
    settings = settings_of("objects")
    replaced = _replaced(settings, obj)
    out: list[Field] = []
    for s in settings:
        keys = tuple(s.key.split("."))
        if s.kind == "args":
            names = [name for _, name in obj.overload.params]
            own = {r.names[0]: r.limit for r in rules_for(obj.shape.name, names) if r.limit is not None}
            for j, (glsl_type, name) in enumerate(obj.overload.params):
                field = field_of(s, ("objects", i, "args", j), group, name, glsl_type)
                limit = own.get(name)
                if limit is not None:   # the argument's own lower bound (a radius >= 0): drags stop there
                    field = replace(field, minimum=limit.minimum, above_minimum=limit.open)
                out.append(field)
        elif keys[0] == "animate_rotation" and obj.quaternion is not None:
            continue   # the loader animates only Euler rotations
        elif s.key not in replaced and _listed(s, obj):
            out.append(field_of(s, ("objects", i, *keys), group, s.key))
    return out
