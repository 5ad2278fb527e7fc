"""The Sound pass offline: mainSound(samp, time) for every sample at 44100 Hz, into a WAV file.

The site renders 180 s once, up front; here the samples are drawn block by block into an RGBA32F target (one
sample per pixel, left and right in red and green), read back, clipped to [-1, 1] and written as 16-bit PCM.
"""

from __future__ import annotations

import os
import wave
from collections.abc import Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from .encode import atomic_write, check_output_path
from .errors import ProjectError
from .multipass import ProjectRenderer
from .project import Pass, Project
from .source import ShaderSource

if TYPE_CHECKING:
    import moderngl

SAMPLE_RATE = 44100
ROW = 2048  # samples per row of the target
BLOCK_ROWS = 256  # rows per draw: 524288 samples (about 12 s) per block


def sound_file_project(path: Path) -> Project:
    """A project whose Sound pass is one .glsl file (its image pass draws black)."""
    silent = ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.0); }", "<no image>")
    return Project.build(image=Pass.image(silent), sound=Pass.sound(ShaderSource.from_file(path)), path=path)


def render_sound(ctx: moderngl.Context, project: Project, *, duration: float, glsl_version: str = "300es",
                 include_dirs: Sequence[Path] = ()) -> np.ndarray:
    """The project's Sound pass as float32 samples, shape (n, 2), n = round(duration * 44100)."""
    if project.sound is None:
        where = f"{project.path}: " if project.path else ""
        raise ProjectError(f"{where}the project has no Sound pass (a pass with vec2 mainSound(int samp, float time))")
    count = round(duration * SAMPLE_RATE)
    renderer = ProjectRenderer(ctx, project, glsl_version=glsl_version, include_dirs=include_dirs, kinds=("sound",))
    target = ctx.framebuffer([ctx.texture((ROW, BLOCK_ROWS), 4, dtype="f4")])
    out = np.empty((count, 2), dtype=np.float32)
    try:
        for offset in range(0, count, ROW * BLOCK_ROWS):
            rows = min(BLOCK_ROWS, -(-(count - offset) // ROW))
            renderer.draw_sound(offset, (ROW, rows), target)
            data = np.frombuffer(target.read(viewport=(0, 0, ROW, rows), components=4, dtype="f4"), np.float32)
            block = data.reshape(-1, 4)[:, :2]  # row 0 first: sample order
            n = min(len(block), count - offset)
            out[offset:offset + n] = block[:n]
    finally:
        renderer.targets.unbind()
        for tex in target.color_attachments:
            tex.release()
        target.release()
        renderer.release()
    return out


def check_wav_path(path: str | os.PathLike[str]) -> Path:
    """Validate a WAV output path (suffix, folder, writable) before rendering."""
    return check_output_path(path, (".wav",))


def write_wav(path: str | os.PathLike[str], samples: np.ndarray) -> Path:
    """Stereo 16-bit PCM at 44100 Hz; values beyond [-1, 1] are clipped. Written atomically."""
    p = check_wav_path(path)
    pcm = (np.clip(np.nan_to_num(samples), -1.0, 1.0) * 32767.0).round().astype("<i2")

    def write(f: IO[bytes]) -> None:
        with wave.open(f, "wb") as w:
            w.setnchannels(2)
            w.setsampwidth(2)
            w.setframerate(SAMPLE_RATE)
            w.writeframes(pcm.tobytes())

    atomic_write(p, write)
    return p
