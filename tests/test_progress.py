"""Progress bars of long work (shadertoy_local/progress.py): drawn by tqdm on a real pseudo-terminal for the history
frames of `render --frame N`, `record` and `bench`, with count, rate and time left; never on a pipe or beside
--events; cleared before the line that ends the command. Each long run is stopped with Ctrl-C once its bar shows,
so no test waits for a fixed time."""

from __future__ import annotations

import io
import os
import re
import select
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

from shadertoy_local.progress import SHOW_AFTER_S, Bar

pty = pytest.importorskip("pty", reason="the bars are drawn on a POSIX pseudo-terminal")
fcntl = pytest.importorskip("fcntl")
termios = pytest.importorskip("termios")

# A program with a buffer: frame N depends on every frame before it, so `render --frame N` draws them all.
FEEDBACK = "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0) + vec4(1.0 / 255.0); }\n"
SHOW = "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0); }\n"
MANIFEST = """
[buffer.A]
file = "a.glsl"
channel0 = { buffer = "A" }

[image]
file = "show.glsl"
channel0 = { buffer = "A" }
"""
PLAIN = "void mainImage(out vec4 c, in vec2 p) { c = vec4(p / iResolution.xy, 0.5 + 0.5 * sin(iTime), 1.0); }\n"


def _bar(desc: str, total: int) -> re.Pattern[str]:
    """tqdm's line: 'desc:  0%|...| done/total [elapsed<left, rate frame/s]'."""
    return re.compile(rf"{desc}: +\d+%\|[^|]*\| \d+/{total} \[\d\d:\d\d<[\d:]+, +[\d.]+frame/s\]")


def on_terminal(argv: list[str], cwd: Path, until: re.Pattern[str] | None, *, wait: float = 120.0,
                stop_after: float | None = None) -> tuple[int, str, float, bytes]:
    """Run the CLI with stderr on a new 100-column pseudo-terminal; once `until` shows on it (or `stop_after`
    seconds have passed), send Ctrl-C (SIGINT). Returns (exit code, all the terminal got, seconds until then,
    stdout)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", *argv], cwd=cwd, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    text, started = b"", time.monotonic()

    def read(timeout: float) -> bytes | None:
        """What the terminal got within `timeout` (b"" for nothing yet); None once its other end is closed."""
        try:
            if not select.select([master], [], [], timeout)[0]:
                return b""
            return os.read(master, 65536) or None
        except OSError:            # EIO: every process holding the terminal has ended
            return None

    try:
        while proc.poll() is None:
            seen = time.monotonic() - started
            if until is not None and until.search(text.decode(errors="replace")) or seen > (stop_after or wait):
                break
            chunk = read(0.1)
            if chunk is None:
                break
            text += chunk
        seen = time.monotonic() - started
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        while (chunk := read(0.5)):
            text += chunk
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()
        os.close(master)
    return proc.returncode, text.decode(errors="replace"), seen, out


def last_line(terminal: str) -> str:
    """What stays on the terminal's last line: the text after the last carriage return of it."""
    return terminal.rstrip("\r\n").rsplit("\n", 1)[-1].rsplit("\r", 1)[-1]


@pytest.fixture
def feedback(tmp_path: Path) -> Path:
    (tmp_path / "a.glsl").write_text(FEEDBACK)
    (tmp_path / "show.glsl").write_text(SHOW)
    (tmp_path / "shadertoy.toml").write_text(MANIFEST)
    return tmp_path


def test_history_frames_of_a_far_frame_show_count_rate_and_time_left(feedback):
    """`render --frame 100000000` of a buffer program: a bar of the 100000001 frames with rate and estimate;
    Ctrl-C clears it, says one line, and writes nothing."""
    before = sorted(p.name for p in feedback.iterdir())
    code, terminal, _, _ = on_terminal(["render", "shadertoy.toml", "--frame", "100000000", "--size", "8x8",
                                        "-o", "out.png"], feedback, _bar("history", 100000001))
    assert _bar("history", 100000001).search(terminal), terminal
    assert code == 130 and last_line(terminal) == "shadertoy-local: interrupted", terminal
    assert "Traceback" not in terminal
    assert sorted(p.name for p in feedback.iterdir()) == before


def test_record_shows_a_bar_and_events_do_not(tmp_path):
    """`record` on a terminal draws the bar; with --events the same run draws none, for longer than the plain
    run took to show its bar (measured here, not assumed), and stderr keeps only the stop line."""
    (tmp_path / "s.glsl").write_text(PLAIN)
    args = ["record", "s.glsl", "--frames", "1000000", "--size", "64x36", "--lossless"]
    code, terminal, shown_after, _ = on_terminal([*args, "-o", "a.mp4"], tmp_path, _bar("record", 1000000))
    assert code == 130 and _bar("record", 1000000).search(terminal), terminal
    assert last_line(terminal).startswith("stopped: a.mp4 holds the "), terminal
    assert shown_after >= SHOW_AFTER_S
    code, terminal, _, out = on_terminal([*args, "-o", "b.mp4", "--events"], tmp_path, None,
                                         stop_after=2 * shown_after + 2)
    assert code == 130 and "frame/s" not in terminal and "|" not in terminal, terminal
    assert b'"event"' in out


def test_bench_shows_its_frames(tmp_path):
    (tmp_path / "s.glsl").write_text(PLAIN)
    code, terminal, _, _ = on_terminal(["bench", "s.glsl", "--frames", "10000000", "--warmup", "0",
                                        "--size", "8x8"], tmp_path, _bar("bench", 10000000))
    assert _bar("bench", 10000000).search(terminal) and code == 130, terminal
    assert "Traceback" not in terminal


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_bar_of_named_steps_shows_the_current_one_after_the_delay():
    """accuracy's configurations: steps begun of all, the current label beside them; nothing before the delay."""
    stream = _Terminal()
    with Bar("config", "accuracy", stream) as bar:
        bar.update(0, 4, "classic baseline")
        assert stream.getvalue() == ""                      # quick work draws nothing
        time.sleep(SHOW_AFTER_S + 0.3)
        bar.update(1, 4, "MARCH_STEPS=64")
        drawn = stream.getvalue()
    assert re.search(r"accuracy: +25%\|[^|]*\| 1/4 \[[^\]]*, MARCH_STEPS=64\]", drawn), drawn
    cleared = stream.getvalue()[len(drawn):]                # closing wipes the line for the next message
    assert cleared.strip(" \r") == "" and cleared.endswith("\r"), repr(cleared)


def test_an_interrupt_between_drawing_the_bar_and_recording_it_still_clears_the_line(monkeypatch):
    """Ctrl-C sent on seeing the first line can land after tqdm wrote it and before it noted the draw (the bar
    was left on the line on NVIDIA, where frames come every 0.3 ms): the line is cleared all the same."""
    stream = _Terminal()
    bar = Bar("frame", "history", stream)
    bar.update(1, 10 ** 8)
    drawn_at = bar._bar.start_t + SHOW_AFTER_S + 0.1
    monkeypatch.setattr(bar._bar, "_time", lambda: drawn_at)
    bar._bar.refresh()    # the line written; last_print_t is still the start, as when the interrupt comes here
    drawn = stream.getvalue()
    assert "history:" in drawn and bar._bar.last_print_t < drawn_at
    bar.close()
    cleared = stream.getvalue()[len(drawn):]
    assert cleared.strip(" \r") == "" and cleared.endswith("\r") and len(cleared) > len("history:"), repr(cleared)


def test_no_bar_where_stderr_is_not_a_terminal():
    stream = io.StringIO()
    bar = Bar("frame", "history", stream)
    assert bar.callback is None
    bar.update(1, 2)
    bar.close()
    assert stream.getvalue() == ""
