"""Every error shadertoy-local raises on purpose.

The tree::

    ShadertoyLocalError            base: the CLI prints str(error) as one clear message
    ├── ProjectError               a shader or project file that cannot be read (missing, empty, binary, ...);
    │                              may carry a Diagnostic (the file, line and column of a manifest or scene error)
    ├── IncludeError               an #include that cannot be resolved, or a cycle; carries a Diagnostic
    ├── ShaderCompileError         the GL compiler or linker refused the source; carries Diagnostics
    ├── ContextError               no OpenGL context could be created (what was tried, what to install)
    ├── RenderError                a frame could not be rendered (bad size, target too large, ...)
    ├── OutputError                a result could not be written (unwritable path, unknown format)
    └── UsageError                 a Python API argument with a bad value, named (also a ValueError)
        └── UsageTypeError         a Python API argument of the wrong type, named (also a TypeError)

The CLI maps ShaderCompileError and IncludeError to exit code 1, everything else to 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .diagnostics import Diagnostic


class ShadertoyLocalError(Exception):
    """Base class of every error this package raises on purpose."""


class ProjectError(ShadertoyLocalError):
    """A shader or project file cannot be loaded; `diagnostic` says where, when the error points into a file
    (a manifest's or scene file's line and column), in the shape compile errors use."""

    def __init__(self, message: str, diagnostic: Diagnostic | None = None) -> None:
        super().__init__(message)
        self.diagnostic = diagnostic


class IncludeError(ShadertoyLocalError):
    """An #include names a missing file, or includes form a cycle."""

    def __init__(self, diagnostic: Diagnostic, watch: tuple[Path, ...] = ()) -> None:
        super().__init__(diagnostic.format())
        self.diagnostic = diagnostic
        #: files whose change could fix this: those read so far and the places a missing include was sought
        self.watch = watch


class ShaderCompileError(ShadertoyLocalError):
    """The GL compiler or linker rejected a shader; `diagnostics` holds each message mapped to user files."""

    def __init__(self, message: str, diagnostics: list[Diagnostic], log: str) -> None:
        super().__init__(message)
        self.diagnostics = diagnostics
        self.log = log


class ContextError(ShadertoyLocalError):
    """No usable OpenGL context."""


class RenderError(ShadertoyLocalError):
    """A frame cannot be rendered with the requested settings."""


class OutputError(ShadertoyLocalError):
    """A rendered result cannot be written."""


class UsageError(ShadertoyLocalError, ValueError):
    """A public function was called with a value it cannot use; the message names the parameter and the value."""


class UsageTypeError(UsageError, TypeError):
    """A public function was called with an argument of the wrong type; the message names the parameter."""
