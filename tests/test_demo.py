"""The bundled default demo: a real picture, finite floats, deterministic bytes."""

from __future__ import annotations

import numpy as np

from shadertoy_local import FrameState, ImageRenderer, ShaderSource, assemble_image_pass
from shadertoy_local.output.headless import default_demo_path


def demo_renderer(ctx) -> ImageRenderer:
    return ImageRenderer(ctx, assemble_image_pass(ShaderSource.from_file(default_demo_path())))


def test_demo_is_not_flat_and_has_no_nan_or_inf(ctx):
    renderer = demo_renderer(ctx)
    for t in (0.0, 7.3, 3600.0):
        state = FrameState(size=(320, 180), time=t, frame=int(t * 60))
        floats = renderer.render(state, "rgba32f")
        assert np.isfinite(floats).all(), f"non-finite values at t={t}"
        rgb = renderer.render(state, "rgba8")[..., :3]
        assert rgb.std() > 10 and len(np.unique(rgb.reshape(-1, 3), axis=0)) > 1000, f"flat image at t={t}"
    renderer.release()


def test_two_renders_with_the_same_inputs_are_byte_identical(ctx, fresh_ctx):
    state = FrameState(size=(160, 90), time=2.5, frame=150, mouse=(40.0, 30.0, 40.0, -30.0))
    first = demo_renderer(ctx).render(state).tobytes()
    again = demo_renderer(ctx).render(state).tobytes()
    other_context = demo_renderer(fresh_ctx).render(state).tobytes()
    assert first == again == other_context
