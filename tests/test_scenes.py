"""Scene files (shadertoy_local.scene): the schema and its file:line errors, the compiler's "only what the scene
uses" (inspected in the generated source), the float64 twin against the compiled GLSL's map(), the course
import, the CLI, and hot reload of a scene file. The course scenes' images are in test_course_scenes.py."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState, ShaderSource, assemble_image_pass
from shadertoy_local.course.convert import import_course
from shadertoy_local.gl.program import compile_program
from shadertoy_local.live.reload import ProgramReloader
from shadertoy_local.output.headless import render
from shadertoy_local.scene import SceneError, compile_scene, load_scene, parse_scene_text, scene_distance

ROOT = Path(__file__).resolve().parent.parent
COURSE_JSON = ROOT / "tests" / "course_scenes" / "course-scenes.json"  # vendored (MIT): see its FROM.md

ONE_SPHERE = """
[camera]
position = [0, 1, -5]
target = [0, 1, 0]
[shadows]
enabled = false
[ao]
enabled = false
[[objects]]
shape = "sphere"
args = [1.0]
position = [0, 1, 0]
"""

RICH = """
name = "rich"
[floor]
height = -0.2
[outline]
width = 0.03
[[lights]]
position = [2, 3, -2]
intensity = 3.0
[[objects]]
shape = "sdRoundBox"
args = [[0.5, 0.4, 0.3], 0.05]
position = [0.8, 0.6, 0.2]
rotation = [10, 35, -20]
smooth = 0.1
color = [0.2, 0.4, 1.0]
[[objects]]
shape = "torus"
args = [[0.6, 0.15]]
position = [-0.7, 0.9, 0]
quaternion = [0.3, 0.1, 0.2, 0.9]
scale = 1.3
round = 0.02
op = "union"
animate_position = { amplitude = [0.2, 0.3, 0], speed = 1.5 }
[[objects]]
shape = "capped_cylinder"
args = [[-0.5, 0.2, 0.0], [0.5, 1.2, 0.3], 0.25]
op = "subtraction"
smooth = 0.05
animate_rotation = { amplitude = [0, 40, 0], speed = 0.7 }
[[objects]]
shape = "sphere"
args = [0.25]
position = [0, 0.5, 0]
repeat = 1.5
op = "intersection"
smooth = 0.02
"""


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, line, needle", [
    ('[[objects]]\nshape = "sdSpere"\nargs = [1.0]\n', 2, "objects[0].shape: unknown primitive 'sdSpere' "
                                                          "(did you mean sdSphere?)"),
    ('[[objects]]\nshape = "torus"\nargs = [0.5]\n', 3, "objects[0].args: sdTorus takes sdTorus(p, vec2 t)"),
    ('[[objects]]\nshape = "box"\nargs = [[1, 2]]\n', 3, "sdBox takes sdBox(p, vec3 b)"),
    ('[[objects]]\nshape = "sphere"\nargs = [1.0]\nop = "cut"\n', 4,
     "objects[0].op: expected one of union, subtraction, intersection, got 'cut'"),
    ('[[objects]]\nshape = "sphere"\nargs = [1.0]\ncolour = [1, 0, 0]\n', 4,
     "objects[0].colour: unknown field (did you mean color?)"),
    ('[camera]\nposition = [0, 1]\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', 2,
     "camera.position: expected a list of 3 numbers"),
    ('[march]\nmax_steps = 0\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', 2,
     "march.max_steps: expected a whole number from 1 to 100000"),
    ('[shadows]\nkind = "fuzzy"\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', 2,
     "shadows.kind: expected one of soft, hard"),
    ('[camera]\nfocal_length = 2\nfov = 50\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', 3,
     "camera.fov: give focal_length or fov, not both"),
    ('[[objects]]\nargs = [1.0]\n', 1, "objects[0]: an object needs shape"),
    ('name = "empty"\n', 1, "the scene has nothing to draw"),
    ('[[objects]]\nshape = "sphere"\nargs = [1.0]\nanimate_position = { amplitude = [0, 1, 0], sped = 2 }\n', 4,
     "objects[0].animate_position.sped: unknown field (did you mean speed?)"),
])
def test_errors_name_the_file_line_and_field(tmp_path, text, line, needle):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: ") and needle in message, message
    assert "\n" not in message


def test_an_empty_table_turns_a_feature_on():
    scene = parse_scene_text('[floor]\n[outline]\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', "s.toml", fmt="toml")
    assert scene.floor.enabled and scene.outline.enabled
    off = parse_scene_text('[floor]\nenabled = false\n[[objects]]\nshape = "sphere"\nargs = [1.0]\n', "s.toml",
                           fmt="toml")
    assert not off.floor.enabled and not off.outline.enabled


def test_json_scenes_and_their_errors(tmp_path):
    good = {"camera": {"position": [0, 1, -5]}, "objects": [{"shape": "sphere", "args": [1.0],
                                                                "position": [0, 1, 0]}]}
    path = write(tmp_path, json.dumps(good, indent=1), "scene.json")
    img = render(str(path), FrameState(size=(32, 18)), target="rgba32f")
    assert np.isfinite(img).all() and img[..., :3].std() > 0.01
    bad = json.dumps({"objects": [{"shape": "sphere", "args": [1.0]}, {"shape": "cube", "args": [1.0]}]}, indent=1)
    with pytest.raises(SceneError, match=r"scene\.json:10: objects\[1\]\.shape: unknown primitive 'cube'"):
        load_scene(write(tmp_path, bad, "scene.json"))
    with pytest.raises(SceneError, match=r"scene\.json:1: not valid JSON"):
        load_scene(write(tmp_path, '{"objects": [', "scene.json"))
    with pytest.raises(SceneError, match=r"scene\.toml:1:10: error: not valid TOML"):
        load_scene(write(tmp_path, "[[objects]\nshape = 1\n"))


def test_bad_scene_on_the_command_line_is_one_line(tmp_path):
    path = write(tmp_path, '[[objects]]\nshape = "sphere"\nargs = ["big"]\n')
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(path), "-o",
                           str(tmp_path / "x.png")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and f"{path}:3: objects[0].args" in proc.stderr


def expanded(glsl: str) -> str:
    """The source the GPU gets, every include expanded, without comments (which may name anything)."""
    import re

    text = assemble_image_pass(ShaderSource(glsl)).fragment
    return re.sub(r"//[^\n]*", "", re.sub(r"/\*.*?\*/", "", text, flags=re.S))


def test_one_sphere_holds_only_what_it_uses():
    """No code of other primitives or of the features the scene leaves off, in the source the GPU gets (with every
    include expanded)."""
    glsl = compile_scene(parse_scene_text(ONE_SPHERE, "one.toml", fmt="toml"))
    full = expanded(glsl)
    assert "sdSphere" in full
    others = ["sdBox", "sdTorus", "sdRoundBox", "sdCapsule", "sdCylinder", "sdPlane", "opRepetition", "qFromEuler",
              "rmSoftShadow", "rmHardShadow", "rmAO", "closest <", "toLight", "animate()", "gPosition", "mat3(vec3"]
    assert [name for name in others if name in full] == []
    assert glsl.count("float object") == 1 and "p.y" not in glsl  # one object, no floor
    rich = expanded(compile_scene(parse_scene_text(RICH, "rich.toml", fmt="toml")))
    for name in ("sdRoundBox", "sdTorus", "sdCappedCylinder", "opRepetition", "qFromEulerDeg", "rmSoftShadow",
                 "rmAO", "closest <", "rmPointLight(p, n, ", "gPosition1", "gRotation2"):
        assert name in rich, name


def test_twin_matches_the_compiled_map(ctx):
    """The float64 twin against the compiled shader's own map() at 10,240 points and two times."""
    scene = parse_scene_text(RICH, "rich.toml", fmt="toml")
    glsl = compile_scene(scene).replace("void mainImage(", "void sceneImage(")
    has_animate = "void animate()" in glsl
    glsl += """
uniform highp sampler2D uPoints;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    %s
    fragColor = vec4(map(texelFetch(uPoints, ivec2(fragCoord), 0).xyz), 0.0, 0.0, 1.0);
}
""" % ("animate();" if has_animate else "")
    w, h = 128, 80
    rng = np.random.default_rng(8)
    pts = rng.uniform(-2.0, 2.0, (w * h, 3)).astype(np.float32)
    prog = compile_program(ctx, assemble_image_pass(ShaderSource(glsl)))
    tex = ctx.texture((w, h), 4, data=np.concatenate([pts, np.ones((w * h, 1), np.float32)], 1).tobytes(), dtype="f4")
    target = ctx.texture((w, h), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    vao = ctx.vertex_array(prog, [])
    f = scene_distance(scene)
    try:
        tex.use(0)
        prog["uPoints"].value = 0
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        for t in (0.0, 1.7):
            prog["iTime"].value = t
            vao.render(mode=4, vertices=3)
            got = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(-1, 4)[:, 0]
            want = f(pts.astype(np.float64), time=t)
            err = np.abs(got - want) / (1.0 + np.linalg.norm(pts, axis=1))
            assert err.max() < 2e-6, (t, err.max())  # measured 1.3e-7 (t = 0) and 1.2e-7 (t = 1.7)
    finally:
        ctx.detect_framebuffer(0).use()
        for r in (vao, fbo, target, tex, prog):
            r.release()


def test_compiled_file_renders_like_the_scene_file(tmp_path):
    path = write(tmp_path, RICH)
    out = tmp_path / "rich.glsl"
    cli = [sys.executable, "-m", "shadertoy_local", "scene", "compile", str(path), "-o", str(out)]
    assert subprocess.run(cli, capture_output=True, text=True, timeout=120).returncode == 0
    again = subprocess.run(cli, capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and "already exists: pass --force" in again.stderr
    state = FrameState(size=(64, 36), time=0.9)
    a = render(str(path), state, target="rgba32f")
    b = render(str(out), state, target="rgba32f")
    assert np.isfinite(a).all() and np.array_equal(a, b)


def test_import_course_writes_a_scene_per_course_scene(tmp_path):
    written = import_course(COURSE_JSON, tmp_path)
    names = sorted(p.stem for p in written)
    assert len(written) == 15 and "union" in names and "sky_and_hs" in names
    union = load_scene(tmp_path / "union.toml")
    assert union.floor.enabled and len(union.objects) == 8 and union.march.epsilon == 0.01
    ops = [o.op for o in union.objects]
    assert ops == sorted(ops, key=("union", "subtraction", "intersection").index)   # op.x 0 .. 0.09: all unions
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "scene", "import-course",
                           str(tmp_path / "missing.json"), "-o", str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "missing.json: no such file or folder" in proc.stderr, proc.stderr


def test_scene_file_hot_reload(ctx, tmp_path):
    path = write(tmp_path, ONE_SPHERE)
    r = ProgramReloader(ctx, path, glsl_version="300es")
    assert r.load().kind == "reloaded" and path.absolute() in r.dependencies
    first = r.renderer
    assert r.load().kind == "unchanged"
    path.write_text(ONE_SPHERE.replace("args = [1.0]", "args = [0.5]"))
    assert r.load().kind == "reloaded" and r.renderer is not first
    path.write_text(ONE_SPHERE.replace('shape = "sphere"', 'shape = "sfere"'))
    result = r.load()
    assert result.kind == "error" and r.renderer is not None and f"{path}:" in result.message
    path.write_text(ONE_SPHERE)
    assert r.load().kind == "reloaded" and not r.failed
    r.release()
