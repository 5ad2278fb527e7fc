"""Driver compile/link logs -> structured diagnostics at (file, line, column) of the user's own text.

Log formats understood (one message per line):

    Mesa          0:12(5): error: `foo' undeclared
    Mesa (glcpp)  2:300005(1): preprocessor error: Illegal non-directive after #
    NVIDIA        0(12) : error C1008: undefined variable "foo"
    ANGLE / AMD   ERROR: 0:12: 'foo' : undeclared identifier      (also WARNING:)

A line in any other format is kept as a raw diagnostic (no location), never dropped. Mesa's compiler counts
columns in the preprocessed line (source_column undoes that); its preprocessor counts them in the line as written.
NVIDIA and ANGLE print no column: where the message names the offending token, the column is where that token is
in the line (token_column), and a message about a directive line points at its `#`, so a located error reads the
same on every driver. Only the reported line number is used for mapping; the source-string number is ignored
because Mesa prints 0 for semantic errors whatever `#line` said (see assembly.py for the numbering scheme that
makes this safe). Where the number alone misleads (the user's own `#line`, an unterminated comment or
conditional, code that ends inside a declaration), log_places.py finds the place in the user's lines.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

# Diagnostic is defined in errors.py (the errors carry it) and re-exported here, where diagnostics are made.
from shadertoy_local.errors import Diagnostic
from shadertoy_local.source import log_places

if TYPE_CHECKING:
    from shadertoy_local.source.assembly import LineMap, Location

_MESA = re.compile(r"^\s*(?P<string>\d+):(?P<line>\d+)\((?P<col>\d+)\):\s*(?P<pp>preprocessor\s+)?"
                   r"(?P<sev>error|warning|info)\s*:\s*(?P<msg>.*)$", re.IGNORECASE)
# glcpp starts some of its messages with a word the line already says: "preprocessor error: Error: macro F ..."
_PP_ECHO = re.compile(r"^(?:error|warning)\s*:\s*", re.IGNORECASE)
_NVIDIA = re.compile(r"^\s*(?P<string>\d+)\((?P<line>\d+)\)\s*:\s*(?P<sev>error|warning|fatal error)\s*"
                     r"(?P<code>[A-Z]\d+)?\s*:\s*(?P<msg>.*)$", re.IGNORECASE)
_ANGLE = re.compile(r"^\s*(?P<sev>ERROR|WARNING|INFO)\s*:\s*(?P<string>\d+):(?P<line>\d+)\s*:\s*(?P<msg>.*)$",
                    re.IGNORECASE)

# moderngl wraps the driver log in a banner; these lines are moderngl's, not the driver's.
_BANNER = re.compile(r"^(GLSL Compiler failed|GLSL Linker failed|vertex_shader|fragment_shader|"
                     r"geometry_shader|=+)\s*$")


@dataclass(frozen=True)
class RawDiagnostic:
    """A parsed log line before mapping: the driver's own numbers.

    `collapsed_column`: the column counts in the preprocessed line (Mesa), not in the source line.
    """

    severity: str
    message: str
    source_string: int | None
    line: int | None
    column: int | None
    text: str
    collapsed_column: bool = False


def source_column(lines: list[str], column: int, in_comment: bool = False) -> tuple[int, int]:
    """Map a Mesa column back to (line offset, 1-based column) in the source.

    Mesa counts columns in glcpp's output, where each run of whitespace and comments has become one space
    (so an error in a line indented by 8 spaces reports column 2 for its first token). A comment that spans
    lines joins them: glcpp reports code after its end on the line where it began, so `lines` is that
    logical line (the reported line and the lines its open comment runs into). `in_comment` says whether the
    first line starts inside a /* */ comment. Columns after a macro expansion cannot be recovered.
    """
    text = "\n".join(lines)
    target, out, i, n = column - 1, 0, 0, len(text)
    found = None
    while i < n and found is None:
        start = i
        while i < n:  # one separator run: whitespace (newlines too) and comments
            if in_comment:
                end = text.find("*/", i)
                i, in_comment = (n, True) if end < 0 else (end + 2, False)
            elif text[i] in " \t\r\f\v\n":
                i += 1
            elif text.startswith("//", i):
                end = text.find("\n", i)
                i = n if end < 0 else end
            elif text.startswith("/*", i):
                i, in_comment = i + 2, True
            else:
                break
        if i > start:
            if out == target:
                found = start
                break
            out += 1
        if i < n:
            if out == target:
                found = i
            out, i = out + 1, i + 1
    if found is None:  # beyond the text: keep the driver's column (no caret is drawn past the line)
        return 0, column
    line_offset = text.count("\n", 0, found)
    line_start = text.rfind("\n", 0, found) + 1
    return line_offset, found - line_start + 1


def _severity(word: str) -> str:
    word = word.lower()
    return "error" if "error" in word else word


def parse_log(log: str) -> list[RawDiagnostic]:
    """Split a driver log into messages; unknown lines become location-less raw messages."""
    result: list[RawDiagnostic] = []
    for text in log.splitlines():
        if not text.strip() or _BANNER.match(text.strip()):
            continue
        m = _MESA.match(text)
        if m:
            severity = _severity(m["sev"])
            prev = result[-1] if result else None
            if prev and prev.message.endswith(":") and (prev.line, prev.column) == (int(m["line"]), int(m["col"])):
                severity = "note"  # Mesa repeats the location for each line of a list ("candidates are:")
            preprocessor = m["pp"] is not None   # glcpp counts columns in the line as written
            message = _PP_ECHO.sub("", m["msg"].strip()) if preprocessor else m["msg"].strip()
            result.append(RawDiagnostic(severity, message, int(m["string"]), int(m["line"]), int(m["col"]), text,
                                        collapsed_column=not preprocessor))
            continue
        m = _NVIDIA.match(text)
        if m:
            msg = m["msg"].strip()
            if m["code"]:
                msg = f"{m['code']}: {msg}"
            result.append(RawDiagnostic(_severity(m["sev"]), msg, int(m["string"]), int(m["line"]), None, text))
            continue
        m = _ANGLE.match(text)
        if m:
            result.append(RawDiagnostic(_severity(m["sev"]), m["msg"].strip(), int(m["string"]),
                                        int(m["line"]), None, text))
            continue
        result.append(RawDiagnostic("error" if "error" in text.lower() else "note", text.strip(),
                                    None, None, None, text))
    return result


def map_diagnostics(raw: list[RawDiagnostic], line_map: LineMap) -> list[Diagnostic]:
    """Translate driver line numbers to the user's files through the line map."""
    out: list[Diagnostic] = []
    for r in raw:
        where = None if r.line is None else line_map.lookup(r.line) or _through_user_line(r.line, line_map)
        if where is None:
            # No location, or a number outside our scheme: show the driver's words as they are.
            out.append(Diagnostic(r.severity, user_spelling(r.message if r.line is None else r.text.strip(),
                                                            line_map)))
            continue
        message = _INLINE_LOCATION.sub(lambda m: _inline(m, line_map), user_spelling(r.message, line_map))
        where, column, message = _place(r, message, where, line_map)
        out.append(Diagnostic(r.severity, message, where.path, where.line, column, where.text))
    return out


# Messages whose reported line is not where the fix goes, as Mesa's glcpp, NVIDIA, ANGLE and glslang word them
# (tests/logs, tests/test_preprocessor_errors.py).
_UNTERMINATED_COMMENT = re.compile(r"unterminated comment|EOF inside comment|end of file found in comment",
                                   re.IGNORECASE)
_UNTERMINATED_CONDITIONAL = re.compile(r"unterminated #if|unmatched #if\b|end of file found in conditional|"
                                       r"missing #endif", re.IGNORECASE)
_UNTERMINATED_CALL = re.compile(r"unexpected HASH_TOKEN|EOF in macro|unterminated macro invocation", re.IGNORECASE)
# NVIDIA reports a directive's syntax error, and an #extension it does not know, on the line after the directive
# (the error is at the directive's end): past the end of the file where the directive is a file's last line.
_NAMES_DIRECTIVE = re.compile(r"\bSyntax error in #(?P<name>\w+)|^C0202: (?P<extension>extension) \w+ not supported")


def _place(r: RawDiagnostic, message: str, where: Location,
           line_map: LineMap) -> tuple[Location, int | None, str]:
    """The line and column of the user's text a message belongs to, from the line it was reported at, and the
    message (reworded where the driver's words name a symptom, not the cause)."""
    lines = line_map.file_lines(where.path)
    # What is left open is reported where the text ends, which may be another file (the host's main() last): the
    # reported file first, then the user's files, the first comment (it swallows the rest) or the last #if.
    others = [p for p in line_map.paths if p not in (where.path, line_map.host_main_path)]
    if _UNTERMINATED_COMMENT.search(message):
        for path in [where.path, *others]:
            if found := log_places.open_comment(line_map.file_lines(path)):
                return _line(line_map, path, found[0]), found[1], message
    if _UNTERMINATED_CONDITIONAL.search(message):
        # Where conditionals nest, Mesa names the innermost open one and NVIDIA the outermost: the innermost (the
        # one the next #endif closes) of the reported file, so both read the same.
        if log_places.is_conditional(where.text):
            innermost = log_places.open_conditional(lines) or where.line
            place = _line(line_map, where.path, innermost)
            return place, place.text.find("#") + 1, message
        for path in [where.path, *reversed(others)]:
            if number := log_places.open_conditional(line_map.file_lines(path)):
                place = _line(line_map, path, number)
                return place, place.text.find("#") + 1, message
    if _UNTERMINATED_CALL.search(message):
        macros = log_places.function_macros([line_map.file_lines(path) for path in line_map.paths])
        if found := log_places.open_macro_call(lines[:where.line], macros):
            place = _line(line_map, where.path, found[0])
            name = re.match(r"\w+", place.text[found[1] - 1:])
            return place, found[1], f"unterminated call of macro {name[0] if name else ''}: its ')' is missing " \
                                    f"({message})"
    named = _NAMES_DIRECTIVE.search(message)
    directive = (named["name"] or named["extension"]) if named else None
    if directive and 1 < where.line <= len(lines) + 1 and not _is_directive(where.text, directive):
        above = _line(line_map, where.path, where.line - 1)
        if _is_directive(above.text, directive):
            where = above
    if where.line > len(lines) and (end := log_places.end_of_file(lines)):
        # counted on past the file's end (the assembly's next #line swallowed or skipped): its last line of code
        return _line(line_map, where.path, end[0]), end[1], f"{message} (reported past the end of the file)"
    column = r.column
    if column is not None and r.collapsed_column:
        offset, column = source_column(line_map.logical_line(where), column, where.in_comment)
        if offset:
            where = _line(line_map, where.path, where.line + offset)
    elif column is None:   # NVIDIA and ANGLE give lines only: find the token the message names
        column = token_column(message, where.text)
        if column is None and where.text.lstrip().startswith("#"):
            column = where.text.find("#") + 1   # a directive's line: its `#`, where Mesa puts these messages
    return where, column, message


def _is_directive(text: str, name: str) -> bool:
    return re.match(rf"\s*#\s*{name}\b", text) is not None


def _line(line_map: LineMap, path: str, line: int) -> Location:
    """Line `line` of the file `path` as the line map knows it."""
    found = line_map.lookup(line_map.first_line(path) + line - 1)
    assert found is not None, (path, line)  # path is a file of the map, and its block holds every line number
    return found


def _through_user_line(reported: int, line_map: LineMap) -> Location | None:
    files = [(path, line_map.file_lines(path)) for path in line_map.paths]
    return log_places.through_user_line(reported, files, lambda path, line: _line(line_map, path, line))


# Messages of drivers without columns that name the offending token, and where (the group "token"): NVIDIA's and
# ANGLE's, as their logs print them (tests/logs). A message of another kind gets no column: a guess could point
# at the wrong place.
_NAMED_TOKEN = (
    re.compile(r'\bat token "(?P<token>[^"]+)"'),                                     # NVIDIA syntax errors
    re.compile(r'\bundefined variable "(?P<token>[^"]+)"'),                           # NVIDIA C1503
    re.compile(r'\b(?:undefined|undeclared) (?:function|identifier) "(?P<token>[^"(]+)'),
    re.compile(r'\boverloaded function "(?P<token>[^"(]+)'),                          # NVIDIA C1115
    re.compile(r'\bdeclaration of "(?P<token>[^"]+)" conflicts'),                    # NVIDIA C1038
    re.compile(r"\barguments to macro (?P<token>\w+)"),                               # NVIDIA C0107, C0108
    re.compile(r"\bUnknown pre-processor directive (?P<token>#\w+)"),                 # NVIDIA C0104: its `#`
    re.compile(r"^C7101: Macro (?P<token>\w+) redefined"),                             # NVIDIA
    re.compile(r"\bmacros prefixed with '(?P<prefix>\w+)' are reserved"),              # NVIDIA C0118
    re.compile(r"^'(?P<token>[^']+)' : (?:undeclared identifier|syntax error|no matching overloaded function|"
               r"macro redefined|predefined macro redefined|macro name is reserved|Not enough arguments for macro|"
               r"Too many arguments for macro|unterminated macro invocation)"),   # ANGLE, its preprocessor's too
)
_IDENTIFIER = re.compile(r"[A-Za-z_]\w*")


def token_column(message: str, line: str | None) -> int | None:
    """The 1-based column of the token `message` names in the source `line`, where it names one and the line
    holds it outside a `//` comment (its first occurrence, as Mesa points at a name's first use); else None."""
    if not line:
        return None
    for pattern in _NAMED_TOKEN:
        m = pattern.search(message)
        if m is None:
            continue
        code = line.split("//", 1)[0]
        if "prefix" in m.groupdict():   # a name that starts so
            found = re.search(rf"\b{re.escape(m['prefix'])}\w*", code)
            return found.start() + 1 if found else None
        token = m["token"].strip()
        if not _IDENTIFIER.fullmatch(token):   # punctuation: its first occurrence
            index = code.find(token)
            return index + 1 if index >= 0 else None
        found = (re.search(rf"(?<![\w.]){re.escape(token)}(?!\w)", code)   # the name, not a member of another
                 or re.search(rf"\b{re.escape(token)}\b", code))            # or a member / swizzle (v.foo)
        return found.start() + 1 if found else None
    return None


def user_spelling(message: str, line_map: LineMap) -> str:
    """`message` with each identifier the assembly renamed for a driver (portability.py) spelled as the user wrote
    it; the new spellings are used nowhere else in the pass, so every match is one of them."""
    for new, old in line_map.renamed.items():
        message = re.sub(rf"\b{re.escape(new)}\b", old, message)
    return message


# NVIDIA refers to other places inside its messages: 'already defined at 2(300001)'.
_INLINE_LOCATION = re.compile(r"\b\d+\((\d+)\)")


def _inline(m: re.Match[str], line_map: LineMap) -> str:
    where = line_map.lookup(int(m[1]))
    return f"{where.path}:{where.line}" if where else m[0]


def explain_host_errors(diags: list[Diagnostic], line_map: LineMap, main_path: str,
                        entry_point: str = "void mainImage(out vec4 fragColor, in vec2 fragCoord)",
                        pass_kind: str = "image") -> list[Diagnostic]:
    """Replace errors inside the host's generated main() with one plain message about the entry point."""
    host = line_map.host_main_path
    in_host = [d for d in diags if d.path == host]
    if not in_host:
        return diags
    others = [d for d in diags if d.path != host]
    text = " ".join(d.message for d in in_host).lower()
    # The host's main() follows the user's code: a syntax error there, after a file left open, is that file
    # ending too soon (the pass's own, whose end the compiler reached, else the first include left open).
    files = [p for p in line_map.paths if p != host and log_places.left_open(line_map.file_lines(p))]
    if "syntax error" in text and files:
        path = main_path if main_path in files else files[0]
        end = log_places.end_of_file(line_map.file_lines(path))
        first = next(d for d in in_host if "syntax error" in d.message.lower())
        if end is not None:
            source = line_map.file_lines(path)[end[0] - 1]
            return others + [Diagnostic("error", f"the file ends inside a declaration or a function: a '}}' or ';' "
                                        f"is missing before its end ({first.message})", path, *end, source)]
    # Mesa: "function `main' redefinition"; NVIDIA: 'function "main" is already defined at ...'
    if re.search(r"\bmain\b", text) and re.search(r"redefin|redeclar|already defined|multiple", text):
        msg = (f"this file defines main(): a Shadertoy pass defines {entry_point} instead "
               "(the host supplies main)")
    else:
        msg = (f"no function {entry_point} found: a Shadertoy {pass_kind} pass must define it "
               "(check its name and parameter types)")
    return others + [Diagnostic("error", msg, main_path)]


# tomllib puts the place of a syntax error only at the end of its text: "Invalid value (at line 57, column 1)".
_TOML_WHERE = re.compile(r"\s*\(at (?:line (\d+), column (\d+)|end of document)\)$")


def toml_syntax_diagnostic(path: str, text: str, error: Exception) -> Diagnostic:
    """A TOML decode error as a Diagnostic at its line and column, with the message `not valid TOML: ...`."""
    message = str(error)
    m = _TOML_WHERE.search(message)
    lines = text.splitlines()
    line: int | None = None
    column: int | None = None
    if m:
        message = message[: m.start()]
        if m[1]:
            line, column = int(m[1]), int(m[2])
        else:  # at the end of the document: just past its last character
            line = len(lines) or 1
            column = len(lines[-1]) + 1 if lines else 1
    source = lines[line - 1] if line is not None and 1 <= line <= len(lines) else None
    return Diagnostic("error", f"not valid TOML: {message}", path, line, column, source)
