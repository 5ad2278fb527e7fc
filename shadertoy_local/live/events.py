"""What a live window tells: `--events` JSON lines on stdout for editors and tests, and human messages on stderr."""

from __future__ import annotations

import json
import sys
from typing import Any, TextIO

from shadertoy_local.source.diagnostics import Diagnostic


class EventStream:
    """Writes `{"event": name, ...}` lines when enabled; a no-op otherwise."""

    def __init__(self, enabled: bool, stream: TextIO | None = None) -> None:
        self.enabled = enabled
        self._stream = stream or sys.stdout

    def emit(self, event: str, **fields: Any) -> None:
        if not self.enabled:
            return
        try:
            self._stream.write(json.dumps({"event": event, **fields}) + "\n")
            self._stream.flush()
        except (BrokenPipeError, ValueError):  # the reader went away: stop writing, keep running
            self.enabled = False


class Messages:
    """Human messages on stderr: say() prints; say_once() prints the first occurrence of a kind in full and its
    repeats as one line with a count, so a frame loop never floods the terminal."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self._stream = stream or sys.stderr
        self._repeats: dict[str, int] = {}

    def say(self, text: str) -> None:
        print(text, file=self._stream, flush=True)

    def say_once(self, key: str, text: str) -> None:
        count = self._repeats.get(key, 0) + 1
        self._repeats[key] = count
        if count == 1:
            self.say(text)
        elif count in (2, 10, 100, 1000) or count % 10000 == 0:
            self.say(f"(the same error again, {count} times so far)")

    def clear(self) -> None:
        """Forget the repeats (after a recovery, the next error is shown in full again)."""
        self._repeats.clear()


def diagnostics_json(diagnostics: list[Diagnostic]) -> list[dict[str, Any]]:
    """Diagnostics as the error event carries them."""
    return [{"file": d.path, "line": d.line, "column": d.column, "severity": d.severity, "message": d.message}
            for d in diagnostics]
