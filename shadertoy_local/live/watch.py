"""Watching a project's dependency files so that every save style is seen.

Editors save in several ways: writing in place, writing a temporary file and renaming it over the original
(vim, JetBrains "safe write", gedit, `sed -i`), deleting and re-creating, leaving backup files. Watching the
*parent folders* (not the files, whose inode a rename replaces) catches all of them. Events are kept only for
the watched paths (or folders on the way to them, so a new include folder is noticed), bursts are debounced,
and the callback only says "look again": the caller compares content hashes and decides whether to reload.

Native watching uses watchfiles (inotify on Linux, FSEvents on macOS, ReadDirectoryChangesW on Windows); when it
is unavailable or fails, polling of (mtime_ns, size, inode) takes over.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterable
from pathlib import Path

# A save is reported once its folder has been quiet for DEBOUNCE_QUIET_MS (an editor writes a shader in well under
# a millisecond), and at the latest DEBOUNCE_MAX_MS after a burst began. Bursts closer than that give one report;
# the reloader's content hash turns every report into at most one compile per distinct content.
DEBOUNCE_QUIET_MS = 10
DEBOUNCE_MAX_MS = 80
POLL_INTERVAL_S = 0.02
# How long the native watcher waits for a first event before it reports that its watch is in place (see
# _native_loop); later waits of the same length are idle wake-ups that do nothing.
READY_LOOK_MS = 50


def _with_link_targets(path: Path) -> list[Path]:
    """The path and, when it is a symbolic link, every path its chain of links passes through: a save or delete of
    the file a link points to happens in the target's folder, which watching the link's folder never sees."""
    chain = [path]
    while chain[-1].is_symlink() and len(chain) <= 40:   # 40: Linux's own limit on links followed in one lookup
        chain.append(Path(os.path.abspath(chain[-1].parent / os.readlink(chain[-1]))))
    return chain


def _existing_folder(path: Path) -> Path:
    """The path's folder, or its nearest existing ancestor when that folder does not exist yet."""
    folder = path.parent
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent
    return folder


class DependencyWatcher:
    """Calls `on_change()` from a background thread after any save to one of the watched files.

    Example:
        >>> w = DependencyWatcher(lambda: print("look again"))
        >>> w.set_files([Path("scene.glsl")])  # doctest: +SKIP
        >>> w.close()
    """

    def __init__(self, on_change: Callable[[], None], *, force_polling: bool = False,
                 on_notice: Callable[[str], None] | None = None) -> None:
        self._on_change = on_change
        self._on_notice = on_notice or (lambda message: None)
        self._lock = threading.Lock()
        self._files: frozenset[Path] = frozenset()
        self._folders: frozenset[Path] = frozenset()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.mode = "polling (mtime_ns, size, inode)" if force_polling else "native (watchfiles)"
        if not force_polling:
            try:
                import watchfiles  # noqa: F401
            except ImportError:
                self.mode = "polling (mtime_ns, size, inode)"

    def set_files(self, paths: Iterable[Path]) -> None:
        """Watch exactly these files (and the files their links point to) from now on (called after every reload:
        includes may have changed)."""
        files = frozenset(f for p in paths for f in _with_link_targets(Path(os.path.abspath(p))))
        folders = frozenset(_existing_folder(p) for p in files)
        with self._lock:
            self._files = files
            restart = folders != self._folders or self._thread is None
            self._folders = folders
        if restart:
            self._restart()

    def _relevant(self, changed: str) -> bool:
        path = Path(os.path.abspath(changed))
        with self._lock:
            files = self._files
        return path in files or any(path in f.parents for f in files)

    def _restart(self) -> None:
        self._stop_thread()
        self._stop = threading.Event()
        target = self._poll_loop if self.mode.startswith("polling") else self._native_loop
        self._thread = threading.Thread(target=target, args=(self._folders, self._stop), daemon=True,
                                        name="shadertoy-local-watch")
        self._thread.start()
        # A save between the last load and this watch starting would otherwise go unseen: look once now, and once
        # more from the thread when its watch is in place (a save between this look and then is seen there).
        self._on_change()

    def _native_loop(self, folders: frozenset[Path], stop: threading.Event) -> None:
        import watchfiles

        try:
            watching = False
            # The watch is in place once the generator yields anything: changes, or the empty set of a timeout.
            for changes in watchfiles.watch(*folders, watch_filter=None, recursive=False, stop_event=stop,
                                            debounce=DEBOUNCE_MAX_MS, step=DEBOUNCE_QUIET_MS,
                                            rust_timeout=READY_LOOK_MS, yield_on_timeout=True,
                                            raise_interrupt=False, ignore_permission_denied=True):
                if not watching or any(self._relevant(p) for _, p in changes):
                    watching = True
                    self._on_change()
        except Exception as exc:  # inotify limits, unsupported file systems, ...
            if stop.is_set():
                return
            self._on_notice(f"native file watching failed ({exc}); polling instead")
            self.mode = "polling (mtime_ns, size, inode)"
            self._poll_loop(folders, stop)

    def _signature(self) -> dict[Path, tuple[int, int, int] | None]:
        with self._lock:
            files = self._files
        result: dict[Path, tuple[int, int, int] | None] = {}
        for f in files:
            try:
                st = f.stat()
                result[f] = (st.st_mtime_ns, st.st_size, st.st_ino)  # a rename changes the inode
            except OSError:
                result[f] = None
        return result

    def _poll_loop(self, folders: frozenset[Path], stop: threading.Event) -> None:
        last = self._signature()
        self._on_change()  # what changed before this first signature would go unseen otherwise
        while not stop.wait(POLL_INTERVAL_S):
            now = self._signature()
            if now == last:
                continue
            # Debounce: wait until the signature holds still for the quiet time (bounded by the max delay).
            first = time.monotonic()
            while not stop.wait(DEBOUNCE_QUIET_MS / 1000):
                settled = self._signature()
                if settled == now or time.monotonic() - first > DEBOUNCE_MAX_MS / 1000:
                    now = settled
                    break
                now = settled
            last = now
            self._on_change()

    def _stop_thread(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._thread = None

    def close(self) -> None:
        """Stop watching."""
        self._stop_thread()
