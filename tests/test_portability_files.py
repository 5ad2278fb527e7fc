"""Output files on every platform (output/files.py): the no-replace rename chosen per platform and both branches run
here, temporary and generated names valid on Windows, and the process check of stale part files.

The Windows branch (rename, which there refuses an existing target) runs on Linux with Linux's own no-replace
rename, renameat2(RENAME_NOREPLACE), as its primitive: the same contract, from a real kernel, on real files."""

from __future__ import annotations

import ctypes
import datetime as dt
import errno
import functools
import os
import subprocess
import sys
from pathlib import Path, PureWindowsPath

import numpy as np
import pytest

from shadertoy_local.errors import OutputError
from shadertoy_local.live.recorder import recording_path
from shadertoy_local.output.files import (
    commit,
    free_name,
    keep_beside,
    no_replace_place,
    part_file,
    place_by_link,
    place_by_rename,
    process_exists,
    stale_parts,
    write_png,
)

WINDOWS_FORBIDDEN = set('<>:"/\\|?*') | {chr(c) for c in range(32)}


def windows_valid(name: str) -> bool:
    """A file name Windows accepts: none of its forbidden characters, no trailing dot or space."""
    return (not WINDOWS_FORBIDDEN & set(name) and not name.endswith((".", " "))
            and PureWindowsPath(name).name == name)


def rename_noreplace(src: Path, dst: Path) -> None:
    """Linux's atomic no-replace rename (renameat2 with RENAME_NOREPLACE): what os.rename is on Windows."""
    libc = ctypes.CDLL(None, use_errno=True)
    at_fdcwd, rename_noreplace_flag = -100, 1
    if libc.renameat2(at_fdcwd, os.fsencode(src), at_fdcwd, os.fsencode(dst), rename_noreplace_flag) != 0:
        code = ctypes.get_errno()
        raise OSError(code, os.strerror(code), str(src), None, str(dst))


def windows_rename_available(folder: Path) -> bool:
    if not sys.platform.startswith("linux") or not hasattr(ctypes.CDLL(None), "renameat2"):
        return False
    a, b = folder / "probe-a", folder / "probe-b"
    a.write_bytes(b"a")
    b.write_bytes(b"b")
    try:
        rename_noreplace(a, b)
    except FileExistsError:
        return True
    except OSError:
        return False   # a file system without RENAME_NOREPLACE
    finally:
        a.unlink(missing_ok=True)
        b.unlink(missing_ok=True)
    return False


def test_each_platform_gets_its_own_no_replace_rename():
    assert no_replace_place("win32") is place_by_rename
    assert no_replace_place("linux") is place_by_link
    assert no_replace_place("darwin") is place_by_link
    assert no_replace_place("freebsd14") is place_by_link


@pytest.mark.skipif(sys.platform == "win32", reason="the POSIX rename semantics are what this checks")
def test_why_posix_needs_the_link_branch(tmp_path):
    # os.rename replaces an existing target here without a word: the Windows branch alone would lose a file.
    (tmp_path / "a").write_text("new")
    (tmp_path / "b").write_text("old")
    os.rename(tmp_path / "a", tmp_path / "b")
    assert (tmp_path / "b").read_text() == "new"


@pytest.fixture(params=["link", "rename"])
def place(request, tmp_path):
    if request.param == "link":
        return place_by_link
    if not windows_rename_available(tmp_path):
        pytest.skip("no renameat2(RENAME_NOREPLACE) here to stand in for Windows' rename")
    return functools.partial(place_by_rename, rename=rename_noreplace)


def new_part(path: Path, data: bytes) -> Path:
    fd, tmp = part_file(path)
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    return tmp


def test_a_free_name_is_taken_and_the_part_file_goes(tmp_path, place):
    path = tmp_path / "out.png"
    tmp = new_part(path, b"new")
    commit(tmp, path, replace=False, place=place)
    assert path.read_bytes() == b"new" and not tmp.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_a_file_that_appeared_is_kept_and_the_new_one_goes_beside_it(tmp_path, place):
    path = tmp_path / "out.png"
    tmp = new_part(path, b"new")
    path.write_bytes(b"theirs")   # appeared after the caller's check
    with pytest.raises(OutputError) as info:
        commit(tmp, path, replace=False, place=place)
    assert path.read_bytes() == b"theirs"
    kept = tmp_path / "out.new.png"
    assert kept.read_bytes() == b"new" and not tmp.exists()
    assert str(kept) in str(info.value) and "--force" in str(info.value)
    # The next one goes to .new2, never over .new.
    second = new_part(path, b"newer")
    assert keep_beside(second, path, place=place) == tmp_path / "out.new2.png"
    assert kept.read_bytes() == b"new" and (tmp_path / "out.new2.png").read_bytes() == b"newer"


def test_replace_still_replaces(tmp_path, place):
    path = tmp_path / "out.png"
    path.write_bytes(b"old")
    tmp = new_part(path, b"new")
    commit(tmp, path, replace=True, place=place)
    assert path.read_bytes() == b"new" and not tmp.exists()


def test_a_refusing_rename_leaves_the_part_file_for_the_caller(tmp_path):
    # The Windows branch raises what its primitive raises (FileExistsError is the signal to keep the new file
    # beside); any other error reaches the caller with the part file still there, for atomic_write to remove.
    path = tmp_path / "out.png"
    tmp = new_part(path, b"new")

    def denied(src: Path, dst: Path) -> None:
        raise PermissionError(errno.EACCES, "Access is denied", str(src))

    with pytest.raises(PermissionError):
        place_by_rename(tmp, path, rename=denied)
    assert tmp.exists() and not path.exists()


def test_temporary_and_generated_names_are_valid_on_windows(tmp_path):
    path = tmp_path / "scene render.png"
    fd, tmp = part_file(path)
    os.close(fd)
    assert windows_valid(tmp.name), tmp.name
    assert tmp.name.startswith(f".{path.name}.{os.getpid()}-") and tmp.name.endswith(".part.png")
    assert stale_parts(tmp_path, "scene render\\.png", ".png")[1] == [(tmp, os.getpid())]
    tmp.unlink()
    kept = keep_beside(new_part(path, b"x"), path)
    assert windows_valid(kept.name), kept.name
    # A recording's name carries the time of day: no ':' in it.
    recording = recording_path(tmp_path, "scene", now=dt.datetime(2024, 5, 6, 13, 14, 15))
    assert recording.name == "scene_20240506_131415.mp4" and windows_valid(recording.name)
    # What a real write leaves behind: the file, and nothing else.
    write_png(tmp_path / "frame.png", np.zeros((2, 2, 4), np.uint8))
    assert all(windows_valid(p.name) for p in tmp_path.iterdir())


def test_free_names_never_overwrite_and_count_from_two(tmp_path):
    """Screenshots and live recordings take free_name: the plain name, then -2, -3, ... (never a file replaced)."""
    assert free_name(tmp_path, "shot_00012", ".png") == tmp_path / "shot_00012.png"
    (tmp_path / "shot_00012.png").write_bytes(b"first")
    (tmp_path / "shot_00012-2.png").write_bytes(b"second")
    assert free_name(tmp_path, "shot_00012", ".png") == tmp_path / "shot_00012-3.png"
    moment = dt.datetime(2024, 5, 6, 13, 14, 15)
    recording_path(tmp_path, "scene", now=moment).write_bytes(b"")
    assert recording_path(tmp_path, "scene", now=moment).name == "scene_20240506_131415-2.mp4"


def test_process_exists_for_a_running_and_a_finished_process():
    assert process_exists(os.getpid())
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    assert not process_exists(child.pid)
