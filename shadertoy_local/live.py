"""Reloading a shader on the GL thread: re-assemble, skip unchanged content, compile, keep the last good program.

The watcher only says "look again"; this decides. Content is compared by the hash of the assembled source, so a
save that changes nothing (or a touch) compiles nothing, and every distinct content is compiled exactly once.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .diagnostics import Diagnostic
from .errors import IncludeError, ProjectError, ShaderCompileError
from .renderer import ImageRenderer
from .source import ShaderSource, assemble_image_pass

if TYPE_CHECKING:
    import moderngl


@dataclass(frozen=True)
class ReloadResult:
    """What a look at the files found: reloaded, error, unchanged, or unreadable (gone, empty, not text)."""

    kind: str
    ms: float = 0.0
    message: str = ""
    diagnostics: list[Diagnostic] = field(default_factory=list)


class ProgramReloader:
    """Holds the last good renderer of a shader file and reloads it on request."""

    def __init__(self, ctx: moderngl.Context, shader: Path, *, glsl_version: str,
                 include_dirs: Sequence[Path] = ()) -> None:
        self.ctx = ctx
        self.shader = shader
        self.glsl_version = glsl_version
        self.include_dirs = tuple(include_dirs)
        self.renderer: ImageRenderer | None = None
        self.dependencies: tuple[Path, ...] = (shader.absolute(),)
        self.failed = False
        self._last_hash: str | None = None
        self._missing_reported = False

    def load(self) -> ReloadResult:
        """Look at the files once; compile when their assembled content differs from the last attempt."""
        t0 = time.perf_counter()
        try:
            source = ShaderSource.from_file(self.shader)
            assembled = assemble_image_pass(source, glsl_version=self.glsl_version, include_dirs=self.include_dirs)
        except ProjectError as exc:
            # The file is gone or half-written (empty): keep the last good program, say so once.
            self.dependencies = tuple(dict.fromkeys((*self.dependencies, self.shader.absolute())))
            if self._missing_reported:
                return ReloadResult("unchanged")
            self._missing_reported = True
            self._last_hash = None
            return ReloadResult("unreadable", message=f"{exc}; keeping the last good program until it is back")
        except IncludeError as exc:
            self._missing_reported = False
            self.dependencies = tuple(dict.fromkeys((self.shader.absolute(), *exc.watch)))
            if self._seen(str(exc)):
                return ReloadResult("unchanged")
            return self._failed([exc.diagnostic], str(exc))
        self._missing_reported = False
        self.dependencies = tuple(dict.fromkeys((self.shader.absolute(), *assembled.dependencies)))
        if self._seen(assembled.fragment):
            return ReloadResult("unchanged")
        try:
            renderer = ImageRenderer(self.ctx, assembled)
        except ShaderCompileError as exc:
            return self._failed(exc.diagnostics, str(exc))
        if self.renderer is not None:
            self.renderer.release()
        self.renderer = renderer
        self.failed = False
        return ReloadResult("reloaded", ms=(time.perf_counter() - t0) * 1e3)

    def _seen(self, content: str) -> bool:
        """Whether this content was the last one tried; records it as the last one otherwise."""
        digest = hashlib.sha256(content.encode()).hexdigest()
        if digest == self._last_hash:
            return True
        self._last_hash = digest
        return False

    def _failed(self, diagnostics: list[Diagnostic], message: str) -> ReloadResult:
        self.failed = True
        return ReloadResult("error", message=message, diagnostics=diagnostics)

    def release(self) -> None:
        if self.renderer is not None:
            self.renderer.release()
            self.renderer = None
