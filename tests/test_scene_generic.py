"""The generic scene shader (shadertoy_local/scene/generic.py), the baseline of benchmarks/scene_specialization.py:
on every course scene it draws the image the compiled scene draws, its uniform arrays hold the scene, and the
scenes it cannot hold are refused with a clear error. Rendered on llvmpipe; the generic program is compiled once."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState, ImageRenderer, ShaderSource, assemble_image_pass
from shadertoy_local.gl.generic_scene import GenericSceneRenderer
from shadertoy_local.output.comparison import compare
from shadertoy_local.scene import compile_scene, load_scene, parse_scene_text
from shadertoy_local.scene.generic import (
    SLOTS,
    euler_degrees,
    generic_shader,
    generic_uniforms,
)
from shadertoy_local.sdf.quat import qFromEulerDeg, qToMat3

ROOT = Path(__file__).resolve().parent.parent

# Thresholds, with what they measured (llvmpipe, 160x90, iTime 0 and 1.7, 13 course scenes + FEATURES, 2026-12-13).
SIZE = (160, 90)
TIMES = (0.0, 1.7)
MIN_PSNR_DB = 40.0          # the target; worst measured 85.5 dB (Rotation, Mod), 14 of 28 images identical;
                            # largest 8-bit difference 1 (at 320x180 one pixel of Mod differs by 53: 62.7 dB)
MAX_EULER_ERROR = 1e-12     # quaternion -> Euler -> matrix against the quaternion's matrix; measured 1.3e-15

# Every feature the generic shader switches by uniform, in one scene the course does not have: a floor off
# y = 0, hard shadows, no AO, an outline colour, a point light, the footprint hit test (no epsilon), a step scale,
# over-relaxation, repetition, a quaternion, a scale, a rounding, sdRoundBox, and all three operations.
FEATURES = """
name = "features"
[camera]
position = [0.6, 1.6, -5.0]
target = [0.0, 0.7, 0.0]
roll = 4.0
fov = 60.0
[sun]
direction = [-3.0, 8.0, -4.0]
color = [1.0, 0.9, 0.8]
[sky]
ambient = 0.5
[floor]
height = -0.2
color = [0.4, 0.5, 0.3]
[shadows]
kind = "hard"
[ao]
enabled = false
[march]
max_steps = 140
step_scale = 0.9
omega = 1.3
far_plane = 6.5
[outline]
width = 0.03
color = [1.0, 0.2, 0.1]
[[lights]]
position = [2.0, 3.0, -2.0]
color = [0.9, 0.8, 1.0]
intensity = 3.0
[[objects]]
shape = "sphere"
args = [0.18]
position = [0.0, 0.1, 0.0]
repeat = 1.1
color = [0.9, 0.9, 0.2]
[[objects]]
shape = "sdRoundBox"
args = [[0.5, 0.4, 0.3], 0.05]
position = [0.8, 0.6, 0.2]
rotation = [10.0, 35.0, -20.0]
smooth = 0.1
color = [0.2, 0.4, 1.0]
[[objects]]
shape = "torus"
args = [[0.6, 0.15]]
position = [-0.7, 0.9, 0.0]
quaternion = [0.3, 0.1, 0.2, 0.9]
scale = 1.3
round = 0.02
animate_position = { amplitude = [0.2, 0.3, 0.0], speed = 1.5 }
[[objects]]
shape = "box"
args = [[0.3, 0.3, 0.9]]
position = [0.8, 0.7, 0.0]
op = "subtraction"
smooth = 0.03
color = [1.0, 0.3, 0.3]
animate_rotation = { amplitude = [0.0, 40.0, 0.0], speed = 0.7 }
[[objects]]
shape = "box"
args = [[2.4, 1.9, 2.4]]
position = [0.0, 0.8, 0.0]
op = "intersection"
smooth = 0.02
"""


def course_scenes() -> list[tuple[str, object]]:
    """The course scenes of examples/course/ (what `scene import-course` makes of the course data; a test in
    test_course_scenes.py keeps them equal), fractal scenes and our own original left out: the generic shader,
    like the course template's buffers, holds only spheres, boxes and tori."""
    out = []
    for path in sorted((ROOT / "examples" / "course").glob("*.toml")):
        if path.stem in ("fractal", "weird", "original"):
            continue
        scene = load_scene(path)
        out.append((scene.name, scene))
    return out


COURSE = course_scenes()


@pytest.fixture(scope="module")
def generic(session_ctx):
    renderer = GenericSceneRenderer(session_ctx)
    yield renderer
    renderer.release()


def compiled_images(ctx, scene) -> list[np.ndarray]:
    # Without bounds, as the generic shader marches: each ray whole (the bounded march is tests/test_bounded_march.py).
    unbounded = scene.without_bounds()
    source = assemble_image_pass(ShaderSource(compile_scene(unbounded), f"{scene.name} (compiled)"))
    renderer = ImageRenderer(ctx, source)
    try:
        return [renderer.render(FrameState(size=SIZE, time=t)) for t in TIMES]
    finally:
        renderer.release()


def generic_images(generic, scene) -> list[np.ndarray]:
    generic.set_scene(scene)
    return [generic.render(FrameState(size=SIZE, time=t)) for t in TIMES]


def test_course_has_the_scenes():
    names = [name for name, _ in COURSE]
    assert len(names) == 13 and {"Main", "Union", "Mod", "Outline", "SoftShadows"} <= set(names)


@pytest.mark.parametrize("name, scene", [*COURSE, ("features", parse_scene_text(FEATURES, "features.toml",
                                                                                  fmt="toml"))],
                         ids=[n for n, _ in COURSE] + ["features"])
def test_generic_draws_the_compiled_image(ctx, generic, name, scene):
    for t, a, b in zip(TIMES, compiled_images(ctx, scene), generic_images(generic, scene), strict=True):
        assert a[..., :3].std() > 5.0, f"{name}: the compiled image is flat, the comparison would prove nothing"
        result = compare(a, b)
        assert result.psnr >= MIN_PSNR_DB, (
            f"{name} at iTime {t}: {result.summary()}")


def test_the_comparison_sees_a_missing_object(ctx, generic):
    """The agreement above can fail: the generic shader with the Union scene's last torus left out is caught."""
    scene = dict(COURSE)["Union"]
    expected = compiled_images(ctx, scene)[0]
    generic.set_scene(scene)
    generic.program["uObjectCount"].value = len(scene.objects) - 1   # the last object in the order
    result = compare(expected, generic.render(FrameState(size=SIZE, time=TIMES[0])))
    assert result.psnr < MIN_PSNR_DB, result.summary()


def test_uniform_arrays_hold_the_scene(generic):
    scene = dict(COURSE)["Main"]    # 2 union spheres, 2 union boxes, 1 union torus, 1 subtraction sphere
    values = generic_uniforms(scene)
    assert values["uObjectCount"] == 6
    assert len(values["uPosition"]) == 3 * SLOTS and len(values["uLightPosition"]) == 4
    generic.set_scene(scene)
    program = generic.program
    assert program["uObjectCount"].value == 6
    order = list(program["uOrder"].value)[:6]
    assert sorted(order) == [0, 1, 2, SLOTS, SLOTS + 1, 2 * SLOTS]    # every used slot once, in the file's order
    assert [kind for kind in (slot // SLOTS for slot in order)] == [
        ("sdSphere", "sdBox", "sdTorus").index(o.shape.name) for o in scene.objects]
    positions = np.asarray(program["uPosition"].value, float).reshape(3 * SLOTS, 3)
    ops = np.asarray(program["uOp"].value, float).reshape(3 * SLOTS, 4)
    sizes = np.asarray(program["uSize"].value, float).reshape(3 * SLOTS, 4)
    spheres = [o for o in scene.objects if o.shape.name == "sdSphere"]
    boxes = [o for o in scene.objects if o.shape.name == "sdBox"]
    tori = [o for o in scene.objects if o.shape.name == "sdTorus"]
    for kind, objects in enumerate((spheres, boxes, tori)):
        for i, obj in enumerate(objects):
            slot = kind * SLOTS + i
            np.testing.assert_allclose(positions[slot], obj.position, rtol=1e-6)
            assert ops[slot, 0] == ("union", "subtraction", "intersection").index(obj.op)
            np.testing.assert_allclose(ops[slot, 1], obj.smooth, rtol=1e-6)
            np.testing.assert_allclose(sizes[slot, 3], obj.round, rtol=1e-6)
    assert ops[SLOTS * 0 + 2, 0] == 1.0                          # the subtraction sphere, after the unions
    np.testing.assert_allclose(sizes[SLOTS * 1, :3], boxes[0].args[0], rtol=1e-6)
    np.testing.assert_allclose(sizes[SLOTS * 2, :2], tori[0].args[0], rtol=1e-6)
    assert not positions[3:SLOTS].any() and not ops[SLOTS + 2:2 * SLOTS].any()   # unused slots stay zero


def test_one_source_for_every_scene():
    """The baseline is one fixed text: nothing of a scene is in it (the scene arrives as uniforms)."""
    text = generic_shader()
    assert text == generic_shader() and "uniform vec3 uPosition[3 * SLOTS];" in text
    assert "#define RM_MAX_STEPS uMaxSteps" in text and "0.43" not in text


@pytest.mark.parametrize("text, needle", [
    ('[[objects]]\nshape = "capped_cylinder"\nargs = [[0, 0, 0], [0, 1, 0], 0.2]\n',
     "holds only spheres, boxes and tori"),
    ('[[objects]]\nshape = "sphere"\nargs = [1.0]\ntrap_color = [1, 0, 0]\n', "holds only spheres, boxes and tori"),
    ("".join('[[objects]]\nshape = "sphere"\nargs = [0.1]\n' for _ in range(SLOTS + 1)), "at most 20 sphere"),
])
def test_scenes_outside_the_generic_shader_are_refused(text, needle):
    scene = parse_scene_text(text, "x.toml", fmt="toml")
    with pytest.raises(ValueError, match="objects\\[") as info:
        generic_uniforms(scene)
    assert needle in str(info.value), str(info.value)


def test_quaternions_become_the_same_rotation():
    rng = np.random.default_rng(8)
    quats = [*rng.normal(size=(200, 4)), qFromEulerDeg([0.0, 90.0, 30.0]), qFromEulerDeg([10.0, -90.0, 0.0]),
             (0.0, 0.0, 0.0, 1.0)]
    worst = 0.0
    for q in quats:
        q = np.asarray(q, float) / np.linalg.norm(q)
        back = np.asarray(qToMat3(qFromEulerDeg(euler_degrees(tuple(q)))), float)
        worst = max(worst, float(np.abs(back - np.asarray(qToMat3(q), float)).max()))
    assert worst <= MAX_EULER_ERROR, worst
