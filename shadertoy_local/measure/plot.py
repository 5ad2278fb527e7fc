"""A scatter plot of cost against error with the Pareto front drawn, as a PNG, with matplotlib.

Logarithmic axes with labelled ticks on both; a horizontal line where the error meets the target (y = 1 when
errors are given as a fraction of the target); a legend above the axes for the marks (filled: meets the target,
hollow: misses it, red: on the Pareto front, black square: the classic baseline). Only the front and the baseline
are labelled (the report's table lists every configuration): each label goes to the first of a few offsets around
its point where it overlaps no other label or mark and stays inside the axes, with a leader line, and is left out
(counted in the legend) where none does.

matplotlib is used through its object API on the Agg canvas (Figure and FigureCanvasAgg, no pyplot): no display,
no global backend switch, no figure registry to close.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# Where a label may go, in points from its mark: (dx, dy, horizontal alignment), tried in order.
_LABEL_OFFSETS = ((7, 6, "left"), (7, -13, "left"), (-7, 6, "right"), (-7, -13, "right"), (7, 18, "left"),
                  (7, -25, "left"), (-7, 18, "right"), (-7, -25, "right"))
FRONT_COLOUR = "#c83c28"
OTHER_COLOUR = "#5a6ec8"
BASELINE_COLOUR = "#141414"
TARGET_COLOUR = "#28a03c"


@dataclass(frozen=True)
class PlotPoint:
    x: float
    y: float
    label: str
    front: bool = False
    meets: bool = False
    baseline: bool = False


@dataclass
class PlotLayout:
    """Where things landed in the PNG (pixels, origin top left), for tests and callers that annotate it."""

    size: tuple[int, int]
    x_ticks: list[tuple[float, str]]
    y_ticks: list[tuple[float, str]]
    points: list[tuple[float, float]]                  # each drawn point's centre, in the order given
    labels: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)  # label -> x0, y0, x1, y1
    unlabelled: list[str] = field(default_factory=list)  # front/baseline labels that found no free place
    target_row: float | None = None                     # the quality-target line's row
    axes_box: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


def _tick_values(lo: float, hi: float) -> list[float]:
    """Tick values within [lo, hi]: powers of ten over a wide range, 1-2-5 over a few decades, and evenly spaced
    round numbers (at most 8) under about one decade, where a log axis has too few powers to label."""
    decades = math.log10(hi / lo)
    if decades <= 1.2:
        for step in (m * 10.0 ** e for e in range(math.floor(math.log10(hi - lo)) - 2, 40) for m in (1, 2, 2.5, 5)):
            first, last = math.ceil(lo / step), math.floor(hi / step)
            if last - first + 1 <= 8:
                return [k * step for k in range(first, last + 1)]
    mantissas = (1,) if decades > 4 else (1, 2, 5)
    out = []
    for e in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        for m in mantissas:
            v = m * 10.0 ** e
            if lo <= v <= hi:
                out.append(v)
    return out


def _fmt(v: float) -> str:
    return f"{v:g}" if 1e-3 <= abs(v) < 1e5 else f"{v:.0e}"


def _limits(values: Sequence[float], pad: float) -> tuple[float, float]:
    lo, hi = min(values) / pad, max(values) * pad
    if hi / lo < 3.0:  # at least half a decade, so two labelled ticks fit
        mid = math.sqrt(lo * hi)
        lo, hi = mid / math.sqrt(3.0), mid * math.sqrt(3.0)
    return lo, hi


def pareto_plot(points: Sequence[PlotPoint], path: str | Path, *, title: str, xlabel: str, ylabel: str,
                target_y: float | None = 1.0, size: tuple[int, int] = (960, 640)) -> PlotLayout:
    """Draw `points` (cost x, error y) to the PNG `path` at `size` pixels; returns where things landed."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator

    dpi = 100
    w, h = size
    fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.09, 0.11, 0.88, 0.73))
    pts = [p for p in points if p.x > 0 and p.y > 0 and math.isfinite(p.x) and math.isfinite(p.y)]
    xs = [p.x for p in pts] or [1.0, 10.0]
    ys = [p.y for p in pts] + ([target_y] if target_y else [])
    x_lo, x_hi = _limits(xs, 1.15)
    y_lo, y_hi = _limits(ys or [0.1, 10.0], 1.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    x_ticks, y_ticks = _tick_values(x_lo, x_hi), _tick_values(y_lo, y_hi)
    for axis, ticks in ((ax.xaxis, x_ticks), (ax.yaxis, y_ticks)):
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_ticklabels([_fmt(v) for v in ticks])
        axis.set_minor_locator(NullLocator())
        axis.set_minor_formatter(NullFormatter())
    ax.grid(True, color="#e6e6e6", linewidth=0.8)
    ax.set_axisbelow(True)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)

    if target_y:
        ax.axhline(target_y, color=TARGET_COLOUR, linewidth=1.6, linestyle="--", zorder=1)
    front = sorted((p for p in pts if p.front), key=lambda p: p.x)
    if len(front) > 1:
        ax.plot([p.x for p in front], [p.y for p in front], color=FRONT_COLOUR, linewidth=1.5, zorder=2)
    for p in pts:
        colour = BASELINE_COLOUR if p.baseline else FRONT_COLOUR if p.front else OTHER_COLOUR
        edge = FRONT_COLOUR if p.front else colour  # a baseline on the front gets the front's red rim
        ax.plot([p.x], [p.y], linestyle="none", marker="s" if p.baseline else "o", markersize=8 if p.front else 6,
                markeredgecolor=edge, markeredgewidth=1.6, markerfacecolor=colour if p.meets else "white",
                zorder=4 if p.baseline else 3)

    unlabelled = _place_labels(canvas, ax, [p for p in pts if p.front or p.baseline], pts)
    handles: list[Any] = [
        Line2D([], [], linestyle="none", marker="o", color="#777777", markerfacecolor="#777777",
               label="meets the target"),
        Line2D([], [], linestyle="none", marker="o", color="#777777", markerfacecolor="white",
               label="misses the target"),
        Line2D([], [], color=FRONT_COLOUR, marker="o", label="Pareto front"),
        Line2D([], [], linestyle="none", marker="s", color=BASELINE_COLOUR, label="classic baseline"),
        Line2D([], [], linestyle="none", marker="o", color=OTHER_COLOUR, label="other configurations (table)"),
    ]
    if target_y:
        handles.append(Line2D([], [], color=TARGET_COLOUR, linestyle="--", label="quality target"))
    if unlabelled:
        handles.append(Line2D([], [], linestyle="none", label=f"{len(unlabelled)} label(s) left out: no room"))
    _legend_above(fig, canvas, ax, handles)
    _fit_title(fig, canvas, title)
    canvas.draw()
    layout = _layout(fig, canvas, ax, pts, target_y, size)
    layout.x_ticks = [(v, _fmt(v)) for v in x_ticks]
    layout.y_ticks = [(v, _fmt(v)) for v in y_ticks]
    layout.unlabelled = unlabelled
    fig.savefig(path, format="png", dpi=dpi)
    return layout


def _place_labels(canvas: Any, ax: Any, labelled: Sequence[PlotPoint], marks: Sequence[PlotPoint]) -> list[str]:
    """Annotate each point at the first offset where its text overlaps no placed label and no mark and fits the
    axes; returns the labels that found no place."""
    from matplotlib.text import Text
    from matplotlib.transforms import Bbox

    renderer = canvas.get_renderer()
    axes_box = ax.get_window_extent(renderer)
    placed: list[Any] = []
    for m in marks:  # each mark is an obstacle of its marker's size (about 8 points, 11 pixels)
        x, y = ax.transData.transform((m.x, m.y))
        placed.append(Bbox.from_extents(x - 6, y - 6, x + 6, y + 6))
    left_out = []
    for p in sorted(labelled, key=lambda q: (not q.baseline, q.x)):
        colour = BASELINE_COLOUR if p.baseline else FRONT_COLOUR
        for dx, dy, ha in _LABEL_OFFSETS:
            text = ax.annotate(p.label, (p.x, p.y), xytext=(dx, dy), textcoords="offset points", ha=ha,
                               va="bottom", fontsize=8, color=colour, zorder=5,
                               bbox={"boxstyle": "square,pad=0.1", "facecolor": "white", "edgecolor": "none",
                                     "alpha": 0.8},
                               arrowprops={"arrowstyle": "-", "color": colour, "linewidth": 0.6, "shrinkA": 0,
                                           "shrinkB": 5})
            text.update_positions(renderer)
            box = Text.get_window_extent(text, renderer)  # the text alone, without its leader line
            inside = (box.x0 >= axes_box.x0 and box.x1 <= axes_box.x1 and box.y0 >= axes_box.y0
                      and box.y1 <= axes_box.y1)
            if inside and not any(box.overlaps(other) for other in placed):
                placed.append(box)
                break
            text.remove()
        else:
            left_out.append(p.label)
    return left_out


def _legend_above(fig: Any, canvas: Any, ax: Any, handles: list[Any]) -> None:
    """The legend in a row above the axes (never over a point or label), in two rows if one is too wide."""
    for ncol in (len(handles), (len(handles) + 1) // 2):
        legend = ax.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.01), ncol=ncol, fontsize=8,
                           frameon=False, handletextpad=0.4, columnspacing=1.2)
        if legend.get_window_extent(canvas.get_renderer()).width <= fig.bbox.width - 10:
            return


def _fit_title(fig: Any, canvas: Any, title: str) -> None:
    """The title on one line if a font of 10 points or more fits it, else on two lines, as large as fits."""
    renderer = canvas.get_renderer()
    width = fig.bbox.width - 20
    text = fig.suptitle(title, fontsize=12, y=0.985, va="top")
    for fontsize in (12, 11, 10):
        text.set_fontsize(fontsize)
        if text.get_window_extent(renderer).width <= width:
            return
    words = title.split(" ")
    for fontsize in (12, 11, 10, 9, 8, 7):
        text.set_fontsize(fontsize)
        # Break where the two lines come out closest in width.
        splits = [(" ".join(words[:i]), " ".join(words[i:])) for i in range(1, len(words))]
        best = min(splits or [(title, "")], key=lambda pair: abs(len(pair[0]) - len(pair[1])))
        text.set_text("\n".join(part for part in best if part))
        if text.get_window_extent(renderer).width <= width:
            return


def _layout(fig: Any, canvas: Any, ax: Any, pts: Sequence[PlotPoint], target_y: float | None,
            size: tuple[int, int]) -> PlotLayout:
    renderer = canvas.get_renderer()
    h = fig.bbox.height

    def flip(box: Any) -> tuple[float, float, float, float]:
        return (box.x0, h - box.y1, box.x1, h - box.y0)

    centres = [ax.transData.transform((p.x, p.y)) for p in pts]
    from matplotlib.text import Text

    labels = {t.get_text(): flip(Text.get_window_extent(t, renderer)) for t in ax.texts}
    row = h - ax.transData.transform((1.0, target_y))[1] if target_y else None
    return PlotLayout(size, [], [], [(float(x), float(h - y)) for x, y in centres], labels, [],
                      None if row is None else float(row), flip(ax.get_window_extent(renderer)))
