"""Headless rendering in one call: load, assemble, compile, draw, read back."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .context import choose_glsl_version, headless_context
from .frame import FrameState
from .renderer import ImageRenderer, Target
from .source import ShaderSource, assemble_image_pass, bundled_shader_dir

if TYPE_CHECKING:
    import moderngl


def default_demo_path() -> str:
    """The bundled default demo shader."""
    return str(bundled_shader_dir() / "demo" / "default.glsl")


def as_source(shader: str | os.PathLike[str] | ShaderSource) -> ShaderSource:
    """A path becomes the file's source; a string holding GLSL code (it has a newline or a brace) is code."""
    if isinstance(shader, ShaderSource):
        return shader
    text = os.fspath(shader)
    if "\n" in text or "{" in text:
        return ShaderSource(text)
    return ShaderSource.from_file(text)


def render(
    shader: str | os.PathLike[str] | ShaderSource,
    state: FrameState | None = None,
    *,
    target: Target = "rgba8",
    include_dirs: Sequence[str | os.PathLike[str]] = (),
    glsl_version: str = "auto",
    ctx: moderngl.Context | None = None,
) -> np.ndarray:
    """Render one frame of an image-pass shader headless; returns (h, w, 4), row 0 the top row.

    Example:
        >>> img = render("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.5); }", FrameState(size=(8, 8)))
        >>> img.shape, int(img[0, 0, 0])
        ((8, 8, 4), 128)
    """
    ctx = ctx or headless_context()
    version = choose_glsl_version(ctx, glsl_version)
    assembled = assemble_image_pass(as_source(shader), glsl_version=version, include_dirs=include_dirs)
    renderer = ImageRenderer(ctx, assembled)
    try:
        return renderer.render(state or FrameState(), target)
    finally:
        renderer.release()
