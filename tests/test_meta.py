"""The public namespace is small and importing the package loads no GL, EGL, glfw, Pillow or PyAV."""

from __future__ import annotations

import json
import subprocess
import sys

import shadertoy_local

EXPECTED = {
    "ComparisonResult", "ContextError", "Diagnostic", "FrameState", "ImageRenderer", "IncludeError", "Input",
    "OutputError", "Pass", "Project", "ProjectError", "ProjectRenderer", "RecordOptions", "RenderError", "Sampler",
    "ShaderCompileError", "ShaderSource", "ShadertoyLocalError", "UsageError", "UsageTypeError",
    "assemble_image_pass", "compare",
    "headless_context", "iter_frames", "load_project", "record", "render",
}


def test_exported_names():
    assert set(shadertoy_local.__all__) == EXPECTED
    for name in EXPECTED:
        assert getattr(shadertoy_local, name).__doc__, f"{name} has no docstring"


def test_error_tree():
    for name in ("ContextError", "IncludeError", "OutputError", "ProjectError", "RenderError", "ShaderCompileError",
                 "UsageError", "UsageTypeError"):
        assert issubclass(getattr(shadertoy_local, name), shadertoy_local.ShadertoyLocalError)


def test_import_is_cheap():
    code = ("import json, sys, shadertoy_local, shadertoy_local.cli; "
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = set(json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                           check=True).stdout))
    assert not loaded & {"moderngl", "glcontext", "glfw", "PIL", "av"}, loaded & {"moderngl", "glcontext", "glfw"}
