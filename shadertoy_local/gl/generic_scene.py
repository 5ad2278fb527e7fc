"""The generic scene shader on the GPU: scene/generic.py gives its source and a scene's uniform values; this module,
beside the renderer, compiles the one and writes the other (the scene package itself touches no GL).

    >>> from shadertoy_local.scene import load_scene  # doctest: +SKIP
    >>> renderer = GenericSceneRenderer(ctx)  # doctest: +SKIP
    >>> renderer.set_scene(load_scene("union.toml"))  # doctest: +SKIP
    >>> image = renderer.render(FrameState(size=(320, 180), time=1.0))  # doctest: +SKIP
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from shadertoy_local.gl.program import set_uniform
from shadertoy_local.gl.renderer import ImageRenderer
from shadertoy_local.scene.generic import generic_source, generic_uniforms

if TYPE_CHECKING:
    import moderngl
    import numpy as np

    from shadertoy_local.frame import FrameState
    from shadertoy_local.gl.program import Target
    from shadertoy_local.scene.model import Scene
    from shadertoy_local.source.assembly import AssembledSource


def apply_uniforms(program: moderngl.Program, values: dict[str, Any]) -> None:
    """Write generic_uniforms' values into the program (uniforms the driver optimised out are skipped)."""
    for name, value in values.items():
        set_uniform(program, name, value)


class GenericSceneRenderer:
    """The generic shader compiled once per set of [defines]; set_scene() loads a scene's uniforms (compiling again
    only when its defines differ from the last scene's), then draw/render as ImageRenderer (which sets only the
    Shadertoy uniforms, so the scene's stay as loaded)."""

    def __init__(self, ctx: moderngl.Context, source: AssembledSource | None = None) -> None:
        self.ctx = ctx
        self.fixed_source = source is not None
        self.defines: tuple[tuple[str, str], ...] = ()
        self.image = ImageRenderer(ctx, source or generic_source())

    @property
    def program(self) -> moderngl.Program:
        """The current generic program (its uniforms hold the last scene set)."""
        return self.image.program

    def set_scene(self, scene: Scene) -> None:
        values = generic_uniforms(scene)      # first: a scene the shader cannot hold is refused before any compile
        if scene.defines != self.defines:
            if self.fixed_source:
                raise ValueError(f"{scene.name}: the scene's [defines] need the generic shader compiled with them")
            replacement = ImageRenderer(self.ctx, generic_source(defines=scene.defines))
            self.image.release()
            self.image = replacement
            self.defines = scene.defines
        apply_uniforms(self.program, values)

    def draw(self, state: FrameState, target: Target = "rgba8") -> moderngl.Framebuffer:
        return self.image.draw(state, target)

    def render(self, state: FrameState, target: Target = "rgba8") -> np.ndarray:
        return self.image.render(state, target)

    def release(self) -> None:
        self.image.release()
