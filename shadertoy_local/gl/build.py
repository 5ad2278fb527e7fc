"""How a project becomes a renderer: one frozen description (BuildOptions) and one function (build_renderer).

Every front end (render, run, record, iter_frames, sound, bench, accuracy, the pytest plugin) builds through
here, so an option means the same everywhere and reaches the GL call by the same road:

    command line (cli.build_options) or keyword arguments --> BuildOptions --> build_renderer(ctx, project, options)
                                                                                 --> ProjectRenderer(...)

"auto" becomes a concrete GLSL version and a concrete pipeline (fragment or compute, gl/pipeline.py) in one place,
`BuildOptions.for_context`, against the context that will compile the programs.

Example:
    >>> from shadertoy_local import headless_context, FrameState
    >>> ctx = headless_context()
    >>> options = BuildOptions(defines={"GREY": "0.5"})
    >>> r = build_renderer(ctx, load("void mainImage(out vec4 c, in vec2 p) { c = vec4(GREY); }"), options)
    >>> int(r.render(FrameState(size=(2, 2)))[0, 0, 0])
    128
    >>> r.release()
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING

from shadertoy_local import validate
from shadertoy_local.errors import UsageError, UsageTypeError
from shadertoy_local.gl.pipeline import PIPELINE_CHOICES

if TYPE_CHECKING:
    import moderngl

    from shadertoy_local.gl.renderer import ProjectRenderer
    from shadertoy_local.input import KeyboardState
    from shadertoy_local.project.model import Project
    from shadertoy_local.source.assembly import ShaderSource

GLSL_CHOICES = ("auto", "300es", "330")
MISSING_MEDIA_CHOICES = ("error", "black")


@dataclass(frozen=True)
class BuildOptions:
    """Everything that decides how a project's passes are assembled and compiled, given once.

    Args:
        glsl_version: "auto" (300 es where the context supports it, as WebGL2; else 330), "300es" or "330".
        include_dirs: folders searched for `#include <...>` before the bundled library.
        defines: {NAME: VALUE}, written as `#define NAME VALUE` before Common and each pass (a read-only mapping).
        time_wrap: iTime is uploaded modulo this many seconds (computed in double precision), if set.
        missing_media: "error" (one error listing every missing file) or "black" (a black placeholder, warned).
        assets: where a Shadertoy JSON's media are looked up (default: the JSON's folder).
        uniform_values: `--set` values of #iUniform controls, as (NAME, VALUE text) pairs (a mapping works too),
            e.g. (("k", "0.7"), ("c", "1,0.5,0")); checked against the controls when the renderer is built.
        pipeline: "auto" (compute where this GPU and driver measured it faster with the same image, else
            fragment), "fragment" (every pass draws a full-screen triangle) or "compute" (every pass that can
            runs as a compute shader; the others say why not). The image is the same under each.
    """

    glsl_version: str = "auto"
    include_dirs: tuple[Path, ...] = ()
    defines: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    time_wrap: float | None = None
    missing_media: str = "error"
    assets: Path | None = None
    uniform_values: tuple[tuple[str, str], ...] = ()
    pipeline: str = "auto"

    def __post_init__(self) -> None:
        if self.glsl_version not in GLSL_CHOICES:
            raise UsageError(f"glsl_version must be one of {', '.join(GLSL_CHOICES)}, got {self.glsl_version!r}")
        # Frozen: the normalised values are set through object.__setattr__, once, here.
        object.__setattr__(self, "include_dirs", validate.folders("include_dirs", self.include_dirs))
        object.__setattr__(self, "defines", MappingProxyType(validate.defines("defines", self.defines)))
        if self.time_wrap is not None:
            wrap = self.time_wrap
            if isinstance(wrap, bool) or not isinstance(wrap, (int, float)):
                raise UsageTypeError(f"time_wrap must be a number of seconds, got {wrap!r}")
            if not (math.isfinite(wrap) and wrap > 0):
                raise UsageError(f"time_wrap must be a finite number of seconds > 0 (e.g. 6.283185307179586), "
                                 f"got {wrap!r}")
            object.__setattr__(self, "time_wrap", float(wrap))
        if self.pipeline not in PIPELINE_CHOICES:
            raise UsageError(f"pipeline must be one of {', '.join(PIPELINE_CHOICES)}, got {self.pipeline!r}")
        if self.missing_media not in MISSING_MEDIA_CHOICES:
            raise UsageError(f"missing_media must be one of {', '.join(MISSING_MEDIA_CHOICES)}, "
                             f"got {self.missing_media!r}")
        if self.assets is not None:
            object.__setattr__(self, "assets", validate.path("assets", self.assets))
        object.__setattr__(self, "uniform_values", _uniform_values(self.uniform_values))

    def __hash__(self) -> int:  # the mapping proxy is not hashable; its items are
        return hash((self.glsl_version, self.include_dirs, tuple(self.defines.items()), self.time_wrap,
                     self.missing_media, self.assets, self.uniform_values, self.pipeline))

    def for_context(self, ctx: moderngl.Context) -> BuildOptions:
        """These options with the GLSL version and the pipeline resolved for `ctx` ("auto" -> "300es" or "330",
        and "fragment" or "compute"; a version or pipeline the context cannot run is a ContextError). The one
        place "auto" is resolved."""
        from shadertoy_local.gl.context import choose_glsl_version
        from shadertoy_local.gl.pipeline import resolve_pipeline

        glsl = choose_glsl_version(ctx, self.glsl_version)
        return replace(self, glsl_version=glsl, pipeline=resolve_pipeline(ctx, self.pipeline))

    def with_defines(self, defines: Mapping[str, str]) -> BuildOptions:
        """These options with `defines` added on top (a later value wins)."""
        return replace(self, defines={**self.defines, **validate.defines("defines", defines)})


def _uniform_values(value: object) -> tuple[tuple[str, str], ...]:
    """BuildOptions.uniform_values as a tuple of (name, value text) pairs, each checked for its form."""
    items = list(value.items()) if isinstance(value, Mapping) else value
    if isinstance(items, (str, bytes)) or not isinstance(items, (list, tuple)):
        raise UsageTypeError(f"uniform_values must be (name, value) pairs, e.g. (('k', '0.7'),), got {value!r:.60}")
    out = []
    for item in items:
        if not (isinstance(item, tuple) and len(item) == 2 and all(isinstance(x, str) for x in item)):
            raise UsageTypeError(f"uniform_values: each item must be a (name, value) pair of strings, e.g. "
                                 f"('k', '0.7'), got {item!r:.60}")
        if not item[0].isidentifier():
            raise UsageError(f"uniform_values: {item[0]!r} is not a uniform name (a GLSL identifier)")
        out.append(item)
    return tuple(out)


def load(project: str | os.PathLike[str] | ShaderSource | Project, options: BuildOptions | None = None) -> Project:
    """A Project from a Project, a ShaderSource, GLSL code (text with a newline or a brace) or a path of any form
    the loaders accept (.glsl, Shadertoy .json, shadertoy.toml, a folder holding one, a scene file); the options'
    assets and missing_media apply to media files."""
    from shadertoy_local.project.model import Pass, Project
    from shadertoy_local.source.assembly import ShaderSource

    options = options or BuildOptions()
    if isinstance(project, Project):
        return project
    if isinstance(project, ShaderSource):
        return Project((Pass.image(project),))
    if not isinstance(project, (str, os.PathLike)):
        raise UsageTypeError(f"shader must be GLSL code, a path, a ShaderSource or a Project, got "
                             f"{type(project).__name__} {project!r:.60}")
    text = os.fspath(project)
    if "\n" in text or "{" in text:
        return Project((Pass.image(ShaderSource(text)),))
    from shadertoy_local.project.loaders import load_project

    return load_project(Path(text), assets=options.assets, missing_media=options.missing_media)


def build_renderer(ctx: moderngl.Context, project: Project, options: BuildOptions | None = None, *,
                   keyboard: KeyboardState | None = None, kinds: Sequence[str] | None = None) -> ProjectRenderer:
    """Compile `project`'s passes on `ctx` as `options` say; returns the renderer (the caller releases it).

    `kinds` picks the passes (default: the frame's buffers, Cube A and Image; ("sound",) for the Sound pass);
    `keyboard` shares a keyboard state with the driver (the window)."""
    from shadertoy_local.gl.context import say_once
    from shadertoy_local.gl.renderer import FRAME_PASSES, ProjectRenderer

    options = (options or BuildOptions()).for_context(ctx)
    renderer = ProjectRenderer(ctx, project, glsl_version=options.glsl_version, include_dirs=options.include_dirs,
                               defines=options.defines, time_wrap=options.time_wrap, keyboard=keyboard,
                               kinds=FRAME_PASSES if kinds is None else tuple(kinds),
                               uniform_values=options.uniform_values, pipeline=options.pipeline)
    for note in renderer.fallback_notes():  # which passes asked for compute and stay fragment passes, and why
        say_once(f"shadertoy-local: note: {note}")
    return renderer
