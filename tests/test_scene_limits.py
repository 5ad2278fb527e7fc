"""One table of the scene file's settings (scene/settings.py SETTINGS, and its LIMITS): the loader refuses exactly
what it refuses and fills in its defaults, the model's dataclasses hold its defaults, the panel's fields clamp to
its ranges and take its kinds, steps and live flags, the live shader's uniforms are its live settings,
docs/scenes.md's table is written from it, and no limit or default is written by hand anywhere else in the scene
package."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import Any

import pytest

from shadertoy_local.scene import SceneError, parse_scene_text
from shadertoy_local.scene.arg_rules import rules_for
from shadertoy_local.scene.edit import fields
from shadertoy_local.scene.glsl import live_values
from shadertoy_local.scene.settings import (
    COLOR_LIMIT,
    LIMITS,
    SETTINGS,
    Limit,
    default,
    limit_of,
    setting,
    settings_of,
)

ROOT = Path(__file__).resolve().parent.parent
SCENE_DIR = ROOT / "shadertoy_local" / "scene"
BASE = '[[objects]]\nshape = "sphere"\nargs = [1.0]\n'


def scene_with(section: str, key: str, value: float):
    """A scene whose section.key is value (objects and lights get one table each)."""
    if section == "objects":
        text = BASE + f"{key} = {value!r}\n"
    elif section == "lights":
        text = BASE + f"[[lights]]\nposition = [1.0, 2.0, 3.0]\n{key} = {value!r}\n"
    elif key == "tmax":   # must also exceed tmin, whose default is above 0
        text = BASE + f"[{section}]\ntmin = 0.0\n{key} = {value!r}\n"
    else:
        text = BASE + f"[{section}]\n{key} = {value!r}\n"
    return parse_scene_text(text, "s.toml", fmt="toml")


def outside(limit: Limit) -> list[float]:
    out = []
    if limit.minimum is not None:
        out.append(limit.minimum if limit.open else limit.minimum - 0.5)
    if limit.maximum is not None:
        out.append(limit.maximum + 0.5)
    return out


@pytest.mark.parametrize(("section", "key"), sorted(LIMITS))
def test_the_loader_refuses_what_the_table_refuses_and_takes_its_bounds(section, key):
    limit = LIMITS[(section, key)]
    integer = key == "max_steps"
    for bad in outside(limit):
        with pytest.raises(SceneError, match=rf"{section}(\[0\])?\.{key}"):
            scene_with(section, key, int(bad) if integer and bad == int(bad) else bad)
    low = limit.minimum or 0.0
    inside = [low + 0.5 if limit.maximum is None else (low + limit.maximum) / 2]
    inside += [b for b in (None if limit.open else limit.minimum, limit.maximum) if b is not None]
    for good in inside:
        scene_with(section, key, int(good) if integer else good)


def test_the_panel_fields_clamp_to_the_loaders_limits():
    text = (BASE + 'trap_color = [1.0, 0.0, 0.0]\n[[lights]]\nposition = [1.0, 2.0, 3.0]\n'
            "[march]\nepsilon = 0.01\nomega = 1.2\n[outline]\nenabled = true\n")
    scene = parse_scene_text(text, "s.toml", fmt="toml")
    found = fields(scene)
    limited = 0
    for f in found:
        limit = COLOR_LIMIT if f.kind == "color" else limit_of(f.path)
        if f.path[2:3] == ("args",):   # a primitive's argument: its own lower bound (scene/arg_rules.py)
            obj = scene.objects[f.path[1]]
            name = obj.overload.params[f.path[3]][1]
            limit = next((r.limit for r in rules_for(obj.shape.name, (name,)) if r.limit is not None), None)
        if limit is None:
            assert f.minimum is None and f.maximum is None, f
            continue
        limited += 1
        assert (f.minimum, f.maximum, f.above_minimum) == (limit.minimum, limit.maximum, limit.open), f
    covered = {(str(f.path[0]), str(f.path[-1])) for f in found if f.kind != "color"}
    assert set(LIMITS) - covered == {("camera", "fov")}   # fov is a field only where the file gives it
    assert limited >= len(LIMITS)


def test_no_limit_is_written_by_hand_in_the_scene_package():
    """minimum=, maximum= and above= with a number belong in LIMITS alone."""
    by_hand = re.compile(r"\b(?:minimum|maximum|above|above_minimum)\s*=\s*(?:-?\d|True)")
    found = [f"{path.name}:{n}: {line.strip()}" for path in sorted(SCENE_DIR.glob("*.py"))
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if by_hand.search(line)]
    assert not found, "\n".join(found)


# A scene that gives every optional value: a sun position, epsilon, omega, a light, a floor, an outline, a trap
# colour, an object turned by a quaternion and one by Euler angles, both animated where the loader allows.
FULL = (BASE + 'trap_color = [1.0, 0.0, 0.0]\nanimate_position = { amplitude = [0.0, 0.5, 0.0], speed = 1.0 }\n'
        'animate_rotation = { amplitude = [0.0, 30.0, 0.0], speed = 2.0 }\n'
        '[[objects]]\nshape = "box"\nargs = [[0.5, 0.5, 0.5]]\nquaternion = [0.0, 0.0, 0.0, 1.0]\n'
        '[[lights]]\nposition = [1.0, 2.0, 3.0]\n[sun]\nposition = [4.0, 5.0, 6.0]\n'
        "[march]\nepsilon = 0.01\nomega = 1.2\n[floor]\n[outline]\n[defines]\nRM_NORMAL_EPS = 0.001\n")


def model_of(scene: Any, s: Any) -> Any:
    """The model object that holds setting s in `scene` (the first light or object for theirs), None for the top."""
    if not s.section:
        return scene
    held = getattr(scene, s.section)
    return held[0] if isinstance(held, tuple) else held


def model_value(model: Any, key: str) -> Any:
    for part in key.split("."):
        model = getattr(model, part)
    return model


MODELLED = [s for s in SETTINGS if s.kind not in ("define", "shape", "args") and s.instead_of != "focal_length"]


def test_the_model_and_the_loader_take_the_tables_defaults():
    """A scene that leaves every setting out reads as the table's defaults, and so does the model built in code."""
    from shadertoy_local.scene.model import Light, Scene

    read = parse_scene_text(BASE + "[[lights]]\nposition = [1.0, 2.0, 3.0]\n", "s.toml", fmt="toml")
    built = Scene(None, lights=(Light((1.0, 2.0, 3.0)),), objects=read.objects)
    for s in MODELLED:
        if s.required:
            continue
        for scene in (read, built):
            assert model_value(model_of(scene, s), s.key) == s.default, (s.section, s.key)
    named = parse_scene_text(BASE, "s.toml", fmt="toml", path=Path("scenes/s.toml"))
    assert named.name == "s" and built.name == setting("", "name").default   # the file's name, where it has one
    present = parse_scene_text(BASE + "[floor]\n[outline]\n", "s.toml", fmt="toml")
    assert present.floor.enabled and present.outline.enabled and not read.floor.enabled
    assert {s.section for s in SETTINGS if s.present} == {"floor", "outline"}


def test_every_dataclass_field_of_the_model_is_a_setting():
    """The model holds nothing the table does not describe (but what no key sets: an object's overload and line,
    the scene's path and its tables)."""
    from shadertoy_local.scene.model import Scene

    scene = parse_scene_text(FULL, "s.toml", fmt="toml")
    keys = {(s.section, s.key.split(".")[0]) for s in SETTINGS}
    for section in ("camera", "sun", "lights", "sky", "floor", "shadows", "ao", "march", "outline", "output",
                    "objects"):
        model = model_of(scene, settings_of(section)[0])
        names = {f.name for f in dataclass_fields(model)} - {"overload", "line"}
        assert {(section, n) for n in names} <= keys, section
    assert {f.name for f in dataclass_fields(Scene)} - {"path", "defines"} <= {s.section for s in SETTINGS} | {"name"}


def test_the_panel_fields_take_the_tables_kind_step_and_live_flag():
    found = fields(parse_scene_text(FULL, "s.toml", fmt="toml"))
    assert len(found) > 60
    for f in found:
        names = [str(p) for p in f.path if isinstance(p, str)]
        s = setting(names[0], "NAME" if names[0] == "defines" else ".".join(names[1:]))
        assert f.structural == (not s.live) and f.choices == s.choices, f
        if s.kind not in ("args", "define"):
            assert f.kind == s.kind and f.speed == s.step, f


def live_settings() -> set[str]:
    """The uniform names the live shader of FULL should read: one per live setting the model holds."""
    scene = parse_scene_text(FULL, "s.toml", fmt="toml")
    names = set()
    for s in MODELLED:
        if not s.live:
            continue
        held = getattr(scene, s.section)
        for i, model in enumerate(held) if isinstance(held, tuple) else [(None, held)]:
            if model_value(model, s.key) is None or (s.key.startswith("animate_rotation") and model.quaternion):
                continue
            if s.key == "rotation" and model.quaternion is not None:
                continue   # turned by its quaternion
            at = "" if i is None else f"{i}_"
            names.add(f"live_{s.section}_{at}{s.key.replace('.', '_')}")
    return names


def test_the_live_shaders_uniforms_are_the_tables_live_settings():
    """scene/glsl.py's live compile reads every live setting from a uniform live_<section>[_<i>]_<key>; the one
    uniform of a structural setting is max_steps (the live shader reads it too, but the panel recompiles)."""
    scene = parse_scene_text(FULL, "s.toml", fmt="toml")
    uniforms = {name for name, _ in live_values(scene)}
    args = {n for n in uniforms if re.fullmatch(r"live_objects_\d+_args_\d+", n)}
    assert len(args) == 2
    assert uniforms - args - live_settings() == {"live_march_max_steps"}
    assert live_settings() <= uniforms
    assert not setting("march", "max_steps").live


# ---- no default or limit written by hand outside the table ----

_DEFAULTS: dict[str, list[Any]] = {}
for _s in SETTINGS:
    for _key in {_s.key, _s.key.rpartition(".")[2]}:
        _DEFAULTS.setdefault(_key, []).append(_s.default)


def _literal(node: ast.AST) -> tuple[bool, Any]:
    try:
        return True, ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return False, None


def _is_default(key: str, node: ast.AST) -> bool:
    """Whether `node` is a literal equal to a default of a setting named `key` (a bool only equal to a bool)."""
    ok, value = _literal(node)
    return ok and any(value == d and isinstance(value, bool) == isinstance(d, bool) for d in _DEFAULTS.get(key, []))


def hand_written_defaults(source: str, name: str) -> list[str]:
    """A setting's default written as a literal next to its key: a call such as number("roll", 0.0) or
    Camera(roll=0.0), a dict entry {"roll": 0.0}, or a dataclass field roll: float = 0.0."""
    found = []
    for node in ast.walk(ast.parse(source, name)):
        pairs: list[tuple[str, ast.AST]] = []
        if isinstance(node, ast.Call):
            keys = [a.value for a in node.args if isinstance(a, ast.Constant) and isinstance(a.value, str)]
            pairs += [(k, a) for k in keys for a in node.args]
            pairs += [(kw.arg, kw.value) for kw in node.keywords if kw.arg]
        elif isinstance(node, ast.Dict):
            pairs += [(k.value, v) for k, v in zip(node.keys, node.values, strict=True)
                      if isinstance(k, ast.Constant) and isinstance(k.value, str)]
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value is not None:
            pairs.append((node.target.id, node.value))
        found += [f"{name}:{node.lineno}: {ast.unparse(node)[:100]}" for key, value in pairs
                  if _is_default(key, value)]
    return found


def test_the_default_check_finds_a_default_written_by_hand():
    source = ('c.number("roll", 0.0)\nCamera(focal_length=2.0)\nx = {"gamma": 0.4545}\n'
              "class Sun:\n    color: Vec3 = (0.98, 1.0, 0.9)\n"
              'c.number("roll", 1.0)\nf(enabled=1)\nclass F:\n    speed: float = 0.01\n')
    found = hand_written_defaults(source, "sample.py")
    assert [line.split(":")[1] for line in found] == ["1", "2", "3", "5"], found


def test_no_default_is_written_by_hand_in_the_scene_package():
    """A setting's default belongs in SETTINGS alone: the loader and the model read it from there."""
    found = [line for path in sorted(SCENE_DIR.glob("*.py")) if path.name != "settings.py"
             for line in hand_written_defaults(path.read_text(encoding="utf-8"), path.name)]
    assert not found, "\n".join(found)


def test_docs_scenes_md_is_up_to_date_with_the_table():
    """docs/scenes.md's table of settings is generated: a setting changed without rerunning the script fails here."""
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "scene_docs.py"), "--check"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    page = (ROOT / "docs" / "scenes.md").read_text(encoding="utf-8")
    assert all(f"`{s.key}`" in page for s in SETTINGS if s.kind != "define"), "docs/scenes.md lacks a setting"


def test_a_json_null_reads_as_the_key_left_out():
    """JSON's null is a key left out: the default, for an optional value none (it once read as an unchecked 0.0 for
    epsilon, and a light's position as None, a traceback later)."""
    base = '{"objects": [{"shape": "sphere", "args": [1.0], "trap_color": null}], '
    scene = parse_scene_text(base + '"march": {"epsilon": null, "omega": null}, "camera": {"fov": null, "roll": null}}',
                             "s.json", fmt="json")
    assert (scene.march.epsilon, scene.march.omega, scene.objects[0].trap_color) == (None, None, None)
    camera = (scene.camera.focal_length, scene.camera.roll)
    assert camera == (default("camera", "focal_length"), default("camera", "roll"))
    with pytest.raises(SceneError, match=r"^s\.json:1: lights\[0\]: a light needs a position = \[x, y, z\]$"):
        parse_scene_text(base + '"lights": [{"position": null}]}', "s.json", fmt="json")
