"""The scene file (TOML, or JSON with the same structure), read into dataclasses with every default filled in.

The schema, with every field and its default, is in docs/scenes.md. Errors name the file, the line, the field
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
from dataclasses import dataclass, field, replace
from pathlib import Path as FilePath
from typing import Any, NoReturn

from shadertoy_local import validate
from shadertoy_local.errors import ProjectError
from shadertoy_local.scene.catalog import Overload, Primitive, match_overload, primitives
from shadertoy_local.scene.locate import Locator, Path, json_locator, toml_locator
from shadertoy_local.source.diagnostics import Diagnostic, toml_syntax_diagnostic
from shadertoy_local.textfile import read_source_text

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

Vec3 = tuple[float, float, float]
OPS = ("union", "subtraction", "intersection")
SHADOW_KINDS = ("soft", "hard")
AMBIENT_FROM = ("normal", "view")        # which direction the sky colour of a surface's ambient light is taken in
FAR_FROM = ("camera", "origin")          # what the far plane's distance is measured from
BUDGET_POLICIES = ("best", "miss", "last")  # a primary ray that runs out of steps (raymarch/config.glsl)
# How a compiled scene uses its objects' bounds (scene/plan.py choose_bounds): "auto" chooses per scene; "span" marches
# each primary ray from its first entry into a bound to its last exit; "regions" marches each bound's interval apart
# and skips far objects in map(); "off" marches every ray whole. true and false read as "auto" and "off".
BOUND_MODES = ("auto", "span", "regions", "off")


@dataclass(frozen=True)
class Limit:
    """The range a scene-file number may take: at least `minimum` (more than it when `open`), at most `maximum`."""

    minimum: float | None = None
    maximum: float | None = None
    open: bool = False


# Every limited number of a scene file, by section and key ("lights" and "objects" for each of their tables): the
# loader refuses what lies outside (_Table.number, _Table.integer), the panel's fields clamp to the same range
# (edit.fields). Colours have COLOR_LIMIT per component.
LIMITS: dict[tuple[str, str], Limit] = {
    ("camera", "focal_length"): Limit(0.0, open=True),
    ("camera", "fov"): Limit(0.0, 179.0, open=True),
    ("lights", "intensity"): Limit(0.0),
    ("sky", "ambient"): Limit(0.0),
    ("shadows", "width"): Limit(0.0, open=True),
    ("shadows", "tmin"): Limit(0.0),
    ("shadows", "tmax"): Limit(0.0, open=True),   # and more than tmin
    ("march", "max_steps"): Limit(1, 100_000),
    ("march", "epsilon"): Limit(0.0, open=True),
    ("march", "step_scale"): Limit(0.0, 1.0, open=True),
    ("march", "omega"): Limit(1.0, 2.0),
    ("march", "far_plane"): Limit(0.0, open=True),
    ("march", "max_distance"): Limit(0.0, open=True),
    ("outline", "width"): Limit(0.0, open=True),
    ("output", "gamma"): Limit(0.0, open=True),
    ("objects", "scale"): Limit(0.0, open=True),
    ("objects", "round"): Limit(0.0),
    ("objects", "smooth"): Limit(0.0),
    ("objects", "repeat"): Limit(0.0),
}
COLOR_LIMIT = Limit(0.0)


def limit_of(path: tuple[str | int, ...]) -> Limit | None:
    """The Limit of the value at a field path such as ("march", "omega") or ("objects", 2, "scale"), if it has one
    (a value nested deeper, such as an animation's speed, has none)."""
    names = tuple(p for p in path if isinstance(p, str))
    return LIMITS.get((names[0], names[1])) if len(names) == 2 else None


class SceneError(ProjectError):
    """A scene file that cannot be used: one line naming the file, line, field and the fix."""


@dataclass(frozen=True)
class Wave:
    """value(t) = base + amplitude * sin(speed * t), per component."""

    amplitude: Vec3 = (0.0, 0.0, 0.0)
    speed: float = 0.0

    @property
    def active(self) -> bool:
        return self.speed != 0.0 and any(a != 0.0 for a in self.amplitude)


@dataclass(frozen=True)
class Camera:
    position: Vec3 = (0.0, 1.0, -6.0)
    target: Vec3 = (0.0, 1.0, 0.0)
    roll: float = 0.0            # degrees
    focal_length: float = 2.0    # rays normalize(vec3(uv, f)), uv in [-1, 1] vertically (fov 53.13 degrees)
    pixel_offset: tuple[float, float] = (0.0, 0.0)   # a pixel's ray goes through fragCoord + this (pixels)


@dataclass(frozen=True)
class Sun:
    direction: Vec3 = (4.87, 25.34, -28.97)   # toward the sun; normalised when compiled
    color: Vec3 = (0.98, 1.0, 0.9)
    position: Vec3 | None = None              # a sun at this point: surfaces are lit from normalize(position - p)


@dataclass(frozen=True)
class Light:
    position: Vec3
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0


@dataclass(frozen=True)
class Sky:
    color: Vec3 = (0.08, 0.39, 1.0)            # the course's backgroundColor: the zenith
    horizon: Vec3 = (0.7, 0.75, 0.85)          # backgroundColor2
    ground: Vec3 = (0.418, 0.394, 0.372)       # backgroundColor3: below the horizon
    ambient: float = 0.35                      # how much the sky lights surfaces (times AO)
    ambient_from: str = "normal"               # the sky colour in the normal's direction, or the view ray's


@dataclass(frozen=True)
class Floor:
    enabled: bool = False
    height: float = 0.0
    color: Vec3 = (0.5, 0.5, 0.5)
    closed_form: bool = True   # rays that meet no bound before the floor hit it exactly, unmarched (scene/plan.py)


@dataclass(frozen=True)
class Shadows:
    enabled: bool = True
    kind: str = "soft"
    width: float = 0.05      # penumbra width (the course's softShadowK): the library's k is 1 / width
    tmin: float = 0.001
    tmax: float = 5.0


@dataclass(frozen=True)
class AO:
    enabled: bool = True


@dataclass(frozen=True)
class March:
    max_steps: int = 100
    epsilon: float | None = None   # an absolute hit threshold (the course's 0.01); None: the library's footprint test
    step_scale: float = 1.0        # the course's marchingStep
    omega: float | None = None     # over-relaxation; None: the library's default
    far_plane: float = 700.0       # hits beyond it show the sky
    max_distance: float = 1000.0   # rays stop here
    far_from: str = "camera"       # the far plane is a distance along the ray, or |p| from the world origin
    budget: str = "best"           # a ray that runs out of steps: best candidate, miss, or hit at the last t
    bounds: str = "auto"           # BOUND_MODES: how rays use the objects' bounds


@dataclass(frozen=True)
class Outline:
    enabled: bool = False
    width: float = 0.05
    color: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Output:
    gamma: float = 0.4545    # exponent applied to the linear colour


@dataclass(frozen=True)
class SceneObject:
    shape: Primitive
    overload: Overload
    args: tuple[Any, ...]
    position: Vec3 = (0.0, 0.0, 0.0)
    rotation: Vec3 = (0.0, 0.0, 0.0)               # Euler degrees, qz * qy * qx (quat.glsl)
    quaternion: tuple[float, float, float, float] | None = None
    scale: float = 1.0
    round: float = 0.0                             # opRound: grown by this
    color: Vec3 = (0.8, 0.8, 0.8)
    trap_color: Vec3 | None = None                 # fractals: colour mixed in by the shape's orbit trap
    op: str = "union"
    smooth: float = 0.0                            # the library's k (k *= 4 form); 0: sharp
    repeat: float = 0.0                            # period of infinite repetition; 0: none
    animate_position: Wave = Wave()
    animate_rotation: Wave = Wave()                # amplitude in degrees
    line: int = 0


@dataclass(frozen=True)
class Scene:
    path: FilePath | None
    name: str = "scene"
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

    def __init__(self, data: Any, path: Path, ctx: _Context) -> None:
        self.ctx = ctx
        self.path = path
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

    def color(self, key: str, default: Vec3) -> Vec3:
        c = self.vec(key, 3, default)
        if any(x < (COLOR_LIMIT.minimum or 0.0) for x in c):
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
        return _Table(self.data.get(key, {}), (*self.path, key), self.ctx)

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


def _wave(t: _Table, key: str) -> Wave:
    if not t.has(key):
        t.used.add(key)
        return Wave()
    w = t.table(key)
    out = Wave(w.vec("amplitude", 3, (0.0, 0.0, 0.0)), w.number("speed", 0.0))
    w.done()
    return out


def _bound_mode(m: _Table) -> str:
    """[march] bounds: one of BOUND_MODES, or true / false (the form before the modes) for "auto" / "off"."""
    if isinstance(m._get("bounds"), bool):
        return "auto" if m.boolean("bounds", True) else "off"
    return m.choice("bounds", BOUND_MODES, "auto")


def _read(top: _Table, path: FilePath | None) -> Scene:
    name = top.text("name", path.stem if path else "scene")
    c = top.table("camera")
    focal = c.number("focal_length", 2.0)
    if c.has("fov"):
        if c.has("focal_length"):
            c.ctx.fail((*c.path, "fov"), "give focal_length or fov, not both")
        fov = c.number("fov", 53.13)
        focal = 1.0 / math.tan(math.radians(fov) / 2.0)
    camera = Camera(c.vec("position", 3, Camera.position), c.vec("target", 3, Camera.target),
                    c.number("roll", 0.0), focal, c.vec("pixel_offset", 2, Camera.pixel_offset))
    if camera.position == camera.target:
        c.ctx.fail((*c.path, "target"), "the camera target must differ from its position")
    c.done()
    s = top.table("sun")
    position = s.vec("position", 3, None) if s.has("position") else None
    direction = s.vec("direction", 3, position if position is not None else Sun.direction)
    sun = Sun(direction, s.color("color", Sun.color), position)
    if not any(sun.direction):
        s.ctx.fail((*s.path, "direction"), "the sun direction must not be zero")
    s.done()
    lights = []
    raw_lights = top._get("lights") or []
    if not isinstance(raw_lights, list):
        top.ctx.fail(("lights",), "expected [[lights]] tables")
    for i, raw in enumerate(raw_lights):
        lt = _Table(raw, ("lights", i), top.ctx)
        if not lt.has("position"):
            lt.ctx.fail(lt.path, "a light needs a position = [x, y, z]")
        lights.append(Light(lt.vec("position", 3, None), lt.color("color", (1.0, 1.0, 1.0)),
                            lt.number("intensity", 1.0)))
        lt.done()
    k = top.table("sky")
    sky = Sky(k.color("color", Sky.color), k.color("horizon", Sky.horizon), k.color("ground", Sky.ground),
              k.number("ambient", Sky.ambient), k.choice("ambient_from", AMBIENT_FROM, "normal"))
    k.done()
    f = top.table("floor")
    floor = Floor(f.boolean("enabled", top.has("floor")), f.number("height", 0.0), f.color("color", Floor.color),
                  f.boolean("closed_form", Floor.closed_form))
    f.done()
    sh = top.table("shadows")
    shadows = Shadows(sh.boolean("enabled", True), sh.choice("kind", SHADOW_KINDS, "soft"),
                      sh.number("width", Shadows.width), sh.number("tmin", Shadows.tmin),
                      sh.number("tmax", Shadows.tmax))
    if shadows.tmax <= shadows.tmin:
        sh.ctx.fail((*sh.path, "tmax"), f"must be greater than tmin ({shadows.tmin:g})")
    sh.done()
    a = top.table("ao")
    ao = AO(a.boolean("enabled", True))
    a.done()
    m = top.table("march")
    march = March(m.integer("max_steps", 100),
                  m.number("epsilon", 0.0) if m.has("epsilon") else None,
                  m.number("step_scale", 1.0),
                  m.number("omega", 1.0) if m.has("omega") else None,
                  m.number("far_plane", 700.0), m.number("max_distance", 1000.0),
                  m.choice("far_from", FAR_FROM, "camera"), m.choice("budget", BUDGET_POLICIES, "best"),
                  _bound_mode(m))
    m.done()
    o = top.table("outline")
    outline = Outline(o.boolean("enabled", top.has("outline")), o.number("width", 0.05),
                      o.color("color", (0.0, 0.0, 0.0)))
    o.done()
    out = top.table("output")
    output = Output(out.number("gamma", 0.4545))
    out.done()
    raw_objects = top._get("objects") or []
    if not isinstance(raw_objects, list):
        top.ctx.fail(("objects",), "expected [[objects]] tables")
    objects = tuple(_object(_Table(raw, ("objects", i), top.ctx)) for i, raw in enumerate(raw_objects))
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
        if isinstance(value, bool):
            text = "1" if value else "0"
        elif isinstance(value, (int, float)) and math.isfinite(value):
            text = repr(value)   # an int stays an int; a finite float's repr has a "." or an "e": a GLSL float
        else:
            t.ctx.fail(where, f"expected a number or true/false (the value of #define {key}), got {_short(value)}")
        out.append((key, text))
    return tuple(out)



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
    quaternion = t.vec("quaternion", 4, None) if t.has("quaternion") else None
    if quaternion is not None and t.has("rotation"):
        t.ctx.fail((*t.path, "quaternion"), "give rotation (Euler degrees) or quaternion, not both")
    if quaternion is not None and not any(quaternion):
        t.ctx.fail((*t.path, "quaternion"), "the quaternion must not be zero")
    obj = SceneObject(
        shape=prim, overload=overload, args=tuple(tuple(a) if isinstance(a, list) else float(a) for a in args),
        position=t.vec("position", 3, (0.0, 0.0, 0.0)), rotation=t.vec("rotation", 3, (0.0, 0.0, 0.0)),
        quaternion=quaternion, scale=t.number("scale", 1.0), round=t.number("round", 0.0),
        color=t.color("color", (0.8, 0.8, 0.8)),
        trap_color=t.color("trap_color", (0.0, 0.0, 0.0)) if t.has("trap_color") else None,
        op=t.choice("op", OPS, "union"), smooth=t.number("smooth", 0.0),
        repeat=t.number("repeat", 0.0), animate_position=_wave(t, "animate_position"),
        animate_rotation=_wave(t, "animate_rotation"), line=t.ctx.locator.line_of(t.path))
    if obj.quaternion is not None and obj.animate_rotation.active:
        t.ctx.fail((*t.path, "animate_rotation"), "animate a rotation given in Euler degrees (rotation = [...])")
    t.done()
    return obj
