"""Writers for rendered frames: PNG (8-bit, what the shader showed) and .npy (float32, exact values).

Every writer checks the destination first and writes through a temporary file in the same folder that is
renamed into place, so a failed or interrupted write never leaves a half-written file behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

import numpy as np

from .errors import OutputError

IMAGE_SUFFIXES = (".png",)
ARRAY_SUFFIXES = (".npy",)


def check_output_path(path: str | os.PathLike[str], suffixes: tuple[str, ...]) -> Path:
    """Validate an output path before any work is done; raise OutputError naming the path and the fix."""
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise OutputError(f"{path}: unknown output type {p.suffix or '(no extension)'!r}: "
                          f"use one of {', '.join(suffixes)}")
    if p.is_dir():
        raise OutputError(f"{path}: is a directory: give a file name such as {p / ('out' + suffixes[0])}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{path}: folder {str(parent)!r} does not exist: create it first")
    # Probe by creating a file: os.access says yes to root even on read-only mounts.
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".probe", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{path}: folder {str(parent)!r} is not writable ({exc.strerror or exc}): "
                          "choose a folder you can write to") from None
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{path}: exists and is not writable: choose another name or fix its permissions")
    return p


def new_file_mode() -> int:
    """The mode a plain open() gives a new file (0666 less the umask); mkstemp's files are 0600."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write(path: Path, write: Callable[[IO[bytes]], None]) -> None:
    """Write through a temporary file in the same folder, renamed into place; OutputError on failure."""
    tmp = ""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
        with os.fdopen(fd, "wb") as f:
            write(f)
        # mkstemp makes the file private (0600); give it the mode a plain open() would have.
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else new_file_mode())
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        if tmp and os.path.exists(tmp):
            os.unlink(tmp)


def write_png(path: str | os.PathLike[str], rgba: np.ndarray, *, check: bool = True) -> Path:
    """Write an (h, w, 4) uint8 image (row 0 on top) as an RGB PNG; the image pass's alpha is always 1.

    `check=False` skips the destination checks (a caller writing many files checked the folder once).
    """
    from PIL import Image

    p = check_output_path(path, IMAGE_SUFFIXES) if check else Path(path)
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB")
    atomic_write(p, lambda f: image.save(f, format="PNG"))
    return p


def write_npy(path: str | os.PathLike[str], array: np.ndarray) -> Path:
    """Write a float32 (h, w, 4) array as .npy, unclamped."""
    p = check_output_path(path, ARRAY_SUFFIXES)
    atomic_write(p, lambda f: np.save(f, np.asarray(array, dtype=np.float32)))
    return p
