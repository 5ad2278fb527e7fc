"""Reading shader text from disk with one clear error per way a file can be unusable."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import ProjectError


def read_source_text(path: str | os.PathLike[str], *, what: str = "shader") -> str:
    """Return the text of a UTF-8 source file, or raise ProjectError naming the file and the fix.

    A UTF-8 byte-order mark is dropped (GL compilers reject it); line endings are left to the caller.
    """
    p = Path(path)
    shown = str(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise ProjectError(f"{shown}: no such file: check the {what} path") from None
    except IsADirectoryError:
        raise ProjectError(f"{shown}: is a directory: give a {what} file (.glsl)") from None
    except PermissionError:
        raise ProjectError(f"{shown}: permission denied: make the file readable") from None
    except OSError as exc:
        raise ProjectError(f"{shown}: cannot read: {exc.strerror or exc}") from None
    if not data.strip():
        raise ProjectError(f"{shown}: file is empty: a {what} needs GLSL code (e.g. a mainImage function)")
    if b"\x00" in data:
        raise ProjectError(f"{shown}: looks like a binary file (it contains NUL bytes): give a GLSL text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ProjectError(
            f"{shown}:{line}: not UTF-8 text (bad byte 0x{data[exc.start]:02x} at offset {exc.start}): "
            "save the file as UTF-8"
        ) from None
    return text.removeprefix("\ufeff")
