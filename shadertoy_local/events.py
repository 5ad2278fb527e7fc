"""`--events`: machine-readable JSON lines on stdout, one object per event, for editors and tests."""

from __future__ import annotations

import json
import sys
from typing import Any, TextIO

from .diagnostics import Diagnostic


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


def diagnostics_json(diagnostics: list[Diagnostic]) -> list[dict[str, Any]]:
    """Diagnostics as the error event carries them."""
    return [{"file": d.path, "line": d.line, "column": d.column, "severity": d.severity, "message": d.message}
            for d in diagnostics]
