"""The background compiler's one-slot queue (live/background_compile.py): the latest request replaces the one not
yet started, except that a reload's request (queued with keep=True, because a save asks for it only once) is never
replaced by a scene's, which asks again at every frame. Run in a process of its own on Xvfb: glfw is global state.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

SCRIPT = r"""
import json, threading, time
import glfw
from shadertoy_local.gl.context import window_context
from shadertoy_local.live.background_compile import BackgroundCompiler

window, ctx = window_context("background compiler test", (16, 16), vsync=False)   # the live window's own kind
done = []
compiler = BackgroundCompiler(glfw, window, on_done=done.append)
assert compiler.available, "no shared hidden context"
nothing = lambda: []

def wait_for(key):
    deadline = time.monotonic() + 30
    while key not in done and time.monotonic() < deadline:
        time.sleep(0.01)

def busy_worker(key):
    # A request the worker holds until released: what is queued meanwhile waits in the one slot.
    started, release = threading.Event(), threading.Event()
    def programs():
        started.set()
        release.wait(30)
        return []
    compiler.ready(key, programs)
    assert started.wait(30)
    return release

out = {}
release = busy_worker("busy 1")
out["reload queued"] = compiler.ready("reload", nothing, keep=True)
out["scene queued"] = compiler.ready("scene", nothing)   # must not take the reload's place
release.set()
wait_for("reload")
time.sleep(0.2)   # the worker is idle now: had the scene taken the slot, it would be done too
out["after the reload"] = list(done)
out["scene asked again"] = compiler.ready("scene", nothing)
wait_for("scene")

release = busy_worker("busy 2")
compiler.ready("scene 2", nothing)
compiler.ready("save 1", nothing, keep=True)    # a reload takes a scene's place
compiler.ready("save 2", nothing, keep=True)    # and a later save the earlier one's
release.set()
wait_for("save 2")
time.sleep(0.2)
out["done"] = list(done)
out["ready"] = {key: compiler.ready(key, nothing) for key in ("reload", "scene", "save 2")}
compiler.close()
glfw.destroy_window(window)
glfw.terminate()
print(json.dumps(out))
"""


def test_a_reload_request_is_never_replaced_by_a_scene_request(xvfb):
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120,
                          env={**env, "DISPLAY": xvfb})
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["reload queued"] is False and out["scene queued"] is False
    assert out["after the reload"] == ["busy 1", "reload"], out
    assert out["scene asked again"] is False   # queued now, compiled next
    assert out["done"] == ["busy 1", "reload", "scene", "busy 2", "save 2"], out
    assert out["ready"] == {"reload": True, "scene": True, "save 2": True}, out
