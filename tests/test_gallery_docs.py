"""examples/gallery.glsl and docs/sdf.md (written by scripts/sdf_docs.py), on the real renderer.

The gallery renders at 160x90 into RGBA32F (as #version 300 es and 330 core) without a single non-finite value and
shows its colourful objects; its bound (map() evaluates the 2 x 2 cells around p, not 34 objects) gives the same
image as evaluating every object; every object stays inside the part of its cell that the bound assumes; and it
draws every 3D primitive of shadertoy_local/shaders/sdf/. The page names every sd*/ud* function defined in
shadertoy_local/shaders/sdf/*.glsl
(found here with a regex of its own, not the script's parser) and every image it shows exists.
"""

from __future__ import annotations

import colorsys
import re
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState
from shadertoy_local.output.headless import render

ROOT = Path(__file__).resolve().parent.parent
GALLERY = ROOT / "examples" / "gallery.glsl"
SDF_DIR = ROOT / "shadertoy_local" / "shaders" / "sdf"
PAGE = ROOT / "docs" / "sdf.md"
SIZE = (160, 90)

# Thresholds, with the values measured on llvmpipe (LLVM 15) at 160x90, iTime 0.
MIN_COLOURFUL = 0.05     # fraction of pixels with HSV saturation > 0.3 (the objects): measured 0.106
MIN_HUES = 8             # of 12 hue bins, how many such pixels fill (at least 3 pixels each): measured 12
MAX_BOUND_DIFF = 0.02    # max |bounded - every object| over RGB: measured 0.00014 (0.0099 at 640x360)
MIN_CELL_GAP = 0.0       # smallest distance of an object to the walls of its cell prism: measured 0.040 (object 29)

DEFINITION_RE = re.compile(r"^\w+\s+((?:sd|ud)\w*)\s*\(([^)]*)\)[^;{]*\{", re.M)


def definitions() -> list[tuple[str, int, bool]]:
    """(name, number of parameters, whether the first is a vec3 point) of every sd*/ud* function in
    shadertoy_local/shaders/sdf/."""
    out = []
    for path in sorted(SDF_DIR.glob("*.glsl")):
        for name, params in DEFINITION_RE.findall(path.read_text()):
            args = [a.strip() for a in params.split(",") if a.strip()]
            out.append((name, len(args), bool(args) and args[0].startswith("vec3 ")))
    return out


@pytest.fixture(scope="module")
def gallery_images(session_ctx):
    """{variant: (90, 160, 4) float32} for the default gallery and the one that evaluates every object."""
    out = {}
    for variant, defines in (("bounded", None), ("all", {"GALLERY_ALL": "1"})):
        out[variant] = render(str(GALLERY), FrameState(size=SIZE), target="rgba32f", ctx=session_ctx,
                              defines=defines)
    assert session_ctx.error == "GL_NO_ERROR"
    return out


def test_gallery_renders_finite_with_content(gallery_images):
    img = gallery_images["bounded"]
    assert img.shape == (SIZE[1], SIZE[0], 4) and img.dtype == np.float32
    bad = int((~np.isfinite(img)).sum())
    assert bad == 0, f"{bad} non-finite values in the gallery at {SIZE}"
    rgb = np.clip(img[..., :3], 0.0, 1.0).reshape(-1, 3)
    hsv = np.array([colorsys.rgb_to_hsv(*px) for px in rgb])
    colourful = hsv[:, 1] > 0.3
    fraction = colourful.mean()
    assert fraction >= MIN_COLOURFUL, f"{fraction:.3f} of the pixels are colourful (objects); limit {MIN_COLOURFUL}"
    bins = np.bincount((hsv[colourful, 0] * 12).astype(int) % 12, minlength=12)
    hues = int((bins >= 3).sum())
    assert hues >= MIN_HUES, f"the objects fill {hues} of 12 hue bins ({bins.tolist()}); limit {MIN_HUES}"


def test_gallery_renders_the_same_under_glsl_330(gallery_images, session_ctx):
    img = render(str(GALLERY), FrameState(size=SIZE), target="rgba32f", ctx=session_ctx, glsl_version="330")
    assert np.isfinite(img).all()
    assert float(np.abs(img - gallery_images["bounded"]).max()) <= MAX_BOUND_DIFF   # measured 0.0


def test_bounded_map_matches_every_object(gallery_images):
    """The per-cell bound changes the cost, not the picture (a block chosen half a cell off, for one, makes
    the bound negative and speckles the shadows: 0.64 here)."""
    diff = np.abs(gallery_images["bounded"][..., :3] - gallery_images["all"][..., :3])
    assert np.isfinite(gallery_images["all"]).all()
    worst = float(diff.max())
    y, x = np.unravel_index(int(diff.max(axis=-1).argmax()), diff.shape[:2])
    assert worst <= MAX_BOUND_DIFF, f"bounded and full gallery differ by {worst:.4f} at pixel ({x}, {y})"


FIT_CHECK = """#define mainImage galleryImage
%s
#undef mainImage
// Pixel k: the smallest distance of object k over points on the walls and the top of its prism
// |x|, |z| <= OBJECT_HALF_WIDTH, y <= OBJECT_HEIGHT (from y = -0.3, below the floor).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    int id = int(fragCoord.x);
    const int N = 48;
    float w = OBJECT_HALF_WIDTH;
    float dmin = 1e10;
    for (int i = RM_ZERO; i <= N; i++) {
        for (int j = 0; j <= N; j++) {
            float u = -1.0 + 2.0 * float(i) / float(N);
            float v = float(j) / float(N);
            float y = mix(-0.3, OBJECT_HEIGHT, v);
            dmin = min(dmin, objectDistance(id, vec3(w, y, u * w)));
            dmin = min(dmin, objectDistance(id, vec3(-w, y, u * w)));
            dmin = min(dmin, objectDistance(id, vec3(u * w, y, w)));
            dmin = min(dmin, objectDistance(id, vec3(u * w, y, -w)));
            dmin = min(dmin, objectDistance(id, vec3(u * w, OBJECT_HEIGHT, (2.0 * v - 1.0) * w)));
        }
    }
    fragColor = vec4(dmin, 0.0, 0.0, 1.0);
}
"""


def test_objects_stay_inside_their_cells(session_ctx):
    """map()'s bound on the other cells assumes every object inside |x|, |z| <= OBJECT_HALF_WIDTH, y <= OBJECT_HEIGHT
    around its cell's floor centre: no wall or top point of that prism may be inside an object."""
    count = int(re.search(r"#define OBJECT_COUNT (\d+)", GALLERY.read_text())[1])
    img = render(FIT_CHECK % GALLERY.read_text(), FrameState(size=(count, 1)), target="rgba32f", ctx=session_ctx)
    gaps = img[0, :, 0]
    worst = int(np.argmin(gaps))
    assert gaps[worst] > MIN_CELL_GAP, f"object {worst} reaches out of its cell prism (distance {gaps[worst]:.4f})"


def test_gallery_draws_every_primitive():
    """Each 3D sd*/ud* function (each overload, by its number of arguments) is called by some object."""
    text = GALLERY.read_text()
    drawn = set()
    for expr in re.findall(r"^\s*case \d+: return (.*?);\s*$", text, re.M | re.S):
        for m in re.finditer(r"\b((?:sd|ud)[A-Z]\w*)\s*\(", expr):
            depth, count = 0, 1
            for c in expr[m.end() - 1:]:
                depth += (c == "(") - (c == ")")
                count += c == "," and depth == 1
                if depth == 0:
                    break
            drawn.add((m[1], count))
    missing = [f"{name} ({n} arguments)" for name, n, is3d in definitions()
               if is3d and "_" not in name and (name, n) not in drawn]
    assert not missing, f"not in {GALLERY.name}: {missing}"


def test_page_names_every_function_and_its_images_exist():
    page = PAGE.read_text()
    names = sorted({name for name, _, _ in definitions()})
    assert len(names) >= 35, names                    # the regex found the library
    missing = [n for n in names if not re.search(rf"\b{n}\b", page)]
    assert not missing, f"docs/sdf.md does not name {missing}: rerun scripts/sdf_docs.py"
    images = re.findall(r"\]\((img/[^)\s]+\.png)\)", page)
    assert "img/gallery.png" in images and sum(i.startswith("img/sdf/") for i in images) >= 34
    absent = sorted({i for i in images if not (PAGE.parent / i).is_file()})
    assert not absent, f"docs/sdf.md shows images that do not exist: {absent}"


def test_page_is_up_to_date_with_the_glsl():
    """docs/sdf.md is generated: a header, signature or setting changed without rerunning the script fails here."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "sdf_docs.py"), "--check"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
