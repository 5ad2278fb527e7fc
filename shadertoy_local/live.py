"""Reloading a project on the GL thread: reload files, skip unchanged content, compile, keep the last good program.

The watcher only says "look again"; this decides. Content is compared by a hash of every assembled pass and of
the media files' (path, mtime, size), so a save that changes nothing (or a touch) compiles nothing, and every
distinct content is compiled exactly once. Buffers keep their content across a reload.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .diagnostics import Diagnostic
from .errors import IncludeError, ProjectError, ShaderCompileError
from .input import KeyboardState
from .multipass import ProjectRenderer, assemble_project

if TYPE_CHECKING:
    import moderngl


@dataclass(frozen=True)
class ReloadResult:
    """What a look at the files found: reloaded, error, unchanged, or unreadable (gone, empty, not text)."""

    kind: str
    ms: float = 0.0
    message: str = ""
    diagnostics: list[Diagnostic] = field(default_factory=list)
    warnings: tuple[str, ...] = ()


def _file_signature(paths: Sequence[Path]) -> str:
    parts = []
    for p in paths:
        try:
            st = p.stat()
            parts.append(f"{p}:{st.st_mtime_ns}:{st.st_size}")
        except OSError:
            parts.append(f"{p}:missing")
    return "\n".join(parts)


class ProgramReloader:
    """Holds the last good renderer of a project (any form load_project accepts) and reloads it on request."""

    def __init__(self, ctx: moderngl.Context, path: Path, *, glsl_version: str, include_dirs: Sequence[Path] = (),
                 keyboard: KeyboardState | None = None, assets: Path | None = None,
                 missing_media: str = "error", defines: Mapping[str, str] | None = None,
                 time_wrap: float | None = None) -> None:
        self.ctx = ctx
        self.defines = dict(defines or {})
        self.time_wrap = time_wrap
        self.path = path
        self.glsl_version = glsl_version
        self.include_dirs = tuple(include_dirs)
        self.keyboard = keyboard or KeyboardState()
        self.assets = assets
        self.missing_media = missing_media
        self.renderer: ProjectRenderer | None = None
        self.dependencies: tuple[Path, ...] = (path.absolute(),)
        self.failed = False
        self._last_hash: str | None = None
        self._missing_reported = False

    def _watch(self, *paths: Path) -> None:
        self.dependencies = tuple(dict.fromkeys(p.absolute() for p in (self.path, *paths)))

    def load(self) -> ReloadResult:
        """Look at the files once; compile when their content differs from the last attempt."""
        from .loaders import load_project

        t0 = time.perf_counter()
        try:
            project = load_project(self.path, assets=self.assets, missing_media=self.missing_media)
            assembled = assemble_project(project, glsl_version=self.glsl_version, include_dirs=self.include_dirs,
                                         defines=self.defines)
        except IncludeError as exc:
            self._missing_reported = False
            self._watch(*self.dependencies, *exc.watch)
            if self._seen(str(exc)):
                return ReloadResult("unchanged")
            return self._failed([exc.diagnostic], str(exc))
        except ProjectError as exc:
            self._watch(*self.dependencies)
            if not self._main_file_present():
                # The file is gone or half-written (empty): keep the last good program, say so once.
                if self._missing_reported:
                    return ReloadResult("unchanged")
                self._missing_reported = True
                self._last_hash = None
                return ReloadResult("unreadable", message=f"{exc}; keeping the last good program until it is back")
            self._missing_reported = False
            if self._seen(str(exc)):
                return ReloadResult("unchanged")
            return self._failed([Diagnostic("error", str(exc), str(self.path))], str(exc))
        self._missing_reported = False
        media = [f.absolute() for f in project.input_files()]
        self._watch(*(d for _, a in assembled for d in a.dependencies), *project.files, *media)
        content = "\n".join(a.fragment for _, a in assembled) + _file_signature([*project.files, *media])
        if self._seen(content):
            return ReloadResult("unchanged")
        try:
            renderer = ProjectRenderer(self.ctx, project, glsl_version=self.glsl_version,
                                       include_dirs=self.include_dirs, keyboard=self.keyboard, defines=self.defines,
                                       time_wrap=self.time_wrap)
        except ShaderCompileError as exc:
            return self._failed(exc.diagnostics, str(exc))
        except ProjectError as exc:  # a texture that cannot be read, ...
            return self._failed([Diagnostic("error", str(exc), str(self.path))], str(exc))
        if self.renderer is not None:
            renderer.adopt_state(self.renderer)
            self.renderer.release()
        self.renderer = renderer
        self.failed = False
        return ReloadResult("reloaded", ms=(time.perf_counter() - t0) * 1e3, warnings=project.warnings)

    def _main_file_present(self) -> bool:
        target = self.path / "shadertoy.toml" if self.path.is_dir() else self.path
        try:
            return target.stat().st_size > 0
        except OSError:
            return False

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
