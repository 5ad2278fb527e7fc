"""Lines and columns of fields in a scene file, so an error can say `file:line` (and carry the column for
editors). tomllib and json give values only; this scans the text for where each table, array-of-tables entry and
key starts.

A field path is a tuple like ("objects", 2, "shape"). where() returns the (line, column) of the deepest part of
the path it can find (the key, else its table, else line 1, column 1); line_of() its line."""

from __future__ import annotations

import json
import re

Path = tuple[str | int, ...]

_TABLE = re.compile(r"^\s*\[(\[)?\s*([A-Za-z0-9_.\-\" ]+?)\s*\]\]?\s*(?:#.*)?$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+|\"[^\"]*\")\s*=")


class Locator:
    def __init__(self, lines: dict[Path, tuple[int, int]]) -> None:
        self.lines = lines

    def where(self, path: Path) -> tuple[int, int]:
        for end in range(len(path), 0, -1):
            if path[:end] in self.lines:
                return self.lines[path[:end]]
        return 1, 1

    def line_of(self, path: Path) -> int:
        return self.where(path)[0]


def toml_locator(text: str) -> Locator:
    lines: dict[Path, tuple[int, int]] = {}
    table: Path = ()
    counts: dict[Path, int] = {}
    for number, line in enumerate(text.splitlines(), 1):
        m = _TABLE.match(line)
        if m:
            keys: Path = tuple(k.strip().strip('"') for k in m[2].split("."))
            if m[1]:  # [[array]]: the next entry
                index = counts.get(keys, 0)
                counts[keys] = index + 1
                table = (*keys, index)
            else:
                table = keys
            lines.setdefault(table, (number, len(line) - len(line.lstrip()) + 1))
            continue
        k = _KEY.match(line)
        if k:
            key = k[1].strip('"')
            lines.setdefault((*table, key), (number, k.start(1) + 1))
            # keys of an inline table on the same line: { amplitude = [...], speed = 1 }
            for inner in re.finditer(r"[{,]\s*([A-Za-z0-9_\-]+)\s*=", line[k.end():]):
                lines.setdefault((*table, key, inner[1]), (number, k.end() + inner.start(1) + 1))
    return Locator(lines)


def json_locator(text: str) -> Locator:
    """Positions of every object key and array element, by a small scan that follows json's own grammar."""
    lines: dict[Path, tuple[int, int]] = {}
    decoder = json.JSONDecoder()
    line_starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]

    def line_at(pos: int) -> tuple[int, int]:
        lo, hi = 0, len(line_starts)
        while lo + 1 < hi:
            mid = (lo + hi) // 2
            if line_starts[mid] <= pos:
                lo = mid
            else:
                hi = mid
        return lo + 1, pos - line_starts[lo] + 1

    def skip(pos: int) -> int:
        while pos < len(text) and text[pos] in " \t\r\n":
            pos += 1
        return pos

    def value(pos: int, path: Path) -> int:
        pos = skip(pos)
        lines.setdefault(path, line_at(pos))
        if pos >= len(text):
            return pos
        if text[pos] == "{":
            pos = skip(pos + 1)
            while pos < len(text) and text[pos] != "}":
                key, end = decoder.raw_decode(text, pos)
                key_path: Path = (*path, str(key))
                lines[key_path] = line_at(pos)
                pos = skip(end)
                pos = value(pos + 1, key_path)  # past the colon
                pos = skip(pos)
                if pos < len(text) and text[pos] == ",":
                    pos = skip(pos + 1)
            return pos + 1
        if text[pos] == "[":
            pos = skip(pos + 1)
            index = 0
            while pos < len(text) and text[pos] != "]":
                pos = skip(value(pos, (*path, index)))
                index += 1
                if pos < len(text) and text[pos] == ",":
                    pos = skip(pos + 1)
            return pos + 1
        _, end = decoder.raw_decode(text, pos)
        return end

    try:
        value(0, ())
    except (ValueError, IndexError, RecursionError):
        pass  # the caller has already parsed the text; a partial map is still useful
    return Locator(lines)
