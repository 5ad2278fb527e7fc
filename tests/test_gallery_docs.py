"""examples/gallery.glsl and docs/sdf.md (written by scripts/sdf_docs.py), on the real renderer.

The gallery renders at 160x90 into RGBA32F (as #version 300 es and 330 core) without a single non-finite value and
shows its colourful objects; its bound in map() (it evaluates the 2 x 2 cells around p, not 34 objects) gives the
same image as evaluating every object; its ray bounds (one per row, raymarch/intervals.glsl) give the same image as
-D RM_BOUNDS=0, which marches every ray whole, for fewer map() calls (counted by the probe); every object stays
inside the part of its cell that both bounds assume; GALLERY_SOLO shows one object; and it draws every 3D primitive
of shadertoy_local/shaders/sdf/. The page names every sd*/ud* function defined in shadertoy_local/shaders/sdf/*.glsl
and every function of the interval files (found here with regexes of its own, not the script's parser), every image
it shows exists, its bounded example renders the same with and without bounds, and it is what the script writes.
"""

from __future__ import annotations

import colorsys
import re
from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState
from shadertoy_local.gl.build import BuildOptions
from shadertoy_local.measure.probe import MarchProbe, probe_march
from shadertoy_local.output.headless import render

ROOT = Path(__file__).resolve().parent.parent
GALLERY = ROOT / "examples" / "gallery.glsl"
SHADERS = ROOT / "shadertoy_local" / "shaders"
SDF_DIR = SHADERS / "sdf"
INTERVAL_FILES = (SHADERS / "raymarch" / "intervals.glsl", SHADERS / "lighting" / "shadow_intervals.glsl")
PAGE = ROOT / "docs" / "sdf.md"
SIZE = (160, 90)

# Thresholds, with the values measured on llvmpipe (LLVM 15) at 160x90, iTime 0.
MIN_COLOURFUL = 0.05     # fraction of pixels with HSV saturation > 0.3 (the objects): measured 0.106
MIN_HUES = 8             # of 12 hue bins, how many such pixels fill (at least 3 pixels each): measured 12
MAX_BOUND_DIFF = 0.02    # max |bounded - every object| over RGB: measured 0.0000068 (0.0000029 at 640x360)
MIN_CELL_GAP = 0.0       # smallest distance of an object to the walls of its cell prism: measured 0.040 (object 29)
# Bounds against -D RM_BOUNDS=0. The two march from different places (a bound's entry, the camera), so their hits
# agree within the hit threshold: they part only on rays that graze a silhouette within it, and on the Mandelbulb,
# whose detail is finer than a pixel here. A bound that cuts an object moves whole patches of hits; one that stops
# a shadow too early (pad below tmax / k) changes penumbrae where the hits agree. The limits, against what was
# measured with the gallery as it is and with deliberately broken bounds (the rows' tops at y = 1.3 or 1.45, the
# shadow's pad at 0.1 or 0), each of which fails one of them:
MAX_CHANGED = 0.01       # pixels whose colour differs by > 2/255: measured 0.0025 (36 of 14400)
MAX_MOVED = 0.001        # pixels whose first hit moved by > 1% of t (or appeared): measured 0.0003 (4); tops cut: 24
AGREE_T = 1e-4           # hits agree: t within 1e-4 of t and normals within 0.5 degrees (99.2% of pixels)
AGREE_NORMAL_DEG = 0.5
MAX_SHADING_DIFF = 2.0 / 255   # colour where the hits agree: measured 1.1/255; tops at 1.45: 3.3/255 (the shadows
                               # stop there), the pad at 0.1: 6.5/255, at 0: 19.7/255
MAX_EXAMPLE_CHANGED = 0.001   # the page's bounded example (no fractal): measured 0.00014 (2 of 14400)
MIN_EVALS_RATIO = 2.0    # map() calls per pixel without bounds / with: measured 31.0 / 9.24 = 3.4 (the example: 4.3)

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


@pytest.fixture(scope="module")
def gallery_probes(session_ctx) -> dict[str, MarchProbe]:
    """The gallery's march data at SIZE with its bounds and with -D RM_BOUNDS=0 (shadertoy_local/measure/probe.py),
    under the fragment pipeline. What is compared is the march, whichever pipeline runs it. Under compute, which
    `auto` picks on NVIDIA, each of the probe's eight renders builds the fragment program and the compute shader:
    on an H100 this fixture took 311 s, the longest step of the suite there. llvmpipe's `auto` is fragment."""
    options = BuildOptions(pipeline="fragment")
    return {name: probe_march(GALLERY, SIZE, defines=defines, ctx=session_ctx, options=options)
            for name, defines in (("bounded", {}), ("whole", {"RM_BOUNDS": "0"}))}


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels whose colour differs by more than 2/255 in some channel."""
    return float((np.abs(a - b).max(axis=-1) > 2.0 / 255).mean())


def test_bounds_change_the_cost_not_the_picture(gallery_probes):
    """Marching only inside the rows' bounds (and shadowing only near them) gives the picture of marching every
    ray whole, for fewer map() calls."""
    bounded, whole = gallery_probes["bounded"], gallery_probes["whole"]
    assert bounded.nonfinite() == 0 and whole.nonfinite() == 0
    changed = changed_fraction(bounded.color, whole.color)
    assert changed <= MAX_CHANGED, f"{changed:.2%} of the pixels change with -D RM_BOUNDS=0; limit {MAX_CHANGED:.0%}"

    t_b, t_w = np.nan_to_num(bounded.t), np.nan_to_num(whole.t)
    moved = (bounded.hit != whole.hit) | (np.abs(t_b - t_w) > 0.01 * t_w)
    assert moved.mean() <= MAX_MOVED, (f"{int(moved.sum())} pixels hit elsewhere with -D RM_BOUNDS=0 (a bound cuts "
                                       f"an object?); limit {MAX_MOVED:.1%} of {moved.size}")

    # The floor's normal is not computed by rmNormal (it is exactly up), so the probe reads zero there in both.
    unset = (np.abs(bounded.normal).sum(-1) == 0) & (np.abs(whole.normal).sum(-1) == 0)
    cos = np.where(unset, 1.0, (bounded.normal * whole.normal).sum(-1))
    agree = (bounded.hit == whole.hit) & (np.abs(t_b - t_w) <= AGREE_T * t_w) & (
        cos >= np.cos(np.radians(AGREE_NORMAL_DEG)))
    assert agree.mean() > 0.95, f"only {agree.mean():.1%} of the hits agree"
    shading = float(np.abs(bounded.color - whole.color).max(-1)[agree].max())
    assert shading <= MAX_SHADING_DIFF, (f"where the hits agree, the colour still differs by {shading * 255:.1f}/255 "
                                         "(a shadow stopped too early?)")

    ratio = whole.evals.mean() / bounded.evals.mean()
    assert ratio >= MIN_EVALS_RATIO, (f"map() calls per pixel: {bounded.evals.mean():.2f} with bounds, "
                                      f"{whole.evals.mean():.2f} without; expected at least {MIN_EVALS_RATIO}x")


def test_gallery_solo_shows_one_object(session_ctx):
    """-D GALLERY_SOLO=k (the thumbnails) marches one bound around object k alone: the capsule, which reaches up
    to its prism's top, renders finite, on the grey backdrop, and as it does without bounds."""
    defines = {"GALLERY_SOLO": "4"}
    img = render(str(GALLERY), FrameState(size=SIZE), target="rgba32f", ctx=session_ctx, defines=defines)
    whole = render(str(GALLERY), FrameState(size=SIZE), target="rgba32f", ctx=session_ctx,
                   defines={**defines, "RM_BOUNDS": "0"})
    assert np.isfinite(img).all()
    rgb = np.clip(img[..., :3], 0.0, 1.0)
    saturation = rgb.max(-1) - rgb.min(-1)
    # measured: 4.7% of the pixels coloured, 86% grey, none changed without bounds
    assert 0.02 < (saturation > 0.2).mean() < 0.5, "the object should fill part of the frame, not none or all"
    assert (saturation < 0.05).mean() > 0.5, "the backdrop should be grey"
    changed = changed_fraction(img[..., :3], whole[..., :3])
    assert changed <= MAX_CHANGED, f"{changed:.2%} of the pixels change with -D RM_BOUNDS=0"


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
    """map()'s bound on the other cells and the rows' bounds assume every object inside |x|, |z| <= OBJECT_HALF_WIDTH,
    y <= OBJECT_HEIGHT around its cell's floor centre: no wall or top point of that prism may be inside an object."""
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


BOUNDS_SECTION_RE = re.compile(r"^## March only where something is\n(.*?)(?=^## )", re.M | re.S)
GLSL_BLOCK_RE = re.compile(r"^```glsl\n(.*?)^```", re.M | re.S)


def bounds_section() -> str:
    found = BOUNDS_SECTION_RE.search(PAGE.read_text())
    assert found, "docs/sdf.md has no section \"March only where something is\": rerun scripts/sdf_docs.py"
    return found[1]


def test_page_documents_every_interval_function():
    """The section on bounds names the defines and every function of raymarch/intervals.glsl and
    lighting/shadow_intervals.glsl."""
    section = bounds_section()
    names = {"RM_BOUND_COUNT", "RM_BOUNDS", "rmBoundInterval"}
    for path in INTERVAL_FILES:
        names |= set(re.findall(r"^\w+\s+(rm\w+)\s*\([^)]*\)\s*\{", path.read_text(), re.M))
    assert len(names) >= 11, names                    # the regex found the files' functions
    missing = sorted(n for n in names if not re.search(rf"\b{n}\b", section))
    assert not missing, f"docs/sdf.md's section on bounds does not name {missing}"
    assert "scenes.md" in section, "the section should point to the scene files' bounds"


def test_page_bounds_example_renders_the_same_without_bounds(session_ctx):
    """The page's example (its own copy, read from docs/sdf.md) compiles, and its bounds change its cost, not its
    picture: measured 2 of 14400 pixels over 2/255, 13.1 against 56.9 map() calls per pixel."""
    blocks = GLSL_BLOCK_RE.findall(bounds_section())
    assert len(blocks) == 1, "the section should show one complete example"
    bounded, whole = (probe_march(blocks[0], SIZE, defines=d, ctx=session_ctx) for d in ({}, {"RM_BOUNDS": "0"}))
    assert bounded.nonfinite() == 0 and whole.nonfinite() == 0
    changed = changed_fraction(bounded.color, whole.color)
    assert changed <= MAX_EXAMPLE_CHANGED, f"{changed:.2%} of the example's pixels change with -D RM_BOUNDS=0"
    ratio = whole.evals.mean() / bounded.evals.mean()
    assert ratio >= MIN_EVALS_RATIO, (f"the example's map() calls per pixel: {bounded.evals.mean():.2f} with bounds, "
                                      f"{whole.evals.mean():.2f} without")
