"""The watchdog: a frame that runs too long, or a signal the main thread cannot answer, ends the process cleanly.

Why a thread: a GL call blocks the main thread inside C, and Python runs signal handlers only in the main thread,
between bytecodes. So the main thread waits for the GPU only through `glraw.fence_wait` (ctypes releases the GIL
while it waits; moderngl's own calls hold it), and this thread stays free meanwhile: the C-level signal handler
writes the signal number to a socket (`signal.set_wakeup_fd`) that the thread selects on, and the frame deadline is
a plain timer in the same loop.

Fences, not waits, after each pass: the renderer calls `pass_done` right after a pass's GPU work is submitted, and
that only puts a fence (glFenceSync) behind it, named by the pass's file, pass and frame, so the CPU goes on with
the next passes and frames while the GPU works. The main thread waits where it must wait anyway: before a readback
whose pixels it needs now, before a swap, at the end of a command (`wait`; record waits for frame k's fences
before it reads frame k's pixel buffer: `mark`, `done`). A wait first looks at the last fence it needs
(glClientWaitSync, timeout 0): if that has signalled, so have all before it (GL runs commands in order), and they
are deleted at once. Otherwise it goes fence by fence, in slices of _POLL_S, so the deadline of each pass starts
when the fence before it was seen to signal (or when the pass was submitted, if later): a pass that overruns is
named, however many frames are in flight behind it. pass_done also waits for a draw more than
MAX_FRAMES_IN_FLIGHT behind the newest (usually a look at a fence long signalled), so fences never pile up and the
CPU never runs far ahead of the GPU. moderngl's calls that wait for the GPU themselves (fbo.read, ctx.finish)
come after such a wait.

On a CPU renderer (llvmpipe) pass_done waits for its pass at once: there moderngl's own calls wait for earlier
passes, holding the GIL (a draw that samples an earlier pass's output, a copy to a framebuffer or into a pixel
buffer), so the watchdog could not act during them; the wait costs nothing there (measured: the CPU is the GPU,
so there is no overlap to lose). There a compute pass runs to its end inside its dispatch (gl/raw.dispatch_compute,
GIL released), so `pass_started` arms the pass's deadline before the renderer submits it.

What happens:
- A signal: the main thread's handler calls `on_stop` as soon as Python runs again (a recording stops, a window
  closes); during a wait for the GPU, when the wait ends, as if the wait were one call. If the main thread is
  still busy after SIGNAL_GRACE_S (a frame running on the GPU), the thread saves what must survive (`keep`: a
  recording's frames so far), prints one line and ends the process with os._exit, exit code EXIT_INTERRUPTED: the
  GL context cannot be destroyed while a draw is running.
- A pass whose GPU work runs past the frame limit: one line naming the pass's file and the frame, what survived,
  and exit code EXIT_TIMEOUT.
- During a save (`saving`: a GIF, WebP or APNG is written at the end, which takes seconds) a signal is deferred
  with a "please wait" line; a second one within ABORT_WINDOW_S aborts, saying that the frames are lost.

Which signals: `stop_signals()` (SIGINT everywhere; SIGTERM where the platform has it; SIGBREAK, Ctrl-Break, on
Windows), and `stop_hint()` names them for messages. On Windows the wakeup fd must be a socket, which is why it is
one on every platform; there SIGTERM has a number but no other process can send it (os.kill and TerminateProcess
end a process without running its handlers), so the hint names the keys instead.

What it cannot stop: a compile or link (glCompileShader, glLinkProgram) and llvmpipe's lazy code generation at a
program's first draw run inside moderngl, which holds the GIL, so no Python thread runs until they return. The
source checks (shadertoy_local.source.checks) refuse the known way to make a compile take minutes instead.
"""

from __future__ import annotations

import os
import select
import signal
import socket
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, TextIO

from shadertoy_local.gl import raw as glraw  # ctypes only: the GL library loads at the first call
from shadertoy_local.gl.context import is_cpu_renderer

if TYPE_CHECKING:
    from shadertoy_local.frame import FrameState
    from shadertoy_local.gl.renderer import ProjectRenderer

EXIT_TIMEOUT = 3
EXIT_INTERRUPTED = 130
# Headless, a frame of a few seconds is plausible on a CPU renderer (llvmpipe at 1280x720); ten seconds is far
# beyond any shader meant for real time (a window shows one frame per 10 s) and short enough that a runaway
# loop (`for(;;)` on a GPU driver that does not cut it off) is reported within seconds instead of hanging.
DEFAULT_FRAME_TIMEOUT_S = 10.0
SIGNAL_GRACE_S = 1.0
ABORT_WINDOW_S = 3.0
_POLL_S = 0.05
# How many draws may have fences pending before the oldest is waited for: record keeps 3 readbacks in flight
# (output/record.RING), so this must not be lower; more buys nothing (a driver lets the CPU run 1-3 frames ahead).
MAX_FRAMES_IN_FLIGHT = 3
# Renderers whose own calls wait for earlier passes (measured on llvmpipe): pass_done waits for each pass there.


class _Fence(NamedTuple):
    """A fence behind one pass's GPU work (a tuple: one is made per pass, and most are never waited for)."""

    handle: int
    name: str         # the pass ("Image"), and the frame: the label is made only for a wait
    frame: int
    draw: int         # which draw() it belongs to, counted by the watchdog
    submitted: float  # time.monotonic() at pass_done


@dataclass(frozen=True)
class Keeper:
    """What must survive a forced stop: `save()` finishes it and says what survived ("out.mp4 holds 12 frames");
    `saving()` says what a save is writing, `lost()` what an aborted save loses; `kept()`, after the save, how
    many frames it kept (for the on_exit hook)."""

    save: Callable[[], str]
    saving: Callable[[], str]
    lost: Callable[[], str]
    kept: Callable[[], int] | None = None


STOP_SIGNAL_NAMES = ("SIGINT", "SIGTERM", "SIGBREAK")


def stop_signals(module: Any = signal) -> tuple[int, ...]:
    """The signals that ask a command to stop, of those `module` (the signal module, or any object with its
    SIG* attributes) has: SIGINT (Ctrl-C) everywhere, SIGTERM, SIGBREAK (Ctrl-Break, Windows only)."""
    return tuple(int(getattr(module, name)) for name in STOP_SIGNAL_NAMES if hasattr(module, name))


def stop_hint(module: Any = signal) -> str:
    """How a user stops a command on this platform, for messages: "Ctrl-C or SIGTERM" on POSIX, "Ctrl-C or
    Ctrl-Break" where SIGBREAK exists (Windows, whose SIGTERM no other process can send)."""
    if hasattr(module, "SIGBREAK"):
        return "Ctrl-C or Ctrl-Break"
    return "Ctrl-C or SIGTERM" if hasattr(module, "SIGTERM") else "Ctrl-C"


def _signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


class Watchdog:
    """Guards one command's frames and signals; use as a context manager around the work.

    Args:
        command: how messages start ("shadertoy-local record").
        frame_timeout: seconds a pass's GPU work may take; 0 means no limit.
        wait_each_pass: wait for each pass in pass_done (True) or only fence it (False); None: wait on a CPU
            renderer (gl/context.CPU_RENDERERS), fence elsewhere.

    Example:
        >>> with Watchdog("shadertoy-local render", frame_timeout=10.0) as dog:  # doctest: +SKIP
        ...     dog.attach(renderer)
        ...     renderer.draw(state)
        ...     dog.wait()  # before the pixels are read: a pass that overruns is reported by name
        ...     image = renderer.read(state.size)
    """

    def __init__(self, command: str, *, frame_timeout: float = 0.0, err: TextIO | None = None,
                 wait_each_pass: bool | None = None) -> None:
        if not frame_timeout >= 0.0:
            raise ValueError(f"frame_timeout must be >= 0 seconds (0: no limit), got {frame_timeout!r}")
        self.command = command
        self.frame_timeout = frame_timeout
        self.err = err or sys.stderr
        #: called in the main thread by the signal handler (default: raise KeyboardInterrupt)
        self.on_stop: Callable[[int], None] = self._interrupt
        #: if set, called in the watchdog's thread with "LABEL ran longer than T s" instead of ending the process
        #: (a worker of record --cluster reports it and is ended by the job)
        self.on_timeout: Callable[[str], None] | None = None
        #: if set, called in the watchdog's thread right before it ends the process, with the exit code, the line
        #: it said and the frames kept (Keeper.kept; 0 when the save was lost, None without one): record --events
        #: prints its `stopped` event there
        self.on_exit: Callable[[int, str, int | None], None] | None = None
        self._keeper: Keeper | None = None
        self._lock = threading.Lock()
        self._deadline: float | None = None
        self._label = ""                                    # the pass the main thread waits for; "" when none
        self._stop_asked: tuple[int, float] | None = None   # (signal, when) while the main thread has not answered
        self._answered = False                              # the main thread is stopping by itself
        self._save_started: float | None = None             # the main thread is saving (or the thread is)
        # Each signal reaches both threads: the main thread's handler and a byte on the wakeup socket. Counting
        # both tells the thread which bytes are signals the main thread had seen when the save began (the one
        # that started it among them), so that one Ctrl-C between two frames is not also read as a second one.
        self._main_signals = 0
        self._thread_signals = 0
        self._signals_before_save = 0
        self._abort_until = 0.0
        self._exiting = False
        self._saved: threading.Event = threading.Event()
        self._save_result: tuple[str, BaseException | None] = ("", None)
        self._save_owner: int | None = None
        self._closed = threading.Event()
        self._thread: threading.Thread | None = None
        self._sockets: tuple[socket.socket, socket.socket] | None = None
        self._previous: dict[int, Any] = {}
        self._previous_fd = -1
        self._names: dict[str, str] = {}
        # The fences below belong to the main thread alone (the thread that draws): no lock.
        self._fences: deque[_Fence] = deque()
        self._issued = 0                          # fences made so far; a mark is this count
        self._retired = 0                         # fences seen signalled (all before them have too: GL runs in order)
        self._signalled_at = 0.0                  # when the last retired fence was seen signalled
        self._draws = 0
        self._last_state: FrameState | None = None
        self._last_pass = ("<no pass yet>", 0)     # (name, frame) of the last pass fenced
        self._wait_each_pass = wait_each_pass
        self._waiting = False                     # the main thread is in a wait for a fence
        self._deferred: int | None = None         # a signal that came during that wait
        #: how often the main thread found a fence unsignalled and waited for it: for tests and benchmarks
        self.waits = 0

    # ---- lifetime ---------------------------------------------------------------------------------------------
    def __enter__(self) -> Watchdog:
        if threading.current_thread() is threading.main_thread():
            read, write = socket.socketpair()
            read.setblocking(False)
            write.setblocking(False)
            self._sockets = (read, write)
            self._previous_fd = signal.set_wakeup_fd(write.fileno(), warn_on_full_buffer=False)
            self._previous = {sig: signal.signal(sig, self._handler) for sig in stop_signals()}
        self._thread = threading.Thread(target=self._watch, name="shadertoy-local-watchdog", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop watching and put the previous signal handlers back (the main thread is done)."""
        if self._closed.is_set():
            return
        self._closed.set()
        if self._thread is not None:
            self._thread.join()
        if self._sockets is not None:
            for sig, handler in self._previous.items():
                signal.signal(sig, handler)
            signal.set_wakeup_fd(self._previous_fd)
            for s in self._sockets:
                s.close()
            self._sockets = None
        # Fences still pending (a command that ended by an exception) are left to their context, which may be
        # gone by now: deleting them there would be an error, or worse.
        self._fences.clear()

    # ---- what the front ends call -----------------------------------------------------------------------------
    def attach(self, renderer: ProjectRenderer) -> None:
        """Fence each pass of the renderer's frames (pass_done); on llvmpipe, warn about loops it cuts short
        (shaderchecks.loop_warnings), which run away on the site's GPUs instead."""
        from shadertoy_local.source.checks import loop_warnings

        self._names = {p.name: str(p.source.path) for p in renderer.project.passes}
        renderer.after_pass = self.pass_done
        gl_renderer = str(renderer.ctx.info.get("GL_RENDERER", ""))
        if self._wait_each_pass is None:
            self._wait_each_pass = is_cpu_renderer(gl_renderer)
        # A CPU renderer runs a compute dispatch to its end inside the call (gl/raw.dispatch_compute releases the
        # GIL there): the submission itself must be under the pass's deadline.
        renderer.before_pass = self.pass_started if self._wait_each_pass else None
        for warning in loop_warnings(gl_renderer, (compiled.source for compiled in renderer.passes)):
            self.err.write(warning + "\n")
        self.err.flush()

    def _pass_label(self, name: str, frame: int) -> str:
        """How messages name a pass: "shader.glsl (Image): frame 12"."""
        return f"{self._names.get(name, '<shader>')} ({name}): frame {frame}"

    def pass_started(self, name: str, state: FrameState) -> None:
        """Arm the deadline of the pass about to be submitted (pass_done disarms it): for a renderer that runs
        the pass inside the submitting call."""
        if self.frame_timeout:
            with self._lock:
                self._label = self._pass_label(name, state.frame)
                self._deadline = time.monotonic() + self.frame_timeout

    def pass_done(self, name: str, state: FrameState) -> None:
        """Put a fence behind the pass just submitted, without waiting (on a CPU renderer: and wait for it); wait
        for a draw more than MAX_FRAMES_IN_FLIGHT behind (usually long done: one look at its fence)."""
        if self._deadline is not None and not self._waiting:  # armed by pass_started: the submission is over
            with self._lock:
                self._label, self._deadline = "", None
        if state is not self._last_state:  # draw() hands one FrameState object to all of its passes
            self._last_state = state
            self._draws += 1
        self._fence(name, state.frame)
        if self._wait_each_pass:
            self.wait()
        elif self._fences[0].draw <= self._draws - MAX_FRAMES_IN_FLIGHT:
            while self._fences and self._fences[0].draw <= self._draws - MAX_FRAMES_IN_FLIGHT:
                self._wait_oldest()

    def mark(self) -> int:
        """A mark of the GPU work submitted so far, for `done` and `wait`. On a GPU it fences the work since the
        last pass first (a frame's readback into a pixel buffer, named as the frame's last pass), so that `done`
        says when the pixels are there; on a CPU renderer that work ran at once."""
        if not self._wait_each_pass:
            self._fence(*self._last_pass)
        return self._issued

    def done(self, mark: int) -> bool:
        """Whether the GPU work up to `mark` has run; looks without waiting."""
        self._retire(mark)
        return self._retired >= mark

    def wait(self, mark: int | None = None) -> None:
        """Wait (GIL released) until the GPU work up to `mark` (default: all so far) has run, pass by pass under
        the frame limit. Call it before moderngl reads pixels the GPU may still be drawing, a swap, the end of a
        command."""
        until = self._issued if mark is None else mark
        self._retire(until)
        while self._retired < until and self._fences:
            self._wait_oldest()

    @property
    def in_flight(self) -> int:
        """Fences not yet seen signalled."""
        return len(self._fences)

    def _fence(self, name: str, frame: int) -> None:
        self._fences.append(_Fence(glraw.fence(), name, frame, self._draws, time.monotonic()))
        self._issued += 1
        self._last_pass = (name, frame)

    def _retire(self, mark: int) -> None:
        """Delete the fences up to `mark` if the last of them has signalled: one look, no wait (GL runs commands
        in order, so the fences before it have signalled too)."""
        count = min(mark - self._retired, len(self._fences))
        if count > 0 and glraw.fence_wait(self._fences[count - 1].handle, 0.0):
            for _ in range(count):
                self._drop_oldest()

    def _drop_oldest(self) -> None:
        glraw.fence_delete(self._fences.popleft().handle)
        self._retired += 1
        self._signalled_at = time.monotonic()

    def _wait_oldest(self) -> None:
        """Wait for the oldest fence in slices, its pass's deadline armed for the watchdog thread; a signal that
        comes meanwhile is answered (on_stop) when the wait ends."""
        fence = self._fences[0]
        started = max(fence.submitted, self._signalled_at)  # the GPU cannot have begun the pass before either
        if glraw.fence_wait(fence.handle, 0.0):
            self._drop_oldest()
            return
        self.waits += 1
        with self._lock:
            self._label = self._pass_label(fence.name, fence.frame)
            self._deadline = started + self.frame_timeout if self.frame_timeout else None
        self._waiting = True
        try:
            while not glraw.fence_wait(fence.handle, _POLL_S):
                pass
        finally:
            self._waiting = False
            with self._lock:
                self._label, self._deadline = "", None
        self._drop_oldest()
        if self._deferred is not None:
            signum, self._deferred = self._deferred, None
            self.on_stop(signum)

    def keep(self, keeper: Keeper) -> Callable[[], str]:
        """Register what must survive a forced stop; returns the function the main thread calls to save it
        (it runs once: whichever of the main thread and the watchdog comes first saves, the other waits)."""
        self._keeper = keeper

        def save() -> str:
            return self._save(from_watchdog=False)

        return save

    def answered(self) -> None:
        """The main thread has stopped its frames and is finishing normally: no forced stop any more."""
        with self._lock:
            self._answered = True
            self._stop_asked = None

    def _interrupt(self, signum: int) -> None:
        self.answered()  # raising is answering: what is left is the main thread's own cleanup
        raise KeyboardInterrupt

    # ---- the main thread's signal handler -----------------------------------------------------------------------
    def _handler(self, signum: int, frame: Any) -> None:
        self._main_signals += 1
        if self._save_started is not None:
            return  # the watchdog thread answers signals during a save
        if self._waiting:
            self._deferred = signum  # answered when the GPU is done (the watchdog thread acts if it is not soon)
            return
        self.on_stop(signum)

    # ---- saving (both threads) ----------------------------------------------------------------------------------
    def _save(self, *, from_watchdog: bool) -> str:
        keeper = self._keeper
        if keeper is None:
            return ""
        with self._lock:
            first = self._save_owner is None
            if first:
                self._save_owner = threading.get_ident()
                self._signals_before_save = self._main_signals
                self._save_started = time.monotonic()
                self._answered = True
                self._stop_asked = None
        if not first:
            self._saved.wait()
            if self._exiting and not from_watchdog:
                threading.Event().wait()  # the watchdog reports and ends the process; nothing to add here
            text, error = self._save_result
            if error is not None:
                raise error
            return text
        try:
            self._save_result = (keeper.save(), None)
        except BaseException as exc:
            self._save_result = ("", exc)
        finally:
            self._saved.set()
        text, error = self._save_result
        if error is not None:
            raise error
        return text

    # ---- the thread ---------------------------------------------------------------------------------------------
    def _watch(self) -> None:
        while not self._closed.is_set():
            read = self._sockets[0] if self._sockets is not None else None
            if read is not None:
                ready, _, _ = select.select([read], [], [], _POLL_S)
                if ready:
                    self._drain()
            else:
                self._closed.wait(_POLL_S)
            self._check_time()

    def _drain(self) -> None:
        """Answer the signals the C-level handler wrote to the wakeup socket."""
        if self._sockets is None:
            return
        try:
            data = self._sockets[0].recv(64)
        except OSError:
            return
        for signum in data:
            self._on_signal(signum)

    def _on_signal(self, signum: int) -> None:
        now = time.monotonic()
        self._thread_signals += 1
        if self._save_started is not None and not self._saved.is_set():
            if self._thread_signals <= self._signals_before_save:
                return   # a signal the main thread answered before the save began: not one during it
            keeper = self._keeper
            assert keeper is not None
            if now < self._abort_until:
                self._exit(EXIT_INTERRUPTED, f"aborted during the save: {keeper.lost()}", 0)
            self._abort_until = now + ABORT_WINDOW_S
            self._say(f"{keeper.saving()}, please wait (Ctrl-C again within {ABORT_WINDOW_S:g} s to abort: "
                      "the file will be lost)")
            return
        with self._lock:
            if self._stop_asked is None and not self._answered:
                self._stop_asked = (signum, now)

    def _check_time(self) -> None:
        now = time.monotonic()
        with self._lock:
            deadline, label, asked = self._deadline, self._label, self._stop_asked
        if deadline is not None and now > deadline and self.on_timeout is not None:
            with self._lock:
                self._deadline = None   # said once; the frame goes on until whoever was told ends it
            self.on_timeout(f"{label} ran longer than {self.frame_timeout:g} s")
        elif deadline is not None and now > deadline:
            self._force(EXIT_TIMEOUT, f"{label} ran longer than {self.frame_timeout:g} s; the GPU work cannot be "
                                      "interrupted, so shadertoy-local stops here; raise the limit with "
                                      "--frame-timeout SECONDS (0: no limit)")
        elif asked is not None and now > asked[1] + SIGNAL_GRACE_S:
            where = f" ({label})" if label else ""
            self._force(EXIT_INTERRUPTED, f"stopped by {_signal_name(asked[0])} while the GPU was still busy{where}")

    def _force(self, code: int, message: str) -> None:
        """Save what must survive (in a helper thread, so that signals are still answered meanwhile), report,
        and end the process."""
        self._exiting = True
        with self._lock:
            self._deadline = None
            self._stop_asked = None
        kept: list[str] = []
        failed: list[BaseException] = []

        def save() -> None:
            try:
                kept.append(self._save(from_watchdog=True))
            except BaseException as exc:
                failed.append(exc)

        if self._keeper is not None:
            saver = threading.Thread(target=save, name="shadertoy-local-save", daemon=True)
            saver.start()
            while saver.is_alive():
                if self._sockets is not None and select.select([self._sockets[0]], [], [], _POLL_S)[0]:
                    self._drain()
                saver.join(_POLL_S)
        if failed:
            message += f"; saving failed: {failed[0]}"
        elif kept and kept[0]:
            message += f"; {kept[0]}"
        frames = None
        if self._keeper is not None:
            frames = 0 if failed or self._keeper.kept is None else self._keeper.kept()
        self._exit(code, message, frames)

    def _exit(self, code: int, line: str, frames: int | None) -> None:
        """Say the line, tell on_exit, end the process."""
        self._say(line)
        if self.on_exit is not None:
            try:
                self.on_exit(code, line, frames)
            except Exception:  # the process ends whatever the hook does
                pass
        os._exit(code)

    def _say(self, line: str) -> None:
        try:
            self.err.write(f"{self.command}: {line}\n")
            self.err.flush()
        except (OSError, ValueError):
            pass
