"""Editing scene files in place (shadertoy_local.scene.edit): every field of every course and benchmark scene set
and set back (text byte-identical, untouched lines kept), refused edits leave the text alone with the loader's
message, the fields' limits agree with the loader, objects added, removed and duplicated, JSON scenes, and the
number style (float32 values, ints, comments' columns)."""

from __future__ import annotations

import dataclasses
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from shadertoy_local.errors import UsageError, UsageTypeError
from shadertoy_local.scene import SceneError, parse_scene_text, scene_distance
from shadertoy_local.scene.arg_rules import broken_rule, by_name
from shadertoy_local.scene.catalog import primitives
from shadertoy_local.scene.edit import Field, SceneDocument, fields, tidy_float
from shadertoy_local.scene.model import Scene

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
COURSE = ROOT / "examples" / "course"
SCENE_FILES = sorted(COURSE.glob("*.toml")) + sorted((ROOT / "benchmarks" / "scenes").glob("*.toml"))

RICH = """# a scene with the optional parts the course scenes leave out
name = "rich"

[camera]
fov = 60.0                 # degrees

[sun]
direction = [1, 2, -1]

[[lights]]
position = [2, 3, -2]      # warm
color = [1.0, 0.8, 0.6]
intensity = 3.0

[floor]
height = -0.2

[march]
epsilon = 0.002
omega = 1.2

[outline]
width = 0.03

[defines]
RM_NORMAL_EPS = 0.001
MANDELBULB_FAR_BOUND = true

[[objects]]
shape = "sdRoundBox"
args = [[0.5, 0.4, 0.3], 0.05]
position = [0.8, 0.6, 0.2]
rotation = [10, 35, -20]
smooth = 0.1

[[objects]]
shape = "torus"
args = [[0.6, 0.15]]
quaternion = [0.3, 0.1, 0.2, 0.9]
scale = 1.3

[[objects]]
shape = "mandelbulb"
trap_color = [0.2, 0.4, 1.0]
"""


def _normal(scene: Scene) -> Scene:
    """The scene without what depends on where its text sits (object lines)."""
    return dataclasses.replace(scene, objects=tuple(dataclasses.replace(o, line=0) for o in scene.objects))


def _file_value(data: Any, path: tuple[str | int, ...]) -> Any:
    for part in path:
        if isinstance(part, int):
            if not isinstance(data, list) or part >= len(data):
                return None
        elif not isinstance(data, dict) or part not in data:
            return None
        data = data[part]
    return data


def _bump(x: float, field: Field) -> float:
    """x moved by 0.25, staying inside the field's limits."""
    y = x + 0.25
    if field.maximum is not None and y > field.maximum:
        y = (x + (field.minimum or 0.0)) / 2.0
    return y


def _changed(field: Field, old: Any) -> Any:
    """A new value for the field that the loader accepts."""
    if field.kind == "bool":
        return not old
    if field.kind == "choice":
        return field.choices[(field.choices.index(old) + 1) % len(field.choices)]
    if field.kind == "int":
        return old + 1 if field.maximum is None or old < field.maximum else old - 1
    if field.kind == "float":
        return _bump(old, field)
    return (_bump(old[0], field), *old[1:])


def _expect(doc: SceneDocument, field: Field, value: Any) -> None:
    got = doc.value(field.path)
    want = tuple(value) if isinstance(value, (list, tuple)) else value
    assert got == want and type(got) is type(want) or (isinstance(got, float) and got == want), (field.path, got, want)


def _is_subsequence(short: list[str], long: list[str]) -> bool:
    it = iter(long)
    return all(line in it for line in short)


def _assert_kept(lines: list[str], edited: list[str], in_file: bool, field: Field) -> None:
    """One line changed (the value's; a new key of an inline table changes its line too), or, for a key the
    file omitted, only lines added."""
    if in_file or len(edited) == len(lines):
        assert len(edited) == len(lines), field.path
        assert sum(a != b for a, b in zip(lines, edited, strict=True)) == 1, field.path
    else:
        assert _is_subsequence(lines, edited) and len(edited) - len(lines) <= 4, (field.path, "\n".join(edited))


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_field_set_and_set_back(path: Path) -> None:
    """Each field: set to a new value (read back as set, one line changed, or lines only added where the file
    omitted it), then back (the original text again, or every original line kept and the same Scene)."""
    text = path.read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, path.name, "toml")
    original = doc.scene
    checked = 0
    for field in fields(original):
        text = doc.text()   # a field the file omitted stays written (with its default) after the one before
        lines = text.splitlines()
        old = doc.value(field.path)
        new = _changed(field, old)
        in_file = _file_value(tomllib.loads(text), field.path) is not None
        doc.set(field.path, new)
        _expect(doc, field, new)
        assert doc.dirty and doc.scene != original
        assert parse_scene_text(doc.text(), path.name, fmt="toml") == doc.scene
        _assert_kept(lines, doc.text().splitlines(), in_file, field)
        doc.set(field.path, old)
        if in_file:
            assert doc.text() == text, field.path
        else:
            _assert_kept(lines, doc.text().splitlines(), in_file, field)
        assert _normal(doc.scene) == _normal(original), field.path
        checked += 1
    assert checked >= 40


def _other_rule_refuses(doc: SceneDocument, field: Field, value: Any) -> bool:
    """Whether an argument value at its field's limit breaks another rule of the primitive (one between its
    arguments, scene/arg_rules.py), which the loader then names."""
    if field.path[:1] != ("objects",) or field.path[2:3] != ("args",):
        return False
    obj = doc.scene.objects[field.path[1]]
    args = list(obj.args)
    args[field.path[3]] = value
    broken = broken_rule(obj.shape.name, by_name(obj.overload.params, args))
    if broken is None:
        return False
    assert broken.limit is None, f"{field.path}: its own limit {broken.text} refuses {value}"
    with pytest.raises(SceneError, match=re.escape(broken.text)):
        doc.set(field.path, value)
    return True


def _limits_cases(field: Field, old: Any) -> list[tuple[float, bool]]:
    """(value, accepted) at and beyond the field's limits, applied to its first component."""
    cases: list[tuple[float, bool]] = []
    if field.minimum is None:
        cases.append((-5.0, True))
    else:
        cases += [(field.minimum - 1.0, False), (field.minimum, not field.above_minimum)]
    if field.maximum is not None:
        cases += [(field.maximum, True), (field.maximum + 1.0, False)]
    return cases


@pytest.mark.parametrize("source", ["rich", "original.toml", "main.toml"])
def test_field_limits_are_the_loaders(source: str) -> None:
    """A field's minimum, maximum and choices are exactly what the loader refuses beyond (and accepts at)."""
    text = RICH if source == "rich" else (COURSE / source).read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, source, "toml")
    for field in doc.fields():
        before = doc.text()
        if field.kind == "bool":
            continue
        if field.kind == "choice":
            with pytest.raises(SceneError, match="expected one of"):
                doc.set(field.path, "bogus")
            assert doc.text() == before
            continue
        old = doc.value(field.path)
        for x, accepted in _limits_cases(field, old):
            value: Any = int(x) if field.kind == "int" else (x if field.kind == "float" else (x, *old[1:]))
            before = doc.text()
            if accepted and _other_rule_refuses(doc, field, value):
                continue   # e.g. sdRoundBox's b at 0 with r = 0.05: r <= min(b) refuses, and names that rule
            if accepted:
                doc.set(field.path, value)
                doc.set(field.path, old)
            else:
                with pytest.raises(SceneError) as info:
                    doc.set(field.path, value)
                assert str(info.value).startswith(f"{source}:"), str(info.value)
                assert doc.text() == before and doc.value(field.path) == old, field.path


def test_refused_edit_keeps_the_text_and_shows_the_loaders_line() -> None:
    path = COURSE / "main.toml"
    text = path.read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, "main.toml", "toml")
    before = doc.scene
    with pytest.raises(SceneError) as info:
        doc.set(("march", "step_scale"), 1.5)
    assert str(info.value) == "main.toml:26: march.step_scale: must be at most 1, got 1.5"
    with pytest.raises(SceneError, match=r"main.toml:\d+: objects\[0\].colour: unknown field \(did you mean color"):
        doc.set(("objects", 0, "colour"), [1.0, 0.0, 0.0])
    with pytest.raises(SceneError, match="camera.target: the camera target must differ from its position"):
        doc.set(("camera", "target"), [0.0, 1.0, -6.0])
    with pytest.raises(SceneError, match="expected a finite number"):
        doc.set(("sky", "ambient"), float("nan"))
    assert doc.text() == text and doc.scene is before and not doc.dirty
    doc.set(("sky", "ambient"), 0.5)   # the document still edits after refusals
    assert doc.scene.sky.ambient == 0.5


def test_bad_arguments_are_usage_errors() -> None:
    doc = SceneDocument.from_text(RICH, "rich.toml", "toml")
    with pytest.raises(UsageError, match="no objects\\[9\\]"):
        doc.set(("objects", 9, "color"), [1.0, 1.0, 1.0])
    with pytest.raises(UsageError, match="no value at camera.nope"):
        doc.value(("camera", "nope"))
    with pytest.raises(UsageTypeError, match="path must be"):
        doc.set("camera.position", [0, 0, 0])  # type: ignore[arg-type]
    with pytest.raises(UsageTypeError, match="value must be"):
        doc.set(("sky", "ambient"), object())
    with pytest.raises(UsageError, match="index must be"):
        doc.remove_object(3)
    with pytest.raises(UsageError, match="fmt must be"):
        SceneDocument.from_text(RICH, "rich.yaml", "yaml")
    with pytest.raises(SceneError, match="rich.toml:1: objects: the scene has nothing to draw"):
        SceneDocument.from_text("name = 'x'\n", "rich.toml", "toml")
    assert doc.text() == RICH


def test_number_style() -> None:
    """float32 values as their shortest decimal, whole numbers where the file had integers, floats stay floats,
    a float64 value exactly, and a changed value's comment at its column."""
    doc = SceneDocument.from_text(RICH, "rich.toml", "toml")
    doc.set(("sun", "direction"), np.array([0.3, 2.0, -1.0], np.float32))
    assert "direction = [0.3, 2, -1]\n" in doc.text()
    assert np.float32(doc.value(("sun", "direction"))[0]) == np.float32(0.3)
    doc.set(("floor", "height"), 2)
    assert "height = 2.0\n" in doc.text()
    doc.set(("lights", 0, "intensity"), 0.1 + 0.2)
    assert "intensity = 0.30000000000000004\n" in doc.text() and doc.value(("lights", 0, "intensity")) == 0.1 + 0.2
    column = RICH.index("# warm") - RICH.rindex("\n", 0, RICH.index("# warm"))
    doc.set(("lights", 0, "position"), (2.0, 3.5, -2.0))
    assert "\nposition = [2, 3.5, -2]    # warm\n" in doc.text()
    line = next(line for line in doc.text().splitlines() if "# warm" in line)
    assert line.index("#") + 1 == column     # the comment keeps its column
    doc.set(("lights", 0, "position"), (2.125, 3.5, -2.75))
    assert "\nposition = [2.125, 3.5, -2.75] # warm\n" in doc.text()   # at least one space before it
    doc.set(("camera", "fov"), np.float32(45.5))
    assert "\nfov = 45.5                 # degrees\n" in doc.text()
    spelled = SceneDocument.from_text("[shadows]\nwidth = 5e-2\n[floor]\ncolor = [1.0, 0.50, 0.0]\n", "s.toml", "toml")
    spelled.set(("floor", "color"), (1.0, 0.25, 0.0))
    spelled.set(("shadows", "width"), 0.05)   # equal to the file's: its spelling stays
    assert spelled.text() == "[shadows]\nwidth = 5e-2\n[floor]\ncolor = [1.0, 0.25, 0.0]\n"
    assert tidy_float(float(np.float32(0.1))) == 0.1 and tidy_float(0.1) == 0.1 and tidy_float(1e300) == 1e300
    assert str(tidy_float(-0.0)) == "0.0"   # a zero is written without its sign


def test_focal_length_goes_to_the_files_fov() -> None:
    doc = SceneDocument.from_text(RICH, "rich.toml", "toml")
    assert [f.path for f in doc.fields()][:4] == [("camera", "position"), ("camera", "target"), ("camera", "roll"),
                                                 ("camera", "fov")]
    assert doc.value(("camera", "fov")) == 60.0
    doc.set(("camera", "focal_length"), 2.0)
    assert "\nfov = 53.1301              # degrees\n" in doc.text() and "focal_length" not in doc.text()
    assert doc.scene.camera.focal_length == pytest.approx(2.0, rel=1e-6)


def test_new_keys_and_tables_go_where_a_person_would_put_them() -> None:
    text = (COURSE / "sphere.toml").read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, "sphere.toml", "toml")
    doc.set(("floor", "height"), 0.5)           # the [floor] table turns the floor on: it stays off
    doc.set(("sky", "ambient"), 0.5)
    doc.set(("camera", "fov"), 40.0)           # the file gives focal_length: it gets the converted value
    doc.set(("ao", "enabled"), False)
    doc.set(("objects", 0, "animate_position", "speed"), 1.5)
    doc.set(("objects", 0, "animate_position", "amplitude"), (0.0, 0.5, 0.0))
    doc.set(("outline", "enabled"), True)
    out = doc.text()
    assert not doc.scene.floor.enabled and doc.scene.floor.height == 0.5 and doc.scene.outline.enabled
    assert ('ambient_from = "view"         # get_ambient_light(..., rd)\n\n[floor]\nenabled = false\nheight = 0.5\n\n'
            '[ao]\nenabled = false\n\n[march]\n') in out
    assert "\nfocal_length = 2.74748        # the template's" in out
    assert "\n[outline]\nenabled = true\n\n[output]\n" in out
    assert out.endswith('smooth = 0.00025\nanimate_position = { speed = 1.5, amplitude = [0.0, 0.5, 0.0] }\n')
    kept = [line for line in text.splitlines() if not line.startswith(("focal_length", "ambient ="))]
    assert _is_subsequence(kept, out.splitlines())


def test_new_key_goes_before_comments_that_lead_into_the_next_table() -> None:
    text = "[sky]\nambient = 0.5\n# commented = 1\n\n# the objects\n[[objects]]\nshape = 'sphere'\nargs = [1.0]\n"
    doc = SceneDocument.from_text(text, "s.toml", "toml")
    doc.set(("sky", "horizon"), (0.1, 0.2, 0.3))
    doc.add_object("box")
    assert doc.text() == ("[sky]\nambient = 0.5\nhorizon = [0.1, 0.2, 0.3]\n# commented = 1\n\n# the objects\n"
                          "[[objects]]\nshape = 'sphere'\nargs = [1.0]\n\n[[objects]]\nshape = \"box\"\n"
                          "args = [[0.5, 0.5, 0.5]]\nposition = [0.0, 1.0, 0.0]\n")


def test_add_remove_duplicate_objects() -> None:
    path = COURSE / "union.toml"
    text = path.read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, "union.toml", "toml")
    first = _normal(doc.scene).objects
    assert doc.duplicate_object(1) == 2
    objs = _normal(doc.scene).objects
    assert len(objs) == len(first) + 1 and objs[2] == objs[1] == first[1] and objs[3:] == first[2:]
    assert _is_subsequence(text.splitlines(), doc.text().splitlines())
    doc.remove_object(2)
    assert doc.text() == text
    assert doc.add_object("sdCappedTorus") == len(first)
    new = doc.scene.objects[-1]
    assert new.shape.name == "sdCappedTorus" and new.position == doc.scene.camera.target
    assert doc.text().startswith(text) and doc.text()[len(text):].startswith("\n[[objects]]\nshape = \"sdCappedTorus\"")
    doc.remove_object(len(first))
    assert doc.text() == text
    with pytest.raises(SceneError, match=r"unknown primitive 'toruss' \(did you mean torus\?\)"):
        doc.add_object("toruss")
    doc.remove_object(0)
    assert _normal(doc.scene).objects == first[1:]
    assert parse_scene_text(doc.text(), "union.toml", fmt="toml") == doc.scene


def test_last_object_removed() -> None:
    """Without a floor the last object cannot go (the loader: nothing to draw); with one, `objects` goes."""
    text = (COURSE / "sphere.toml").read_text(encoding="utf-8")
    doc = SceneDocument.from_text(text, "sphere.toml", "toml")
    with pytest.raises(SceneError, match="nothing to draw"):
        doc.remove_object(0)
    assert doc.text() == text
    doc.set(("floor", "enabled"), True)
    doc.remove_object(0)
    assert doc.scene.objects == () and "objects" not in doc.text() and doc.text().startswith(text[:200])
    assert doc.add_object("sphere") == 0 and "\n[[objects]]\nshape = \"sphere\"\nargs = [0.5]\n" in doc.text()


@pytest.mark.parametrize("shape", sorted({p.name for p in primitives().values()}))
def test_new_object_of_every_primitive_is_a_visible_shape(shape: str) -> None:
    """add_object's default arguments: the loader takes them and the shape's surface is within a unit of the
    camera's target (the float64 twin: finite distances, some inside or on it and some outside)."""
    doc = SceneDocument.from_file(COURSE / "sphere.toml")
    index = doc.add_object(shape)
    obj = doc.scene.objects[index]
    assert obj.shape.name == shape and obj.overload == obj.shape.overloads[0]
    alone = dataclasses.replace(doc.scene, objects=(obj,))
    axis = np.linspace(-1.0, 1.0, 9)
    grid = np.stack(np.meshgrid(axis, axis, axis), -1).reshape(-1, 3) + np.asarray(obj.position)
    d = scene_distance(alone)(grid)
    assert np.isfinite(d).all() and d.min() < 0.05 and d.max() > 0.05, (shape, d.min(), d.max())


def test_windows_line_endings_stay() -> None:
    text = "# s\r\n[camera]\r\nposition = [0, 1, -5]\r\n\r\n[[objects]]\r\nshape = 'sphere'\r\nargs = [1.0]\r\n"
    doc = SceneDocument.from_text(text, "s.toml", "toml")
    doc.set(("camera", "roll"), 5.0)
    doc.set(("floor", "height"), 1.0)
    doc.add_object("box")
    assert "\n" not in doc.text().replace("\r\n", "") and doc.text().startswith("# s\r\n[camera]\r\nposition")
    assert doc.scene.camera.roll == 5.0 and len(doc.scene.objects) == 2


def test_dirty_and_mark_saved() -> None:
    doc = SceneDocument.from_text(RICH, "rich.toml", "toml")
    assert not doc.dirty
    doc.set(("floor", "height"), 0.0)
    assert doc.dirty
    doc.mark_saved()
    assert not doc.dirty
    doc.set(("floor", "height"), -0.2)
    assert doc.dirty and doc.text() == RICH


def test_fields_order_kinds_and_structure() -> None:
    scene = parse_scene_text(RICH, "rich.toml", fmt="toml")
    listed = fields(scene)
    groups = list(dict.fromkeys(f.group for f in listed))
    assert groups == ["camera", "sun", "lights[0]", "sky", "floor", "shadows", "ao", "march", "outline", "output",
                      "defines", "objects[0] sdRoundBox", "objects[1] sdTorus", "objects[2] sdMandelbulb"]
    box = [f.label for f in listed if f.group == "objects[0] sdRoundBox"]
    assert box == ["b", "r", "position", "rotation", "scale", "round", "color", "op", "smooth", "repeat",
                   "animate_position.amplitude", "animate_position.speed", "animate_rotation.amplitude",
                   "animate_rotation.speed"]
    torus = [f.label for f in listed if f.group == "objects[1] sdTorus"]
    assert "quaternion" in torus and "rotation" not in torus and "animate_rotation.speed" not in torus
    assert "trap_color" in [f.label for f in listed if f.group == "objects[2] sdMandelbulb"]
    by_path = {f.path: f for f in listed}
    assert by_path[("objects", 0, "args", 0)].kind == "vec3" and by_path[("objects", 1, "args", 0)].kind == "vec2"
    assert by_path[("sun", "color")].kind == "color" and by_path[("march", "max_steps")].kind == "int"
    assert ("march", "epsilon") in by_path and ("sun", "position") not in by_path
    structural = {f.path for f in listed if f.structural}
    assert {("floor", "enabled"), ("shadows", "kind"), ("march", "max_steps"), ("objects", 0, "op"),
            ("defines", "RM_NORMAL_EPS")} <= structural
    assert not structural & {("camera", "position"), ("objects", 0, "smooth"), ("march", "step_scale")}
    assert by_path[("march", "step_scale")].clamp(0.0) == pytest.approx(0.0005)
    assert by_path[("march", "omega")].clamp(3.0) == 2.0
    doc_kinds = {f.path: f.kind for f in SceneDocument.from_text(RICH, "rich.toml", "toml").fields()}
    assert doc_kinds[("defines", "MANDELBULB_FAR_BOUND")] == "bool"
    assert doc_kinds[("defines", "RM_NORMAL_EPS")] == "float"


# ---- JSON ----

def _json_of(path: Path, *, indent: int | None) -> str:
    return json.dumps(tomllib.loads(path.read_text(encoding="utf-8")), indent=indent) + "\n"


@pytest.mark.parametrize("name", ["main.toml", "original.toml", "fractal.toml"])
@pytest.mark.parametrize("indent", [2, None])
def test_json_every_field_set_and_set_back(name: str, indent: int | None) -> None:
    """JSON is edited as text: a set changes only the value's bytes (an indented file keeps its line count), a
    missing key is added with the file's separator, and setting back gives the original text."""
    text = _json_of(COURSE / name, indent=indent)
    data = json.loads(text)
    doc = SceneDocument.from_text(text, name.replace(".toml", ".json"), "json")
    original = doc.scene
    for field in fields(original):
        old = doc.value(field.path)
        new = _changed(field, old)
        in_file = _file_value(data, field.path) is not None
        doc.set(field.path, new)
        _expect(doc, field, new)
        assert parse_scene_text(doc.text(), "x.json", fmt="json") == doc.scene
        if in_file:
            assert doc.text().count("\n") == text.count("\n"), field.path
        doc.set(field.path, old)
        if in_file:
            assert doc.text() == text, field.path
        else:
            assert _normal(doc.scene) == _normal(original), field.path
            # every line kept, but the one before the new key gains a comma
            assert indent is None or _is_subsequence([line.rstrip(",") for line in text.splitlines()],
                                   [line.rstrip(",") for line in doc.text().splitlines()]), field.path
            doc = SceneDocument.from_text(text, "x.json", "json")


def test_json_keys_and_objects() -> None:
    text = ('{\n  "name": "j",\n  "floor": {},\n  "objects": [\n    {\n      "shape": "sphere",\n'
            '      "args": [0.5]\n    }\n  ]\n}\n')
    doc = SceneDocument.from_text(text, "j.json", "json")
    doc.set(("objects", 0, "animate_position", "speed"), 2.0)
    doc.set(("floor", "height"), 0.25)
    doc.set(("sky", "ambient"), 0.5)
    assert doc.text() == ('{\n  "name": "j",\n  "floor": {"height": 0.25},\n  "objects": [\n    {\n'
                          '      "shape": "sphere",\n      "args": [0.5],\n      "animate_position": {"speed": 2.0}\n'
                          '    }\n  ],\n  "sky": {"ambient": 0.5}\n}\n')
    assert doc.duplicate_object(0) == 1
    assert _normal(doc.scene).objects[0] == _normal(doc.scene).objects[1]
    assert doc.text().count('"shape": "sphere"') == 2 and doc.text().count("\n") == 17
    doc.add_object("box")
    assert '    },\n    {"shape": "box", "args": [[0.5, 0.5, 0.5]], "position": [0.0, 1.0, 0.0]}\n  ],' in doc.text()
    doc.remove_object(1)
    doc.remove_object(1)
    assert doc.text().count('"shape"') == 1 and json.loads(doc.text())["objects"][0]["animate_position"]
    doc.remove_object(0)
    assert json.loads(doc.text())["objects"] == [] and doc.scene.floor.enabled
    with pytest.raises(SceneError, match=r"j.json:3: floor.height: expected a number"):
        doc.set(("floor", "height"), "low")
