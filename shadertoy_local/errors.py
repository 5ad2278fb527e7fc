"""Every error shadertoy-local raises on purpose.

The tree::

    ShadertoyLocalError            base: the CLI prints str(error) as one clear message
    ├── ProjectError               a shader or project file that cannot be read (missing, empty, binary, ...)
    ├── IncludeError               an #include that cannot be resolved, or a cycle; carries a Diagnostic
    ├── ShaderCompileError         the GL compiler or linker refused the source; carries Diagnostics
    ├── ContextError               no OpenGL context could be created (what was tried, what to install)
    ├── RenderError                a frame could not be rendered (bad size, target too large, ...)
    └── OutputError                a result could not be written (unwritable path, unknown format)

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
    """A shader or project file cannot be loaded."""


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
