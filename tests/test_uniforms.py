"""Uniform values, fragCoord convention and alpha, probed through an RGBA32F target."""

from __future__ import annotations

import numpy as np
import pytest

from shadertoy_local import FrameState, ShaderCompileError

# Pixel x = i writes probe i; values chosen exactly representable in float32.
PROBE = """
void mainImage(out vec4 o, in vec2 fc) {
    int i = int(fc.x);
    if (i == 0) o = vec4(iResolution, iTime);
    else if (i == 1) o = vec4(iTimeDelta, float(iFrame), iFrameRate, iSampleRate);
    else if (i == 2) o = iMouse;
    else if (i == 3) o = iDate;
    else if (i == 4) o = vec4(iChannelTime[0], iChannelTime[1], iChannelTime[2], iChannelTime[3]);
    else if (i == 5) o = vec4(iChannelResolution[0] + iChannelResolution[1],
                              dot(iChannelResolution[2] + iChannelResolution[3], vec3(1.0)));
    else if (i == 6) o = texture(iChannel0, vec2(0.5)) + texture(iChannel3, vec2(0.25)) * vec4(1.0, 1.0, 1.0, 0.0);
    else o = vec4(float(iFrame == 37), float(HW_PERFORMANCE), iGlobalTime, 0.0);
}
"""


@pytest.mark.parametrize("glsl_version", ["300es", "330"])
def test_uniform_values_are_exact(render_glsl, glsl_version):
    state = FrameState(size=(8, 2), time=12.5, frame=37, time_delta=0.03125, frame_rate=32.0,
                       mouse=(10.0, 20.0, -3.0, -4.0), date=(2024.0, 0.0, 15.0, 3600.5))
    px = render_glsl(PROBE, state, glsl_version=glsl_version)[1]  # bottom row (row 0 is the top)
    # Alpha is forced to 1 in the image pass, so only rgb of each probe is checked where alpha differs.
    np.testing.assert_array_equal(px[0, :3], [8.0, 2.0, 1.0])
    np.testing.assert_array_equal(px[1, :3], [0.03125, 37.0, 32.0])
    np.testing.assert_array_equal(px[2, :3], [10.0, 20.0, -3.0])
    np.testing.assert_array_equal(px[3, :3], [2024.0, 0.0, 15.0])
    np.testing.assert_array_equal(px[4, :3], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(px[5, :3], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(px[6, :3], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(px[7, :3], [1.0, 1.0, 12.5])
    assert (px[:, 3] == 1.0).all()


def test_fourth_components_through_rgb(render_glsl):
    """The w components (iTime, iSampleRate, iMouse.w, iDate.w, ...) checked through rgb."""
    code = """
    void mainImage(out vec4 o, in vec2 fc) {
        o = vec4(iTime, iSampleRate, iMouse.w, 0.0);
        if (fc.x > 1.0) o = vec4(iDate.w, iChannelTime[3], texture(iChannel1, vec2(0.5)).a, 0.0);
    }"""
    state = FrameState(size=(2, 1), time=12.5, mouse=(1.0, 2.0, 3.0, -4.0), date=(2024.0, 0.0, 15.0, 3600.5))
    px = render_glsl(code, state)[0]
    np.testing.assert_array_equal(px[0, :3], [12.5, 44100.0, -4.0])
    # An unbound channel samples as (0,0,0,1), as an empty texture unit in WebGL2.
    np.testing.assert_array_equal(px[1, :3], [3600.5, 0.0, 1.0])


def test_fragcoord_pixel_centres_and_origin_bottom_left(render_glsl):
    code = "void mainImage(out vec4 o, in vec2 fc) { o = vec4(fc, fc.x * 100.0 + fc.y, 1.0); }"
    img = render_glsl(code, FrameState(size=(5, 3)))
    assert img.shape == (3, 5, 4)
    # PNG row 0 is the top row: it holds the largest fragCoord.y.
    np.testing.assert_array_equal(img[0, 0, :2], [0.5, 2.5])
    np.testing.assert_array_equal(img[2, 0, :2], [0.5, 0.5])
    np.testing.assert_array_equal(img[2, 4, :2], [4.5, 0.5])
    assert np.all(np.diff(img[:, 0, 1]) < 0)


def test_alpha_forced_to_one_and_start_colour(render_glsl):
    """The host starts from (0,0,0,1): a mainImage that writes nothing gives opaque black."""
    img = render_glsl("void mainImage(out vec4 o, in vec2 fc) { o.a = 0.25; o.r = 2.0; }",
                      FrameState(size=(2, 2)))
    assert (img[..., 3] == 1.0).all()
    assert (img[..., 0] == 2.0).all(), "the float target keeps values above 1 unclamped"


def test_untouched_output_is_opaque_black(render_glsl):
    img = render_glsl("void mainImage(out vec4 o, in vec2 fc) { }", FrameState(size=(2, 2)), target="rgba8")
    assert (img == [0, 0, 0, 255]).all()


def test_rgba8_stores_values_without_srgb_encoding(render_glsl):
    # n/255 is stored as n on every driver (0.5 itself is a rounding tie: Mesa stores 128, NVIDIA 127).
    img = render_glsl("void mainImage(out vec4 o, in vec2 fc) { o = vec4(128.0, 64.0, 510.0, 0.0) / 255.0; }",
                      FrameState(size=(1, 1)), target="rgba8")
    assert img[0, 0].tolist() == [128, 64, 255, 255]


def test_implicit_int_to_float_fails_under_300es_as_on_the_site(render_glsl):
    code = "void mainImage(out vec4 o, in vec2 fc) { float x = 1; o = vec4(x); }"
    with pytest.raises(ShaderCompileError) as info:
        render_glsl(code, glsl_version="300es")
    assert info.value.diagnostics[0].line == 1
    # Desktop GLSL 3.30 converts implicitly, which is why 300 es is the default.
    assert render_glsl(code, glsl_version="330")[0, 0, 0] == 1.0


def test_optimised_out_uniforms_are_not_an_error(render_glsl):
    img = render_glsl("void mainImage(out vec4 o, in vec2 fc) { o = vec4(1.0); }")
    assert (img[..., :3] == 1.0).all()


def test_only_first_element_of_array_used(render_glsl):
    """A driver may shorten an array uniform to the elements used; setting it must still work."""
    code = "void mainImage(out vec4 o, in vec2 fc) { o = vec4(iChannelResolution[0], iChannelTime[0]); }"
    assert (render_glsl(code)[..., :3] == 0.0).all()
