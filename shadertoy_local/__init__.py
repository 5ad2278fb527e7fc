"""shadertoy-local: Shadertoy-exact GLSL live coding, headless rendering and snapshot tests.

Importing the package is cheap: GL, EGL and glfw load only when a context is made.

Example:
    >>> import shadertoy_local as st
    >>> image = st.render("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }",
    ...                   st.FrameState(size=(64, 36)))
"""

__version__ = "0.1.0"

from shadertoy_local.errors import (
    ContextError,
    IncludeError,
    OutputError,
    ProjectError,
    RenderError,
    ShaderCompileError,
    ShadertoyLocalError,
    UsageError,
    UsageTypeError,
)
from shadertoy_local.frame import FrameState
from shadertoy_local.gl.renderer import ImageRenderer, ProjectRenderer
from shadertoy_local.output.comparison import ComparisonResult, compare
from shadertoy_local.output.headless import render
from shadertoy_local.output.record import RecordOptions, iter_frames, record
from shadertoy_local.project.loaders import load_project
from shadertoy_local.project.model import Input, Pass, Project, Sampler
from shadertoy_local.source.assembly import ShaderSource, assemble_image_pass
from shadertoy_local.source.diagnostics import Diagnostic

__all__ = [
    "ComparisonResult",
    "ContextError",
    "Diagnostic",
    "FrameState",
    "ImageRenderer",
    "IncludeError",
    "Input",
    "OutputError",
    "Pass",
    "Project",
    "ProjectError",
    "ProjectRenderer",
    "RecordOptions",
    "RenderError",
    "Sampler",
    "ShaderCompileError",
    "ShaderSource",
    "ShadertoyLocalError",
    "UsageError",
    "UsageTypeError",
    "assemble_image_pass",
    "compare",
    "headless_context",
    "iter_frames",
    "load_project",
    "record",
    "render",
]

from shadertoy_local.gl.context import headless_context  # noqa: E402
