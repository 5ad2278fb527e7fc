"""Render a few frames of a shader headless with the Python API and save them as PNGs.

    python examples/render_frames.py [SHADER] [--out DIR]

With no SHADER it renders the bundled default demo. Every example runs in CI.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import shadertoy_local as st
from shadertoy_local.output.files import write_png
from shadertoy_local.output.headless import default_demo_path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("shader", nargs="?", default=default_demo_path())
    parser.add_argument("--out", type=Path, default=Path("frames"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    ctx = st.headless_context()
    # Assemble and compile once, then render as many frames as wanted from explicit frame states.
    renderer = st.ImageRenderer(ctx, st.assemble_image_pass(st.ShaderSource.from_file(args.shader)))
    for frame in (0, 60, 120):
        state = st.FrameState(size=(320, 180), time=frame / 60.0, frame=frame)
        path = write_png(args.out / f"frame_{frame:04d}.png", renderer.render(state))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
