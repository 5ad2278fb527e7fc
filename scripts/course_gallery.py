"""Render a thumbnail of every scene in examples/course/ with the tool's headless renderer into docs/img/course/,
and rewrite the gallery table in README.md between its <!-- course-gallery --> markers.

Run from the checkout: python scripts/course_gallery.py   (about a second per scene on llvmpipe)"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COURSE = ROOT / "examples" / "course"
IMAGES = ROOT / "docs" / "img" / "course"
README = ROOT / "README.md"
SIZE = (240, 135)
TIME = 1.0
COLUMNS = 4
START, END = "<!-- course-gallery -->", "<!-- /course-gallery -->"


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from shadertoy_local import FrameState
    from shadertoy_local.gl.context import headless_context
    from shadertoy_local.output.files import write_png
    from shadertoy_local.output.headless import render
    from shadertoy_local.scene import load_scene

    ctx = headless_context()
    IMAGES.mkdir(parents=True, exist_ok=True)
    cells = []
    started = time.perf_counter()
    for path in sorted(COURSE.glob("*.toml")):
        scene = load_scene(path)
        image = render(str(path), FrameState(size=SIZE, time=TIME), ctx=ctx)
        out = IMAGES / f"{path.stem}.png"
        write_png(out, image)
        cells.append(f"[![{scene.name}](docs/img/course/{out.name})](examples/course/{path.name})<br>"
                     f"`{path.name}`")
    seconds = time.perf_counter() - started
    rows = ["| " + " | ".join([""] * COLUMNS) + " |", "|" + "---|" * COLUMNS]
    for i in range(0, len(cells), COLUMNS):
        chunk = cells[i:i + COLUMNS] + [""] * (COLUMNS - len(cells[i:i + COLUMNS]))
        rows.append("| " + " | ".join(chunk) + " |")
    text = README.read_text(encoding="utf-8")
    if START not in text or END not in text:
        print(f"README.md has no {START} ... {END} section", file=sys.stderr)
        return 1
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    note = (f"*{len(cells)} scenes at {SIZE[0]}x{SIZE[1]}, iTime {TIME:g}, rendered by `scripts/course_gallery.py` "
            f"on {ctx.info['GL_RENDERER']}.*")
    README.write_text(head + START + "\n" + "\n".join(rows) + "\n\n" + note + "\n" + END + tail, encoding="utf-8")
    print(f"{len(cells)} thumbnails in {seconds:.1f} s; README.md updated", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
