"""Whole programs on the CPU renderer: buffer read rules, reset, resize, samplers, keyboard, Cube A, volumes,
channel resolutions and Common, read back from RGBA32F targets; each under the fragment and the compute pipeline."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from PIL import Image

from shadertoy_local import FrameState, ShaderCompileError, ShaderSource
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.input import KeyTimeline
from shadertoy_local.output.headless import run_to_frame
from shadertoy_local.project.model import Input, Pass, Project, Sampler


def src(body: str, name: str = "<string>") -> ShaderSource:
    return ShaderSource(body, name)


def fetch(channel: int) -> str:
    return f"texelFetch(iChannel{channel}, ivec2(p), 0)"


@pytest.fixture(params=["fragment", "compute"])
def renderers(ctx, request):
    """Every test here runs under both pipelines (docs/pipelines.md): the same values either way. Under compute,
    a pass runs as a compute shader unless it says why it cannot."""
    made: list[ProjectRenderer] = []

    def make(project: Project, **kw) -> ProjectRenderer:
        kw.setdefault("pipeline", request.param)
        r = ProjectRenderer(ctx, project, **kw)
        for name, pipeline, reason in r.pipelines():
            assert pipeline == request.param or (reason and request.param == "compute"), (name, pipeline, reason)
        made.append(r)
        return r

    yield make
    for r in made:
        r.release()


def counters() -> Project:
    """A counts frames; B reads A (earlier), C (later) and itself; C reads B; Image shows A, B.g, C."""
    a = Pass.buffer("A", src(f"void mainImage(out vec4 c, in vec2 p) {{ c = {fetch(0)} + vec4(1.0); }}"),
                    [Input.buffer(0, "A")])
    b = Pass.buffer("B", src(
        "void mainImage(out vec4 c, in vec2 p) {\n"
        f"  c = vec4({fetch(0)}.r, {fetch(1)}.r, {fetch(2)}.b + 1.0, 1.0);\n}}"),
        [Input.buffer(0, "A"), Input.buffer(1, "C"), Input.buffer(2, "B")])
    c = Pass.buffer("C", src(f"void mainImage(out vec4 c, in vec2 p) {{ c = vec4({fetch(0)}.r * 10.0); }}"),
                    [Input.buffer(0, "B")])
    image = Pass.image(src(f"void mainImage(out vec4 c, in vec2 p) {{ c = vec4({fetch(0)}.r, {fetch(1)}.g, "
                           f"{fetch(2)}.r, 1.0); }}"),
                       [Input.buffer(0, "A"), Input.buffer(1, "B"), Input.buffer(2, "C")])
    return Project.build(buffers=[a, b, c], image=image)


def test_buffer_read_rules_frames_0_to_3(renderers):
    r = renderers(counters())
    for k in range(4):
        px = r.render(FrameState(size=(4, 2), frame=k), "rgba32f")[0, 0]
        # self: previous frame (A = k+1); earlier buffer: current (B.r = A now); later: previous (B.g = C of k-1)
        assert px[:3].tolist() == [k + 1, 10 * k, 10 * (k + 1)], k
        b = r.buffer_contents("B")[0, 0]
        assert b[:3].tolist() == [k + 1, 10 * k, k + 1]


def test_frame_zero_clears_buffers_and_resize_keeps_the_count(renderers):
    r = renderers(counters())
    for k in range(3):
        r.draw(FrameState(size=(4, 2), frame=k))
    r.draw(FrameState(size=(6, 3), frame=3))  # resize: content kept, iFrame goes on
    assert r.buffer_contents("A")[-1, 0, 0] == 4.0  # bottom-left pixel kept counting
    assert r.buffer_contents("A")[0, 5, 0] == 1.0  # a new pixel started from zero
    r.draw(FrameState(size=(6, 3), frame=0))  # reset
    assert (r.buffer_contents("A")[..., 0] == 1.0).all()


def test_resize_anchors_bottom_left(renderers):
    paint = Pass.buffer("A", src(
        "void mainImage(out vec4 c, in vec2 p) {\n"
        "  c = iFrame == 0 ? vec4(p, 0.0, 1.0) : vec4(texelFetch(iChannel0, ivec2(p), 0).rg, float(iFrame), 1.0);\n"
        "}"), [Input.buffer(0, "A")])
    show = Pass.image(src(f"void mainImage(out vec4 c, in vec2 p) {{ c = {fetch(0)}; }}"), [Input.buffer(0, "A")])
    r = renderers(Project.build(buffers=[paint], image=show))
    r.draw(FrameState(size=(8, 6), frame=0))
    r.draw(FrameState(size=(12, 4), frame=1))
    a = r.buffer_contents("A")[::-1]  # row 0 = bottom
    assert a[0, 0, :2].tolist() == [0.5, 0.5] and a[3, 7, :2].tolist() == [7.5, 3.5]
    assert a[0, 9, :2].tolist() == [0.0, 0.0]  # outside the old size: zero
    assert (a[..., 2] == 1.0).all()  # iFrame kept counting through the resize


def write_png(path, pixels) -> None:
    Image.fromarray(np.asarray(pixels, np.uint8), "RGBA").save(path)


# A 2x2 image: top row red, green; bottom row blue, white.
TOP_LEFT, TOP_RIGHT, BOTTOM_LEFT, BOTTOM_RIGHT = (255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), (255,) * 4


@pytest.fixture
def image_2x2(tmp_path):
    path = tmp_path / "quad.png"
    write_png(path, [[TOP_LEFT, TOP_RIGHT], [BOTTOM_LEFT, BOTTOM_RIGHT]])
    return path


def sample_points(render, path, sampler: Sampler, points: list[tuple[float, float]]) -> list[list[int]]:
    table = ", ".join(f"vec2({u}, {v})" for u, v in points)
    code = (f"const vec2 UV[{len(points)}] = vec2[]({table});\n"
            + "void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, UV[int(p.x)]); }")
    project = Project.build(image=Pass.image(src(code), [Input.texture(0, path, sampler)]))
    img = render(project).render(FrameState(size=(len(points), 1)), "rgba32f")[0]
    return [[round(float(v) * 255) for v in px[:3]] for px in img]


def test_texture_vflip_filter_and_wrap(renderers, image_2x2):
    nearest = Sampler("nearest", "clamp", True)
    # vflip: the image's bottom row is at v = 0.
    assert sample_points(renderers, image_2x2, nearest, [(0.25, 0.25), (0.25, 0.75)]) == [[0, 0, 255], [255, 0, 0]]
    assert sample_points(renderers, image_2x2, Sampler("nearest", "clamp", False), [(0.25, 0.25)]) == [[255, 0, 0]]
    linear = sample_points(renderers, image_2x2, Sampler("linear", "clamp", True), [(0.5, 0.5)])[0]
    assert linear == [128, 128, 128] or linear == [127, 127, 127]  # the average of the four texels
    repeat = sample_points(renderers, image_2x2, Sampler("nearest", "repeat", True), [(1.25, 0.25)])[0]
    clamp = sample_points(renderers, image_2x2, Sampler("nearest", "clamp", True), [(1.25, 0.25)])[0]
    assert repeat == [0, 0, 255] and clamp == [255, 255, 255]


def test_single_channel_image_is_r8(renderers, tmp_path):
    path = tmp_path / "grey.png"
    Image.fromarray(np.full((2, 2), 51, np.uint8), "L").save(path)
    px = sample_points(renderers, path, Sampler("nearest", "clamp", True), [(0.5, 0.5)])[0]
    assert px == [51, 0, 0]


def test_buffer_inputs_ignore_vflip_and_mipmaps_are_rebuilt(renderers):
    # Buffer A: a per-pixel checker of 0 and 1 whose phase flips each frame.
    checker = Pass.buffer("A", src(
        "void mainImage(out vec4 c, in vec2 p) { ivec2 q = ivec2(p);"
        " c = vec4(float((q.x + q.y + iFrame) % 2), p.y, 0.0, 1.0); }"))
    code = ("void mainImage(out vec4 c, in vec2 p) {\n"
            "  vec4 lo = texture(iChannel0, vec2(0.5 / 16.0));\n"  # the bottom-left texel
            "  vec4 mip = textureLod(iChannel1, vec2(0.5), 10.0);\n"  # the 1x1 mipmap level
            "  c = vec4(lo.g, mip.r, textureLod(iChannel2, vec2(0.5 / 16.0), 10.0).r, 1.0);\n}")
    image = Pass.image(src(code), [Input.buffer(0, "A", Sampler("nearest", "clamp", True)),
                                   Input.buffer(1, "A", Sampler("mipmap", "clamp", False)),
                                   Input.buffer(2, "A", Sampler("nearest", "clamp", False))])
    r = renderers(Project.build(buffers=[checker], image=image))
    for k in range(2):
        px = r.render(FrameState(size=(16, 16), frame=k), "rgba32f")[0, 0]
        assert px[0] == 0.5, "buffer input with vflip still has its bottom row at v = 0"
        assert px[1] == pytest.approx(0.5, abs=1e-3), "mipmaps rebuilt from this frame's content"
        assert px[2] == float(k % 2), "without mipmap filtering the base level is sampled"


def test_keyboard_rows_from_a_scripted_timeline(renderers):
    code = ("void mainImage(out vec4 c, in vec2 p) {\n"
            "  c = vec4(texelFetch(iChannel0, ivec2(65, 0), 0).x, texelFetch(iChannel0, ivec2(65, 1), 0).x,\n"
            "           texelFetch(iChannel0, ivec2(65, 2), 0).x, 1.0);\n}")
    project = Project.build(image=Pass.image(src(code), [Input.keyboard(0)]))
    rows = []
    for frame in range(6):
        r = renderers(project)
        run_to_frame(r, frame=frame, size=(1, 1), keys=KeyTimeline.parse("A@2-3"), target="rgba32f")
        rows.append(r.read((1, 1), "rgba32f")[0, 0, :3].tolist())
    assert rows == [[0, 0, 0], [0, 0, 0], [1, 1, 1], [1, 0, 1], [0, 0, 1], [0, 0, 1]]


def test_cube_a_faces_follow_the_sampling_direction(renderers):
    cube = Pass.cubemap(src("void mainCubemap(out vec4 c, in vec2 p, in vec3 ro, in vec3 rd) "
                            "{ c = vec4(normalize(rd), 1.0); }"))
    dirs = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1), (0.6, 0.48, -0.64)]
    table = ", ".join(f"vec3({x}, {y}, {z})" for x, y, z in dirs)
    code = (f"const vec3 D[7] = vec3[]({table});\n"
            + "void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, D[int(p.x)]); }")
    image = Pass.image(src(code), [Input("cubebuffer", 0, "A")])
    r = renderers(Project.build(cubemap=cube, image=image))
    out = r.render(FrameState(size=(7, 1)), "rgba32f")[0, :, :3]
    np.testing.assert_allclose(out, np.array(dirs, float) / np.linalg.norm(dirs, axis=1)[:, None], atol=2e-3)


def test_static_cubemap_faces_in_gl_order(renderers, tmp_path):
    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0), (0, 255, 255), (255, 0, 255)]
    names = ["sky.png"] + [f"sky_{k}.png" for k in range(1, 6)]
    for name, colour in zip(names, colours, strict=True):
        Image.new("RGB", (4, 4), colour).save(tmp_path / name)
    dirs = ["vec3(1,0,0)", "vec3(-1,0,0)", "vec3(0,1,0)", "vec3(0,-1,0)", "vec3(0,0,1)", "vec3(0,0,-1)"]
    code = (f"const vec3 D[6] = vec3[]({', '.join(dirs)});\n"
            "void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, D[int(p.x)]); }")
    image = Pass.image(src(code), [Input("cubemap", 0, tmp_path / "sky.png")])
    out = renderers(Project.build(image=image)).render(FrameState(size=(6, 1)), "rgba8")[0, :, :3]
    assert [tuple(px) for px in out.tolist()] == colours


def write_volume(path, data: np.ndarray, fmt: int) -> None:
    z, y, x, channels = data.shape
    path.write_bytes(struct.pack("<IIIIBBH", 0x004E4942, x, y, z, channels, 0, fmt) + data.tobytes())


@pytest.mark.parametrize("fmt, dtype", [(0, np.uint8), (10, np.float32)])
def test_volume_samples_back_its_values(renderers, tmp_path, fmt, dtype):
    values = np.arange(2 * 2 * 2, dtype=dtype).reshape(2, 2, 2, 1) * (30 if fmt == 0 else 0.5)
    write_volume(tmp_path / "v.bin", values.astype(dtype), fmt)
    code = ("void mainImage(out vec4 c, in vec2 p) { int i = int(p.x);\n"
            "  c = vec4(texelFetch(iChannel0, ivec3(i % 2, (i / 2) % 2, i / 4), 0).r, iChannelResolution[0]); }")
    image = Pass.image(src(code), [Input("volume", 0, tmp_path / "v.bin", Sampler("nearest", "clamp", False))])
    out = renderers(Project.build(image=image)).render(FrameState(size=(8, 1)), "rgba32f")[0]
    expect = values.reshape(-1) / (255.0 if fmt == 0 else 1.0)
    # Every sampler is highp (as desktop GPUs treat the site's `mediump sampler3D`): 8-bit values read as k/255.
    np.testing.assert_allclose(out[:, 0], expect.astype(np.float32), rtol=0, atol=1e-7)
    assert out[0, 1:3].tolist() == [2.0, 2.0]  # iChannelResolution = (x, y, z); alpha is forced to 1


def test_channel_resolution_per_input_kind(renderers, image_2x2):
    code = ("void mainImage(out vec4 c, in vec2 p) { int i = int(p.x);\n"
            "  c = vec4(i == 0 ? iChannelResolution[0] : i == 1 ? iChannelResolution[1] :\n"
            "           i == 2 ? iChannelResolution[2] : iChannelResolution[3], 1.0); }")
    cube = Pass.cubemap(src("void mainCubemap(out vec4 c, in vec2 p, in vec3 o, in vec3 d) { c = vec4(1.0); }"))
    buf = Pass.buffer("A", src("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"))
    image = Pass.image(src(code), [Input.texture(0, image_2x2), Input.buffer(1, "A"), Input.keyboard(2)])
    r = renderers(Project.build(buffers=[buf], cubemap=cube, image=image))
    out = r.render(FrameState(size=(4, 1)), "rgba32f")[0, :, :3].tolist()
    assert out == [[2, 2, 1], [4, 1, 1], [256, 3, 1], [0, 0, 0]]
    image2 = Pass.image(src(code), [Input("cubebuffer", 0, "A")])
    r2 = renderers(Project.build(cubemap=cube, image=image2))
    assert r2.render(FrameState(size=(1, 1)), "rgba32f")[0, 0, :3].tolist() == [1024, 1024, 1]


def test_placeholder_inputs_sample_black(renderers):
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(texture(iChannel0, vec3(1.0)).rgb + 0.25, 1.0); }"
    image = Pass.image(src(code), [Input("cubemap", 0, None, placeholder=True)])
    out = renderers(Project.build(image=image)).render(FrameState(size=(1, 1)), "rgba32f")[0, 0]
    assert out[:3].tolist() == [0.25, 0.25, 0.25]


def test_common_code_is_in_every_pass_and_errors_map_to_it(renderers):
    common = src("float shared_value() { return 0.25; }\n", "common.glsl")
    buf = Pass.buffer("A", src("void mainImage(out vec4 c, in vec2 p) { c = vec4(shared_value()); }"))
    image = Pass.image(src(f"void mainImage(out vec4 c, in vec2 p) {{ c = {fetch(0)} + shared_value(); }}"),
                       [Input.buffer(0, "A")])
    r = renderers(Project.build(buffers=[buf], image=image, common=common))
    assert r.render(FrameState(size=(1, 1)), "rgba32f")[0, 0, 0] == 0.5
    broken = src("// common\nfloat shared_value() { return nope; }\n", "common.glsl")
    with pytest.raises(ShaderCompileError) as info:
        renderers(Project.build(buffers=[buf], image=image, common=broken))
    errors = [d for d in info.value.diagnostics if d.severity == "error"]
    assert errors[0].path == "common.glsl" and errors[0].line == 2
    assert str(info.value).count("common.glsl:2") == len({d.message for d in errors}), "reported once, not per pass"


def test_errors_in_several_passes_name_each_file(renderers):
    buf = Pass.buffer("A", src("void mainImage(out vec4 c, in vec2 p) { c = vec4(bad_a); }", "a.glsl"))
    image = Pass.image(src("void mainImage(out vec4 c, in vec2 p) {\n c = vec4(bad_img);\n}", "image.glsl"))
    with pytest.raises(ShaderCompileError) as info:
        renderers(Project.build(buffers=[buf], image=image))
    where = {(d.path, d.line) for d in info.value.diagnostics if d.severity == "error"}
    assert ("a.glsl", 1) in where and ("image.glsl", 2) in where


def test_program_built_in_code_renders_like_the_manifest(renderers):
    from pathlib import Path

    from shadertoy_local import load_project

    folder = Path(__file__).resolve().parents[1] / "examples" / "multipass"
    loaded = load_project(folder)
    common = ShaderSource.from_file(folder / "common.glsl")
    buffer = Pass.buffer("A", ShaderSource.from_file(folder / "buffer_a.glsl"),
                         [Input.buffer(0, "A"), Input.keyboard(1)])
    image = Pass.image(ShaderSource.from_file(folder / "image.glsl"), [Input.buffer(0, "A")])
    built = Project.build(buffers=[buffer], image=image, common=common)
    a, b = renderers(loaded), renderers(built)
    for r in (a, b):
        run_to_frame(r, frame=30, size=(64, 36), mouse=(20.0, 10.0, 20.0, -10.0), target="rgba32f")
    np.testing.assert_array_equal(a.read((64, 36), "rgba32f"), b.read((64, 36), "rgba32f"))
    assert a.read((64, 36), "rgba32f").std() > 0
