"""Writers for frame sequences: videos through PyAV, animated images through Pillow, PNG sequences, raw RGB.

Every writer takes (h, w, 4) uint8 RGBA frames (alpha is ignored), top row first, and a frame rate; `close()`
always leaves a valid, playable file with the frames written so far (an interrupted recording is closed the same
way). Files are written under a temporary name in the same folder and renamed into place by `close()`, so an
existing file is only ever replaced by a complete new one, and only with `force`.

Formats by extension: .mp4 and .mov (H.264, yuv420p), .webm (VP9), .mkv (H.264), .gif, .webp, .png/.apng
(animated PNG), a PNG sequence (a path with a %d field, e.g. frames/%05d.png), and "-" for raw RGB on stdout.
"""

from __future__ import annotations

import os
import sys
import tempfile
from fractions import Fraction
from pathlib import Path
from typing import Any, BinaryIO, cast

import numpy as np

from .errors import OutputError

VIDEO_CODECS = {".mp4": "libx264", ".mov": "libx264", ".mkv": "libx264", ".webm": "libvpx-vp9"}
ANIMATED = {".gif": "GIF", ".webp": "WEBP", ".png": "PNG", ".apng": "PNG"}
LOSSLESS = {".mp4": ("libx264rgb", "rgb24"), ".mov": ("libx264rgb", "rgb24"), ".mkv": ("ffv1", "bgr0"),
            ".webm": ("libvpx-vp9", "gbrp")}


def output_kind(path: str) -> str:
    """'raw', 'sequence', 'video' or 'animated' for an output path; OutputError for anything else."""
    if path == "-":
        return "raw"
    if "%" in Path(path).name:
        return "sequence"
    suffix = Path(path).suffix.lower()
    if suffix in VIDEO_CODECS:
        return "video"
    if suffix in ANIMATED:
        return "animated"
    known = ", ".join([*VIDEO_CODECS, *ANIMATED, "frames/%05d.png", "- (with --raw)"])
    raise OutputError(f"{path}: unknown output type {Path(path).suffix or '(no extension)'!r}: use one of {known}")


def sequence_path(pattern: str, index: int) -> Path:
    try:
        return Path(pattern.replace(Path(pattern).name, Path(pattern).name % index))
    except (TypeError, ValueError) as exc:
        raise OutputError(f"{pattern}: bad frame-number pattern ({exc}): use e.g. frames/%05d.png") from None


def check_destination(path: str, *, force: bool, indices: range | None = None) -> None:
    """Refuse to overwrite without force; the folder must exist and be writable. Runs before any rendering."""
    if path == "-":
        return
    targets = [sequence_path(path, i) for i in (indices or range(0))] if output_kind(path) == "sequence" \
        else [Path(path)]
    folder = (targets[0] if targets else sequence_path(path, 0)).parent
    if not folder.is_dir():
        raise OutputError(f"{path}: folder {str(folder)!r} does not exist: create it first")
    try:
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{path}: folder {str(folder)!r} is not writable ({exc.strerror or exc})") from None
    existing = [t for t in targets if t.exists()]
    if existing and not force:
        shown = str(existing[0]) + (f" and {len(existing) - 1} more" if len(existing) > 1 else "")
        raise OutputError(f"{shown} already exists: pass --force to overwrite, or choose another name")
    if any(t.is_dir() for t in existing):
        raise OutputError(f"{path}: is a directory: give a file name")


class _TempFile:
    """A temporary file beside `path`, renamed onto it on commit."""

    def __init__(self, path: Path) -> None:
        self.path = path
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".part{path.suffix}", dir=path.parent)
        os.close(fd)
        self.tmp = Path(name)

    def commit(self) -> None:
        from .encode import new_file_mode

        os.chmod(self.tmp, new_file_mode())
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        self.tmp.unlink(missing_ok=True)


class FrameWriter:
    """Base: counts frames; subclasses write them."""

    def __init__(self, path: str, size: tuple[int, int], fps: float) -> None:
        self.path, self.size, self.fps = path, size, fps
        self.frames = 0

    def write(self, rgba: np.ndarray) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError


class VideoWriter(FrameWriter):
    """A video through PyAV: stream rate = fps, frame k at pts k, so duration = frames / fps exactly."""

    def __init__(self, path: str, size: tuple[int, int], fps: float, *, codec: str | None = None,
                 crf: int | None = None, pix_fmt: str | None = None, lossless: bool = False) -> None:
        super().__init__(path, size, fps)
        import av

        suffix = Path(path).suffix.lower()
        if lossless:
            codec, pix_fmt = codec or LOSSLESS[suffix][0], pix_fmt or LOSSLESS[suffix][1]
        codec = codec or VIDEO_CODECS[suffix]
        if codec in ("libx264", "libx264rgb", "libvpx-vp9") and size[0] % 2 + size[1] % 2 and \
                (pix_fmt or "yuv420p") == "yuv420p":
            raise OutputError(f"{path}: {size[0]}x{size[1]} has an odd side, which yuv420p cannot store: "
                              "use an even size (e.g. 1280x720) or --pix-fmt yuv444p")
        self._file = _TempFile(Path(path))
        try:
            self.container: Any = av.open(str(self._file.tmp), mode="w",
                                          format=None if suffix != ".mkv" else "matroska")
            rate = Fraction(fps).limit_denominator(1001)
            self.stream: Any = cast(Any, self.container.add_stream(codec, rate=rate))
            self.stream.width, self.stream.height = size
            self.stream.pix_fmt = pix_fmt or ("yuv420p" if codec != "ffv1" else "bgr0")
            self.stream.time_base = 1 / rate
            options: dict[str, str] = {}
            if lossless and codec.startswith("libx264"):
                options["crf"] = "0"
            elif lossless and codec == "libvpx-vp9":
                options["lossless"] = "1"
            elif crf is not None:
                options["crf"] = str(crf)
            if codec == "libvpx-vp9" and not lossless:
                options.setdefault("crf", "32")
                options["b"] = "0"  # constant quality
            self.stream.options = cast(Any, options)
            if codec.startswith("libx264") and (os.cpu_count() or 1) >= 4:
                # Frame threads scale with cores (H100 host, 16 cores: 77 fps at 1080p against 49-55 fps with
                # libavcodec's default slice threads); on 2 cores slices are as fast (scripts/x264_threads.py).
                self.stream.codec_context.thread_type = "FRAME"
        except av.FFmpegError as exc:
            self._file.discard()
            raise OutputError(f"{path}: cannot set up the {codec} encoder: {exc}") from None

    def write(self, rgba: np.ndarray) -> None:
        import av

        frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgba), format="rgba")
        frame.pts = self.frames
        try:
            for packet in self.stream.encode(frame):
                self.container.mux(packet)
        except (av.FFmpegError, OSError) as exc:
            raise OutputError(f"{self.path}: writing frame {self.frames} failed: {exc}") from None
        self.frames += 1

    def close(self) -> None:
        import av

        try:
            for packet in self.stream.encode(None):
                self.container.mux(packet)
            self.container.close()
        except (av.FFmpegError, OSError) as exc:
            self._file.discard()
            raise OutputError(f"{self.path}: finishing the file failed: {exc}") from None
        if self.frames == 0:
            self._file.discard()
            return
        self._file.commit()


class AnimatedImageWriter(FrameWriter):
    """GIF, WebP or APNG through Pillow; frame durations add up to frames / fps (GIF counts centiseconds)."""

    def __init__(self, path: str, size: tuple[int, int], fps: float) -> None:
        super().__init__(path, size, fps)
        self._images: list[Any] = []

    def write(self, rgba: np.ndarray) -> None:
        from PIL import Image

        self._images.append(Image.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB"))
        self.frames += 1

    def durations_ms(self) -> list[float]:
        """Each frame's duration; GIF's are whole centiseconds whose running sum follows k / fps."""
        n = len(self._images)
        if Path(self.path).suffix.lower() != ".gif":
            return [1000.0 / self.fps] * n
        ends = [round(100 * (k + 1) / self.fps) for k in range(n)]
        return [10.0 * (b - a) for a, b in zip([0, *ends], ends, strict=False)]

    def close(self) -> None:
        if not self._images:
            return
        fmt = ANIMATED[Path(self.path).suffix.lower()]
        target = _TempFile(Path(self.path))
        first, rest = self._images[0], self._images[1:]
        extra: dict[str, Any] = {"lossless": True} if fmt == "WEBP" else {}
        try:
            with open(target.tmp, "wb") as f:
                first.save(f, format=fmt, save_all=True, append_images=rest, duration=self.durations_ms(), loop=0,
                           **extra)
        except OSError as exc:
            target.discard()
            raise OutputError(f"{self.path}: cannot write: {exc.strerror or exc}") from None
        target.commit()


class PngSequenceWriter(FrameWriter):
    """One PNG per frame, numbered by the frame's index in the whole recording (so parts join by name).

    PNG compression (zlib) runs on one core per file, so frames are compressed by a pool of threads, one per core
    (zlib releases the GIL); `close()` waits for all of them and reports the first failure.
    """

    def __init__(self, path: str, size: tuple[int, int], fps: float, first_index: int = 0) -> None:
        super().__init__(path, size, fps)
        from concurrent.futures import ThreadPoolExecutor

        self.index = first_index
        self._workers = max(1, min(8, os.cpu_count() or 1))
        self._pool = ThreadPoolExecutor(max_workers=self._workers, thread_name_prefix="shadertoy-local-png")
        self._pending: list[Any] = []

    def write(self, rgba: np.ndarray) -> None:
        from .encode import write_png

        # The same PNG writer `render` uses, so frames are byte-identical; the folder was checked once up front.
        # The caller reuses its array, so the worker gets its own copy.
        self._pending.append(self._pool.submit(write_png, sequence_path(self.path, self.index), rgba.copy(),
                                               check=False))
        self._pending = [f for f in self._pending if not f.done() or f.exception()]
        self._raise_failures()
        if len(self._pending) > 2 * self._workers:  # bound the frames held in memory
            self._pending[0].result()
        self.index += 1
        self.frames += 1

    def _raise_failures(self) -> None:
        for f in self._pending:
            error = f.exception() if f.done() else None
            if error is not None:
                raise error

    def close(self) -> None:
        self._pool.shutdown(wait=True)
        self._raise_failures()


class RawWriter(FrameWriter):
    """Raw rgb24 frames on stdout, for piping into other tools (e.g. ffmpeg -f rawvideo -pix_fmt rgb24)."""

    def __init__(self, path: str, size: tuple[int, int], fps: float, stream: BinaryIO | None = None) -> None:
        super().__init__(path, size, fps)
        self.stream = stream or sys.stdout.buffer

    def write(self, rgba: np.ndarray) -> None:
        try:
            self.stream.write(np.ascontiguousarray(rgba[..., :3]).tobytes())
        except BrokenPipeError:
            raise OutputError("stdout closed by the reader: stopping") from None
        self.frames += 1

    def close(self) -> None:
        try:
            self.stream.flush()
        except BrokenPipeError:
            pass


def open_writer(path: str, size: tuple[int, int], fps: float, *, codec: str | None = None, crf: int | None = None,
                pix_fmt: str | None = None, lossless: bool = False, first_index: int = 0) -> FrameWriter:
    """The writer for an output path (see the module docstring for the formats)."""
    kind = output_kind(path)
    if kind == "raw":
        return RawWriter(path, size, fps)
    if kind == "sequence":
        return PngSequenceWriter(path, size, fps, first_index)
    if kind == "animated":
        return AnimatedImageWriter(path, size, fps)
    return VideoWriter(path, size, fps, codec=codec, crf=crf, pix_fmt=pix_fmt, lossless=lossless)


def concat_videos(parts: list[Path], output: Path) -> int:
    """Join videos recorded as consecutive --frame-range parts into one file without re-encoding; returns frames.

    The parts must share codec, size and frame rate; their packets are copied with timestamps shifted by the
    frames before them, so the result plays as one recording.
    """
    import av

    if output.suffix.lower() not in VIDEO_CODECS:
        raise OutputError(f"{output}: concat joins videos: use one of {', '.join(VIDEO_CODECS)} "
                          "(PNG sequence parts join by their file names already)")
    target = _TempFile(output)
    total = 0
    try:
        with av.open(str(target.tmp), "w", format="matroska" if output.suffix.lower() == ".mkv" else None) as out:
            stream: Any = None
            first: Any = None
            for part in parts:
                try:
                    container = av.open(str(part))
                except (av.FFmpegError, OSError) as exc:
                    raise OutputError(f"{part}: cannot read as a video: {exc}") from None
                with container:
                    src: Any = container.streams.video[0]
                    if src.average_rate is None:
                        raise OutputError(f"{part}: the video stream has no frame rate: not a recording part")
                    shape = (src.codec_context.name, src.width, src.height, src.average_rate)
                    if stream is None:
                        first = shape
                        stream = out.add_stream_from_template(src)
                    elif shape != first:
                        raise OutputError(f"{part}: {shape} differs from the first part's {first}: "
                                          "parts must share codec, size and frame rate")
                    # Each part starts at pts 0: shift it by the frames of the parts before it.
                    shift = total * round(1 / (src.time_base * src.average_rate))
                    count = 0
                    for packet in container.demux(src):
                        if packet.dts is None:  # the demuxer's end-of-stream marker
                            continue
                        packet.pts = (packet.pts or 0) + shift
                        packet.dts = packet.dts + shift
                        packet.stream = stream
                        out.mux(packet)
                        count += 1
                    total += count
    except OutputError:
        target.discard()
        raise
    except (av.FFmpegError, OSError) as exc:
        target.discard()
        raise OutputError(f"{output}: joining failed: {exc}") from None
    target.commit()
    return total
