"""shadertoy-local: Shadertoy-exact GLSL live coding, headless rendering and snapshot tests.

Importing the package is cheap: GL, EGL and glfw load only when a context is made.

Example:
    >>> import shadertoy_local as st
    >>> image = st.render("void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }",
    ...                   st.FrameState(size=(64, 36)))
"""

__version__ = "0.1.0"

from .comparison import ComparisonResult, compare
from .diagnostics import Diagnostic
from .errors import (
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
from .frame import FrameState
from .headless import render
from .loaders import load_project
from .multipass import ImageRenderer, ProjectRenderer
from .project import Input, Pass, Project, Sampler
from .record import RecordOptions, iter_frames, record
from .source import ShaderSource, assemble_image_pass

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

from .context import headless_context  # noqa: E402
