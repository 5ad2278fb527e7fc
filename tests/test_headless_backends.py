"""Headless contexts per platform: the backend plan for Linux, macOS and Windows (a pure choice, tested here for all
three), the override, the failure message, the once-only 330 note, and a real render through the hidden-glfw
fallback on Xvfb (conftest's `xvfb`, which skips where there is none) that matches the same frame through EGL."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local.environment import read_environment
from shadertoy_local.errors import ContextError
from shadertoy_local.gl.backends import Backend, backends_to_try
from shadertoy_local.gl.context import failure_text, glsl_330_note, importable_modules

ALL = {"glcontext.egl", "glcontext.darwin", "glcontext.wgl", "glfw"}
DEMO = Path(__file__).resolve().parents[1] / "shadertoy_local" / "demo" / "default.glsl"


def names(plan: list[Backend]) -> list[str]:
    return [b.name for b in plan]


def run_python(code: str, env: dict[str, str | None], timeout: float = 120) -> subprocess.CompletedProcess:
    """`python -c code` with os.environ plus `env`; a value of None removes that variable."""
    full = {**os.environ, **env}
    for key in [k for k, v in full.items() if v is None]:
        del full[key]
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=timeout)


def run_cli(*args: str, env: dict[str, str | None]) -> subprocess.CompletedProcess:
    return run_python(f"import sys; from shadertoy_local.cli import main; sys.exit(main({list(args)!r}))", env)


# --- the plan, per platform -------------------------------------------------------------------------------------

@pytest.mark.parametrize("platform, first", [("linux", "egl"), ("darwin", "cgl"), ("win32", "wgl"),
                                             ("freebsd14", "egl")])
def test_each_platform_tries_its_own_backend_then_a_hidden_glfw_window(platform, first):
    plan = backends_to_try(platform, ALL, display=True)
    assert names(plan) == [first, "glfw"]
    assert all(b.unavailable is None and b.reason and b.label for b in plan)
    assert first.upper() in plan[1].reason  # the fallback says what it falls back from


def test_linux_without_a_display_does_not_try_glfw():
    egl, glfw = backends_to_try("linux", ALL, display=False)
    assert egl.unavailable is None
    assert glfw.unavailable is not None and "DISPLAY" in glfw.unavailable


@pytest.mark.parametrize("platform", ["darwin", "win32"])
def test_macos_and_windows_need_no_display_variable(platform):
    assert all(b.unavailable is None for b in backends_to_try(platform, ALL, display=False))


@pytest.mark.parametrize("platform, module", [("linux", "glcontext.egl"), ("darwin", "glcontext.darwin"),
                                              ("win32", "glcontext.wgl")])
def test_a_backend_module_that_does_not_import_is_named_with_the_fix(platform, module):
    own, glfw = backends_to_try(platform, ALL - {module}, display=True)
    assert own.unavailable is not None and module in own.unavailable and "pip install" in own.unavailable
    assert glfw.unavailable is None
    _, glfw = backends_to_try(platform, ALL - {"glfw"}, display=True)
    assert glfw.unavailable is not None and "glfw does not import" in glfw.unavailable


@pytest.mark.parametrize("platform, own", [("linux", "egl"), ("darwin", "cgl"), ("win32", "wgl")])
def test_the_override_forces_one_backend(platform, own):
    for name in (own, "glfw"):
        plan = backends_to_try(platform, ALL, name, display=True)
        assert names(plan) == [name]
        assert "SHADERTOY_LOCAL_HEADLESS_BACKEND=" + name in plan[0].reason
    # Forced even when its module is missing: the attempt then says why.
    (forced,) = backends_to_try(platform, ALL - {"glfw"}, "glfw", display=True)
    assert forced.unavailable is not None


def test_the_override_of_another_os_is_one_clear_error():
    with pytest.raises(ContextError) as info:
        backends_to_try("linux", ALL, "cgl", display=True)
    text = str(info.value)
    assert "SHADERTOY_LOCAL_HEADLESS_BACKEND='cgl'" in text and "macOS" in text and "Linux" in text
    assert "use egl or glfw" in text and "\n" not in text


def test_a_bad_override_value_is_one_clear_error():
    with pytest.raises(ContextError) as info:
        backends_to_try("win32", ALL, "vulkan", display=True)
    text = str(info.value)
    assert "SHADERTOY_LOCAL_HEADLESS_BACKEND='vulkan'" in text and "auto, egl, cgl, wgl, glfw" in text
    assert "\n" not in text


def test_a_bad_override_from_the_command_line_exits_2_without_a_traceback():
    proc = run_cli("info", env={"SHADERTOY_LOCAL_HEADLESS_BACKEND": "Vulkan"})
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "shadertoy-local info: error: SHADERTOY_LOCAL_HEADLESS_BACKEND='vulkan' is not a headless backend: "
        "expected one of auto, egl, cgl, wgl, glfw (or unset it)"]


def test_read_environment():
    assert read_environment({}).headless_backend is None
    assert read_environment({"SHADERTOY_LOCAL_HEADLESS_BACKEND": " "}).headless_backend is None
    assert read_environment({"SHADERTOY_LOCAL_HEADLESS_BACKEND": "Auto"}).headless_backend is None
    assert read_environment({"SHADERTOY_LOCAL_HEADLESS_BACKEND": " GLFW "}).headless_backend == "glfw"


def test_this_machine_finds_its_backend_modules():
    found = importable_modules()
    assert {"glcontext.egl", "glfw"} <= found  # Linux wheels carry EGL; glfw is a dependency
    assert "glcontext.wgl" not in found and "glcontext.darwin" not in found


# --- what a failure says --------------------------------------------------------------------------------------

@pytest.mark.parametrize("platform, fix", [("linux", "libegl1"), ("darwin", "CGL comes with macOS"),
                                           ("win32", "GLCONTEXT_WIN_LIBGL")])
def test_the_failure_lists_every_backend_and_what_to_install_on_that_os(platform, fix):
    own, glfw = backends_to_try(platform, ALL, display=True)
    text = failure_text(platform, [(own, "failed: no pixel format"), (glfw, "failed: no window")])
    lines = text.splitlines()
    assert lines[0].startswith("no headless OpenGL 3.3 context on ")
    assert lines[1] == f"  1. {own.label}: failed: no pixel format"
    assert lines[2] == f"  2. {glfw.label}: failed: no window"
    assert lines[3].startswith("  fix: ") and fix in lines[3]


def test_a_real_failure_on_linux_lists_egl_and_glfw():
    # A vendor file that does not exist leaves EGL with no device; no display leaves glfw untried.
    proc = run_cli("info", env={"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/none.json", "DISPLAY": None,
                                "WAYLAND_DISPLAY": None, "SHADERTOY_LOCAL_HEADLESS_BACKEND": None})
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert lines[0] == "shadertoy-local info: error: no headless OpenGL 3.3 context on Linux; tried, in order:"
    assert lines[1].startswith("  1. EGL (headless): failed: ")
    assert lines[2].startswith("  2. hidden glfw window") and "not tried: no display" in lines[2]
    assert lines[3].startswith("  fix: ") and "libegl1" in lines[3]
    assert len(lines) == 4


def test_info_names_the_backend_and_why():
    proc = run_cli("info", env={"SHADERTOY_LOCAL_HEADLESS_BACKEND": None})
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "backend: EGL (headless)"
    assert lines[1] == "backend chosen: the headless default on Linux: no window or display needed"


# --- the 330 note -----------------------------------------------------------------------------------------------

def test_the_330_note_names_macos_there():
    mac = glsl_330_note("darwin", "Apple M1")
    assert "macOS's OpenGL has no OpenGL ES 3.0 compatibility" in mac and "#version 330 core" in mac
    assert "shadertoy.com" in mac and "\n" not in mac
    other = glsl_330_note("linux", "llvmpipe")
    assert "(llvmpipe)" in other and "macOS" not in other


NO_ES3 = {"MESA_GL_VERSION_OVERRIDE": "3.3", "MESA_EXTENSION_OVERRIDE": "-GL_ARB_ES3_compatibility"}


def test_auto_on_a_context_without_es3_says_330_once_per_process():
    # Mesa's overrides give a real GL 3.3 context without ES3 compatibility: what macOS's OpenGL 4.1 offers here.
    code = """
import json
from shadertoy_local import FrameState, headless_context, render
ctx = headless_context()
shader = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.25, 1.0); }"
images = [render(shader, FrameState(size=(16, 9), frame=k), ctx=ctx) for k in range(3)]
print(json.dumps({"version": ctx.version_code, "renderer": ctx.info["GL_RENDERER"], "gl": ctx.info["GL_VERSION"],
                  "texel": images[2][8, 4].tolist()}))
"""
    proc = run_python(code, {**NO_ES3, "SHADERTOY_LOCAL_HEADLESS_BACKEND": None})
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    if "Mesa" not in out["gl"]:
        pytest.skip(f"Mesa's version overrides do not reach {out['renderer']} ({out['gl']}): no context without ES3 "
                    "to try here")
    assert out["version"] == 330
    assert out["texel"] == [round(4.5 / 16 * 255), round(0.5 / 9 * 255), round(0.25 * 255), 255]
    # Three renders, each resolving 'auto': the note once, and nothing else on stderr.
    assert proc.stderr.splitlines() == [glsl_330_note(sys.platform, out["renderer"])]


def test_a_context_with_es3_says_nothing():
    code = ("from shadertoy_local import FrameState, render\n"
            "render('void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }', FrameState(size=(4, 4)))\n")
    proc = run_python(code, {"SHADERTOY_LOCAL_HEADLESS_BACKEND": None})
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


# --- a real render through the hidden-glfw fallback ---------------------------------------------------------------

# Renders the demo at 320x180 through whatever backend the environment selects; then checks that the hidden window
# goes with its context (glfw terminated), that a new one can be opened after it, and that two live side by side.
RENDER_SCRIPT = """
import gc, json, sys
import numpy as np
from pathlib import Path
from shadertoy_local import FrameState, render
from shadertoy_local.gl import context

opened = context.open_headless()
state = FrameState(size=(320, 180), time=2.5, frame=150, mouse=(100.0, 60.0, 0.0, 0.0))
image = render(Path(sys.argv[1]), state, ctx=opened.ctx, target="rgba32f")
np.save(sys.argv[2], image)
report = {"backend": opened.backend.name, "reason": opened.reason, "renderer": opened.ctx.info["GL_RENDERER"]}
if opened.backend.name == "glfw":
    import glfw
    report["windows_while_open"] = len(context._hidden_windows)
    opened.ctx.release()
    del opened, image
    gc.collect()
    report["windows_after_release"] = len(context._hidden_windows)
    codes = []
    glfw.set_error_callback(lambda code, text: codes.append(code))
    glfw.get_time()  # after glfw.terminate() this reports GLFW_NOT_INITIALIZED
    report["terminated"] = glfw.NOT_INITIALIZED in codes
    glfw.set_error_callback(None)
    a = context.open_headless()
    b = context.open_headless()
    report["windows_two"] = len(context._hidden_windows)
    del a
    gc.collect()
    small = render("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.5); }", FrameState(size=(8, 8)), ctx=b.ctx)
    report["second_renders"] = int(small[0, 0, 0])
    report["windows_one"] = len(context._hidden_windows)
print(json.dumps(report))
"""


def render_through(backend: str, tmp_path: Path, display: str) -> tuple[np.ndarray, dict]:
    """Render the demo in a fresh process through `backend`, with Xvfb's display (never a Wayland desktop's)."""
    out = tmp_path / f"{backend}.npy"
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}
    proc = subprocess.run([sys.executable, "-c", RENDER_SCRIPT, str(DEMO), str(out)], capture_output=True,
                          text=True, timeout=180,
                          env={**env, "DISPLAY": display, "SHADERTOY_LOCAL_HEADLESS_BACKEND": backend})
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "", proc.stderr  # no glfw warning, at exit or before
    return np.load(out), json.loads(proc.stdout)


def test_the_hidden_glfw_window_renders_what_egl_renders(xvfb, tmp_path):
    egl_image, egl = render_through("egl", tmp_path, xvfb)
    glfw_image, glfw = render_through("glfw", tmp_path, xvfb)
    assert egl["backend"] == "egl" and glfw["backend"] == "glfw"
    assert "llvmpipe" in egl["renderer"] and "llvmpipe" in glfw["renderer"]
    assert glfw_image.shape == egl_image.shape == (180, 320, 4)
    assert np.isfinite(egl_image).all() and egl_image[..., :3].std() > 0.05  # a real picture, not a flat fill
    # The same llvmpipe behind GLX as behind EGL: the float frames agree to the last bit.
    assert np.array_equal(glfw_image, egl_image), np.abs(glfw_image - egl_image).max()
    assert glfw["windows_while_open"] == 1 and glfw["windows_after_release"] == 0 and glfw["terminated"]
    assert glfw["windows_two"] == 2 and glfw["second_renders"] == 128 and glfw["windows_one"] == 1


def test_linux_falls_back_to_the_hidden_window_when_egl_fails(xvfb):
    proc = run_cli("info", env={"DISPLAY": xvfb, "WAYLAND_DISPLAY": None, "SHADERTOY_LOCAL_HEADLESS_BACKEND": None,
                                "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/none.json"})
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("backend: hidden glfw window")
    assert lines[1].startswith("backend chosen: the fallback when EGL fails") and "egl failed: " in lines[1]
    assert any(line.startswith("renderer: llvmpipe") for line in lines)
