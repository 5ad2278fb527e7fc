"""The domain of each primitive's arguments (scene/arg_rules.py): the scene loader refuses a value outside it with a
one-line error naming the file, the line, the overload and the rule; a value inside it loads; every rule names a
real primitive's real parameters; a new object's default arguments keep every rule; and outside a rule the float64
twin of the primitive shows why it is one (NaN, or a distance that is no distance of the shape)."""

from __future__ import annotations

import numpy as np
import pytest

from shadertoy_local.scene import SceneError, parse_scene_text
from shadertoy_local.scene.arg_rules import ARG_RULES, ArgRule, broken_rule, rules_for
from shadertoy_local.scene.catalog import primitives
from shadertoy_local.scene.edit import DEFAULT_ARGS

# Per rule between arguments (or on one component), args that break it and args that keep it.
BETWEEN: dict[tuple[str, str], tuple[list, list]] = {
    ("sdRoundBox", "r <= min(b)"): ([[0.5, 0.2, 0.5], 0.3], [[0.5, 0.3, 0.5], 0.3]),
    ("sdCappedCone", "a != b"): ([[0, 1, 0], [0, 1, 0], 0.3, 0.1], [[0, 0, 0], [0, 1, 0], 0.3, 0.1]),
    ("sdCappedCylinder", "a != b"): ([[1, 1, 1], [1, 1, 1], 0.3], [[1, 1, 1], [1, 2, 1], 0.3]),
    ("sdCone", "c.y > 0 (c = (sin, cos) of the half angle)"): ([[0.5, -0.866], 1.0], [[0.5, 0.866], 1.0]),
    ("sdCutHollowSphere", "-r < h < r"): ([0.5, 0.6, 0.05], [0.5, -0.4, 0.05]),
    ("sdCutSphere", "-r < h < r"): ([0.5, -0.7, ], [0.5, 0.45]),
    ("sdCylinder", "c.z >= 0 (the radius)"): ([[1.0, 2.0, -0.3]], [[-1.0, -2.0, 0.3]]),
    ("sdDeathStar", "|ra - rb| < d < ra + rb (the spheres cross)"): ([0.5, 0.35, 0.9], [0.5, 0.35, 0.8]),
    ("sdPlane", "n != 0 (the plane's normal)"): ([[0, 0, 0], 1.0], [[0, 0, -1], 1.0]),
    ("sdRhombus", "la + lb > 0"): ([0.0, 0.0, 0.1, 0.02], [0.0, 0.3, 0.1, 0.02]),
    ("sdRoundCone", "|r1 - r2| < h"): ([0.5, 0.1, 0.3], [0.5, 0.1, 0.5]),
    ("sdRoundCone", "|r1 - r2| < |b - a|"): ([[0, 0, 0], [0, 0.3, 0], 0.5, 0.1], [[0, 0, 0], [0, 0, 0.5], 0.5, 0.1]),
    ("sdRoundedCylinder", "rb <= 2 ra"): ([0.1, 0.3, 0.4], [0.15, 0.3, 0.4]),
    ("sdVesicaSegment", "w <= |b - a| / 2"): ([[0, -0.5, 0], [0, 0.5, 0], 0.6], [[0, -0.5, 0], [0, 0.5, 0], 0.5]),
}


def scene(shape: str, args: list) -> str:
    return f'name = "rules"\n\n[[objects]]\nshape = "{shape}"\nargs = {args!r}\ncolor = [1.0, 0.0, 0.0]\n'


def all_rules() -> list[tuple[str, ArgRule]]:
    return [(prim, r) for prim, rules in sorted(ARG_RULES.items()) for r in rules]


def params_of(prim: str, rule: ArgRule) -> list[tuple[str, str]]:
    """(type, name) of the overload a rule applies to (the first one that has all its names)."""
    for ov in primitives()[prim].overloads:
        if set(rule.names) <= {name for _, name in ov.params}:
            return list(ov.params)
    raise AssertionError(f"{prim}: no overload has {rule.names}")


def with_defaults(prim: str, params: list[tuple[str, str]], **given) -> list:
    """Arguments for the overload `params`: DEFAULT_ARGS where it is the primitive's first overload, else
    sensible values, with `given` put in."""
    first = [name for _, name in primitives()[prim].overloads[0].params] == [name for _, name in params]
    base = list(DEFAULT_ARGS[prim]) if first else [
        [0.0, float(i), 0.0] if t == "vec3" else 0.2 for i, (t, _) in enumerate(params)]
    out = [list(v) if isinstance(v, tuple) else v for v in base]
    for i, (_, name) in enumerate(params):
        if name in given:
            out[i] = given[name]
    return out


@pytest.mark.parametrize(("prim", "rule"), all_rules(), ids=lambda x: x if isinstance(x, str) else x.text)
def test_every_rule_names_a_real_primitive_and_its_parameters(prim, rule):
    assert prim in primitives() and primitives()[prim].name == prim, f"{prim}: not a primitive of the library"
    params_of(prim, rule)


def test_new_objects_keep_every_rule():
    for prim, args in DEFAULT_ARGS.items():
        names = [name for _, name in primitives()[prim].overloads[0].params]
        named = dict(zip(names, [tuple(a) if isinstance(a, tuple) else a for a in args], strict=True))
        broken = broken_rule(prim, named)
        assert broken is None, f"{prim}'s default args {args} break {broken and broken.text}"


@pytest.mark.parametrize(("prim", "rule"), [(p, r) for p, r in all_rules() if r.limit is not None],
                         ids=lambda x: x if isinstance(x, str) else x.text)
def test_a_lower_bound_is_refused_below_and_taken_at_or_above(prim, rule):
    params = params_of(prim, rule)
    name = rule.names[0]
    glsl_type = dict((n, t) for t, n in params)[name]
    bound = rule.limit.minimum

    def value(x: float):
        return x if glsl_type == "float" else [x] + [0.5] * (int(glsl_type[-1]) - 1)

    index = [n for _, n in params].index(name)
    for bad in (bound - 0.25, *((bound,) if rule.limit.open else ())):
        with pytest.raises(SceneError) as info:
            parse_scene_text(scene(prim, with_defaults(prim, params, **{name: value(bad)})), "r.toml", fmt="toml")
        assert str(info.value).startswith(f"r.toml:5: objects[0].args[{index}]: {prim}(p, "), str(info.value)
        assert f"needs {rule.text}, got {name} = " in str(info.value)
    good = bound if not rule.limit.open else bound + 0.05
    # at the bound, only a rule between arguments may still object (sdRoundBox's b at 0 with r > 0)
    args = with_defaults(prim, params, **{name: value(good)})
    named = {n: tuple(a) if isinstance(a, list) else a for (_, n), a in zip(params, args, strict=True)}
    broken = broken_rule(prim, named)
    if broken is None:
        parse_scene_text(scene(prim, args), "r.toml", fmt="toml")
    else:
        assert broken.limit is None, f"{prim}: {name} = {good} breaks its own bound {broken.text}"


@pytest.mark.parametrize(("prim", "text"), sorted(BETWEEN))
def test_a_rule_between_arguments_refuses_and_takes(prim, text):
    bad, good = BETWEEN[(prim, text)]
    with pytest.raises(SceneError) as info:
        parse_scene_text(scene(prim, bad), "r.toml", fmt="toml")
    message = str(info.value)
    assert message.startswith("r.toml:5: objects[0].args[") and f"needs {text}, got " in message, message
    assert "\n" not in message
    parse_scene_text(scene(prim, good), "r.toml", fmt="toml")


def test_every_rule_between_arguments_has_its_cases():
    assert {(p, r.text) for p, r in all_rules() if r.limit is None} == set(BETWEEN)


def test_rules_apply_to_the_overloads_that_have_their_parameters():
    assert [r.text for r in rules_for("sdCappedCone", ("h", "r1", "r2"))] == ["h > 0", "r1 >= 0", "r2 >= 0"]
    assert [r.text for r in rules_for("sdCappedCone", ("a", "b", "ra", "rb"))] == ["ra >= 0", "rb >= 0", "a != b"]
    assert rules_for("udTriangle", ("a", "b", "c")) == ()


def twin_at(prim: str, args: list, points: np.ndarray) -> np.ndarray:
    fn = primitives()[prim].twin()
    values = [np.asarray(a, dtype=np.float64) if isinstance(a, list) else float(a) for a in args]
    return np.asarray(fn(points, *values), dtype=np.float64)


POINTS = np.random.default_rng(7).uniform(-1.5, 1.5, size=(4000, 3))


@pytest.mark.parametrize(("prim", "args", "why"), [
    ("sdSphere", [-0.5], "nothing drawn"),
    ("sdCutSphere", [0.5, 0.7], "NaN"),                 # the cut above the sphere: sqrt(r^2 - h^2) of < 0
    ("sdCutHollowSphere", [0.5, -0.6, 0.05], "drawn"),  # the cut below the bowl leaves nothing; a shell is drawn
    ("sdRoundCone", [0.5, 0.1, 0.3], "NaN"),            # one sphere inside the other: no common tangent
    ("sdEllipsoid", [[0.5, 0.0, 0.5]], "NaN"),          # p / r with a zero semi-axis
])
def test_outside_a_rule_the_twin_shows_why(prim, args, why):
    """Each case is one the loader refuses; its float64 twin draws nothing (every point at least |s| away), gives
    NaN, or draws a shape where the primitive's own description leaves none."""
    with pytest.raises(SceneError):
        parse_scene_text(scene(prim, args), "r.toml", fmt="toml")
    with np.errstate(all="ignore"):
        d = twin_at(prim, args, POINTS)
    if why == "NaN":
        assert not np.isfinite(d).all(), f"{prim}{args}: the twin is finite everywhere"
    elif why == "drawn":
        assert np.isfinite(d).all() and float(d.min()) < 0.0, f"{prim}{args}: no point inside"
    else:
        assert np.isfinite(d).all() and float(d.min()) >= 0.5, f"{prim}{args}: a point within {d.min()}"
