"""The scene file (TOML, or JSON with the same structure), read into dataclasses with every default filled in.

The schema, every setting with its default and limits, is the table of scene/settings.py (docs/scenes.md is
written from it); the loader reads each section by it. Errors name the file, the line, the field
and what is allowed, as one line (SceneError, a ProjectError): `union.toml:12: objects[2].shape: unknown
primitive 'sdSpere' (did you mean sdSphere?)`."""

from __future__ import annotations

import datetime as dt
import difflib
import json
import math
import re
import sys
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path as FilePath
from typing import Any, NoReturn

from shadertoy_local import validate
from shadertoy_local.errors import ProjectError
from shadertoy_local.scene.arg_rules import broken_rule, by_name
from shadertoy_local.scene.catalog import Overload, Primitive, library_options, match_overload, primitives
from shadertoy_local.scene.locate import Locator, Path, json_locator, toml_locator
from shadertoy_local.scene.settings import COLOR_LIMIT, Limit, Setting, Vec3, default, limit_of, setting
from shadertoy_local.source.diagnostics import Diagnostic, toml_syntax_diagnostic
from shadertoy_local.textfile import read_source_text

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

class SceneError(ProjectError):
    """A scene file that cannot be used: one line naming the file, line, field and the fix."""


@dataclass(frozen=True)
class Wave:
    """value(t) = base + amplitude * sin(speed * t), per component."""

    amplitude: Vec3 = default("objects", "animate_position.amplitude")
    speed: float = default("objects", "animate_position.speed")

    @property
    def active(self) -> bool:
        return self.speed != 0.0 and any(a != 0.0 for a in self.amplitude)


# The model of each section; its fields are the section's settings (scene/settings.py: their meaning and defaults).

@dataclass(frozen=True)
class Camera:
    position: Vec3 = default("camera", "position")
    target: Vec3 = default("camera", "target")
    roll: float = default("camera", "roll")
    focal_length: float = default("camera", "focal_length")   # the file's fov, when it gives one, converted
    pixel_offset: tuple[float, float] = default("camera", "pixel_offset")


@dataclass(frozen=True)
class Sun:
    direction: Vec3 = default("sun", "direction")   # normalised when compiled
    color: Vec3 = default("sun", "color")
    position: Vec3 | None = default("sun", "position")


@dataclass(frozen=True)
class Light:
    position: Vec3
    color: Vec3 = default("lights", "color")
    intensity: float = default("lights", "intensity")


@dataclass(frozen=True)
class Sky:
    color: Vec3 = default("sky", "color")
    horizon: Vec3 = default("sky", "horizon")
    ground: Vec3 = default("sky", "ground")
    ambient: float = default("sky", "ambient")
    ambient_from: str = default("sky", "ambient_from")


@dataclass(frozen=True)
class Floor:
    enabled: bool = default("floor", "enabled")
    height: float = default("floor", "height")
    color: Vec3 = default("floor", "color")
    closed_form: bool = default("floor", "closed_form")


@dataclass(frozen=True)
class Shadows:
    enabled: bool = default("shadows", "enabled")
    kind: str = default("shadows", "kind")
    width: float = default("shadows", "width")
    tmin: float = default("shadows", "tmin")
    tmax: float = default("shadows", "tmax")


@dataclass(frozen=True)
class AO:
    enabled: bool = default("ao", "enabled")


@dataclass(frozen=True)
class March:
    max_steps: int = default("march", "max_steps")
    epsilon: float | None = default("march", "epsilon")   # None: the library's footprint test
    step_scale: float = default("march", "step_scale")
    omega: float | None = default("march", "omega")       # None: the library's default
    far_plane: float = default("march", "far_plane")
    max_distance: float = default("march", "max_distance")
    far_from: str = default("march", "far_from")
    budget: str = default("march", "budget")
    bounds: str = default("march", "bounds")


@dataclass(frozen=True)
class Outline:
    enabled: bool = default("outline", "enabled")
    width: float = default("outline", "width")
    color: Vec3 = default("outline", "color")


@dataclass(frozen=True)
class Output:
    gamma: float = default("output", "gamma")


@dataclass(frozen=True)
class SceneObject:
    shape: Primitive
    overload: Overload
    args: tuple[Any, ...]
    position: Vec3 = default("objects", "position")
    rotation: Vec3 = default("objects", "rotation")      # Euler degrees, qz * qy * qx (quat.glsl)
    quaternion: tuple[float, float, float, float] | None = default("objects", "quaternion")
    scale: float = default("objects", "scale")
    round: float = default("objects", "round")
    color: Vec3 = default("objects", "color")
    trap_color: Vec3 | None = default("objects", "trap_color")
    op: str = default("objects", "op")
    smooth: float = default("objects", "smooth")
    repeat: float = default("objects", "repeat")
    animate_position: Wave = Wave()
    animate_rotation: Wave = Wave(default("objects", "animate_rotation.amplitude"),
                                  default("objects", "animate_rotation.speed"))
    line: int = 0   # the file line of its [[objects]] (not a setting)


@dataclass(frozen=True)
class Scene:
    path: FilePath | None
    name: str = default("", "name")
    camera: Camera = Camera()
    sun: Sun = Sun()
    lights: tuple[Light, ...] = ()
    sky: Sky = Sky()
    floor: Floor = Floor()
    shadows: Shadows = Shadows()
    ao: AO = AO()
    march: March = March()
    outline: Outline = Outline()
    output: Output = Output()
    objects: tuple[SceneObject, ...] = field(default=())
    defines: tuple[tuple[str, str], ...] = ()      # [defines]: library options, NAME = value, in file order

    def without_bounds(self) -> Scene:
        """The same scene marched as classic sphere tracing does: `[march] bounds = "off"` and `[floor] closed_form =
        false`, so every ray is marched whole and map() never skips an object."""
        return replace(self, march=replace(self.march, bounds="off"), floor=replace(self.floor, closed_form=False))

    @property
    def animated(self) -> bool:
        return any(o.animate_position.active or o.animate_rotation.active for o in self.objects)


# ---- reading ------------------------------------------------------------------------------------------------

class _Table:
    """One table of the file, read with location-aware errors; unknown keys are an error."""

    def __init__(self, data: Any, path: Path, ctx: _Context, *, given: bool = True) -> None:
        self.ctx = ctx
        self.path = path
        self.given = given   # whether the file has this table (False: read as an empty one)
        if not isinstance(data, dict):
            ctx.fail(path, f"expected a table (key = value pairs), got {_kind(data)}")
        self.data: dict[str, Any] = data
        self.used: set[str] = set()
        self.known: set[str] = set()   # fields this table allows beyond those read (for the "allowed here" hint)

    def _get(self, key: str) -> Any:
        self.used.add(key)
        return self.data.get(key)

    def has(self, key: str) -> bool:
        self.known.add(key)  # an optional field asked about is one this table allows, even when absent
        return key in self.data

    def number(self, key: str, default: float) -> float:
        """The number at key (default when absent), within its LIMITS entry if it has one."""
        v = self._get(key)
        if v is None:
            return default
        where = (*self.path, key)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.ctx.fail(where, f"expected a number, got {_kind(v)}")
        if not math.isfinite(v):
            self.ctx.fail(where, f"expected a finite number, got {_short(v)}")
        limit = limit_of(where) or Limit()
        if limit.minimum is not None and not limit.open and v < limit.minimum:
            self.ctx.fail(where, f"must be at least {limit.minimum:g}, got {v:g}")
        if limit.minimum is not None and limit.open and v <= limit.minimum:
            self.ctx.fail(where, f"must be greater than {limit.minimum:g}, got {v:g}")
        if limit.maximum is not None and v > limit.maximum:
            self.ctx.fail(where, f"must be at most {limit.maximum:g}, got {v:g}")
        return float(v)

    def integer(self, key: str, default: int) -> int:
        """The whole number at key (default when absent), within its LIMITS entry (which every integer has)."""
        v = self._get(key)
        if v is None:
            return default
        limit = limit_of((*self.path, key))
        assert limit and limit.minimum is not None and limit.maximum is not None, f"{key}: no LIMITS range"
        low, high = int(limit.minimum), int(limit.maximum)
        if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
            self.ctx.fail((*self.path, key), f"expected a whole number from {low} to {high}, got {v!r}")
        return int(v)

    def vec(self, key: str, n: int, default: Any) -> Any:
        v = self._get(key)
        if v is None:
            return default
        if not _is_vec(v, n):
            self.ctx.fail((*self.path, key), f"expected a list of {n} numbers, e.g. {_example(n)}, got {_short(v)}")
        return tuple(float(x) for x in v)

    def color(self, key: str, default: Vec3 | None) -> Vec3:
        c = self.vec(key, 3, default)
        if c is not None and any(x < (COLOR_LIMIT.minimum or 0.0) for x in c):
            self.ctx.fail((*self.path, key), f"colour components must be >= 0 (linear 0..1), got {list(c)}")
        return c

    def boolean(self, key: str, default: bool) -> bool:
        v = self._get(key)
        if v is None:
            return default
        if not isinstance(v, bool):
            self.ctx.fail((*self.path, key), f"expected true or false, got {_short(v)}")
        return v

    def choice(self, key: str, options: tuple[str, ...], default: str) -> str:
        v = self._get(key)
        if v is None:
            return default
        if v not in options:
            self.ctx.fail((*self.path, key), f"expected one of {', '.join(options)}, got {_short(v)}")
        return str(v)

    def text(self, key: str, default: str) -> str:
        v = self._get(key)
        if v is None:
            return default
        if not isinstance(v, str):
            self.ctx.fail((*self.path, key), f"expected a string, got {_kind(v)}")
        bad = next((c for c in v if unicodedata.category(c) in ("Cc", "Zl", "Zp")), None)
        if bad is not None:  # a newline or NUL would end the generated GLSL's header comment
            self.ctx.fail((*self.path, key), f"must be one line of printable text, got {_short(v)} (holds "
                          f"{bad!r}, a control character)")
        return v

    def table(self, key: str) -> _Table:
        self.used.add(key)
        return _Table(self.data.get(key, {}), (*self.path, key), self.ctx, given=key in self.data)

    def read(self, s: Setting, fallback: Any = None) -> Any:
        """The value of setting `s` (a key of this table, the last part of a dotted one): the file's, checked by
        its kind and limits, else `fallback` or the setting's default (an `enabled` that the table's presence
        turns on: whether the file has the table). None for an optional or required one the file leaves out."""
        key = s.key.rpartition(".")[2]
        if fallback is None:
            fallback = self.given if s.present else s.default
        if s.kind in ("vec2", "vec3", "vec4"):
            return self.vec(key, int(s.kind[3]), fallback)
        readers: dict[str, Callable[[str, Any], Any]] = {
            "float": self.number, "int": self.integer, "color": self.color, "bool": self.boolean, "text": self.text,
            "choice": lambda k, d: self.choice(k, s.choices, d)}
        return readers[s.kind](key, fallback)

    def done(self, allowed_extra: tuple[str, ...] = ()) -> None:
        for key in self.data:
            if key not in self.used and key not in allowed_extra:
                allowed = sorted(self.used | self.known | set(allowed_extra))
                near = difflib.get_close_matches(key, allowed, n=1)
                hint = f" (did you mean {near[0]}?)" if near else ""
                self.ctx.fail((*self.path, key), f"unknown field{hint}; allowed here: {', '.join(allowed)}")


@dataclass
class _Context:
    name: str
    locator: Locator

    def fail(self, path: Path, message: str) -> NoReturn:
        line, column = self.locator.where(path)
        text = f"{dotted(path)}: {message}"
        raise SceneError(f"{self.name}:{line}: {text}", Diagnostic("error", text, self.name, line, column))


def dotted(path: Path) -> str:
    """A field path as the error messages spell it: ("objects", 2, "args") -> objects[2].args."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or "(top level)"


def _kind(v: Any) -> str:
    return {bool: "true/false", int: "a number", float: "a number", str: "a string", list: "a list",
            dict: "a table", dt.date: "a date", dt.datetime: "a date-time", dt.time: "a time of day"}.get(
                type(v), type(v).__name__)


def _short(v: Any) -> str:
    """A value as the file spells it (TOML dates and nan included), cut to 40 characters."""
    text = _spell(v, 3)
    return text if len(text) <= 40 else text[:37] + "..."


def _spell(v: Any, depth: int) -> str:
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, (dt.date, dt.time)):  # dt.datetime is a dt.date
        return v.isoformat()
    if isinstance(v, list):
        return "[" + (", ".join(_spell(x, depth - 1) for x in v[:8]) if depth else "...") + "]"
    if isinstance(v, dict):
        return "{" + (", ".join(f"{k} = {_spell(x, depth - 1)}" for k, x in list(v.items())[:8])
                      if depth else "...") + "}"
    return repr(v)


def _check_finite(data: Any, ctx: _Context) -> None:
    """Refuse nan and inf anywhere in the file, with its line: no field has a use for them, and they would reach
    the generated GLSL as `nan.0`. Iterative, so a deeply nested file cannot exhaust the stack."""
    stack: list[tuple[Any, Path]] = [(data, ())]
    while stack:
        value, where = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            ctx.fail(where, f"expected a finite number, got {_spell(value, 0)}")
        if isinstance(value, dict):  # pushed last first, so the file's first bad value is the one reported
            stack += reversed([(v, (*where, str(k))) for k, v in value.items()])
        elif isinstance(value, list):
            stack += reversed([(v, (*where, i)) for i, v in enumerate(value)])


def _is_vec(v: Any, n: int) -> bool:
    return (isinstance(v, list) and len(v) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v))


def _example(n: int) -> str:
    return str([0, 1, 0, 1][:n]) if n > 1 else "0.5"


def parse_scene_text(text: str, name: str, *, fmt: str, path: FilePath | None = None) -> Scene:
    """A Scene from TOML or JSON text; `name` is how errors name the file."""
    if fmt == "toml":
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            diagnostic = toml_syntax_diagnostic(name, text, exc)
            raise SceneError(diagnostic.format(with_source=False), diagnostic) from None
        except RecursionError:
            raise SceneError(f"{name}: TOML nested too deeply to be a scene file") from None
        except ValueError as exc:  # e.g. an integer literal longer than Python converts
            raise SceneError(f"{name}: not usable TOML: {exc}") from None
        locator = toml_locator(text)
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SceneError(f"{name}:{exc.lineno}: not valid JSON: {exc.msg}",
                             Diagnostic("error", f"not valid JSON: {exc.msg}", name, exc.lineno, exc.colno)) from None
        except RecursionError:
            raise SceneError(f"{name}: JSON nested too deeply to be a scene file") from None
        except ValueError as exc:  # e.g. an integer literal longer than Python converts
            raise SceneError(f"{name}: not usable JSON: {exc}") from None
        locator = json_locator(text)
    ctx = _Context(name, locator)
    _check_finite(data, ctx)
    top = _Table(data, (), ctx)
    scene = _read(top, path)
    top.done()
    return scene


def load_scene(path: str | FilePath) -> Scene:
    """Read a scene file (.toml or .json); SceneError names the file, line and field of any problem."""
    p = validate.path("path", path)
    text = read_source_text(p)
    return parse_scene_text(text, str(p), fmt="json" if p.suffix.lower() == ".json" else "toml", path=p)


def _section(t: _Table, cls: type, **rules: Callable[[], Any]) -> Any:
    """The dataclass `cls` of the section t: each field the value of its setting, read in the dataclass's order (so
    a file with several problems is told of the same first one), or given by a rule of its own."""
    section = str(t.path[0]) if t.path else ""
    return cls(**{f.name: rules[f.name]() if f.name in rules else t.read(setting(section, f.name))
                  for f in fields(cls)})


def _wave(t: _Table, key: str) -> Wave:
    """An object's animate_position or animate_rotation: { amplitude = [x, y, z], speed = s }."""
    parts = [setting("objects", f"{key}.{name}") for name in ("amplitude", "speed")]
    if not t.has(key):
        t.used.add(key)
        return Wave(*(s.default for s in parts))
    w = t.table(key)
    out = Wave(*(w.read(s) for s in parts))
    w.done()
    return out


def _bound_mode(m: _Table) -> str:
    """[march] bounds: one of BOUND_MODES, or true / false (the form before the modes) for "auto" / "off"."""
    value = m._get("bounds")
    if isinstance(value, bool):
        return "auto" if value else "off"
    return m.read(setting("march", "bounds"))


def _camera(c: _Table) -> Camera:
    focal = c.read(setting("camera", "focal_length"))
    if c.has("fov"):
        if c.has("focal_length"):
            c.ctx.fail((*c.path, "fov"), "give focal_length or fov, not both")
        fov = c.read(setting("camera", "fov"))
        if fov is not None:   # JSON's null: as if absent
            focal = 1.0 / math.tan(math.radians(fov) / 2.0)
    camera: Camera = _section(c, Camera, focal_length=lambda: focal)
    if camera.position == camera.target:
        c.ctx.fail((*c.path, "target"), "the camera target must differ from its position")
    return camera


def _sun(s: _Table) -> Sun:
    position = s.read(setting("sun", "position"))
    sun: Sun = _section(s, Sun, direction=lambda: s.read(setting("sun", "direction"), position),
                        position=lambda: position)
    if not any(sun.direction):
        s.ctx.fail((*s.path, "direction"), "the sun direction must not be zero")
    return sun


def _entries(top: _Table, key: str) -> list[_Table]:
    """The tables of [[lights]] or [[objects]]."""
    raw = top._get(key) or []
    if not isinstance(raw, list):
        top.ctx.fail((key,), f"expected [[{key}]] tables")
    return [_Table(entry, (key, i), top.ctx) for i, entry in enumerate(raw)]


def _light(lt: _Table) -> Light:
    if lt.read(setting("lights", "position")) is None:
        lt.ctx.fail(lt.path, "a light needs a position = [x, y, z]")
    light: Light = _section(lt, Light)
    return light


def _shadows(sh: _Table) -> Shadows:
    shadows: Shadows = _section(sh, Shadows)
    if shadows.tmax <= shadows.tmin:
        sh.ctx.fail((*sh.path, "tmax"), f"must be greater than tmin ({shadows.tmin:g})")
    return shadows


def _read(top: _Table, path: FilePath | None) -> Scene:
    name = top.read(setting("", "name"), path.stem if path else None)

    def section(key: str, cls: type, read: Callable[[_Table], Any] | None = None) -> Any:
        t = top.table(key)
        value = read(t) if read else _section(t, cls)
        t.done()
        return value

    camera, sun = section("camera", Camera, _camera), section("sun", Sun, _sun)
    lights = []
    for lt in _entries(top, "lights"):
        lights.append(_light(lt))
        lt.done()
    sky, floor = section("sky", Sky), section("floor", Floor)
    shadows, ao = section("shadows", Shadows, _shadows), section("ao", AO)
    march = section("march", March, lambda m: _section(m, March, bounds=lambda: _bound_mode(m)))
    outline, output = section("outline", Outline), section("output", Output)
    objects = tuple(_object(t) for t in _entries(top, "objects"))
    if not objects and not floor.enabled:
        top.ctx.fail(("objects",), "the scene has nothing to draw: add [[objects]] or a [floor]")
    return Scene(path, name, camera, sun, tuple(lights), sky, floor, shadows, ao, march, outline, output, objects,
                 _defines(top.table("defines")))


def _defines(t: _Table) -> tuple[tuple[str, str], ...]:
    """[defines]: NAME = number or true/false, emitted as #define NAME value before the library's includes."""
    out = []
    for key, value in t.data.items():
        t.used.add(key)
        where = (*t.path, key)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key):
            t.ctx.fail(where, "a define's name must be a GLSL identifier (letters, digits, _)")
        if key not in library_options():
            t.ctx.fail(where, f"{key!r} is not an option of the library{_define_hint(key)}: [defines] sets the "
                              "library's #ifndef options, e.g. RM_MAX_STEPS or RM_NORMAL_EPS (docs/scenes.md)")
        if isinstance(value, bool):
            text = "1" if value else "0"
        elif isinstance(value, (int, float)) and math.isfinite(value):
            text = repr(value)   # an int stays an int; a finite float's repr has a "." or an "e": a GLSL float
        else:
            t.ctx.fail(where, f"expected a number or true/false (the value of #define {key}), got {_short(value)}")
        out.append((key, text))
    return tuple(out)



def _define_hint(key: str) -> str:
    """Where a name that is no library option probably belongs: a scene section's setting, or a near option."""
    sections = {"camera": Camera, "sun": Sun, "sky": Sky, "floor": Floor, "shadows": Shadows, "ao": AO,
                "march": March, "outline": Outline, "output": Output}
    owners = [name for name, cls in sections.items() if key.lower() in {f.name for f in fields(cls)}]
    if owners:
        return f" ({key.lower()} is a [{owners[0]}] setting: write it there)"
    near = difflib.get_close_matches(key.upper(), sorted(library_options()), n=1)
    return f" (did you mean {near[0]}?)" if near else ""


def _object(t: _Table) -> SceneObject:
    table = primitives()
    shape_name = t.text("shape", "")
    if not shape_name:
        t.ctx.fail(t.path, "an object needs shape = \"<primitive>\", e.g. \"sphere\" or \"sdRoundBox\"")
    if shape_name not in table:
        names = sorted(table)
        near = difflib.get_close_matches(shape_name, names, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        t.ctx.fail((*t.path, "shape"), f"unknown primitive {shape_name!r}{hint}; the primitives: "
                   + ", ".join(sorted({p.name for p in table.values()})))
    prim = table[shape_name]
    raw_args = t._get("args")
    args = raw_args if isinstance(raw_args, list) else ([] if raw_args is None else [raw_args])
    overload = match_overload(prim, args)
    if overload is None:
        forms = " or ".join(ov.describe(prim.name) for ov in prim.overloads)
        t.ctx.fail((*t.path, "args"), f"{prim.name} takes {forms}; give args = [...] with those values in "
                   f"order (numbers for float, lists for vec2/vec3), got {_short(args)}")
    broken = broken_rule(prim.name, by_name(overload.params, args))
    if broken is not None:
        names = [name for _, name in overload.params]
        values = ", ".join(f"{n} = {_short(args[names.index(n)])}" for n in broken.names)
        t.ctx.fail((*t.path, "args", names.index(broken.names[0])),
                   f"{overload.describe(prim.name)} needs {broken.text}, got {values}")
    quaternion = t.read(setting("objects", "quaternion"))
    if quaternion is not None and t.has("rotation"):
        t.ctx.fail((*t.path, "quaternion"), "give rotation (Euler degrees) or quaternion, not both")
    if quaternion is not None and not any(quaternion):
        t.ctx.fail((*t.path, "quaternion"), "the quaternion must not be zero")
    obj: SceneObject = _section(
        t, SceneObject, shape=lambda: prim, overload=lambda: overload,
        args=lambda: tuple(tuple(a) if isinstance(a, list) else float(a) for a in args),
        quaternion=lambda: quaternion, animate_position=lambda: _wave(t, "animate_position"),
        animate_rotation=lambda: _wave(t, "animate_rotation"), line=lambda: t.ctx.locator.line_of(t.path))
    if obj.quaternion is not None and obj.animate_rotation.active:
        t.ctx.fail((*t.path, "animate_rotation"), "animate a rotation given in Euler degrees (rotation = [...])")
    t.done()
    return obj
