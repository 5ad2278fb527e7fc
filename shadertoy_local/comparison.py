"""Tolerant, explained image comparison and golden-image metadata (used by the pytest plugin and `compare`).

A pixel differs when any channel differs by more than `tolerance` (0-255). Two images match when the share of
differing pixels is at most `max_fraction` and, if `min_psnr` is given, the PSNR is at least that.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import OutputError, ProjectError

DEFAULT_TOLERANCE = 2
DEFAULT_MAX_FRACTION = 0.001
METADATA_KEYS = ("renderer", "glsl_version", "size", "time", "frame", "tool_version")


@dataclass(frozen=True)
class ComparisonResult:
    """How two images differ, and whether that is within the thresholds."""

    passed: bool
    max_diff: int
    beyond: int
    pixels: int
    psnr: float
    worst_pixel: tuple[int, int] | None  # (x, y), y from the top row
    tolerance: int
    max_fraction: float
    min_psnr: float | None
    size_mismatch: str | None = None

    @property
    def fraction(self) -> float:
        return self.beyond / self.pixels if self.pixels else 0.0

    def summary(self) -> str:
        """One line of metrics."""
        if self.size_mismatch:
            return self.size_mismatch
        psnr = "inf" if math.isinf(self.psnr) else f"{self.psnr:.1f} dB"
        worst = f" at x={self.worst_pixel[0]}, y={self.worst_pixel[1]} (from the top)" if self.worst_pixel else ""
        floor = f", PSNR floor {self.min_psnr:g} dB" if self.min_psnr is not None else ""
        return (f"max difference {self.max_diff}/255{worst}; {self.beyond} of {self.pixels} pixels "
                f"({100 * self.fraction:.3f}%) beyond {self.tolerance}/255 (allowed {100 * self.max_fraction:.3f}%); "
                f"PSNR {psnr}{floor}")


def load_rgb(image: str | os.PathLike[str] | np.ndarray) -> np.ndarray:
    """An (h, w, 3) uint8 array from a path or an array (RGBA, grey and float 0-1 arrays are converted)."""
    if isinstance(image, np.ndarray):
        arr = image
        if arr.dtype != np.uint8:
            arr = np.clip(np.round(arr * 255.0), 0, 255).astype(np.uint8)
        if arr.ndim == 2:
            arr = np.stack([arr] * 3, axis=-1)
        return np.ascontiguousarray(arr[..., :3])
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(image) as im:
            return np.asarray(im.convert("RGB"))
    except FileNotFoundError:
        raise ProjectError(f"{image}: no such image file") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise ProjectError(f"{image}: not a readable image ({exc})") from None


def compare(expected: str | os.PathLike[str] | np.ndarray, actual: str | os.PathLike[str] | np.ndarray, *,
            tolerance: int = DEFAULT_TOLERANCE, max_fraction: float = DEFAULT_MAX_FRACTION,
            min_psnr: float | None = None) -> ComparisonResult:
    """Compare two images (paths or arrays).

    Example:
        >>> a = np.zeros((2, 2, 3), np.uint8); b = a.copy(); b[0, 0] = 9
        >>> r = compare(a, b, tolerance=2, max_fraction=0.3)
        >>> r.passed, r.max_diff, r.beyond
        (True, 9, 1)
    """
    a, b = load_rgb(expected), load_rgb(actual)
    if a.shape != b.shape:
        return ComparisonResult(False, 255, a.shape[0] * a.shape[1], a.shape[0] * a.shape[1], 0.0, None, tolerance,
                                max_fraction, min_psnr,
                                f"size differs: expected {a.shape[1]}x{a.shape[0]}, got {b.shape[1]}x{b.shape[0]}")
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    beyond = int((diff > tolerance).sum())
    max_diff = int(diff.max()) if diff.size else 0
    worst = None
    if max_diff:
        y, x = np.unravel_index(int(diff.argmax()), diff.shape)
        worst = (int(x), int(y))
    mse = float(((a.astype(np.float64) - b.astype(np.float64)) ** 2).mean()) if a.size else 0.0
    psnr = math.inf if mse == 0 else 10.0 * math.log10(255.0 ** 2 / mse)
    passed = beyond <= max_fraction * diff.size and (min_psnr is None or psnr >= min_psnr)
    return ComparisonResult(passed, max_diff, beyond, int(diff.size), psnr, worst, tolerance, max_fraction, min_psnr)


def diff_image(expected: str | os.PathLike[str] | np.ndarray, actual: str | os.PathLike[str] | np.ndarray,
               tolerance: int = DEFAULT_TOLERANCE) -> np.ndarray:
    """An amplified heat map, (h, w, 3) uint8: the expected image dimmed where equal, yellow to red as the
    difference grows (x16, so 1/255 shows), magenta beyond the tolerance; all magenta when the sizes differ."""
    a, b = load_rgb(expected), load_rgb(actual)
    if a.shape != b.shape:
        h, w = max(a.shape[0], b.shape[0]), max(a.shape[1], b.shape[1])
        return np.full((h, w, 3), (255, 0, 255), np.uint8)
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1).astype(np.float32)
    amplified = np.clip(diff * 16.0, 0, 255) / 255.0  # a 1/255 difference is already visible
    base = (0.25 * a.mean(axis=-1) / 255.0)[..., None] * np.ones(3)  # the expected image, dimmed, for orientation
    heat = np.stack([np.ones_like(amplified), 1.0 - amplified, np.zeros_like(amplified)], axis=-1)
    out = np.where((diff > 0)[..., None], heat, base)
    out[diff > tolerance] = (1.0, 0.0, 1.0)
    return (out * 255).astype(np.uint8)


def write_golden(path: str | os.PathLike[str], rgb: np.ndarray, metadata: dict[str, str]) -> Path:
    """Write a PNG with metadata in text chunks (through a temporary file, renamed into place)."""
    from PIL import Image, PngImagePlugin

    from .encode import atomic_write

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    info = PngImagePlugin.PngInfo()
    for key, value in metadata.items():
        info.add_text(f"shadertoy-local:{key}", str(value))
    image = Image.fromarray(np.ascontiguousarray(rgb[..., :3]), "RGB")
    atomic_write(p, lambda f: image.save(f, format="PNG", pnginfo=info))
    return p


def read_metadata(path: str | os.PathLike[str]) -> dict[str, str]:
    """The shadertoy-local text chunks of a PNG (empty when it has none)."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            text = getattr(im, "text", {}) or {}
    except OSError as exc:
        raise OutputError(f"{path}: cannot read ({exc})") from None
    prefix = "shadertoy-local:"
    return {k[len(prefix):]: v for k, v in text.items() if k.startswith(prefix)}
