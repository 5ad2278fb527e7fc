"""GLSL that GLSL ES 3.00 (and so shadertoy.com and Mesa) accepts but a known driver refuses, made portable. Pure
text, no GL.

Two kinds of difference, each kept in one table:
- RESERVED: identifiers that GLSL ES 3.00 allows but a driver reserves. The site never meets them (its WebGL layer,
  ANGLE, renames every user identifier); here each use becomes a spelling of the same length that the pass does
  not use anywhere (`char` -> `cha0`, else `cha1`, ..., `ch00`, ...): the same length keeps every column, so
  diagnostics map as before, and the driver's messages get the user's spelling back (diagnostics.py,
  user_spelling). Renamed: code, struct fields and `#define` bodies and parameters. Kept as written: comments,
  directives other than `#define` (so `#if`/`#ifdef` tests and `#error` texts stay), and a word the pass defines
  as a macro itself (`#define char ...`: the compiler never sees it).
  A word GLSL ES 3.00 reserves itself (`input`, `filter`, `cast`, `hvec2`, ...) is not in the table: the site
  rejects it, and so must `--glsl-version 300es`.
- CONSTANT_EXPRESSIONS: constant expressions GLSL ES 3.00 allows that a driver refuses; each rewrite keeps the
  line's length and visible characters.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Reserved:
    """An identifier a driver reserves although GLSL ES 3.00 allows it: who reserves it and the evidence."""

    drivers: str
    why: str


# Checked on Mesa in 300 es and 330 mode: accepted as a variable name (tests/test_portability.py compiles each).
RESERVED: dict[str, Reserved] = {
    "char": Reserved("NVIDIA (580.178, H100)",
                     "its compiler reserves `char` (\"syntax error, unexpected reserved word \\\"char\\\"\"); "
                     "GLSL ES 3.00 neither uses nor reserves it; four Shadertoy programs the site and Mesa accept "
                     "failed on NVIDIA for this alone"),
    "register": Reserved("NVIDIA (580.178, H200)",
                         "its compiler reserves `register` (\"syntax error, unexpected reserved word "
                         "\\\"register\\\"\"); GLSL ES 3.00 neither uses nor reserves it "
                         "(scripts/reserved_words.py: of the C and C++ words Mesa accepts, NVIDIA refuses `char` "
                         "and `register` alone)"),
}


@dataclass(frozen=True)
class ConstantRewrite:
    """A constant expression a driver refuses, and the text that GLSL ES 3.00 gives the same value."""

    what: str
    drivers: str
    rewrite: Callable[[str, str], str]  # (text, comment-blanked text) -> text of the same length, line by line


_CONST_INT = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?int\s+[A-Za-z_]\w*\s*=(?P<init>[^;]*);")
_LENGTH = re.compile(r"(?<![\w.])(?P<name>[A-Za-z_]\w*)\.length\(\)")
# A declarator with a literal size: `TYPE name[4]` or `TYPE[4] name` (a first declarator only); `return a[2]` and
# the like are indexing, not declarations.
_SIZED = (re.compile(r"\b(?P<type>[A-Za-z_]\w*)\s+(?P<name>[A-Za-z_]\w*)\s*\[\s*(?P<size>\d+)u?\s*\]"),
          re.compile(r"\b(?P<type>[A-Za-z_]\w*)\s*\[\s*(?P<size>\d+)u?\s*\]\s*(?P<name>[A-Za-z_]\w*)"))
_NOT_TYPES = frozenset({"return", "else", "case", "do"})
_DIRECTIVE_LINE = re.compile(r"^\s*#.*$", re.MULTILINE)


def _array_sizes(blanked: str) -> dict[str, int]:
    """Array name -> its literal size, for names every sized declaration (outside directives) gives the same
    size; a name indexed with a literal next to a word that could be a type counts as a size too, so a clash
    leaves the name out rather than guess."""
    code = _DIRECTIVE_LINE.sub("", blanked)
    sizes: dict[str, set[int]] = {}
    for pattern in _SIZED:
        for m in pattern.finditer(code):
            if m["type"] not in _NOT_TYPES:
                sizes.setdefault(m["name"], set()).add(int(m["size"]))
    return {name: next(iter(s)) for name, s in sizes.items() if len(s) == 1}


def _const_length(text: str, blanked: str) -> str:
    """`const int N = arr.length();` with `arr.length()` as the array's literal size, written as an int literal of
    the same length (`0x00000004`): `arr.length()` is at least 10 characters, so 8 hex digits always fit. Only
    `int`: length() is an int, so `const uint N = arr.length();` is an error in GLSL ES 3.00 and stays one."""
    sizes = _array_sizes(blanked)
    out, last = [], 0
    for decl in _CONST_INT.finditer(blanked):
        for m in _LENGTH.finditer(blanked, decl.start("init"), decl.end("init")):
            size = sizes.get(m["name"])
            if size is None:
                continue
            out += [text[last:m.start()], f"0x{size:0{m.end() - m.start() - 2}x}"]
            last = m.end()
    return "".join(out) + text[last:]


CONSTANT_EXPRESSIONS: tuple[ConstantRewrite, ...] = (
    ConstantRewrite("a const int initialised from a sized array's .length() (GLSL ES 3.00: a constant expression "
                    "for an explicitly sized array); rewritten to the declared literal size",
                    "NVIDIA (580.178, H100): refused as not constant", _const_length),
)

_DIRECTIVE = re.compile(r"^\s*#\s*(?P<word>\w*)")
_DEFINE_NAME = re.compile(r"^\s*#\s*define\s+(?P<name>[A-Za-z_]\w*)")
_MACRO_NAMES = re.compile(r"^\s*#\s*(?:define|undef)\s+(?P<name>[A-Za-z_]\w*)", re.MULTILINE)
_WORD = re.compile(r"[A-Za-z_]\w*")


def _spare(word: str, used: set[str]) -> str:
    """A spelling of word's length that `used` does not hold: its last characters replaced by digits."""
    for digits in range(1, len(word)):
        for n in range(10 ** digits):
            candidate = word[:-digits] + f"{n:0{digits}d}"
            if candidate not in used and candidate not in RESERVED:
                return candidate
    raise ValueError(f"no spare spelling for {word!r}")  # needs every cha0..c999 used


def _renamable_spans(blanked: str) -> list[tuple[int, int]]:
    """(start, end) of the parts of the text where identifiers are the compiler's: code and `#define` bodies."""
    spans, pos, directive = [], 0, None
    for line in blanked.split("\n"):
        start, end = pos, pos + len(line)
        pos = end + 1
        if directive is None:
            m = _DIRECTIVE.match(line)
            directive = m["word"] if m else None
            if directive is None:
                spans.append((start, end))
            elif directive == "define" and (d := _DEFINE_NAME.match(line)):
                spans.append((start + d.end(), end))
        elif directive == "define":  # a continuation line of a #define body
            spans.append((start, end))
        if not line.rstrip().endswith("\\"):
            directive = None
    return spans


def rename_reserved(text: str, blanked: str) -> tuple[str, dict[str, str]]:
    """`text` with every RESERVED identifier in code and macro bodies spelled anew (same length), and
    {new spelling: user's spelling}. `blanked`: the text with comments blanked (the same offsets)."""
    words = set(_WORD.findall(blanked))
    wanted = (words & RESERVED.keys()) - set(_MACRO_NAMES.findall(blanked))
    if not wanted:
        return text, {}
    used = set(_WORD.findall(text))
    spelling = {w: _spare(w, used) for w in sorted(wanted)}
    pattern = re.compile(r"\b(?:" + "|".join(map(re.escape, sorted(wanted))) + r")\b")
    spans = _renamable_spans(blanked)
    starts = [start for start, _ in spans]
    out, last = [], 0
    for m in pattern.finditer(blanked):
        k = bisect_right(starts, m.start()) - 1
        if k < 0 or m.end() > spans[k][1]:
            continue   # in a directive line, or a #define's name
        out += [text[last:m.start()], spelling[m.group()]]
        last = m.end()
    return "".join(out) + text[last:], {new: old for old, new in spelling.items()}


def make_portable(text: str, blank: Callable[[str], str]) -> tuple[str, dict[str, str]]:
    """Apply every table to an assembled pass (see the module doc): the new text, line for line and column for
    column the same, and the renamed identifiers ({driver's spelling: user's spelling}). `blank` blanks comments
    (keeping offsets); it is called only when the text holds something a table may change (the reload path)."""
    if ".length()" not in text and not any(word in text for word in RESERVED):   # the common case, fast
        return text, {}
    blanked = blank(text)
    for difference in CONSTANT_EXPRESSIONS:
        rewritten = difference.rewrite(text, blanked)
        if rewritten != text:
            blanked = difference.rewrite(blanked, blanked)  # keep the offsets of both texts equal
            text = rewritten
    return rename_reserved(text, blanked)
