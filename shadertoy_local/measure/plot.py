"""A scatter plot of cost against error with the Pareto front drawn, as a PNG, with Pillow only (no plotting
library is a dependency). Logarithmic axes; each point labelled; a horizontal line where the error meets the
target (y = 1 when errors are given as a fraction of the target)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class PlotPoint:
    x: float
    y: float
    label: str
    front: bool = False
    meets: bool = False
    baseline: bool = False


def _ticks(lo: float, hi: float) -> list[float]:
    """Powers of ten (and 2 and 5 between them when the range is short) within [lo, hi]."""
    out = []
    for e in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        for m in ((1, 2, 5) if hi / lo < 1e3 else (1,)):
            v = m * 10.0 ** e
            if lo <= v <= hi:
                out.append(v)
    return out


def _fmt(v: float) -> str:
    return f"{v:g}" if 1e-3 <= abs(v) < 1e5 else f"{v:.0e}"


def pareto_plot(points: Sequence[PlotPoint], path: str | Path, *, title: str, xlabel: str, ylabel: str,
                target_y: float | None = 1.0, size: tuple[int, int] = (960, 640)) -> None:
    from PIL import Image, ImageDraw, ImageFont

    w, h = size
    left, right, top, bottom = 90, 30, 50, 70
    img = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    pts = [p for p in points if p.x > 0 and p.y > 0 and math.isfinite(p.x) and math.isfinite(p.y)]
    ys = [p.y for p in pts] + ([target_y] if target_y else [])
    xs = [p.x for p in pts]
    if not pts:
        xs, ys = [1.0, 10.0], [0.1, 10.0]
    x_lo, x_hi = min(xs) / 1.3, max(xs) * 1.3
    y_lo, y_hi = min(ys) / 2.0, max(ys) * 2.0

    def px(x: float) -> float:
        return left + (math.log(x) - math.log(x_lo)) / (math.log(x_hi) - math.log(x_lo)) * (w - left - right)

    def py(y: float) -> float:
        return h - bottom - (math.log(y) - math.log(y_lo)) / (math.log(y_hi) - math.log(y_lo)) * (h - top - bottom)

    draw.rectangle([left, top, w - right, h - bottom], outline=(0, 0, 0))
    for t in _ticks(x_lo, x_hi):
        draw.line([px(t), h - bottom, px(t), h - bottom + 5], fill=(0, 0, 0))
        draw.line([px(t), top, px(t), h - bottom], fill=(235, 235, 235))
        draw.text((px(t) - 10, h - bottom + 8), _fmt(t), fill=(0, 0, 0), font=font)
    for t in _ticks(y_lo, y_hi):
        draw.line([left - 5, py(t), left, py(t)], fill=(0, 0, 0))
        draw.line([left, py(t), w - right, py(t)], fill=(235, 235, 235))
        draw.text((left - 60, py(t) - 6), _fmt(t), fill=(0, 0, 0), font=font)
    if target_y:
        draw.line([left, py(target_y), w - right, py(target_y)], fill=(40, 160, 60), width=2)
        draw.text((w - right - 150, py(target_y) - 16), "quality target", fill=(40, 160, 60), font=font)
    front = sorted((p for p in pts if p.front), key=lambda p: p.x)
    if len(front) > 1:
        draw.line([(px(p.x), py(p.y)) for p in front], fill=(200, 60, 40), width=2)
    for p in pts:
        r = 6 if p.front else 4
        colour = (20, 20, 20) if p.baseline else (200, 60, 40) if p.front else (90, 110, 200)
        shape = [px(p.x) - r, py(p.y) - r, px(p.x) + r, py(p.y) + r]
        if p.meets:
            draw.ellipse(shape, fill=colour)
        else:
            draw.ellipse(shape, outline=colour, width=2)
        if p.front or p.baseline:
            draw.text((px(p.x) + 8, py(p.y) - 6), p.label, fill=colour, font=font)
    draw.text((left, 15), title, fill=(0, 0, 0), font=font)
    draw.text((w // 2 - 80, h - 30), xlabel, fill=(0, 0, 0), font=font)
    draw.text((10, top - 30), ylabel, fill=(0, 0, 0), font=font)
    draw.text((w - 420, h - 30), "filled: meets the target; red: Pareto front; black: classic baseline",
              fill=(80, 80, 80), font=font)
    img.save(path)
