"""The Sound pass offline: mainSound(samp, time) for every sample at 44100 Hz, into a WAV file.

The site renders 180 s once, up front; here the samples are drawn block by block into an RGBA32F target (one
sample per pixel, left and right in red and green), read back, clipped to [-1, 1] and written as 16-bit PCM.
`write_wav` takes the blocks as they come (`sound_blocks`), so memory stays one block (4 MiB) whatever the length;
the length is limited by what a WAV file holds (4 GiB of data: MAX_SECONDS, about 6.7 hours).
"""

from __future__ import annotations

import math
import os
import wave
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from shadertoy_local.errors import ProjectError
from shadertoy_local.gl.build import BuildOptions, build_renderer
from shadertoy_local.gl.program import SAMPLE_RATE
from shadertoy_local.output.files import atomic_write, check_output_path
from shadertoy_local.project.model import Pass, Project
from shadertoy_local.source.assembly import ShaderSource

if TYPE_CHECKING:
    import moderngl

ROW = 2048  # samples per row of the target
BLOCK_ROWS = 256  # rows per draw: 524288 samples (about 12 s) per block
MAX_SAMPLES = (2**32 - 1 - 36) // 4  # a WAV's sizes are 32-bit: 4 GiB less its header, 4 bytes per stereo sample
MAX_SECONDS = MAX_SAMPLES / SAMPLE_RATE  # 24347.9 s


def sound_file_project(path: Path) -> Project:
    """A project whose Sound pass is one .glsl file (its image pass draws black)."""
    silent = ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.0); }", "<no image>")
    return Project.build(image=Pass.image(silent), sound=Pass.sound(ShaderSource.from_file(path)), path=path)


def sample_count(duration: float) -> int:
    """round(duration * SAMPLE_RATE), refused (ProjectError naming the limit) unless 1 <= it <= what a WAV holds."""
    if isinstance(duration, bool) or not isinstance(duration, (int, float)):
        raise ProjectError(f"sound duration must be a number of seconds, got {duration!r}")
    if not math.isfinite(duration) or not 0 < duration <= MAX_SECONDS:
        raise ProjectError(f"sound duration {duration:g} s is outside what a WAV file holds: give 0 < duration <= "
                           f"{math.floor(MAX_SECONDS)} s (4 GiB of 16-bit stereo at {SAMPLE_RATE} Hz, about 6.7 hours)")
    count = round(duration * SAMPLE_RATE)
    if count < 1:
        raise ProjectError(f"sound duration {duration:g} s is less than one sample (1/{SAMPLE_RATE} s)")
    return count


def sound_blocks(ctx: moderngl.Context, project: Project, *, duration: float, glsl_version: str = "300es",
                 include_dirs: Sequence[Path] = (), options: BuildOptions | None = None) -> Iterator[np.ndarray]:
    """The project's Sound pass as float32 blocks of up to 524288 samples, shape (n, 2), in order; the first
    `next()` compiles the pass. Together they hold round(duration * SAMPLE_RATE) samples."""
    if project.sound is None:
        where = f"{project.path}: " if project.path else ""
        raise ProjectError(f"{where}the project has no Sound pass (a pass with vec2 mainSound(int samp, float time))")
    count = sample_count(duration)
    if options is None:  # options (a BuildOptions: include dirs, defines, GLSL version) replace the two keywords
        options = BuildOptions(glsl_version=glsl_version, include_dirs=tuple(include_dirs))
    renderer = build_renderer(ctx, project, options, kinds=("sound",))
    target = ctx.framebuffer([ctx.texture((ROW, BLOCK_ROWS), 4, dtype="f4")])
    try:
        for offset in range(0, count, ROW * BLOCK_ROWS):
            rows = min(BLOCK_ROWS, -(-(count - offset) // ROW))
            renderer.draw_sound(offset, (ROW, rows), target)
            data = np.frombuffer(target.read(viewport=(0, 0, ROW, rows), components=4, dtype="f4"), np.float32)
            block = data.reshape(-1, 4)[:, :2]  # row 0 first: sample order
            yield block[:min(len(block), count - offset)]
    finally:
        renderer.targets.unbind()
        for tex in target.color_attachments:
            tex.release()
        target.release()
        renderer.release()


def render_sound(ctx: moderngl.Context, project: Project, *, duration: float, glsl_version: str = "300es",
                 include_dirs: Sequence[Path] = (), options: BuildOptions | None = None) -> np.ndarray:
    """The project's Sound pass as float32 samples, shape (n, 2), n = round(duration * SAMPLE_RATE), in memory
    (8 bytes a sample: for long sounds give `sound_blocks` to `write_wav` instead)."""
    out = np.empty((sample_count(duration), 2), dtype=np.float32)
    offset = 0
    for block in sound_blocks(ctx, project, duration=duration, glsl_version=glsl_version,
                              include_dirs=include_dirs, options=options):
        out[offset:offset + len(block)] = block
        offset += len(block)
    return out


def check_wav_path(path: str | os.PathLike[str]) -> Path:
    """Validate a WAV output path (suffix, folder, writable) before rendering."""
    return check_output_path(path, (".wav",))


def write_wav(path: str | os.PathLike[str], samples: np.ndarray | Iterable[np.ndarray], *,
              replace: bool = True) -> Path:
    """Stereo 16-bit PCM at 44100 Hz from an (n, 2) array or blocks of them (e.g. `sound_blocks`), written as they
    come; values beyond [-1, 1] are clipped. Written atomically."""
    p = check_wav_path(path)
    blocks = [samples] if isinstance(samples, np.ndarray) else samples

    def write(f: IO[bytes]) -> None:
        with wave.open(f, "wb") as w:
            w.setnchannels(2)
            w.setsampwidth(2)
            w.setframerate(SAMPLE_RATE)
            for block in blocks:
                pcm = (np.clip(np.nan_to_num(block), -1.0, 1.0) * 32767.0).round().astype("<i2")
                w.writeframesraw(pcm.tobytes())

    atomic_write(p, write, replace=replace)  # replace=False: never replace an existing file (encode.commit)
    return p
