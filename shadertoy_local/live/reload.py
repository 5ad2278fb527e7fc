"""Reloading a project on the GL thread: reload files, skip unchanged content, compile, keep the last good program.

The watcher only says "look again"; this decides. Content is compared by a hash of every assembled pass and of
the media files' (path, mtime, size), so a save that changes nothing (or a touch) compiles nothing, and every
distinct content is compiled exactly once. Buffers keep their content across a reload. A failure while the files
changed under the reader (a save in progress: truncated, half written) is not reported: that save's own report
looks again. A file that vanished is named for what it is (the scene file, the manifest, a shader, an include).
"""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from shadertoy_local.errors import IncludeError, ProjectError, ShaderCompileError
from shadertoy_local.gl.build import BuildOptions, build_renderer, load
from shadertoy_local.gl.renderer import ProjectRenderer, assemble_project
from shadertoy_local.input import KeyboardState
from shadertoy_local.project.loaders import GLSL_SUFFIXES, MANIFEST_NAME, is_scene_file
from shadertoy_local.project.model import Project
from shadertoy_local.source.diagnostics import Diagnostic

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


def project_kind(path: Path) -> str:
    """What kind of project file a path is, in a user's words (for messages about that file)."""
    suffix = path.suffix.lower()
    if path.is_dir() or (suffix == ".toml" and not is_scene_file(path)):
        return "shadertoy.toml manifest"
    if suffix in (".toml", ".json") and is_scene_file(path):
        return "scene file"
    if suffix == ".json":
        return "Shadertoy JSON"
    return "shader" if suffix in GLSL_SUFFIXES else "project file"


def _file_signature(paths: Sequence[Path]) -> str:
    parts = []
    for p in paths:
        try:
            st = p.stat()
            parts.append(f"{p}:{st.st_mtime_ns}:{st.st_size}")
        except OSError:
            parts.append(f"{p}:missing")
    return "\n".join(parts)


def _vanished(path: Path) -> str | None:
    """How a file of the project went away, in a user's words (None while it is there): deleted or renamed, or,
    for a symbolic link, the file it points to."""
    if not os.path.lexists(path):
        return "was deleted or renamed away"
    if not os.path.exists(path):
        return f"links to {os.path.realpath(path)}, which was deleted or renamed away"
    return None


class ProgramReloader:
    """Holds the last good renderer of a project (any form load_project accepts) and reloads it on request."""

    def __init__(self, ctx: moderngl.Context, path: Path, *, glsl_version: str = "auto",
                 include_dirs: Sequence[Path] = (), keyboard: KeyboardState | None = None, assets: Path | None = None,
                 missing_media: str = "error", defines: Mapping[str, str] | None = None,
                 time_wrap: float | None = None, options: BuildOptions | None = None) -> None:
        """`options` (a BuildOptions) replaces the glsl_version, include_dirs, assets, missing_media, defines and
        time_wrap keywords."""
        self.ctx = ctx
        if options is None:
            options = BuildOptions(glsl_version=glsl_version, include_dirs=tuple(include_dirs), defines=defines or {},
                                   time_wrap=time_wrap, missing_media=missing_media, assets=assets)
        self.options = options.for_context(ctx)  # "auto" resolved once, not on every reload
        self.path = path
        self.keyboard = keyboard or KeyboardState()
        self.renderer: ProjectRenderer | None = None
        self.dependencies: tuple[Path, ...] = (path.absolute(),)
        self.failed = False
        self._last_hash: str | None = None
        self._missing_reported = False
        self._kind = project_kind(path)  # what the main file is, for a message once it is gone
        self._known: dict[Path, str] = {}  # the files of the last good load and what each is
        self._lost_failure: str | None = None  # the failure reported as "a file of the last good load is gone"

    def _watch(self, *paths: Path) -> None:
        self.dependencies = tuple(dict.fromkeys(p.absolute() for p in (self.path, *paths)))

    def load(self) -> ReloadResult:
        """Look at the files once; build when what a build reads differs from the last attempt."""
        t0 = time.perf_counter()
        read = self.dependencies
        before = _file_signature(read)
        try:
            project = load(self.path, self.options)
            self._kind = project_kind(self.path)
        except (IncludeError, ProjectError) as exc:
            return self._unusable(exc, read, before)
        self._missing_reported = False
        media = [f.absolute() for f in project.input_files()]
        # Compared before building: the passes' code and the bytes of every file the last attempt read or was told
        # to watch (includes, manifest); media by (mtime, size). A save that changes nothing builds nothing.
        if self._seen(self._inputs_key(project, media)):
            return ReloadResult("unchanged")
        try:
            renderer = build_renderer(self.ctx, project, self.options, keyboard=self.keyboard)  # assembles once
        except (IncludeError, ShaderCompileError, ProjectError) as exc:  # ProjectError: a texture that cannot be read
            if isinstance(exc, IncludeError):
                self._watch(*self.dependencies, *exc.watch)
            else:
                self._watch_failed_build(project, media)
            if _file_signature(read) != before:
                self._last_hash = None  # what was read may be the whole new content: build it again next time
                return ReloadResult("unchanged")
            if isinstance(exc, IncludeError) and (gone := self._gone(str(exc))) is not None:
                return gone
            self._remember(project, media)  # the same content again is not built again
            if isinstance(exc, ShaderCompileError):
                return self._failed(exc.diagnostics, str(exc))
            return self._failed([exc.diagnostic] if isinstance(exc, IncludeError) else [self._diagnostic(exc)],
                                str(exc))
        assembled = [d for c in renderer.passes for d in c.source.dependencies]
        shadows = [s for c in renderer.passes for s in c.source.shadows]   # an include made earlier on the path
        self._watch(*assembled, *shadows, *project.files, *media)
        if _file_signature(read) == before:
            self._remember(project, media)
        else:
            self._last_hash = None  # changed while building: the next look builds again
        self._swap(renderer)
        self._known = self._kinds(project, assembled, media)
        self._lost_failure = None
        return ReloadResult("reloaded", ms=(time.perf_counter() - t0) * 1e3, warnings=project.warnings)

    def show(self, project: Project) -> ReloadResult:
        """Build a project held in memory (a scene being edited in the window) and make it the current renderer.
        No file is read, and what the next load() compares the files against stays as it was; on failure the last
        good renderer stays."""
        t0 = time.perf_counter()
        try:
            renderer = build_renderer(self.ctx, project, self.options, keyboard=self.keyboard)
        except ShaderCompileError as exc:
            return self._failed(exc.diagnostics, str(exc))
        except (IncludeError, ProjectError) as exc:
            return self._failed([exc.diagnostic] if isinstance(exc, IncludeError) else [self._diagnostic(exc)],
                                str(exc))
        self._swap(renderer)
        return ReloadResult("reloaded", ms=(time.perf_counter() - t0) * 1e3)

    def content_key(self, project: Project) -> str:
        """A digest of everything a build of `project` reads (its passes, the files the last attempt read, media)."""
        key = self._inputs_key(project, [f.absolute() for f in project.input_files()])
        return hashlib.sha256(key.encode()).hexdigest()

    def would_build(self, project: Project) -> bool:
        """Whether load() would build `project` (read from the files now): its inputs differ from the last attempt."""
        return self.content_key(project) != self._last_hash

    def showing(self, project: Project) -> None:
        """The renderer on screen was built from what `project` is (the window saved the scene file it shows):
        the next load() of the same content builds nothing."""
        self._remember(project, [f.absolute() for f in project.input_files()])

    def _swap(self, renderer: ProjectRenderer) -> None:
        """Make a new renderer current: it takes over the buffers' content and the old one is released."""
        if self.renderer is not None:
            renderer.adopt_state(self.renderer)
            self.renderer.release()
        self.renderer = renderer
        self.failed = False

    def _unusable(self, exc: IncludeError | ProjectError, read: tuple[Path, ...], before: str) -> ReloadResult:
        """A project that did not load: report it once, unless the files changed while being read (the save's own
        report follows) or a file of the last good load is gone."""
        self._watch(*self.dependencies, *exc.watch)
        if _file_signature(read) != before:
            return ReloadResult("unchanged")  # read in mid-save (e.g. truncated): the save's own report follows
        if (gone := self._gone(str(exc))) is not None:
            return gone
        self._missing_reported = False
        if self._seen(str(exc)):
            return ReloadResult("unchanged")
        if isinstance(exc, IncludeError):
            return self._failed([exc.diagnostic], str(exc))
        return self._failed([self._diagnostic(exc)], str(exc))

    def _inputs_key(self, project: Project, media: list[Path]) -> str:
        """Everything a build of `project` reads, as text: equal keys build equal renderers (options are fixed)."""
        parts = [f"{p.kind} {p.name} {p.channel_types()}\n{p.source.text}" for p in project.passes]
        if project.common is not None:
            parts.append(project.common.text)
        for path in dict.fromkeys([*self.dependencies, *(f.absolute() for f in project.files)]):
            try:
                parts.append(f"{path}:{hashlib.sha256(path.read_bytes()).hexdigest()}")
            except OSError:
                parts.append(f"{path}:missing")
        return "\n".join(parts) + _file_signature(media)

    def _remember(self, project: Project, media: list[Path]) -> None:
        """After a build: the key over the files it read (now known), so an unchanged save builds nothing."""
        self._last_hash = hashlib.sha256(self._inputs_key(project, media).encode()).hexdigest()

    def _watch_failed_build(self, project: Project, media: list[Path]) -> None:
        """After a build failed past loading: watch what its assembly reads (assembled again: the error path only)."""
        try:
            assembled = assemble_project(project, glsl_version=self.options.glsl_version,
                                         include_dirs=self.options.include_dirs, defines=self.options.defines)
        except (IncludeError, ProjectError):
            assembled = []
        self._watch(*self.dependencies, *(d for _, a in assembled for d in (*a.dependencies, *a.shadows)),
                    *project.files, *media)

    def main_file(self) -> Path:
        """The file the project is read from: a folder's shadertoy.toml, else the path itself."""
        return self.path / MANIFEST_NAME if self.path.is_dir() else self.path

    def _main_file_present(self) -> bool:
        try:
            return self.main_file().stat().st_size > 0
        except OSError:
            return False

    def _kinds(self, project: Project, assembled: list[Path], media: list[Path]) -> dict[Path, str]:
        """Each file of a good load and what it is, in a user's words."""
        sources = [p.source.path for p in project.passes] + ([project.common.path] if project.common else [])
        shaders = {Path(path).resolve() for path in sources}
        known = {p: "shader" if p.resolve() in shaders else "include file" for p in assembled}
        known.update({p: "media file" for p in media})
        known[self.main_file().absolute()] = self._kind
        return known

    def _gone(self, failure: str) -> ReloadResult | None:
        """After a failed load: when the main file is gone or empty, or a file of the last good load vanished
        (deleted, or between the two steps of a delete-and-create save), keep the last good program and say what
        happened to which file, once. None: report the failure as it is."""
        target = self.main_file()
        if not self._main_file_present():
            if self._missing_reported:
                return ReloadResult("unchanged")
            self._missing_reported = True
            what = _vanished(target) or "is empty or cannot be read (a save in progress?)"
            message = f"{target}: the {self._kind} {what}"
        else:
            lost = [(p, kind) for p, kind in self._known.items() if _vanished(p)]
            if not lost:
                self._lost_failure = None
                return None
            if self._lost_failure is not None:  # said already: the same failure is nothing new, another one is
                return ReloadResult("unchanged") if failure == self._lost_failure else None
            self._lost_failure = failure
            message = f"{lost[0][0]}: the {lost[0][1]} {_vanished(lost[0][0])}"
        self._last_hash = None  # the file's return reloads, even with the content it had
        return ReloadResult("unreadable", message=f"{message}; keeping the last good program until it is back")

    def _diagnostic(self, exc: ProjectError) -> Diagnostic:
        """The error's own location (a manifest or scene file line) when it has one, else the main file."""
        return exc.diagnostic or Diagnostic("error", str(exc), str(self.main_file()))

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
