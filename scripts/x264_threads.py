"""Measure libx264 encode-only speed at 1080p (rgba input, yuv420p) for thread types SLICE and FRAME.

    python scripts/x264_threads.py [--frames 120]

Helps choose the encoder threading for `record` on a given machine (prints os.cpu_count()).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import av
import numpy as np


def encode_fps(frames: int, thread_type: str, size: tuple[int, int] = (1920, 1080)) -> float:
    w, h = size
    rng = np.random.default_rng(0)
    base = rng.integers(0, 255, (h, w, 4), dtype=np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        container = av.open(os.path.join(tmp, "t.mp4"), "w")
        stream = container.add_stream("libx264", rate=60)
        cc = stream.codec_context  # not the stream's passthroughs, which PyAV 19 deprecates
        cc.width, cc.height, cc.pix_fmt = w, h, "yuv420p"
        cc.thread_type = thread_type
        start = time.perf_counter()
        for k in range(frames):
            frame = av.VideoFrame.from_ndarray(np.roll(base, k * 8, axis=1), format="rgba")
            frame.pts = k
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode(None):
            container.mux(packet)
        container.close()
        return frames / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120)
    args = parser.parse_args()
    print(f"cpus: {os.cpu_count()}, PyAV {av.__version__}, 1920x1080 rgba -> yuv420p, {args.frames} frames")
    for thread_type in ("SLICE", "FRAME", "SLICE", "FRAME"):
        print(f"  {thread_type}: {encode_fps(args.frames, thread_type):.1f} fps")


if __name__ == "__main__":
    main()
