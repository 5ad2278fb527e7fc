"""One table of limits for scene-file numbers (scene/model.py LIMITS): the loader refuses exactly what it refuses, the
panel's fields clamp to the same range, and no limit is written by hand anywhere else in the scene package."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from shadertoy_local.scene import SceneError, parse_scene_text
from shadertoy_local.scene.edit import fields
from shadertoy_local.scene.model import COLOR_LIMIT, LIMITS, Limit, limit_of

SCENE_DIR = Path(__file__).resolve().parent.parent / "shadertoy_local" / "scene"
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
    found = fields(parse_scene_text(text, "s.toml", fmt="toml"))
    limited = 0
    for f in found:
        limit = COLOR_LIMIT if f.kind == "color" else limit_of(f.path)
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
