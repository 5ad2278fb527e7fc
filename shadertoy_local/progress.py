"""Progress of long work on a terminal: one tqdm bar (count, rate, time left) on stderr.

A bar appears only where stderr is a terminal and only once the work has run SHOW_AFTER_S (quick work draws
nothing); the commands leave it out of --events and --json runs, whose output is read by programs. tqdm is
imported when a bar is made, so `import shadertoy_local` stays cheap.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

SHOW_AFTER_S = 2.0    # work that ends sooner shows no bar
_REFRESH_S = 0.2      # the bar is redrawn at most this often

# A progress callback: (done, total, seconds since the work began); the last call has done == total.
Progress = Callable[[int, int, float], None]


def _columns(stream: Any) -> int:
    """The terminal's width; 80 where it reports none (a new pseudo-terminal says 0, and tqdm would draw
    nothing)."""
    try:
        return os.get_terminal_size(stream.fileno()).columns or 80
    except (AttributeError, OSError, ValueError):
        return 80


def _terminal(stream: Any) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


class Bar:
    """One progress bar of `unit`s, drawn by tqdm on `stream` (stderr) where that is a terminal, else nothing.

    A Progress callback itself (`bar(done, total, elapsed)`); `update(done, total, label)` puts a label beside
    the count. Use it as a context manager, so that an error's message never lands on the bar's line.

    Example:
        >>> with Bar("frame", "history") as bar:
        ...     for k in range(3):
        ...         bar(k + 1, 3, 0.0)
    """

    def __init__(self, unit: str = "frame", desc: str = "", stream: Any = None) -> None:
        self.stream = stream or sys.stderr
        self.enabled = _terminal(self.stream)
        self.unit, self.desc = unit, desc
        self._bar: Any = None

    @property
    def callback(self) -> Bar | None:
        """This bar where it draws, None where it would not (a caller then skips its bookkeeping)."""
        return self if self.enabled else None

    def __call__(self, done: int, total: int, elapsed: float = 0.0) -> None:
        self.update(done, total)

    def update(self, done: int, total: int, label: str = "") -> None:
        if not self.enabled:
            return
        if self._bar is None:
            try:
                from tqdm import tqdm
            except ImportError:   # a broken install: the work goes on without a bar
                self.enabled = False
                return
            self._bar = tqdm(total=total, unit=self.unit, desc=self.desc or None, file=self.stream,
                             delay=SHOW_AFTER_S, mininterval=_REFRESH_S, ncols=_columns(self.stream), leave=False)
        if label:
            self._bar.set_postfix_str(label, refresh=False)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        bar, self._bar = self._bar, None
        if bar is None:
            return
        # tqdm clears only a bar whose last draw it recorded; it records one after writing it. An interrupt that
        # lands in between (Ctrl-C sent on seeing the first line: a fast GPU draws frames while the line is
        # written) would leave the bar on the line, with the error message after it.
        if bar._time() >= bar.start_t + bar.delay and bar.last_print_t < bar.start_t + bar.delay:
            bar.last_print_t = bar.start_t + bar.delay
        bar.close()

    def __enter__(self) -> Bar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
