"""One renderer: ImageRenderer is ProjectRenderer for one assembled image pass and draws the same bytes;
it keeps its documented behaviour (black channels, shapes, unclamped floats, row 0 on top, its compile errors,
release); the scene package reaches no GL module, read from its imports and from a real import."""

from __future__ import annotations

import ast
import ctypes
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import (
    FrameState,
    ImageRenderer,
    Pass,
    Project,
    ProjectRenderer,
    ShaderCompileError,
    ShaderSource,
    UsageTypeError,
    assemble_image_pass,
)
from shadertoy_local.gl.raw import _lib

PACKAGE = Path(__file__).resolve().parent.parent / "shadertoy_local"

# Every uniform of the frame, every channel (unbound: (0,0,0,1)) and values outside [0, 1] for the float target.
EVERYTHING = """
void mainImage(out vec4 c, in vec2 p) {
    vec2 uv = p / iResolution.xy;
    vec4 t = texture(iChannel0, uv) + texture(iChannel1, uv) + texture(iChannel2, uv) + texture(iChannel3, uv);
    c = vec4(sin(uv.x * 7.0 + iTime) * 2.0,
             uv.y * 3.0 - 1.0 + float(iFrame) * 0.01 + iChannelResolution[1].y,
             fract(iDate.w * 0.001) + iMouse.x * 0.01 - iMouse.w * 0.02 + iTimeDelta,
             t.a * 0.25 + iFrameRate * 0.001 + iSampleRate * 1e-6);
}
"""
STATES = (FrameState(size=(16, 9)),
          FrameState(size=(16, 9), time=1.25, frame=7, time_delta=0.02, frame_rate=50.0, mouse=(3.0, 4.0, 3.0, -4.0),
                     date=(2026.0, 11.0, 16.0, 4000.5)),
          FrameState(size=(5, 3), time=2.0, frame=8))


@pytest.fixture
def made(ctx):
    renderers: list[ProjectRenderer] = []
    yield renderers
    for r in renderers:
        r.release()


@pytest.mark.parametrize("target", ["rgba8", "rgba32f"])
def test_image_renderer_and_project_renderer_draw_the_same_bytes(ctx, made, target):
    code = ShaderSource(EVERYTHING, "everything.glsl")
    image = ImageRenderer(ctx, assemble_image_pass(code))
    project = ProjectRenderer(ctx, Project.build(image=Pass.image(code)))
    made += [image, project]
    frames = []
    for state in STATES:
        a, b = image.render(state, target), project.render(state, target)
        assert a.dtype == b.dtype == (np.uint8 if target == "rgba8" else np.float32)
        assert a.shape == b.shape == (state.size[1], state.size[0], 4)
        assert np.array_equal(a, b), f"{target} at {state}: largest difference {np.abs(a - b).max()}"
        frames.append(a)
    assert frames[0].std() > 0.05 and not np.array_equal(frames[0], frames[1]), "the frames prove nothing"
    if target == "rgba32f":
        assert frames[0].min() < -0.5 and frames[0].max() > 1.5      # unclamped, as documented


def test_image_renderer_is_the_one_renderer():
    assert issubclass(ImageRenderer, ProjectRenderer)
    assert not {"draw", "read", "render", "release", "_bind", "_channel"} & set(vars(ImageRenderer)), \
        "ImageRenderer must not keep GL code of its own"
    assert ImageRenderer.__doc__ and "(0,0,0,1)" in ImageRenderer.__doc__


CHANNELS = """
void mainImage(out vec4 c, in vec2 p) {
    int n = int(p.x), row = int(p.y);
    vec2 uv = vec2(0.3, 0.7);
    vec4 sampled = n == 0 ? texture(iChannel0, uv) : n == 1 ? texture(iChannel1, uv)
                 : n == 2 ? texture(iChannel2, uv) : texture(iChannel3, uv);
    vec4 fetched = n == 0 ? texelFetch(iChannel0, ivec2(0), 0) : n == 1 ? texelFetch(iChannel1, ivec2(0), 0)
                 : n == 2 ? texelFetch(iChannel2, ivec2(0), 0) : texelFetch(iChannel3, ivec2(0), 0);
    ivec2 size = n == 0 ? textureSize(iChannel0, 0) : n == 1 ? textureSize(iChannel1, 0)
               : n == 2 ? textureSize(iChannel2, 0) : textureSize(iChannel3, 0);
    c = row == 0 ? sampled : row == 1 ? fetched : row == 2 ? vec4(vec2(size), 0.0, 1.0)
      : vec4(iChannelResolution[n] + 0.25, 1.0);
}
"""


def test_every_channel_samples_as_opaque_black(ctx, made):
    r = ImageRenderer(ctx, assemble_image_pass(ShaderSource(CHANNELS)))
    made.append(r)
    out = r.render(FrameState(size=(4, 4)), "rgba32f")[::-1]      # row 0 of the array is the top: flip to y up
    black = np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    assert (out[0] == black).all() and (out[1] == black).all(), out[:2]   # texture() and texelFetch()
    assert (out[2] == [1.0, 1.0, 0.0, 1.0]).all(), out[2]                 # a 1x1 texture on every unit
    assert (out[3] == [0.25, 0.25, 0.25, 1.0]).all(), out[3]              # iChannelResolution is zero


def test_draw_read_render_and_row_order(ctx, made):
    r = ImageRenderer(ctx, assemble_image_pass(ShaderSource(
        "void mainImage(out vec4 c, in vec2 p) { c = vec4(p.x, p.y, -p.y, 1.0); }")))
    made.append(r)
    state = FrameState(size=(3, 2))
    fbo = r.draw(state, "rgba32f")
    assert fbo.size == (3, 2)
    floats = r.read((3, 2), "rgba32f")
    assert floats[0, 0].tolist() == [0.5, 1.5, -1.5, 1.0]     # row 0 is the top row: fragCoord.y = h - 0.5
    assert floats[1, 2].tolist() == [2.5, 0.5, -0.5, 1.0]
    assert np.array_equal(r.render(state, "rgba32f"), floats)
    red, *rest = r.render(state)[0, 0].tolist()
    assert rest == [255, 0, 255]   # rgba8 clamps
    # 0.5 * 255 = 127.5, a tie: the conversion to 8 bits rounds to the nearest level and names no rule for ties
    # (Mesa gives 128, NVIDIA 127).
    assert red in (127, 128)


def test_compile_errors_and_bad_arguments_as_before(ctx):
    broken = assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec3(1.0); }",
                                              "broken.glsl"))
    with pytest.raises(ShaderCompileError) as info:
        ImageRenderer(ctx, broken)
    lines = str(info.value).splitlines()
    assert lines[0].startswith("broken.glsl:1:") and lines[-1] == "broken.glsl: 1 error, shader not compiled"
    assert [d.path for d in info.value.diagnostics] == ["broken.glsl"]
    with pytest.raises(UsageTypeError, match=r"source must be an AssembledSource \(from assemble_image_pass"):
        ImageRenderer(ctx, "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }")  # type: ignore[arg-type]


def _is(kind: str, glo: int) -> bool:
    query = getattr(_lib(), f"glIs{kind}")
    query.argtypes, query.restype = [ctypes.c_uint], ctypes.c_ubyte
    return bool(query(glo))


def _flagged_for_deletion(program: int) -> bool:
    """A deleted program that is still current lives on, flagged (GL_DELETE_STATUS), until another is used."""
    get = _lib().glGetProgramiv
    get.argtypes, get.restype = [ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_int)], None
    status = ctypes.c_int(0)
    get(program, 0x8B80, ctypes.byref(status))   # GL_DELETE_STATUS
    return status.value == 1


WHITE = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"


def test_release_frees_the_gl_objects_and_keeps_the_context(ctx):
    r = ImageRenderer(ctx, assemble_image_pass(ShaderSource(WHITE)))
    fbo = r.draw(FrameState(size=(2, 2)))
    program, framebuffer, texture = r.program.glo, fbo.glo, fbo.color_attachments[0].glo
    assert not _flagged_for_deletion(program) and _is("Framebuffer", framebuffer) and _is("Texture", texture)
    r.release()
    assert _flagged_for_deletion(program) and not _is("Framebuffer", framebuffer) and not _is("Texture", texture)
    again = ImageRenderer(ctx, assemble_image_pass(ShaderSource(WHITE)))
    try:
        assert again.render(FrameState(size=(2, 2)))[0, 0].tolist() == [255, 255, 255, 255]
    finally:
        again.release()


# ---- the scene layer reaches no GL ----------------------------------------------------------------------------
GL_LIBRARIES = {"moderngl", "glcontext", "glfw"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """Every module a file imports, at any depth (function bodies and TYPE_CHECKING blocks included)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            submodules = {f"{module}.{a.name}" for a in node.names} & modules
            found |= submodules or {module}
    return found


def test_scene_package_imports_no_gl_module():
    """The scene package and everything it imports, read from the source, touch neither a GL library nor a module
    of ours that does (the package's own __init__, which every submodule import runs, is left out: it is the
    public namespace, not a layer)."""
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {name: _imports(path, set(files)) for name, path in files.items()}
    gl = {name for name, found in graph.items() if found & GL_LIBRARIES} | {"shadertoy_local.gl.raw"}
    assert {"shadertoy_local.gl.program", "shadertoy_local.gl.renderer", "shadertoy_local.gl.context"} <= gl
    reached, todo = set(), [name for name in files if name.startswith("shadertoy_local.scene")]
    while todo:
        name = todo.pop()
        if name in reached or name not in graph or name == "shadertoy_local":
            continue
        reached.add(name)
        todo += graph[name]
    assert "shadertoy_local.scene.generic" in reached
    bad = {name: sorted(graph[name] & (gl | GL_LIBRARIES)) for name in reached if graph[name] & (gl | GL_LIBRARIES)}
    assert not bad, f"the scene layer imports GL: {bad}"


def test_scene_package_loads_without_gl():
    """A real import of every scene module (the package's __init__ kept out, so what loads is what scene/ pulls in),
    then the generic shader's source and uniforms made: no GL module of ours or GL library gets loaded."""
    code = f"""
import importlib.util, json, sys
# The package as a module object whose __init__ never runs (a real spec, so importlib.resources finds its data).
spec = importlib.util.spec_from_file_location("shadertoy_local", {str(PACKAGE / "__init__.py")!r},
                                              submodule_search_locations=[{str(PACKAGE)!r}])
root = importlib.util.module_from_spec(spec)
sys.modules["shadertoy_local"] = root
for name in ("catalog", "generic", "glsl", "locate", "model", "twin"):
    importlib.import_module("shadertoy_local.scene." + name)
from shadertoy_local.scene import parse_scene_text
from shadertoy_local.scene.generic import generic_source, generic_uniforms
generic_source()
generic_uniforms(parse_scene_text('[[objects]]\\nshape = "sphere"\\nargs = [1.0]\\n', "s.toml", fmt="toml"))
print(json.dumps(sorted(sys.modules)))
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    loaded = set(json.loads(proc.stdout))
    assert "shadertoy_local.scene.generic" in loaded and "shadertoy_local.source.assembly" in loaded
    ours = {m for m in loaded if m.startswith(("shadertoy_local.gl", "shadertoy_local.output"))}
    assert not loaded & (ours | GL_LIBRARIES), loaded & (ours | GL_LIBRARIES)
