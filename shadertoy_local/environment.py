"""The SHADERTOY_LOCAL_* environment variables, all read here (design: configuration is explicit; the few
variables there are come through this one function).

- SHADERTOY_LOCAL_HEADLESS_BACKEND: egl | cgl | wgl | glfw forces the headless context's backend (gl/backends.py);
  empty or "auto": the platform's order.
- SHADERTOY_LOCAL_PIXEL_SCALE: a number > 0; the `run` window acts as if on a display with that many framebuffer
  pixels per window coordinate on top of the display's own (tests use 2 to see a Retina display's arithmetic on
  an X server, which never scales); empty: 1.
- SHADERTOY_LOCAL_CACHE_DIR: the folder of shadertoy-local's cache (the measured pipeline choice of each GPU and
  driver, gl/pipeline.py); empty: the platform's user cache folder (`user_cache_dir`).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from shadertoy_local.errors import UsageError

HEADLESS_BACKEND_VARIABLE = "SHADERTOY_LOCAL_HEADLESS_BACKEND"
PIXEL_SCALE_VARIABLE = "SHADERTOY_LOCAL_PIXEL_SCALE"
CACHE_DIR_VARIABLE = "SHADERTOY_LOCAL_CACHE_DIR"


@dataclass(frozen=True)
class EnvironmentSettings:
    """What the SHADERTOY_LOCAL_* variables ask for (None / 1.0: not set)."""

    headless_backend: str | None = None
    pixel_scale: float = 1.0
    cache_dir: Path | None = None


def read_environment(environ: Mapping[str, str] | None = None) -> EnvironmentSettings:
    """Read the SHADERTOY_LOCAL_* variables (from os.environ unless given); a value of the wrong form is a
    UsageError naming the variable, the value and the expected form."""
    env = os.environ if environ is None else environ
    backend = env.get(HEADLESS_BACKEND_VARIABLE, "").strip().lower()
    cache = env.get(CACHE_DIR_VARIABLE, "").strip()
    return EnvironmentSettings(headless_backend=None if backend in ("", "auto") else backend,
                               pixel_scale=_pixel_scale(env.get(PIXEL_SCALE_VARIABLE, "").strip()),
                               cache_dir=Path(cache).expanduser() if cache else None)


def user_cache_dir(environ: Mapping[str, str] | None = None, platform: str = sys.platform) -> Path:
    """shadertoy-local's cache folder: SHADERTOY_LOCAL_CACHE_DIR if set, else the platform's user cache folder
    (~/Library/Caches on macOS, %LOCALAPPDATA% on Windows, $XDG_CACHE_HOME or ~/.cache elsewhere)."""
    env = os.environ if environ is None else environ
    own = read_environment(env).cache_dir
    if own is not None:
        return own
    home = Path(env.get("HOME") or env.get("USERPROFILE") or Path.home())
    if platform == "darwin":
        return home / "Library" / "Caches" / "shadertoy-local"
    if platform == "win32":
        return Path(env.get("LOCALAPPDATA") or home / "AppData" / "Local") / "shadertoy-local" / "Cache"
    return Path(env.get("XDG_CACHE_HOME") or home / ".cache") / "shadertoy-local"


def _pixel_scale(text: str) -> float:
    if not text:
        return 1.0
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"{PIXEL_SCALE_VARIABLE}={text!r}: expected a number > 0 (framebuffer pixels per window "
                         "coordinate, e.g. 2), or leave it unset")
    return value
