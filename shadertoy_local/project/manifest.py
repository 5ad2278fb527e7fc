"""A local multipass project described by a ``shadertoy.toml`` manifest -> Project.

The schema (every path is relative to the manifest's folder; docs/manifest.md has the same with examples)::

    common = "common.glsl"                 # optional: code inserted into every pass
    [image]                                # required: the Image pass
    file = "image.glsl"                    # required in every pass table: its GLSL file
    channel0 = { buffer = "A" }            # channel0 ... channel3: optional, one input each
    channel1 = { texture = "noise.png", filter = "mipmap", wrap = "repeat", vflip = true }
    channel2 = { keyboard = true }
    channel3 = { cubemap = "sky.png" }     # sky.png, sky_1.png ... sky_5.png (+X, -X, +Y, -Y, +Z, -Z)
    [buffer.A]                             # Buffer A-D: optional; they render in the order they appear in the file
    file = "buffer_a.glsl"
    channel0 = { buffer = "A", filter = "nearest" }
    [cubemap]                              # optional: Cube A (mainCubemap)
    file = "cube_a.glsl"
    channel0 = { volume = "grey.bin" }     # { cubebuffer = "A" } reads Cube A's output
    [sound]                                # optional: the Sound pass (mainSound)
    file = "sound.glsl"

A channel table has exactly one source key:

    texture = "file"      an image file (PNG, JPEG, ...)          defaults: filter mipmap, wrap repeat, vflip true
    cubemap = "file"      the first of six face files             defaults: filter mipmap, wrap clamp, vflip false
    volume = "file"       a .bin volume                           defaults: filter mipmap, wrap repeat, vflip false
    buffer = "A".."D"     a buffer's output                       defaults: filter linear, wrap clamp (never flipped)
    cubebuffer = "A"      Cube A's output                         defaults: filter linear, wrap clamp (never flipped)
    keyboard = true       the keyboard texture                    always nearest, clamp (no options)

and optionally ``filter`` (nearest | linear | mipmap), ``wrap`` (clamp | repeat) and, for the three file kinds,
``vflip`` (true | false). Unknown keys are errors that list the allowed keys. Errors name ``shadertoy.toml:LINE``
(found by a simple scan of the text for the table or key), the field, the bad value and the allowed values.

Project.files is the manifest and every media file (each cubemap face), for the hot-reload watcher; the pass
files reach the watcher through source assembly (they are the passes' ShaderSource paths).
"""

from __future__ import annotations

import difflib
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from shadertoy_local.errors import ProjectError
from shadertoy_local.project.model import (
    BUFFER_NAMES,
    DEFAULT_SAMPLERS,
    FILTERS,
    WRAPS,
    Input,
    Pass,
    Project,
    Sampler,
    cubemap_faces,
)
from shadertoy_local.project.shadertoy_json import MISSING_MEDIA, is_file, json_type, read_document, short_repr
from shadertoy_local.source.assembly import ShaderSource
from shadertoy_local.source.diagnostics import Diagnostic, toml_syntax_diagnostic
from shadertoy_local.tomlpos import Locator, toml_locator

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

TOP_KEYS = ("common", "image", "buffer", "cubemap", "sound")
PASS_KEYS = ("file", "channel0", "channel1", "channel2", "channel3")
SOURCE_KEYS = ("texture", "cubemap", "volume", "buffer", "keyboard", "cubebuffer")
OPTION_KEYS = ("filter", "wrap", "vflip")
_FILE_KINDS = ("texture", "cubemap", "volume")


def load_manifest(path: str | os.PathLike[str], *, missing_media: str = "error") -> Project:
    """Load a shadertoy.toml manifest (see the module docstring for the schema) into a Project.

    Example:
        >>> project = load_manifest("examples/multipass/shadertoy.toml")
        >>> [p.name for p in project.passes]
        ['Buffer A', 'Image']
    """
    if missing_media not in MISSING_MEDIA:
        raise ProjectError(f"missing media {missing_media!r}: expected one of {', '.join(MISSING_MEDIA)}")
    return _ManifestLoader(Path(path), missing_media).load()


class _ManifestLoader:
    def __init__(self, path: Path, missing_media: str) -> None:
        self.path = path
        self.shown = str(path)
        self.folder = path.parent
        self.missing_media = missing_media
        self.lines = Locator({})
        self.files: list[Path] = [path]
        self.missing: list[str] = []
        self.missing_at: list[tuple[str, ...]] = []  # the key path of each missing media file
        self.warnings: list[str] = []

    def error(self, key: tuple[str, ...], message: str) -> ProjectError:
        at = self.lines.find(key)
        where = f"{self.shown}:{at[0]}" if at else self.shown
        field = ".".join(key)
        text = f"{field}: {message}" if field else message
        line, column = at if at else (None, None)
        return ProjectError(f"{where}: {text}", Diagnostic("error", text, self.shown, line, column))

    def load(self) -> Project:
        text = read_document(self.path, "shadertoy.toml manifest", 'an [image] table with file = "image.glsl"')
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            diagnostic = toml_syntax_diagnostic(self.shown, text, exc)
            raise ProjectError(diagnostic.format(with_source=False), diagnostic) from None
        except RecursionError:
            raise self.error((), "TOML nested too deeply to be a manifest") from None
        except ValueError as exc:  # e.g. an integer literal longer than Python converts
            raise self.error((), f"not usable TOML: {exc}") from None
        # An error inside a channel's inline table points at the channel's key (on the same line).
        self.lines = toml_locator(text, inline_keys=False)
        return self.build(data)

    def check_keys(self, table: Mapping[str, Any], allowed: tuple[str, ...], at: tuple[str, ...]) -> None:
        for key in table:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise self.error((*at, key), f"unknown key {key!r}{hint}: allowed keys are {', '.join(allowed)}")

    def table(self, value: Any, at: tuple[str, ...], example: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.error(at, f"expected a table (e.g. {example}), found {json_type(value)}")
        return value

    def build(self, data: dict[str, Any]) -> Project:
        self.check_keys(data, TOP_KEYS, ())
        common = None
        if "common" in data:
            common = self.shader_file(data["common"], ("common",))
        if "image" not in data:
            raise self.error((), 'no [image] table: a manifest needs one, e.g. [image] file = "image.glsl"')
        image_table = self.table(data["image"], ("image",), '[image] file = "image.glsl"')
        buffers: list[tuple[str, dict[str, Any]]] = []
        if "buffer" in data:
            for name, table in self.table(data["buffer"], ("buffer",), '[buffer.A] file = "buffer_a.glsl"').items():
                if name not in BUFFER_NAMES:
                    raise self.error(("buffer", name), f"buffer name {name!r} is not one of {', '.join(BUFFER_NAMES)}")
                buffers.append((name, self.table(table, ("buffer", name), f'[buffer.{name}] file = "..."')))
        written = {name for name, _ in buffers}
        has_cube = "cubemap" in data

        def make(kind: str, table: dict[str, Any], at: tuple[str, ...], output: str | None = None) -> Pass:
            self.check_keys(table, PASS_KEYS, at)
            if "file" not in table:
                raise self.error(at, f'no "file": every pass table needs its GLSL file, e.g. file = "{kind}.glsl"')
            source = self.shader_file(table["file"], (*at, "file"))
            inputs = [self.channel(table[f"channel{c}"], c, (*at, f"channel{c}"), written, has_cube, kind)
                      for c in range(4) if f"channel{c}" in table]
            try:
                return Pass(kind, source, tuple(inputs), output)
            except ProjectError as exc:
                raise self.error(at, str(exc)) from None

        passes = [make("buffer", table, ("buffer", name), name) for name, table in buffers]
        cubemap = None
        if has_cube:
            cubemap = make("cubemap", self.table(data["cubemap"], ("cubemap",), '[cubemap] file = "cube_a.glsl"'),
                           ("cubemap",), "A")
        image = make("image", image_table, ("image",))
        sound = None
        if "sound" in data:
            sound = make("sound", self.table(data["sound"], ("sound",), '[sound] file = "sound.glsl"'), ("sound",))
        if self.missing and self.missing_media == "error":
            count = len(self.missing)
            text = (f"{'1 media file' if count == 1 else f'{count} media files'} not found: "
                    f"{'; '.join(self.missing)} (paths are relative to the manifest's folder)")
            line, column = self.lines.find(self.missing_at[0]) or (None, None)
            raise ProjectError(f"{self.shown}: {text}", Diagnostic("error", text, self.shown, line, column))
        try:
            return Project.build(image=image, buffers=passes, cubemap=cubemap, sound=sound, common=common,
                                 path=self.path, files=tuple(dict.fromkeys(self.files)), warnings=self.warnings)
        except ProjectError as exc:
            raise (exc if str(exc).startswith(f"{self.path}:") else self.error((), str(exc))) from None

    def file_path(self, value: Any, at: tuple[str, ...], what: str) -> Path:
        """A path value, relative to the manifest's folder."""
        if not isinstance(value, str) or not value.strip():
            raise self.error(at, f"expected the {what} file's path as a string, found {json_type(value)}")
        if "\x00" in value:
            raise self.error(at, f"{value!r}: a path cannot hold a NUL character")
        return self.folder / value

    def shader_file(self, value: Any, at: tuple[str, ...]) -> ShaderSource:
        path = self.file_path(value, at, "GLSL")
        try:
            return ShaderSource.from_file(path)
        except ProjectError as exc:
            raise self.error(at, str(exc)) from None
        except ValueError as exc:  # a name the OS cannot encode
            raise self.error(at, f"{value!r}: unusable path: {exc}") from None

    def channel(self, value: Any, channel: int, at: tuple[str, ...], written: set[str], has_cube: bool,
                pass_kind: str) -> Input:
        table = self.table(value, at, '{ buffer = "A" }')
        self.check_keys(table, SOURCE_KEYS + OPTION_KEYS, at)
        sources = [k for k in SOURCE_KEYS if k in table]
        if not sources:
            raise self.error(at, f"no input source: give one of {', '.join(SOURCE_KEYS)} "
                                 '(e.g. { texture = "noise.png" })')
        if len(sources) > 1:
            raise self.error(at, f"both {sources[0]} and {sources[1]}: a channel has one input")
        kind = sources[0]
        value = table[kind]
        options = [k for k in OPTION_KEYS if k in table]
        if kind == "keyboard":
            if value is not True:
                raise self.error((*at, kind), f"{short_repr(value)}: expected keyboard = true "
                                              "(leave the channel out for no input)")
            if options:
                raise self.error((*at, options[0]), "the keyboard input takes no sampler options: it is always "
                                                    "read nearest/clamp, as on the site")
        elif kind in ("buffer", "cubebuffer"):
            names = BUFFER_NAMES if kind == "buffer" else ("A",)
            if value not in names:
                label = "buffer" if kind == "buffer" else "cube buffer"
                raise self.error((*at, kind), f"{label} {short_repr(value)} is not one of {', '.join(names)}")
            if "vflip" in table:
                raise self.error((*at, "vflip"), "buffer inputs are never flipped: vflip applies to image files")
            if kind == "buffer" and value not in written:
                raise self.error((*at, kind), f"reads Buffer {value}, which no [buffer.{value}] table writes")
            if kind == "cubebuffer" and not has_cube:
                raise self.error((*at, kind), "reads Cube A, which no [cubemap] table writes")
        sampler = self.sampler(table, kind, at)
        if kind == "keyboard":
            return Input("keyboard", channel, None, sampler)
        if kind in ("buffer", "cubebuffer"):
            return Input(kind, channel, value, sampler)
        path = self.file_path(value, (*at, kind), kind)
        paths = cubemap_faces(path) if kind == "cubemap" else [path]
        lost = [p for p in paths if not is_file(p)]
        if not lost:
            self.files += paths
            return Input(kind, channel, path, sampler)
        found = self.lines.find((*at, kind))
        where = f"{self.shown}:{found[0]}: " if found else ""
        self.missing_at.append((*at, kind))
        self.missing.append(f"{where}{'.'.join(at)} {kind} {value!r}: {', '.join(str(p) for p in lost)}")
        if self.missing_media == "black":
            self.warnings.append(f"{where or self.shown + ': '}{'.'.join(at)}: {kind} {value!r} not found: "
                                 "reading black instead")
        return Input(kind, channel, None, sampler, placeholder=True)

    def sampler(self, table: dict[str, Any], kind: str, at: tuple[str, ...]) -> Sampler:
        default = DEFAULT_SAMPLERS[kind]
        filt = table.get("filter", default.filter)
        if filt not in FILTERS:
            raise self.error((*at, "filter"), f"{short_repr(filt)} is not one of {', '.join(FILTERS)}")
        wrap = table.get("wrap", default.wrap)
        if wrap not in WRAPS:
            raise self.error((*at, "wrap"), f"{short_repr(wrap)} is not one of {', '.join(WRAPS)}")
        vflip = table.get("vflip", default.vflip)
        if not isinstance(vflip, bool):
            raise self.error((*at, "vflip"), f"{short_repr(vflip)} is not true or false")
        return Sampler(str(filt), str(wrap), vflip)
