"""Output writers: atomic, with normal file permissions, rows as given."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
from PIL import Image

from shadertoy_local import OutputError
from shadertoy_local.output.files import write_npy, write_png


def test_png_has_the_mode_a_plain_open_gives(tmp_path):
    mask = os.umask(0o022)
    try:
        p = write_png(tmp_path / "a.png", np.zeros((2, 3, 4), np.uint8))
    finally:
        os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o644
    with Image.open(p) as image:
        assert image.size == (3, 2)
    assert not [f for f in os.listdir(tmp_path) if f != "a.png"], "temporary files left behind"


def test_overwrite_keeps_existing_mode(tmp_path):
    p = tmp_path / "a.npy"
    p.write_bytes(b"old")
    p.chmod(0o640)
    write_npy(p, np.ones((1, 1, 4), np.float32))
    assert stat.S_IMODE(p.stat().st_mode) == 0o640 and np.load(p).dtype == np.float32


def test_unknown_suffix(tmp_path):
    with pytest.raises(OutputError, match="use one of .png"):
        write_png(tmp_path / "a.gif", np.zeros((1, 1, 4), np.uint8))
