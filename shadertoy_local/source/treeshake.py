"""Tree-shaking GLSL text: keep only the top-level items reachable from the entry points. Pure text, no GL.

Used by the export to shadertoy.com: a pass with the library's includes expanded holds ~94 KB of functions, of which
a scene calls a few. The text's top level is split into items, each with the names it defines and the identifiers
it uses:
- function definitions and prototypes (a name keeps all its overloads and prototypes);
- declarations: const, uniform, in/out, plain globals (several names in one), structs with or without a trailing
  variable, interface blocks; precision statements and nameless items are always kept;
- preprocessor lines, one item each (continuation lines included). `#define` is an item that defines its name;
  its body's identifiers count as uses when it is kept. Every other directive is kept, and the identifiers of
  `#if`/`#ifdef`/`#ifndef`/`#elif`/`#undef` lines count as uses, so include guards and options tested in an `#if`
  stay. `#if 0` up to its `#else`/`#elif`/`#endif` is opaque text: kept as it is, never parsed.
- a call of a function-like macro at the top level (`OP(name)`, which may define anything) is kept, with its uses.

What goes, besides the unreachable items: a conditional group left with nothing inside (`#ifdef X` .. `#endif`),
and `#ifndef N` / `#define N ...` / `#endif` where nothing else kept uses N (an unused option's default, or the
include guard of a file none of whose items are used). A `#define` whose name nothing kept uses goes too; this
never hits a guard or an option tested in an `#if`, since those lines use the name.

Kept items keep their text byte for byte, comments included; an item's leading comments go with it. Runs of blank
lines left by removals collapse to one. When the text cannot be parsed (unbalanced brackets, a directive inside a
declaration, a statement without its end), it comes back unchanged with a note saying why: never broken GLSL.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

from shadertoy_local.errors import UsageError
from shadertoy_local.source.assembly import blank_comments_and_blocks

# The host's main() reads these macros (source/assembly.py): keep them whatever the roots.
HOST_ROOTS = ("SHADERTOY_ENTRY",)

_IDENT = re.compile(r"[A-Za-z_]\w*")
_NUMBER = re.compile(r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\w*")
_TWO_CHAR = {"==", "!=", "<=", ">=", "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=", "&&", "||", "^^", "++", "--",
             "<<", ">>"}
_DIRECTIVE = re.compile(r"#\s*(\w*)")
_DEFINE = re.compile(r"#\s*define\s+([A-Za-z_]\w*)(\([^)]*\))?")
_IF_ZERO = re.compile(r"#\s*if\s+0\s*$")
_OPENERS = ("if", "ifdef", "ifndef")
_USES = ("if", "ifdef", "ifndef", "elif", "undef")
# Words of the language that are never a reference to something a text defines (left out of `references`).
_KEYWORDS = frozenset("""
attribute const uniform varying layout centroid flat smooth break continue do for while switch case default if else
in out inout float int uint void bool true false invariant discard return struct precision highp mediump lowp
mat2 mat3 mat4 mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 vec2 vec3 vec4 ivec2 ivec3 ivec4
uvec2 uvec3 uvec4 bvec2 bvec3 bvec4 sampler2D sampler3D samplerCube sampler2DShadow samplerCubeShadow
sampler2DArray sampler2DArrayShadow isampler2D isampler3D isamplerCube isampler2DArray usampler2D usampler3D
usamplerCube usampler2DArray defined
""".split())


@dataclass(frozen=True)
class ShakeResult:
    """What shake() returns.

    text: the shaken text (the input unchanged when `note` is set).
    removed: the names of the removed items, in file order (a name once).
    note: why nothing was removed because the text could not be parsed, else None.
    references: the identifiers the kept text uses but does not define (builtins included): the roots for shaking
        the text it relies on, e.g. Common.
    """

    text: str
    removed: tuple[str, ...] = ()
    note: str | None = None
    references: frozenset[str] = field(default_factory=frozenset)


class _Unparsable(Exception):
    """The text's top level is not what this parser understands; the message says where."""


@dataclass
class _Token:
    kind: str  # "id", "num", "punct", "dir"
    text: str
    start: int
    end: int
    after_dot: bool = False


@dataclass
class _Item:
    kind: str  # "function", "declaration", "define", "directive", "always"
    start: int  # first character of its first token
    end: int  # after its last token
    names: set[str] = field(default_factory=set)
    uses: set[str] = field(default_factory=set)
    directive: str = ""  # the directive's word: "ifndef", "define", ...
    macro_body_empty: bool = False


def _in_block(pos: int, blocks: list[tuple[int, int]]) -> bool:
    return any(s <= pos < e for s, e in blocks)


def _tokens(blanked: str, blocks: list[tuple[int, int]]) -> list[_Token]:
    """The tokens of the comment-blanked text; a preprocessor line (with its continuations) is one token."""
    out: list[_Token] = []
    i, n, line_start = 0, len(blanked), True
    while i < n:
        c = blanked[i]
        if c == "\n":
            line_start, i = True, i + 1
            continue
        if c.isspace():
            i += 1
            continue
        if c == "#" and line_start:
            end = i
            while True:
                end = blanked.find("\n", end)
                if end < 0:
                    end = n
                    break
                if _in_block(end, blocks) or blanked[max(i, end - 2):end].rstrip("\r").endswith("\\"):
                    end += 1
                    continue
                break
            out.append(_Token("dir", blanked[i:end], i, end))
            i = end
            continue
        line_start = False
        m = _IDENT.match(blanked, i) or _NUMBER.match(blanked, i)
        if m is not None:
            kind = "id" if m.re is _IDENT else "num"
            after_dot = bool(out) and out[-1].text == "."
            out.append(_Token(kind, m.group(), i, m.end(), after_dot))
            i = m.end()
            continue
        two = blanked[i:i + 2]
        width = 2 if two in _TWO_CHAR else 1
        out.append(_Token("punct", blanked[i:i + width], i, i + width))
        i += width
    return out


def _uses(tokens: Iterable[_Token]) -> set[str]:
    """Identifiers used by these tokens (not field names or swizzles after a dot), directives' included."""
    found: set[str] = set()
    for t in tokens:
        if t.kind == "id" and not t.after_dot:
            found.add(t.text)
        elif t.kind == "dir":
            found |= _directive_uses(t.text, inner=True)
    return found


def _directive_uses(line: str, *, inner: bool = False) -> set[str]:
    """Identifiers a directive line uses: a define's body, a conditional's or #undef's names."""
    word = _DIRECTIVE.match(line)
    kind = word.group(1) if word else ""
    if kind == "define":
        m = _DEFINE.match(line)
        if m is None:
            return set()
        params = set(_IDENT.findall(m.group(2) or ""))
        body = line[m.end():]
        names = {x for x in _idents_not_after_dot(body) if x not in params}
        return names | ({m.group(1)} if inner else set())
    if kind in _USES:
        return set(_IDENT.findall(line[word.end():] if word else line))
    return set()


def _idents_not_after_dot(text: str) -> set[str]:
    return {m.group() for m in _IDENT.finditer(text)
            if not text[:m.start()].rstrip().endswith(".") and not _is_number_tail(text, m.start())}


def _is_number_tail(text: str, pos: int) -> bool:
    """Whether the identifier at pos is the tail of a number (1e5, 2.0f)."""
    return pos > 0 and (text[pos - 1].isdigit() or text[pos - 1] == ".")


def _parse(text: str) -> list[_Item]:
    """The top-level items of `text`, in order; _Unparsable when its structure is not understood."""
    blanked, blocks = blank_comments_and_blocks(text)
    toks = _tokens(blanked, blocks)
    fmacros = {m.group(1) for t in toks if t.kind == "dir" and (m := _DEFINE.match(t.text)) and m.group(2)}
    items: list[_Item] = []
    k = 0
    while k < len(toks):
        t = toks[k]
        if t.kind == "dir":
            k = _directive_item(toks, k, items)
        else:
            k = _statement_item(toks, k, items, fmacros, text)
    return items


def _directive_item(toks: list[_Token], k: int, items: list[_Item]) -> int:
    t = toks[k]
    word = _DIRECTIVE.match(t.text)
    kind = word.group(1) if word else ""
    end_k = k + 1
    if _IF_ZERO.match(t.text.rstrip()):
        depth = 0  # swallow the dead text up to the matching #else/#elif/#endif, unparsed
        while end_k < len(toks):
            d = toks[end_k]
            if d.kind == "dir":
                w = _DIRECTIVE.match(d.text)
                dk = w.group(1) if w else ""
                if dk in _OPENERS:
                    depth += 1
                elif dk in ("else", "elif", "endif"):
                    if depth == 0:
                        break
                    if dk == "endif":
                        depth -= 1
            end_k += 1
        items.append(_Item("directive", t.start, toks[end_k - 1].end, directive="if"))
        return end_k
    if kind == "define":
        m = _DEFINE.match(t.text)
        if m is None:
            raise _Unparsable(f"a #define without a name: {t.text.strip()!r}")
        items.append(_Item("define", t.start, t.end, names={m.group(1)}, uses=_directive_uses(t.text),
                           directive=kind, macro_body_empty=not t.text[m.end():].strip()))
    else:
        items.append(_Item("directive", t.start, t.end, uses=_directive_uses(t.text), directive=kind))
    return end_k


def _statement_item(toks: list[_Token], k: int, items: list[_Item], fmacros: set[str], text: str) -> int:
    """Parse one top-level statement from toks[k]; returns the index after it."""
    start = k
    first = toks[k]
    if first.kind == "id" and first.text in fmacros and k + 1 < len(toks) and toks[k + 1].text == "(":
        k = _skip_group(toks, k + 1, text)
        if k < len(toks) and toks[k].text == ";":
            k += 1
        body = toks[start:k]
        items.append(_Item("always", first.start, body[-1].end, uses=_uses(body)))
        return k
    depth, brace_open_after_paren = 0, False
    while k < len(toks):
        t = toks[k]
        if t.kind == "dir" and depth == 0:
            raise _Unparsable(f"a preprocessor line inside a declaration at {_where(text, t.start)}: "
                              f"{t.text.strip()!r}")
        if t.text in "([{" and t.kind == "punct":
            if t.text == "{" and depth == 0:
                brace_open_after_paren = k > start and toks[k - 1].text == ")"
            depth += 1
        elif t.text in ")]}" and t.kind == "punct":
            depth -= 1
            if depth < 0:
                raise _Unparsable(f"an unmatched {t.text!r} at {_where(text, t.start)}")
            if t.text == "}" and depth == 0 and brace_open_after_paren:
                k += 1
                break
        elif t.text == ";" and depth == 0:
            k += 1
            break
        k += 1
    else:
        raise _Unparsable(f"a statement without its end (';' or '}}') from {_where(text, first.start)}")
    items.append(_classify(toks[start:k], text))
    return k


def _skip_group(toks: list[_Token], k: int, text: str) -> int:
    """The index after the bracket group opening at toks[k]."""
    depth = 0
    for j in range(k, len(toks)):
        if toks[j].kind != "punct":
            continue
        if toks[j].text in "([{":
            depth += 1
        elif toks[j].text in ")]}":
            depth -= 1
            if depth == 0:
                return j + 1
    raise _Unparsable(f"an unclosed {toks[k].text!r} at {_where(text, toks[k].start)}")


def _where(text: str, pos: int) -> str:
    return f"line {text.count(chr(10), 0, pos) + 1}"


def _classify(body: list[_Token], text: str) -> _Item:
    """A statement's kind and the names it defines."""
    item = _Item("declaration", body[0].start, body[-1].end, uses=_uses(body))
    inner_defines = {m.group(1) for t in body if t.kind == "dir" and (m := _DEFINE.match(t.text))}
    if body[0].text == "precision" or [t.text for t in body] == [";"]:
        item.kind = "always"
        return item
    depth, paren, brace, eq = 0, None, None, None
    for j, t in enumerate(body):
        if t.kind == "punct" and t.text in "([{":
            if depth == 0:
                if t.text == "(" and paren is None and not (j > 0 and body[j - 1].text == "layout"):
                    paren = j
                if t.text == "{" and brace is None:
                    brace = j
            depth += 1
        elif t.kind == "punct" and t.text in ")]}":
            depth -= 1
        elif t.text == "=" and depth == 0 and eq is None:
            eq = j
    if brace is not None and (paren is None or brace < paren):
        before = [t for t in body[:brace] if t.kind == "id"]  # struct NAME {  /  uniform BLOCK {
        if len(before) >= 2:
            item.names.add(before[-1].text)
        close = _matching(body, brace)
        if body[-1].text != ";" or any(t.text == "{" for t in body[close + 1:]):
            raise _Unparsable(f"a struct or block without its ';' at {_where(text, body[0].start)}")
        item.names |= _declarators(body[close + 1:], first_is_type=False)
    elif paren is not None and (eq is None or paren < eq) and paren >= 2 and body[paren - 1].kind == "id":
        item.kind = "function"
        item.names.add(body[paren - 1].text)
        close = _matching(body, paren)
        if close + 1 >= len(body) or body[close + 1].text not in "{;" or (
                body[close + 1].text == "{" and _matching(body, close + 1) != len(body) - 1):
            raise _Unparsable(f"a function {body[paren - 1].text!r} not followed by its body or ';' "
                              f"at {_where(text, body[0].start)}")
        # a parameter hides any global of its name in the body: not a use (the list's types still are)
        params = body[paren + 1:close]
        names = _declarators(params, first_is_type=True, every_segment_typed=True)
        item.uses -= names
        item.uses |= _uses(t for t in params if t.text not in names)
    else:
        if body[-1].text != ";":
            raise _Unparsable(f"a declaration without its ';' at {_where(text, body[0].start)}")
        item.names |= _declarators(body, first_is_type=True)
    item.names |= inner_defines
    if not item.names:
        item.kind = "always"
    return item


def _matching(body: list[_Token], k: int) -> int:
    depth = 0
    for j in range(k, len(body)):
        if body[j].kind == "punct" and body[j].text in "([{":
            depth += 1
        elif body[j].kind == "punct" and body[j].text in ")]}":
            depth -= 1
            if depth == 0:
                return j
    return len(body) - 1


def _declarators(body: list[_Token], *, first_is_type: bool, every_segment_typed: bool = False) -> set[str]:
    """The names declared by `type a[2] = ..., b, c = ...;` (first_is_type) or `} a, b;` (after a struct); with
    every_segment_typed, a parameter list's `in T a, out U b`."""
    segments: list[list[_Token]] = [[]]
    depth = 0
    for t in body:
        if t.kind == "punct" and t.text in "([{":
            depth += 1
        elif t.kind == "punct" and t.text in ")]}":
            depth -= 1
        if depth == 0 and t.text == ",":
            segments.append([])
        elif depth == 0 and t.text == ";":
            continue
        else:
            segments[-1].append(t)
    names: set[str] = set()
    for n, seg in enumerate(segments):
        head, depth = [], 0
        for t in seg:
            if depth == 0 and t.text == "=":
                break
            if t.kind == "punct" and t.text in "([{":
                depth += 1
            elif t.kind == "punct" and t.text in ")]}":
                depth -= 1
            elif depth == 0 and t.kind == "id":
                head.append(t.text)
        if head:
            typed = (n == 0 and first_is_type) or every_segment_typed
            if not typed or len(head) >= 2:  # `void` alone, or an unnamed parameter, declares nothing
                names.add(head[-1] if typed else head[0])
    return names


def _reachable(items: list[_Item], alive: list[bool], roots: set[str], provided: set[str]) -> list[bool]:
    """Which of the alive items the roots and the always-kept items reach."""
    by_name: dict[str, list[int]] = {}
    for i, it in enumerate(items):
        if alive[i]:
            for name in it.names:
                by_name.setdefault(name, []).append(i)
    kept = [alive[i] and items[i].kind in ("directive", "always") for i in range(len(items))]
    todo = [u for i, it in enumerate(items) if kept[i] for u in it.uses] + list(roots)
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen or name in provided:
            continue
        seen.add(name)
        for i in by_name.get(name, ()):
            if not kept[i]:
                kept[i] = True
                todo.extend(items[i].uses)
    return kept


def _empty_groups(items: list[_Item], kept: list[bool], roots: set[str]) -> set[int]:
    """Kept directives that do nothing once the rest is gone: empty conditional groups, and `#ifndef N` /
    `#define N ...` / `#endif` triples where nothing else kept uses N."""
    order = [i for i in range(len(items)) if kept[i]]
    dead: set[int] = set()
    for pos, i in enumerate(order):
        it = items[i]
        if it.kind != "directive" or it.directive not in _OPENERS:
            continue
        j = pos + 1  # an empty group: the opener, any #elif/#else, then #endif
        while j < len(order) and items[order[j]].directive in ("elif", "else") and items[order[j]].kind == "directive":
            j += 1
        if j < len(order) and items[order[j]].directive == "endif":
            dead.update(order[pos:j + 1])
            continue
        if it.directive != "ifndef" or pos + 2 >= len(order):
            continue
        d, e = items[order[pos + 1]], items[order[pos + 2]]
        guard = it.uses
        if d.kind == "define" and e.directive == "endif" and len(guard) == 1 and d.names == guard:
            name = next(iter(guard))
            others = [items[x] for x in order if x not in (i, order[pos + 1], order[pos + 2])]
            if name not in roots and not any(name in o.uses for o in others):
                dead.update((i, order[pos + 1], order[pos + 2]))
    return dead


def _check_conditionals(items: list[_Item]) -> None:
    depth = 0
    for it in items:
        if it.directive in _OPENERS:
            depth += 1
        elif it.directive == "endif":
            depth -= 1
        elif it.directive in ("else", "elif") and depth == 0:
            raise _Unparsable(f"#{it.directive} without #if")
        if depth < 0:
            raise _Unparsable("#endif without #if")
    if depth:
        raise _Unparsable(f"{depth} #if without #endif")


def _line_end(blanked: str, blocks: list[tuple[int, int]], pos: int) -> int:
    """Where the item ending at pos takes its text to: past the end of its line when only blanks (or comments)
    follow it there, else pos itself."""
    i = pos
    while True:
        nl = blanked.find("\n", i)
        end = len(blanked) if nl < 0 else nl
        if blanked[pos:end].strip():
            return pos
        if nl < 0:
            return len(blanked)
        if not _in_block(nl, blocks):
            return nl + 1
        i = nl + 1


_LEADING_BLANKS = re.compile(r"\A(?:[ \t\r]*\n)+")


def _join(text: str, items: list[_Item], kept: list[bool]) -> str:
    """The kept items' text, each with its leading comments; blank-line runs at removals collapsed to one."""
    blanked, blocks = blank_comments_and_blocks(text)
    out: list[str] = []
    prev, removed_before = 0, False
    for it, keep in zip(items, kept, strict=True):
        end = _line_end(blanked, blocks, it.end)
        piece = text[prev:end]
        prev = end
        if not keep:
            removed_before = True
            continue
        out.append(_after_removal(out, piece) if removed_before else piece)
        removed_before = False
    tail = text[prev:]
    out.append(_after_removal(out, tail) if removed_before else tail)
    return "".join(out)


def _after_removal(out: list[str], piece: str) -> str:
    stripped = _LEADING_BLANKS.sub("", piece)
    if stripped == piece or not out:
        return stripped
    before = "".join(out[-2:])
    return stripped if before.endswith("\n\n") else "\n" + stripped


def shake(text: str, roots: Iterable[str], *, keep_defined: Iterable[str] = ()) -> str:
    """GLSL `text` with only the top-level items reachable from `roots`; unchanged when it cannot be parsed
    (shake_report says why).

    Args:
        text: GLSL ES 3.00 source, includes already expanded (source.assembly.expand_includes).
        roots: the entry points, e.g. ("mainImage",), or a multipass export's several.
        keep_defined: names defined elsewhere (e.g. in Common when shaking a pass): uses of them are not followed
            here, so this text's own definitions of them go unless something else keeps them.

    Example:
        >>> shake("float a() { return 1.0; }\\nfloat b() { return 2.0; }\\n", ["b"])
        'float b() { return 2.0; }\\n'
    """
    return shake_report(text, roots, keep_defined=keep_defined).text


def shake_report(text: str, roots: Iterable[str], *, keep_defined: Iterable[str] = ()) -> ShakeResult:
    """shake() with what it did: the text, the removed names, the note when it left the text alone, and the
    names the kept text uses from elsewhere."""
    if not isinstance(text, str):
        raise UsageError(f"shake: text must be a str of GLSL, got {type(text).__name__}")
    if isinstance(roots, str):
        raise UsageError(f"shake: roots must be a list of names, e.g. [{roots!r}], not a str")
    root_set, provided = set(roots) | set(HOST_ROOTS), set(keep_defined)
    try:
        items = _parse(text)
        _check_conditionals(items)
    except _Unparsable as exc:
        return ShakeResult(text, (), f"left unshaken: {exc}", frozenset())
    alive = [True] * len(items)
    while True:
        kept = _reachable(items, alive, root_set, provided)
        dead = _empty_groups(items, kept, root_set)
        if not dead:
            break
        for i in dead:
            alive[i] = False
    removed: list[str] = []
    for it, keep in zip(items, kept, strict=True):
        for name in sorted(it.names):
            if not keep and name not in removed:
                removed.append(name)
    defined = {n for it, keep in zip(items, kept, strict=True) if keep for n in it.names}
    used = {u for it, keep in zip(items, kept, strict=True) if keep for u in it.uses}
    return ShakeResult(_join(text, items, kept), tuple(removed), None, frozenset(used - defined - _KEYWORDS))


def identifiers(text: str) -> list[tuple[str, int]]:
    """Every identifier of `text` outside comments, with its offset, in order: in code and in preprocessor lines
    alike (a macro's body counts), the tails of numbers (`1e5`) left out. A stage check that must not be fooled
    by comments, and a rename that must reach macro bodies, both read the text through this."""
    blanked, blocks = blank_comments_and_blocks(text)
    found: list[tuple[str, int]] = []
    for t in _tokens(blanked, blocks):
        if t.kind == "id":
            found.append((t.text, t.start))
        elif t.kind == "dir":
            found += [(m.group(), t.start + m.start()) for m in _IDENT.finditer(t.text)
                      if not _is_number_tail(t.text, m.start())]
    return found


def defined_names(text: str) -> frozenset[str]:
    """The names `text` defines at its top level (functions, globals, structs, macros); empty when it cannot be
    parsed, so a caller passing them as keep_defined drops nothing."""
    try:
        items = _parse(text)
    except _Unparsable:
        return frozenset()
    return frozenset(n for it in items for n in it.names)
