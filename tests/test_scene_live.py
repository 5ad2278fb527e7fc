"""The live variant of a compiled scene (compile_scene(scene, live=True), live_values, live_signature): its values
as uniforms draw the same picture as the same values folded into constants.

Every image here is rendered at 160x90, iTime 1, as rgba32f; the constant shader is compiled with bounds off
(Scene.without_bounds()), so both march every ray whole. Tolerance: 1/255 on every channel of every pixel (measured
at most 1.9e-4 on llvmpipe: the live shader derives in float32 what the constant one folds in float64, e.g.
rotation matrices, the normalised sun, 1 / width), but for a few pixels of a fractal (FRACTAL_PIXELS). Each live
shader is compiled once and fed the values of every edit of its scene; every edit is checked to change the
picture, so a value left folded in would fail."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState, ImageRenderer, ShaderSource, assemble_image_pass
from shadertoy_local.errors import UsageTypeError
from shadertoy_local.scene import Scene, SceneError, load_scene, parse_scene_text
from shadertoy_local.scene.glsl import compile_scene, live_signature, live_values
from shadertoy_local.scene.model import Light
from shadertoy_local.sdf import fractals
from shadertoy_local.source.assembly import bundled_shader_dir

ROOT = Path(__file__).resolve().parent.parent
COURSE = ROOT / "examples" / "course"
SCENES = sorted(COURSE.glob("*.toml"))
SIZE = (160, 90)
TIME = 1.0
TOL = 1.0 / 255.0
CHANGED = 0.02     # an edit must move some pixel by more than this, or it tests nothing


def scene(name: str) -> Scene:
    return load_scene(COURSE / f"{name}.toml")


def obj(s: Scene, i: int, **changes: object) -> Scene:
    """s with object i changed."""
    objects = list(s.objects)
    objects[i] = replace(objects[i], **changes)  # type: ignore[arg-type]
    return replace(s, objects=tuple(objects))


LiveRender = Callable[..., np.ndarray]
Render = Callable[[Scene], np.ndarray]


@pytest.fixture(scope="module")
def renders(session_ctx) -> Iterator[tuple[LiveRender, Render]]:
    """(live, constant): live(s, shader_of=base) is s's image through the live shader of `base` (default s; each
    compiled once), fed live_values(s); constant(s) is its image through the constant shader, bounds off."""
    live_programs: dict[str, ImageRenderer] = {}

    def program(code: str, name: str) -> ImageRenderer:
        return ImageRenderer(session_ctx, assemble_image_pass(ShaderSource(code, name, bundled_shader_dir())))

    def live(s: Scene, shader_of: Scene | None = None) -> np.ndarray:
        code = compile_scene(shader_of or s, live=True)
        if code not in live_programs:
            live_programs[code] = program(code, f"{s.name} (live).glsl")
        state = FrameState(size=SIZE, time=TIME, uniforms=live_values(s))
        return live_programs[code].render(state, "rgba32f")[..., :3]

    def constant(s: Scene) -> np.ndarray:
        r = program(compile_scene(s.without_bounds()), f"{s.name}.glsl")
        try:
            return r.render(FrameState(size=SIZE, time=TIME), "rgba32f")[..., :3]
        finally:
            r.release()

    yield live, constant
    for r in live_programs.values():
        r.release()


# A fractal's gradient normal is ill-conditioned: on NVIDIA two hits at the same t, whose distances differ in the
# third digit of a 5e-6 residual (uniforms against literals), gave normals 0.9 degrees apart: 2 pixels of 14,400 at
# 0.0052. A scene with a fractal may have FRACTAL_PIXELS such pixels, each within FRACTAL_TOL.
FRACTAL_PIXELS = 8      # 0.05 % of SIZE
FRACTAL_TOL = 0.02


def has_fractal(s: Scene) -> bool:
    """Whether an object is one of the library's fractals (its float64 twin lives in shadertoy_local.sdf.fractals)."""
    return any(o.shape.twin().__module__ == fractals.__name__ for o in s.objects)


def assert_same(live: np.ndarray, constant: np.ndarray, what: str, fractal: bool = False) -> None:
    __tracebackhide__ = True
    assert np.isfinite(live).all(), f"{what}: the live image has NaN or Inf"
    err = np.abs(live - constant)
    worst = np.unravel_index(int(err.argmax()), err.shape)
    over = int((err.max(axis=2) > TOL).sum())
    said = (f"{what}: live and constant differ by {err.max():.4g} at pixel (row, col, channel) {worst}, {over} "
            "pixels over 1/255")
    if fractal:
        assert over <= FRACTAL_PIXELS and err.max() <= FRACTAL_TOL, said
    else:
        assert err.max() <= TOL, said


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_live_shader_draws_the_course_scene(ctx, renders, path):
    live, constant = renders
    s = load_scene(path)
    assert_same(live(s), constant(s), path.name, has_fractal(s))


# Value edits: (name, base scene, edit). Each edit keeps the structure (one live shader shows the base and the
# edit) and most take a value to or from the special form the constant code gives it.
def _main() -> Scene:
    return scene("main")


def _original() -> Scene:
    return scene("original")


def _quaternion() -> Scene:   # a structural variant: object 0 (a box) turned by a quaternion
    return obj(scene("rotation"), 0, rotation=(0.0, 0.0, 0.0), quaternion=(0.2, 0.3, 0.1, 0.9))


EDITS: list[tuple[str, Callable[[], Scene], Callable[[Scene], Scene]]] = [
    ("move-round-args", _main,   # object 0: round 0 -> 0.1 (the constant code had no `- round`)
     lambda s: obj(s, 0, position=(-0.6, 1.5, -0.9), round=0.1, args=(0.45,))),
    ("smooth-0-round-0", _main,  # the constant code: min() for k = 0, no `- round`
     lambda s: obj(s, 1, smooth=0.0, round=0.0)),
    ("smooth-0.3-scale-1.5", _main,
     lambda s: obj(obj(s, 1, smooth=0.3), 2, scale=1.5)),
    ("colour-rotation-animation", _main,  # object 0 becomes animated (the constant code had a fixed position)
     lambda s: obj(obj(obj(s, 3, color=(1.0, 0.2, 0.6)), 4, rotation=(20.0, 40.0, 0.0)), 0,
                   animate_position=replace(s.objects[0].animate_position, amplitude=(0.6, 0.0, 0.0), speed=2.0))),
    ("repeat", _main, lambda s: obj(s, 0, repeat=2.5)),
    ("camera", _main,
     lambda s: replace(s, camera=replace(s.camera, position=(1.5, 2.2, -5.0), target=(0.2, 1.1, 0.0), roll=8.0,
                                         focal_length=2.4, pixel_offset=(0.0, 0.0)))),
    ("lighting-march", _main,
     lambda s: replace(s, sun=replace(s.sun, position=(-8.0, 12.0, -10.0), color=(1.0, 0.8, 0.6)),
                       sky=replace(s.sky, color=(0.5, 0.2, 0.1), horizon=(0.2, 0.6, 0.3), ground=(0.4, 0.4, 0.9)),
                       shadows=replace(s.shadows, width=0.1, tmax=3.0), output=replace(s.output, gamma=0.6),
                       march=replace(s.march, far_plane=2.6, epsilon=0.02, max_steps=40, omega=1.3,
                                     step_scale=0.8))),
    ("rotate-unrotate-smooth", _original,  # rotation none -> some and some -> none, smooth 0 -> 0.3, 0.015 -> 0
     lambda s: obj(obj(obj(s, 0, rotation=(0.0, 35.0, 10.0), smooth=0.3), 3, rotation=(0.0, 0.0, 0.0)), 1,
                   smooth=0.0)),
    ("floor-light-sun-ambient", _original,  # floor height 0 -> 0.15 and ambient 0.35 -> 1 (special forms both)
     lambda s: replace(s, floor=replace(s.floor, height=0.15, color=(0.9, 0.3, 0.3)),
                       lights=(Light((-1.5, 1.5, -1.5), (0.3, 0.6, 1.0), 3.0),),
                       sun=replace(s.sun, direction=(4.0, 3.0, -2.0)), sky=replace(s.sky, ambient=1.0))),
    ("quaternion", _quaternion, lambda s: obj(s, 0, quaternion=(-0.4, 0.1, 0.5, 0.6))),
    ("quaternion-identity", _quaternion, lambda s: obj(s, 0, quaternion=(0.0, 0.0, 0.0, -2.0))),
    ("outline", lambda: scene("outline"),
     lambda s: replace(s, outline=replace(s.outline, width=0.09, color=(1.0, 0.0, 0.0)))),
    ("trap-colour", lambda: scene("fractal"),
     lambda s: obj(s, 0, color=(0.2, 0.9, 0.3), trap_color=(1.0, 0.1, 0.1), position=(0.2, 0.9, 0.0))),
]


@pytest.mark.parametrize(("base", "edit"), [(b, e) for _, b, e in EDITS], ids=[n for n, _, _ in EDITS])
def test_edited_values_as_uniforms_draw_the_edited_scene(ctx, renders, base, edit):
    """The real test: the live shader of the base scene, fed the edited scene's values, draws what a constant
    compile of the edited scene draws."""
    live, constant = renders
    before, after = base(), edit(base())
    want = constant(after)
    assert np.abs(want - constant(before)).max() > CHANGED, "the edit does not change the picture"
    assert_same(live(after, shader_of=before), want, "edited", has_fractal(after))
    assert live_signature(after) == live_signature(before)   # the window would keep the live shader


STRUCTURE: list[tuple[str, Callable[[Scene], Scene]]] = [
    ("add an object", lambda s: replace(s, objects=(*s.objects, s.objects[0]))),
    ("drop an object", lambda s: replace(s, objects=s.objects[:-1])),
    ("shape", lambda s: obj(s, 0, shape=s.objects[1].shape, overload=s.objects[1].overload,
                            args=s.objects[1].args)),
    ("op", lambda s: obj(s, 0, op="intersection")),
    ("quaternion", lambda s: obj(s, 0, quaternion=(0.0, 0.0, 0.0, 1.0))),
    ("trap colour", lambda s: obj(s, 0, trap_color=(1.0, 0.0, 0.0))),
    ("sun position", lambda s: replace(s, sun=replace(s.sun, position=None))),
    ("floor", lambda s: replace(s, floor=replace(s.floor, enabled=True))),
    ("shadow kind", lambda s: replace(s, shadows=replace(s.shadows, kind="hard"))),
    ("shadows off", lambda s: replace(s, shadows=replace(s.shadows, enabled=False))),
    ("AO off", lambda s: replace(s, ao=replace(s.ao, enabled=False))),
    ("outline", lambda s: replace(s, outline=replace(s.outline, enabled=True))),
    ("a light", lambda s: replace(s, lights=(Light((0.0, 2.0, 0.0)),))),
    ("defines", lambda s: replace(s, defines=(*s.defines, ("RM_AO_TAPS", "3")))),
    ("budget", lambda s: replace(s, march=replace(s.march, budget="best"))),
    ("epsilon", lambda s: replace(s, march=replace(s.march, epsilon=None))),
    ("omega", lambda s: replace(s, march=replace(s.march, omega=None))),
    ("far from", lambda s: replace(s, march=replace(s.march, far_from="camera"))),
    ("ambient from", lambda s: replace(s, sky=replace(s.sky, ambient_from="normal"))),
]


def test_signature_follows_the_structure_not_the_values():
    base = _main()
    sig = live_signature(base)
    for name, b, edit in EDITS:
        if b is _main:
            assert live_signature(edit(base)) == sig, name
    assert live_signature(base.without_bounds()) == sig                 # the live shader has no bounds
    assert live_signature(replace(base, name="renamed", path=None)) == sig  # names are comments
    changed = {name: live_signature(edit(base)) for name, edit in STRUCTURE}
    assert [name for name, s in changed.items() if s == sig] == []
    assert len(set(changed.values())) == len(changed)


def test_step_scale_1_leaves_a_defined_step_scale_alone():
    """[defines] RM_STEP_SCALE is used where [march] step_scale is 1 (the constant code's rule): the live code
    keeps the rule, so step_scale 1 -> 0.5 is then a structural change."""
    base = replace(_main(), defines=(("RM_STEP_SCALE", "0.7"),))
    glsl = compile_scene(base, live=True)
    assert "live_march_step_scale" not in glsl and "#define RM_STEP_SCALE 0.7" in glsl
    halved = replace(base, march=replace(base.march, step_scale=0.5))
    assert live_signature(halved) != live_signature(base)
    assert "#define RM_STEP_SCALE live_march_step_scale" in compile_scene(halved, live=True)


def test_live_values_are_the_declared_uniforms():
    """Every uniform the live shader declares has a value, named after the scene file, ready for FrameState."""
    s = _original()
    glsl = compile_scene(s, live=True)
    declared = dict((name, kind) for kind, name in re.findall(r"^uniform (\w+) (live_\w+);$", glsl, re.M))
    values = dict(live_values(s))
    assert list(declared) == list(values)
    assert declared["live_march_max_steps"] == "int" and values["live_march_max_steps"] == 100
    assert values["live_objects_2_rotation"] == (0.0, 20.0, 12.0) and declared["live_objects_2_rotation"] == "vec3"
    assert values["live_lights_0_intensity"] == 1.6 and values["live_camera_focal_length"] == 2.2
    FrameState(uniforms=live_values(s))   # accepted as they are


def test_live_shader_marches_without_bounds_and_says_so():
    s = _main()
    assert s.march.bounds
    glsl = compile_scene(s, live=True)
    assert "#define RM_BOUNDS 0" in glsl and "RM_BOUNDS 0: the bounds are constants of the values" in glsl
    assert "BOUND_SPHERE" not in glsl and "near(" not in glsl and "marchScene" not in glsl
    assert "#define RM_BOUNDS 1" in compile_scene(s)


def test_a_scene_without_objects_or_animation():
    """A floor alone: no animate(), values still uniforms."""
    s = parse_scene_text("[floor]\nheight = 0.5\n", "floor.toml", fmt="toml")
    glsl = compile_scene(s, live=True)
    assert "animate" not in glsl and "p.y - live_floor_height" in glsl
    assert dict(live_values(s))["live_floor_height"] == 0.5


def test_bad_arguments():
    with pytest.raises(UsageTypeError, match="scene must be a Scene"):
        live_values("main.toml")
    with pytest.raises(UsageTypeError, match="live must be a bool"):
        compile_scene(_main(), live="yes")
    with pytest.raises(SceneError, match="no GLSL literal"):
        live_values(obj(_main(), 0, position=(float("nan"), 0.0, 0.0)))
