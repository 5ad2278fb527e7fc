"""Recording what the window shows: every drawn frame, at the window's framebuffer size, into a video through the
same writers as `record` (output/video.py), at a fixed frame rate (one drawn frame is one video frame).

H.264 in yuv420p needs even sizes: an odd width or height is cropped by one pixel (said when recording starts).
A window resized while recording keeps the first size (frames are cropped, or padded with black at the right
and bottom). The recording holds the shader's image, never the panel.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from shadertoy_local.errors import ShadertoyLocalError
from shadertoy_local.output.files import free_name
from shadertoy_local.output.video import FrameWriter, open_writer

RECORD_FPS = 60.0


def recording_path(folder: Path, stem: str, now: dt.datetime | None = None) -> Path:
    """A new file name in folder: <stem>_<date>_<time>.mp4, with -2, -3 ... if that exists."""
    moment = (now or dt.datetime.now()).strftime("%Y%m%d_%H%M%S")
    return free_name(folder, f"{stem}_{moment}", ".mp4")


class LiveRecorder:
    """One recording in progress."""

    def __init__(self, path: Path, size: tuple[int, int]) -> None:
        self.path = path
        self.size = (size[0] - size[0] % 2, size[1] - size[1] % 2)
        self.cropped = self.size != size
        if self.size[0] < 2 or self.size[1] < 2:
            raise ShadertoyLocalError(f"{path}: the window is too small to record ({size[0]}x{size[1]})")
        self._writer: FrameWriter | None = open_writer(str(path), self.size, RECORD_FPS)
        self.frames = 0

    def write(self, rgba: np.ndarray) -> None:
        """One frame of the shader's image (renderer.read: top row first); the panel is not in it."""
        assert self._writer is not None
        w, h = self.size
        frame = np.zeros((h, w, 4), np.uint8)
        src = rgba[:h, :w]
        frame[: src.shape[0], : src.shape[1]] = src
        self._writer.write(frame)
        self.frames += 1

    def close(self) -> None:
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.close()
