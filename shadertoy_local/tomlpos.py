"""Lines and columns of the fields of a TOML text (manifests and scene files), so an error can say `file:line`
and carry the column for editors. tomllib gives values only; this scans the text for where each table header,
array-of-tables entry and key starts.

A field path is a tuple like ("objects", 2, "shape") (an int is the entry of an array of tables). Locator.find()
returns the (line, column) of the deepest part of the path it can find (the key, else its table), or None.
The scan is line by line and simple on purpose: it runs after tomllib has accepted the text, only to place
error messages, and a field it cannot place falls back to its enclosing table.
"""

from __future__ import annotations

import re

FieldPath = tuple[str | int, ...]

# [table] or [[array of tables]], with dotted and quoted names.
_HEADER = re.compile(r"^\s*\[(\[)?\s*([^\[\]]+?)\s*\]\]?\s*(?:#.*)?$")
# A key at the start of a line: bare, "quoted" or 'literal', possibly dotted (a.b = 1).
_KEY = re.compile(r"""^\s*((?:[A-Za-z0-9_-]+|"[^"]*"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_-]+|"[^"]*"|'[^']*'))*)\s*=""")
# A key of an inline table on the key's line: { amplitude = [...], speed = 1 }
_INLINE_KEY = re.compile(r"[{,]\s*([A-Za-z0-9_\-]+)\s*=")


class Locator:
    """The (line, column) of each field path found in a text, both 1-based."""

    def __init__(self, lines: dict[FieldPath, tuple[int, int]]) -> None:
        self.lines = lines

    def find(self, path: FieldPath) -> tuple[int, int] | None:
        """(line, column) of the path, or of its nearest enclosing field that can be found; None if none can."""
        for end in range(len(path), 0, -1):
            if path[:end] in self.lines:
                return self.lines[path[:end]]
        return None

    def where(self, path: FieldPath) -> tuple[int, int]:
        """Like find(), but line 1, column 1 when nothing of the path can be found."""
        return self.find(path) or (1, 1)

    def line_of(self, path: FieldPath) -> int:
        return self.where(path)[0]


def split_key(key: str) -> tuple[str, ...]:
    """A (possibly dotted, possibly quoted) TOML key as its parts: 'a."b.c"' -> ("a", "b.c")."""
    parts = re.findall(r'"[^"]*"|\'[^\']*\'|[^.\s]+', key)
    return tuple(p[1:-1] if p[:1] in "\"'" else p for p in parts)


def toml_locator(text: str, *, inline_keys: bool = True) -> Locator:
    """Where each table, array-of-tables entry and key of a TOML text starts.

    `inline_keys`: also place the keys of an inline table written on its key's line (an error about
    `speed` in `wave = { amplitude = 1, speed = "fast" }` then points at `speed`, not at `wave`)."""
    lines: dict[FieldPath, tuple[int, int]] = {}
    table: FieldPath = ()
    counts: dict[FieldPath, int] = {}
    for number, line in enumerate(text.splitlines(), 1):
        m = _HEADER.match(line)
        if m:
            keys: FieldPath = split_key(m[2])
            if m[1]:  # [[array]]: its next entry
                index = counts.get(keys, 0)
                counts[keys] = index + 1
                table = (*keys, index)
            else:
                table = keys
            lines.setdefault(table, (number, len(line) - len(line.lstrip()) + 1))
            continue
        k = _KEY.match(line)
        if k:
            parts = split_key(k[1])
            for end in range(1, len(parts) + 1):  # a dotted key a.b places both a and a.b
                lines.setdefault((*table, *parts[:end]), (number, k.start(1) + 1))
            if inline_keys:
                for inner in _INLINE_KEY.finditer(line, k.end()):
                    lines.setdefault((*table, *parts, inner[1]), (number, inner.start(1) + 1))
    return Locator(lines)
