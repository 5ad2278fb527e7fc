"""The compute pipeline (docs/pipelines.md): a pass run as a compute shader gives the fragment pass's image; what
keeps a pass in the fragment stage, read with the tokeniser; the site's strictness under either; `auto`, its
measurement and its cache; the option on the command line and in the snapshot plugin.

Equality where a test says `exact`: bit for bit. Elsewhere to what GLSL ES 3.00 allows two compiles of the same code:
a compiler may contract a*b+c into one fused operation in one stage and not the other (the precision rules bound
each operation, not whether two are fused), so an rgba8 value on a rounding boundary may move by 1/255, never more.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from shadertoy_local import FrameState, ShaderCompileError, ShaderSource
from shadertoy_local.errors import ContextError
from shadertoy_local.gl import pipeline as pipeline_module
from shadertoy_local.gl.build import BuildOptions, build_renderer, load
from shadertoy_local.gl.context import compute_derivatives, compute_missing
from shadertoy_local.gl.pipeline import CACHE_FILE, SPEEDUP_NEEDED, auto_choice, decide, resolve_pipeline
from shadertoy_local.gl.renderer import ProjectRenderer
from shadertoy_local.output.headless import default_demo_path, run_to_frame
from shadertoy_local.project.model import Input, Pass, Project, Sampler
from shadertoy_local.source.assembly import assemble_image_pass
from shadertoy_local.source.compute import compute_blockers, compute_text

ROOT = Path(__file__).resolve().parent.parent
# Share of pixels that may differ by 1/255 (an FMA contracted in one stage and not the other), and by no more.
EQUAL_FRACTION = 0.999


def render_both(ctx, project: Project, size=(64, 36), frames=1, target="rgba8", **state):
    """The last of `frames` frames under each pipeline: {pipeline: image}, and the compute renderer's pipelines."""
    images, used = {}, None
    for pipeline in ("fragment", "compute"):
        r = ProjectRenderer(ctx, project, pipeline=pipeline)
        try:
            last = run_to_frame(r, frame=frames - 1, size=size, fps=60.0, target=target, **state)
            images[pipeline] = r.read(last.size, target)
            if pipeline == "compute":
                used = r.pipelines()
        finally:
            r.release()
    return images, used


def assert_same(images, exact=False):
    a, b = (images[p].astype(np.float64) for p in ("fragment", "compute"))
    scale = 255.0 if images["fragment"].dtype == np.uint8 else 1.0
    diff = np.abs(a - b).max(axis=2) / scale
    if exact:
        assert diff.max() == 0, f"{int((diff > 0).sum())} pixels differ, up to {diff.max():.3g}"
        return
    assert diff.max() <= 1 / 255 + 1e-9, f"largest difference {diff.max() * 255:.2f}/255"
    assert (diff == 0).mean() >= EQUAL_FRACTION


def image_project(code: str, inputs=(), name="<string>") -> Project:
    return Project.build(image=Pass.image(ShaderSource(code, name), list(inputs)))


# ---- equality ---------------------------------------------------------------------------------------------------
def test_the_demo_is_the_same_under_compute(ctx):
    images, used = render_both(ctx, load(default_demo_path()), size=(96, 54), time=1.0)
    assert used == [("Image", "compute", "")]
    assert_same(images)


def test_frag_coord_is_the_pixel_centre_at_depth_half(ctx):
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(gl_FragCoord.xy - p, gl_FragCoord.z, gl_FragCoord.w); }"
    images, used = render_both(ctx, image_project(code), size=(13, 7), target="rgba32f")
    assert used[0][1] == "compute"
    assert_same(images, exact=True)
    assert np.all(images["compute"][..., :2] == 0.0) and np.all(images["compute"][..., 2] == 0.5)


def test_image_alpha_is_forced_to_one_and_odd_sizes_fill_every_pixel(ctx):
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.25, 0.0); }"
    images, _ = render_both(ctx, image_project(code), size=(17, 5), target="rgba32f")
    assert_same(images, exact=True)
    assert np.all(images["compute"][..., 3] == 1.0)
    assert np.all(images["compute"][..., 0] > 0.0)  # every column written, the last one included


def test_buffer_feedback_frame_counter_and_previous_frame_reads(ctx):
    """A counts frames through its own feedback; B reads A (this frame) and itself (last frame)."""
    a = Pass.buffer("A", ShaderSource("void mainImage(out vec4 c, in vec2 p) { "
                                      "c = texelFetch(iChannel0, ivec2(p), 0) + vec4(1.0, float(iFrame), 0.0, 0.0); }"),
                    [Input.buffer(0, "A")])
    b = Pass.buffer("B", ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = 0.5 * "
                                      "texelFetch(iChannel1, ivec2(p), 0) + texelFetch(iChannel0, ivec2(p), 0); }"),
                    [Input.buffer(0, "A"), Input.buffer(1, "B")])
    image = Pass.image(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0) "
                                    "/ 64.0; }"), [Input.buffer(0, "B")])
    project = Project.build(buffers=[a, b], image=image)
    images, used = render_both(ctx, project, size=(9, 6), frames=5, target="rgba32f")
    assert [u[1] for u in used] == ["compute"] * 3
    assert_same(images, exact=True)
    # B after 5 frames: sum over k of 0.5^(4-k) * (k + 1) for the frame count in A.r
    expected = sum(0.5 ** (4 - k) * (k + 1) for k in range(5)) / 64.0
    assert images["compute"][0, 0, 0] == pytest.approx(expected, abs=1e-6)


def test_cube_a_under_compute(ctx):
    cube = Pass.cubemap(ShaderSource("void mainCubemap(out vec4 c, in vec2 p, in vec3 ro, in vec3 rd) "
                                     "{ c = vec4(rd * 0.5 + 0.5, 1.0); }"))
    image = Pass.image(ShaderSource("void mainImage(out vec4 c, in vec2 p) { vec2 uv = p / iResolution.xy * 6.283; "
                                    "c = texture(iChannel0, vec3(cos(uv.x), uv.y - 3.0, sin(uv.x))); }"),
                       [Input("cubebuffer", 0, "A")])
    images, used = render_both(ctx, Project.build(cubemap=cube, image=image), size=(32, 16))
    assert [u[1] for u in used] == ["compute", "compute"]
    assert_same(images)


def test_keyboard_and_a_texture_without_mipmaps(ctx, tmp_path):
    rng = np.random.default_rng(3)
    Image.fromarray(rng.integers(0, 256, (8, 8, 3), dtype=np.uint8)).save(tmp_path / "t.png")
    code = ("void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, p / iResolution.xy * 1.7) "
            "+ texelFetch(iChannel1, ivec2(65, 0), 0); }")
    project = image_project(code, [Input.texture(0, tmp_path / "t.png", Sampler("linear", "repeat", True)),
                                   Input.keyboard(1)])
    images, used = render_both(ctx, project, size=(40, 24))
    assert used[0][1] == "compute"  # texture() without mipmaps: the level of detail picks nothing
    assert_same(images)


# ---- what keeps a pass in the fragment stage ----------------------------------------------------------------------
def test_derivatives_run_in_quads_or_fall_back(ctx, tmp_path):
    """With GL_NV_compute_shader_derivatives (NVIDIA) dFdx, dFdy, fwidth and a mipmapped texture() run as compute and
    give the fragment stage's values bit for bit; without it (llvmpipe) the pass stays a fragment pass, saying why."""
    rng = np.random.default_rng(5)
    Image.fromarray(rng.integers(0, 256, (64, 64, 3), dtype=np.uint8)).save(tmp_path / "n.png")
    code = ("void mainImage(out vec4 c, in vec2 p) {\n    float f = sin(p.x * p.y * 0.01);\n"
            "    c = vec4(dFdx(f), dFdy(f), fwidth(f), 0.0) + texture(iChannel0, p / iResolution.xy * 3.7) * 0.5;\n}")
    project = image_project(code, [Input.texture(0, tmp_path / "n.png", Sampler("mipmap", "repeat", True))],
                            name="d.glsl")
    images, used = render_both(ctx, project, size=(30, 18), target="rgba32f")
    (_, pipeline, why), = used
    if compute_derivatives(ctx):
        assert pipeline == "compute", why
    else:
        assert pipeline == "fragment" and "screen-space derivatives (dFdx) at d.glsl:3; " in why, why
    assert_same(images, exact=True)


@pytest.mark.parametrize(("body", "reason"), [
    ("if (p.x < 3.0) discard; c = vec4(1.0);", "discard"),
    ("c = vec4(gl_FrontFacing ? 1.0 : 0.0);", "gl_FrontFacing, which only the fragment stage has, at pass.glsl:2"),
    ("c = vec4(1.0); gl_FragDepth = 0.5;", "gl_FragDepth"),
])
def test_fallback_reasons_name_the_line(ctx, body, reason):
    code = f"void mainImage(out vec4 c, in vec2 p) {{\n    {body}\n}}\n"
    r = ProjectRenderer(ctx, image_project(code, name="pass.glsl"), pipeline="compute")
    try:
        (name, pipeline, why), = r.pipelines()
        assert pipeline == "fragment" and reason in why and "at pass.glsl:2" in why, why
        assert r.fallback_notes() == [f"project: Image pass runs in the fragment stage: {why}"]
    finally:
        r.release()


def test_a_macro_body_counts_and_a_comment_does_not():
    comment = assemble_image_pass(ShaderSource("// dFdx, discard and gl_FrontFacing\n/* fwidth */\n"
                                               "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }"))
    assert compute_blockers(comment) == ()
    macro = assemble_image_pass(ShaderSource("#define EDGE(x) fwidth(x)\n#define KILL discard\n"
                                             "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }", "m.glsl"))
    reasons = compute_blockers(macro)
    assert any("(fwidth) at m.glsl:1" in r for r in reasons) and any("discard" in r for r in reasons)
    pasted = assemble_image_pass(ShaderSource("#define D(a) dF##a\nvoid mainImage(out vec4 c, in vec2 p) "
                                              "{ c = vec4(1.0); }"))
    assert any("token pasting" in r for r in compute_blockers(pasted))


def test_implicit_lod_lookups_stay_only_with_mipmaps():
    src = assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, p); }"))
    assert compute_blockers(src) == ()
    (reason,) = compute_blockers(src, mipmapped=[0])
    assert reason.startswith("texture() with an implicit level of detail at <string>:1 (iChannel0 has mipmaps")
    assert compute_blockers(src, mipmapped=[0], derivatives=True) == ()
    lod = assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = textureLod(iChannel0, p, "
                                           "2.0); }"))
    assert compute_blockers(lod, mipmapped=[0]) == ()


def test_glsl_330_and_the_sound_pass_stay_fragment():
    code = ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }")
    assert "GLSL 330" in compute_blockers(assemble_image_pass(code, glsl_version="330"))[0]


def test_a_mipmapped_texture_falls_back_and_still_renders_the_same(ctx, tmp_path):
    Image.fromarray(np.full((16, 16, 3), 200, np.uint8)).save(tmp_path / "t.png")
    code = "void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, p / iResolution.xy); }"
    project = image_project(code, [Input.texture(0, tmp_path / "t.png", Sampler("mipmap", "repeat", True))])
    images, used = render_both(ctx, project, size=(20, 10))
    expected = "compute" if compute_derivatives(ctx) else "fragment"
    assert used[0][1] == expected
    assert_same(images, exact=True)


def test_a_compute_shader_the_driver_refuses_falls_back_with_its_error(ctx):
    """`buffer` is a keyword of GLSL ES 3.10, not of 3.00: the fragment pass compiles, the compute shader not."""
    code = "void mainImage(out vec4 c, in vec2 p) {\n    float buffer = 0.5;\n    c = vec4(buffer);\n}"
    images, used = render_both(ctx, image_project(code, name="kw.glsl"), size=(4, 4))
    (_, pipeline, why), = used
    assert pipeline == "fragment" and "does not compile on this driver" in why and "kw.glsl:2" in why, why
    assert_same(images, exact=True)


def test_the_compute_text_keeps_every_line_number_and_column():
    src = assemble_image_pass(ShaderSource("void mainImage(out vec4 c, in vec2 p) {\n"
                                           "    c = gl_FragCoord / iResolution.xyxy;\n}", "f.glsl"))
    text = compute_text(src, image_format="rgba8")
    assert text.startswith("#version 310 es\n")
    assert "    c = st_FragCoord / iResolution.xyxy;" in text and "gl_FragCoord" not in text.split("#line")[-2]
    body = lambda t: [line for line in t.split("\n") if line.startswith("#line")][:-1]  # noqa: E731
    assert body(text) == body(src.fragment)  # the same #line directives up to the host main


# ---- the site's strictness ----------------------------------------------------------------------------------------
def test_a_program_300_es_rejects_is_rejected_with_the_same_lines_under_compute(ctx):
    code = "void mainImage(out vec4 c, in vec2 p) {\n    float r = 1;\n    c = vec4(r);\n}"
    errors = {}
    for pipeline in ("fragment", "compute"):
        with pytest.raises(ShaderCompileError) as info:
            ProjectRenderer(ctx, image_project(code, name="strict.glsl"), pipeline=pipeline)
        errors[pipeline] = [d.location() for d in info.value.diagnostics]
    assert errors["fragment"] == errors["compute"] and errors["compute"][0].startswith("strict.glsl:2")


def test_a_310_es_function_is_refused_as_under_300_es(ctx):
    """bitfieldExtract exists in GLSL ES 3.10 (the compute text's version), not in 3.00 (the site's)."""
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(float(bitfieldExtract(7, 0, 2))); }"
    with pytest.raises(ShaderCompileError):
        ProjectRenderer(ctx, image_project(code), pipeline="compute")


# ---- the option ---------------------------------------------------------------------------------------------------
def test_compute_on_a_context_without_it_is_one_line():
    old = SimpleNamespace(version_code=330, extensions=set(),
                          info={"GL_VENDOR": "v", "GL_RENDERER": "old GPU", "GL_VERSION": "3.3"})
    assert "compute shaders (OpenGL 4.3" in compute_missing(old)
    with pytest.raises(ContextError) as info:
        resolve_pipeline(old, "compute")
    assert "\n" not in str(info.value) and "--pipeline fragment or auto" in str(info.value)
    assert resolve_pipeline(old, "auto") == "fragment"


def test_build_options_check_the_pipeline():
    from shadertoy_local.errors import UsageError

    with pytest.raises(UsageError, match="pipeline must be one of auto, fragment, compute"):
        BuildOptions(pipeline="vulkan")


def test_render_pipeline_flag_gives_the_same_png(tmp_path):
    shader = tmp_path / "s.glsl"
    shader.write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5, 1.0); }\n")
    out = {}
    for pipeline in ("fragment", "compute"):
        out[pipeline] = tmp_path / f"{pipeline}.png"
        proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(shader), "-o",
                               str(out[pipeline]), "--size", "32x16", "--pipeline", pipeline],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
    assert np.array_equal(np.asarray(Image.open(out["fragment"])), np.asarray(Image.open(out["compute"])))
    bad = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(shader), "-o",
                          str(tmp_path / "x.png"), "--pipeline", "vulkan"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "invalid choice: 'vulkan'" in bad.stderr and "Traceback" not in bad.stderr


def test_fallback_notes_are_said_by_build_renderer(ctx, capsys):
    code = "void mainImage(out vec4 c, in vec2 p) { c = vec4(fwidth(p.x) * 123.0 + 0.0001); }"
    r = build_renderer(ctx, image_project(code, name="said.glsl"), BuildOptions(pipeline="compute"))
    r.release()
    err = capsys.readouterr().err
    if compute_derivatives(ctx):  # the driver has derivatives in compute: nothing falls back
        assert "said.glsl" not in err
    else:
        assert "Image pass runs in the fragment stage: screen-space derivatives (fwidth) at said.glsl:1" in err


def test_extra_uniforms_reach_every_compute_shader_of_the_pass(ctx):
    """An extra uniform set before the rgba32f shader exists (it is compiled when first asked for) still reaches it."""
    code = "uniform float extra;\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(extra); }"
    r = ProjectRenderer(ctx, image_project(code), pipeline="compute")
    try:
        r.set_extra_uniform("extra", 0.25)
        assert r.render(FrameState(size=(4, 4)), "rgba8")[0, 0, 0] in (63, 64)
        assert r.render(FrameState(size=(4, 4)), "rgba32f")[0, 0, 0] == 0.25
    finally:
        r.release()


# ---- auto: the measurement and its cache --------------------------------------------------------------------------
def test_decide_never_picks_compute_when_the_image_changes():
    assert decide(10.0, 1.0, False)[0] == "fragment"
    assert decide(10.0, 10.0 / (SPEEDUP_NEEDED * 0.99), True)[0] == "fragment"
    assert decide(10.0, 10.0 / (SPEEDUP_NEEDED * 1.01), True)[0] == "compute"


def test_auto_measures_once_and_reads_the_cache_after(ctx, tmp_path, monkeypatch):
    first = auto_choice(ctx, cache_dir=tmp_path)
    assert first.pipeline in ("fragment", "compute") and first.fragment_ms and first.compute_ms
    assert first.images_equal is True  # the calibration program is the same under both here
    data = json.loads((tmp_path / CACHE_FILE).read_text())
    assert data["entries"][first.renderer]["pipeline"] == first.pipeline

    def no_measuring(ctx):
        raise AssertionError("measured again although the cache holds this renderer")

    monkeypatch.setattr(pipeline_module, "measure_pipelines", no_measuring)
    again = auto_choice(ctx, cache_dir=tmp_path)
    assert (again.pipeline, again.reason, again.cache) == (first.pipeline, first.reason, str(tmp_path / CACHE_FILE))
    assert again.line().startswith(f"pipeline (auto): {first.pipeline} (")


def test_a_broken_or_unwritable_cache_is_measured_again(ctx, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pipeline_module, "measure_pipelines", lambda ctx: (5.0, 1.0, True))
    (tmp_path / CACHE_FILE).write_text("{not json")
    choice = auto_choice(ctx, cache_dir=tmp_path)
    assert choice.pipeline == "compute" and "cannot read the pipeline cache" in capsys.readouterr().err
    assert json.loads((tmp_path / CACHE_FILE).read_text())["version"] == 1  # rewritten whole
    blocked = tmp_path / "file"
    blocked.write_text("")
    choice = auto_choice(ctx, cache_dir=blocked / "sub")
    assert choice.pipeline == "compute" and choice.cache == ""
    assert "cannot write the pipeline cache" in capsys.readouterr().err


def test_a_calibration_that_cannot_run_keeps_the_fragment_stage(ctx, tmp_path, monkeypatch):
    from shadertoy_local.errors import RenderError

    def refused(ctx):
        raise RenderError("its compute shader does not compile on this driver: x.glsl:1: error: nope")

    monkeypatch.setattr(pipeline_module, "measure_pipelines", refused)
    choice = auto_choice(ctx, cache_dir=tmp_path)
    assert choice.pipeline == "fragment" and "did not run under both pipelines here: its compute" in choice.reason
    assert not (tmp_path / CACHE_FILE).exists()


def test_no_compute_without_glsl_es(ctx):
    """A context with compute shaders but without ES 3.0 compatibility cannot compile the compute text."""
    no_es = SimpleNamespace(version_code=330, extensions={"GL_ARB_compute_shader", "GL_ARB_ES3_1_compatibility"},
                            info=ctx.info)
    assert "GLSL ES 3.10" in compute_missing(no_es)


def test_auto_never_picks_a_pipeline_that_changes_the_image(ctx, tmp_path, monkeypatch):
    monkeypatch.setattr(pipeline_module, "measure_pipelines", lambda ctx: (50.0, 1.0, False))
    choice = auto_choice(ctx, cache_dir=tmp_path)
    assert choice.pipeline == "fragment" and "changed the calibration image" in choice.reason


def test_auto_says_its_measurement_once_and_logs_its_choice(ctx, tmp_path, monkeypatch, capsys, caplog):
    import logging

    monkeypatch.setenv("SHADERTOY_LOCAL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(pipeline_module, "_logged", set())
    with caplog.at_level(logging.INFO, logger="shadertoy_local"):
        first = resolve_pipeline(ctx, "auto")
        assert "measured once for this GPU and driver, cached in" in capsys.readouterr().err
        assert resolve_pipeline(ctx, "auto") == first
        assert capsys.readouterr().err == ""  # read from the cache: nothing on stderr
    logged = [r.getMessage() for r in caplog.records if r.name == "shadertoy_local"]
    assert len(logged) == 1 and logged[0].startswith(f"pipeline (auto): {first} (")


def test_info_prints_the_choice(tmp_path):
    env = {**__import__("os").environ, "SHADERTOY_LOCAL_CACHE_DIR": str(tmp_path)}
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "info"], capture_output=True, text=True,
                          timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "compute passes: yes" in proc.stdout and "pipeline (auto): " in proc.stdout
    assert (tmp_path / CACHE_FILE).is_file()


# ---- the snapshot plugin ----------------------------------------------------------------------------------------
def test_snapshot_plugin_takes_the_pipeline_from_the_marker_and_the_ini(pytester):
    (pytester.path / "s.glsl").write_text("void mainImage(out vec4 c, in vec2 p) { c = vec4(p.x / 32.0); }\n")
    pytester.makeini("[pytest]\nshader_snapshot_pipeline = compute\n")
    pytester.makepyfile(test_s="""
import pytest

def test_ini(shader_snapshot):
    shader_snapshot("s.glsl", size=(32, 8))

@pytest.mark.shader_snapshot(pipeline="fragment")
def test_marker(shader_snapshot):
    shader_snapshot("s.glsl", size=(32, 8))

def test_bad(shader_snapshot):
    shader_snapshot("s.glsl", size=(32, 8), pipeline="vulkan")
""")
    result = pytester.runpytest("--shader-snapshot-update")
    result.assert_outcomes(passed=2, errors=0, failed=1)
    from shadertoy_local.output.comparison import read_metadata

    folder = pytester.path / "__snapshots__" / "test_s"
    assert read_metadata(folder / "test_ini.png")["pipeline"] == "compute"
    assert read_metadata(folder / "test_marker.png")["pipeline"] == "fragment"
