"""GL fixtures in tiers: one session context, a per-test check that no GL error was left behind,
and `fresh_ctx` for tests that need a context of their own. Real rendering on Mesa llvmpipe; no mocks."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator

import pytest

from shadertoy_local import FrameState, ImageRenderer, ShaderSource, assemble_image_pass, headless_context

# `--pipeline auto` caches its measured choice per GPU and driver in the user's cache folder (gl/pipeline.py):
# the suite (and every command it starts) keeps a cache of its own, so it neither reads nor writes the user's.
os.environ["SHADERTOY_LOCAL_CACHE_DIR"] = tempfile.mkdtemp(prefix="shadertoy-local-test-cache-")


@pytest.fixture(scope="session")
def session_ctx():
    ctx = headless_context()
    yield ctx
    ctx.release()


@pytest.fixture(scope="session", autouse=True)
def pipeline_measured(session_ctx) -> None:
    """`auto` measured once, before any test: the process that measures says so on stderr, and no test's command
    should be that process by chance of the order the tests run in."""
    from shadertoy_local.gl.pipeline import auto_choice

    auto_choice(session_ctx)


@pytest.fixture(scope="session")
def slow_frames(session_ctx):
    """make(pipeline, gpu_seconds): tests/runaway.py's Slow for that pipeline on this renderer ("auto": the one
    the commands choose), measured once per test process (use `slow`, which takes the GPU turn first)."""
    from runaway import GPU_SLOW_SECONDS, Slow, measure_slow

    from shadertoy_local.gl.pipeline import resolve_pipeline

    found: dict[tuple[str, float], Slow] = {}

    def make(pipeline: str = "auto", gpu_seconds: float = GPU_SLOW_SECONDS) -> Slow:
        key = (resolve_pipeline(session_ctx, pipeline), gpu_seconds)
        if key not in found:
            found[key] = measure_slow(session_ctx, *key)
        return found[key]

    return make


@pytest.fixture
def gpu_turn(tmp_path_factory) -> Iterator[None]:
    """Held for the whole test: tests that keep the GPU busy for seconds (runaway frames, the watchdog's slow
    passes) run one at a time, so that none measures its frames while another's share the GPU. An exclusive lock on
    a file in the run's temporary folder, which every pytest-xdist worker shares; no lock where fcntl is missing
    (Windows)."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    base = tmp_path_factory.getbasetemp()
    folder = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base   # a worker's is popen-gwN in the run's
    with open(folder / "shadertoy-local-gpu-turn.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


@pytest.fixture
def slow(slow_frames, gpu_turn):
    """slow(pipeline="auto", gpu_seconds=GPU_SLOW_SECONDS), as slow_frames, with the GPU turn held for the test."""
    return slow_frames


@pytest.fixture
def ctx(session_ctx) -> Iterator:
    """The session context; fails the test if it leaves a GL error behind."""
    _ = session_ctx.error  # reading clears a stale error flag left by an earlier test's expected failure
    yield session_ctx
    assert session_ctx.error == "GL_NO_ERROR"


@pytest.fixture
def fresh_ctx() -> Iterator:
    ctx = headless_context()
    yield ctx
    ctx.release()


@pytest.fixture
def render_glsl(ctx):
    """render_glsl(code, state=None, target='rgba32f', glsl_version='300es') -> (h, w, 4) array."""

    def _render(code: str, state: FrameState | None = None, target: str = "rgba32f",
                glsl_version: str = "300es", **assemble_kwargs):
        src = assemble_image_pass(ShaderSource(code), glsl_version=glsl_version, **assemble_kwargs)
        renderer = ImageRenderer(ctx, src)
        try:
            return renderer.render(state or FrameState(size=(8, 8)), target)
        finally:
            renderer.release()

    return _render


@pytest.fixture(scope="session")
def xvfb():
    """An X display on Xvfb for window tests (its name, e.g. ':90'); skips where there is none to start (macOS,
    Windows, Linux without Xvfb or xdotool)."""
    from shadertoy_local.testing.windows import MissingTool, start_xvfb

    try:
        proc, display = start_xvfb()
    except MissingTool as exc:
        pytest.skip(str(exc))
    yield display
    proc.terminate()
    proc.wait(timeout=10)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """A window helper that finds a tool missing in the middle of a test (x11grab for a screenshot) skips it."""
    from shadertoy_local.testing.windows import MissingTool

    try:
        return (yield)
    except MissingTool as exc:
        pytest.skip(str(exc))


pytest_plugins = ["pytester"]  # tests of the shader_snapshot plugin run pytest inside pytest


@pytest.fixture
def pytester(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> pytest.Pytester:
    """pytester whose inner runs load no installed plugin but ours (a test that needs another names it with `-p`):
    an installed plugin can change their output or warn into this suite's warnings-as-errors, and they test ours."""
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")
    monkeypatch.setenv("PYTEST_PLUGINS", "shadertoy_local.testing.pytest_plugin")
    return pytester
