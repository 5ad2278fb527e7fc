"""The accuracy harness (shadertoy_local.measure.accuracy, metrics, probe, plot): metric functions on synthetic
per-pixel data with known answers, the edge rules, supersampled colour against exact area coverage, Pareto
extraction, sweep parsing and its errors, a tiny sweep end to end on llvmpipe with every JSON field the issue
names, the score separating an aliasing-only change from a broken march, and the plot read back from its PNG."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from shadertoy_local.errors import ProjectError
from shadertoy_local.frame import FrameState
from shadertoy_local.measure.accuracy import (
    CLASSIC,
    QualityTarget,
    Reference,
    error_score,
    measure,
    pareto,
    parse_sweep,
    run_accuracy,
    write_outputs,
)
from shadertoy_local.measure.metrics import (
    continuous_depth,
    depth_error_px,
    false_hits_pct,
    holes_pct,
    normal_error_deg,
    percentile,
    pixel_angle,
    silhouette,
    warp_cost,
)
from shadertoy_local.measure.plot import PlotPoint, pareto_plot
from shadertoy_local.measure.probe import MarchProbe, subpixel_offsets, supersampled_color

SCENE = """
[camera]
position = [0, 1, -5]
target = [0, 1, 0]
[shadows]
enabled = false
[[objects]]
shape = "sphere"
args = [1.0]
position = [0, 1, 0]
[[objects]]
shape = "box"
args = [[0.4, 0.4, 0.4]]
position = [1.3, 0.6, 0.5]
smooth = 0.1
"""


def test_metric_functions_on_known_data():
    hit = np.array([True, True, False, False, True])
    ref = np.array([True, False, True, False, True])
    assert holes_pct(hit, ref) == 20.0 and false_hits_pct(hit, ref) == 20.0
    clearance = np.array([0.0, 0.5, 0.0, 0.0, 0.0])
    assert false_hits_pct(hit, ref, clearance, np.full(5, 1.0)) == 0.0      # within one footprint: not counted
    assert false_hits_pct(hit, ref, clearance, np.full(5, 0.25)) == 20.0
    t, t_ref = np.array([2.0, 5.0, 0, 0, 4.5]), np.array([2.1, 0, 0, 0, 4.0])
    assert np.allclose(depth_error_px(t, t_ref, np.full(5, 0.1), hit & ref), [1.0, 5.0])
    n = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    m = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    assert np.allclose(normal_error_deg(n, m, np.array([True, True])), [0.0, 90.0])
    assert percentile(np.array([]), 99) == 0.0 and percentile(np.arange(101.0), 95) == 95.0
    it = np.zeros((4, 16), int)
    it[0, 0] = 10  # one slow pixel makes its whole 8x4 tile slow
    assert warp_cost(it) == 5.0 and pixel_angle(2.0, 100) == 0.01


def _probe(hit, t, normal, color, steps=None):
    h, w = hit.shape
    steps = np.ones((h, w), int) if steps is None else steps
    return MarchProbe(hit=hit, t=np.where(hit, t, np.nan), steps=steps, evals=steps + 4 * hit, normal=normal,
                      d=np.zeros((h, w)), exhausted=np.zeros((h, w), bool), inside=np.zeros((h, w), bool),
                      closest=np.zeros((h, w)), color=color)


def test_measure_and_error_score_on_synthetic_pixels():
    hit = np.ones((4, 8), bool)
    t = np.full((4, 8), 4.0)
    normal = np.zeros((4, 8, 3))
    normal[..., 2] = 1.0
    color = np.full((4, 8, 3), 0.5)
    ref = Reference("self-reference", hit, t.copy(), normal.copy(), np.zeros((4, 8)), color.copy(), 0.01)
    exact = measure(_probe(hit, t, normal, color), ref)
    assert exact["holes_pct"] == 0 and exact["depth_err_px_p99"] == 0 and exact["psnr_db"] == 99.0
    assert exact["evals_per_pixel"] == 5.0 and error_score(exact, QualityTarget()) < 0.01  # PSNR 99 dB
    shifted = measure(_probe(hit, t + 0.04, normal, color + 0.01), ref)  # 0.04 / (4 * 0.01) = 1 px
    assert shifted["depth_err_px_p99"] == pytest.approx(1.0) and shifted["psnr_db"] == pytest.approx(40.0)
    assert error_score(shifted, QualityTarget(depth_err_px_p99=0.5)) == pytest.approx(2.0)  # 1 px against 0.5
    assert error_score(shifted, QualityTarget()) == pytest.approx(1.0)  # 1 px, 40 dB: both just at the target
    holes = hit.copy()
    holes[0, :4] = False
    assert measure(_probe(holes, t, normal, color), ref)["holes_pct"] == 12.5


def test_pareto_front():
    points = [(10, 5.0), (20, 1.0), (15, 6.0), (30, 1.0), (5, 9.0)]
    assert pareto(points) == [True, True, False, False, True]


def test_sweep_parsing():
    configs = parse_sweep(["omega=1,1.2", "normal=tetra,central", "max_steps=64"])
    assert len(configs) == 4 and configs[0] == {"RM_OMEGA": "1.0", "RM_NORMAL": "RM_NORMAL_TETRA",
                                                "RM_MAX_STEPS": "64"}
    assert parse_sweep(["RM_REFINE=0,2"])[1] == {"RM_REFINE": "2"}


@pytest.mark.parametrize("item, needle", [
    ("omega", "expected KEY=V1,V2"),
    ("omega=", "expected KEY=V1,V2"),
    ("speed=1,2", "unknown key 'speed'"),
    ("omega=fast", "'fast' is not a number"),
    ("normal=sobel", "or one of tetra, central"),
    ("max_steps=12.5", "takes whole numbers"),
    ("eps=-1", "must be a finite number >= 0"),
    ("eps=nan", "must be a finite number >= 0"),
])
def test_malformed_sweeps_are_clear_errors(item, needle):
    with pytest.raises(ProjectError, match=needle):
        parse_sweep([item])


def test_malformed_sweep_on_the_command_line(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "accuracy", str(scene), "--sweep", "omega=x"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    bad_target = subprocess.run([sys.executable, "-m", "shadertoy_local", "accuracy", str(scene), "--target",
                                 "speed=3"], capture_output=True, text=True, timeout=120)
    assert bad_target.returncode == 2 and "NAME one of holes" in bad_target.stderr


def test_tiny_sweep_end_to_end(session_ctx, tmp_path):
    """A scene file against its float64 twin at 64x36: the classic baseline and two configurations."""
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    report = run_accuracy(scene, configs=parse_sweep(["omega=1.0,1.5"]), size=(64, 36), timing_frames=2,
                          ctx=session_ctx)
    assert report.reference == "float64 twin" and len(report.rows) == 3 and report.rows[0].defines == CLASSIC
    files = write_outputs(report, tmp_path / "out")
    assert all(f.is_file() and f.stat().st_size > 0 for f in files)
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    assert data["renderer"] == session_ctx.info["GL_RENDERER"] and data["reference"] == "float64 twin"
    for row in data["rows"]:
        for key in ("config", "gpu_ms", "evals_per_pixel", "iterations_mean", "iterations_p95", "warp_cost",
                    "holes_pct", "false_hits_pct", "depth_err_px_p99", "normal_err_deg_p95", "psnr_db",
                    "nonfinite", "exhausted_pct", "pareto", "meets_target"):
            assert key in row, key
        assert row["nonfinite"] == 0 and row["evals_per_pixel"] > 1 and math.isfinite(row["psnr_db"])
    assert any(row["pareto"] for row in data["rows"])
    # The columns the edge rules added, after the old ones (which keep their places).
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:17] == ["config", "evals_per_pixel", "iterations_mean", "iterations_p95", "warp_cost", "gpu_ms",
                           "host_ms", "holes_pct", "false_hits_pct", "depth_err_px_p99", "normal_err_deg_p95",
                           "psnr_db", "nonfinite", "exhausted_pct", "error_score", "pareto", "meets_target"]
    assert {"samples", "edge_holes", "depth_excluded", "normal_excluded", "depth_err_px_p99_all"} <= set(header)
    assert data["samples"] == 4 and all(row["samples"] == 4 for row in data["rows"])
    md = (tmp_path / "out" / "report.md").read_text()
    assert "4x4 sub-pixel samples" in md
    # Which side ran where: the twin's geometry on the CPU, the configurations (and the twin's colour) on this GL
    # renderer under the pipeline its passes took.
    renderer = session_ctx.info["GL_RENDERER"]
    assert data["reference_ran"].startswith("geometry in float64 on the CPU") and renderer in data["reference_ran"]
    assert data["configurations_ran"].startswith("Image: ") and renderer in data["configurations_ran"]
    assert data["configurations_ran"].split(",")[0] in ("Image: fragment", "Image: compute")
    assert f"every configuration, {data['configurations_ran']}" in md
    from PIL import Image

    with Image.open(tmp_path / "out" / "pareto.png") as plot:
        assert plot.size == (960, 640)


# ---- the edge rules ---------------------------------------------------------------------------------------------

def _grazing_floor_with_box(h=40, w=48, angle=0.01):
    """Reference depth of a floor seen at grazing angles (t = 1 / sin(row angle below the horizon), the horizon
    above row 0) with a nearer box covering rows 20-29, columns 10-19: an outside answer for the edge rules."""
    rows = np.arange(h)[:, None] + 3.0  # the horizon 3 pixels above row 0
    t = np.broadcast_to(1.0 / np.sin(rows * angle), (h, w)).copy()
    t[20:30, 10:20] = 5.0
    return t, np.ones((h, w), bool), t * angle


def test_continuous_depth_excludes_both_sides_of_a_silhouette_only():
    t, hit, footprint = _grazing_floor_with_box()
    ok = continuous_depth(t, hit, footprint)
    box = np.zeros(t.shape, bool)
    box[20:30, 10:20] = True
    ring = np.zeros(t.shape, bool)
    ring[19:31, 9:21] = True
    ring &= ~np.pad(np.ones((8, 8), bool), ((21, 11), (11, 29)))  # one pixel either side of the box's outline
    assert np.array_equal(~ok, ring)  # the grazing floor (1.5 to 30 footprints per row) stays judged
    missing = hit.copy()
    missing[:, 30:] = False  # a silhouette against the sky: the hits beside it are not judged
    assert not continuous_depth(t, missing, footprint)[:, 29].any() and continuous_depth(t, missing, footprint)[
        5:15, 28].all()


def test_silhouette_marks_both_sides():
    hit = np.zeros((6, 6), bool)
    hit[2:4, 2:4] = True
    edge = silhouette(hit)
    assert edge[1:5, 1:5].all() and edge.sum() == 16 and not edge[0].any()


def test_edge_holes_and_silhouette_depth_are_reported_not_scored():
    """A miss on the reference's silhouette by a ray that came within a footprint is an edge decision; a miss
    inside is a hole; a far-surface depth beside a silhouette is excluded and counted."""
    h, w = 12, 16
    ref_hit = np.zeros((h, w), bool)
    ref_hit[3:9, 4:12] = True
    t_ref = np.where(ref_hit, 4.0, np.inf)
    normal = np.zeros((h, w, 3))
    normal[..., 2] = 1.0
    color = np.full((h, w, 3), 0.5)
    ref = Reference("float64 twin", ref_hit, t_ref, normal, np.full((h, w), 1.0), color, 0.01)
    hit = ref_hit.copy()
    hit[3, 6] = False   # on the silhouette
    hit[5, 7] = False   # inside
    probe = _probe(hit, np.where(hit, 4.0, np.nan), normal, color)
    closest = np.full((h, w), 0.02)  # within one footprint (0.04) of the surface
    probe = MarchProbe(**{**probe.__dict__, "closest": closest})
    v = measure(probe, ref)
    assert v["edge_holes"] == 1 and v["holes_pct"] == pytest.approx(100 / (h * w))
    assert v["holes_any_pct"] == pytest.approx(200 / (h * w))
    far = MarchProbe(**{**probe.__dict__, "closest": np.full((h, w), 0.5)})  # passed far away: a hole as well
    assert measure(far, ref)["edge_holes"] == 0
    # A step in the reference's depth: the pixels beside it are left out of depth and normals, and counted.
    t_step = np.where(np.arange(w)[None, :] < 8, 4.0, 8.0) * np.ones((h, 1))
    ref2 = Reference("float64 twin", np.ones((h, w), bool), t_step, normal, np.zeros((h, w)), color, 0.01)
    flipped = t_step.copy()
    flipped[:, 8] = 4.0  # the test's ray caught the near side's edge: a correct answer at one sample
    v2 = measure(_probe(np.ones((h, w), bool), flipped, normal, color), ref2)
    assert v2["depth_err_px_p99"] == 0.0 and v2["depth_excluded"] == 2 * h
    assert v2["depth_err_px_p99_all"] == pytest.approx(50.0)  # (8 - 4) / (8 * 0.01): what the old rule scored


# ---- supersampled colour ----------------------------------------------------------------------------------------

def test_supersampled_colour_of_flat_and_linear_shaders(session_ctx, monkeypatch):
    """A flat colour comes back unchanged; a colour linear in fragCoord comes back at the pixel centre (the
    sub-samples are centred); all 16 sub-samples share one compiled program."""
    import shadertoy_local.gl.renderer as renderer_module

    compiled = []
    real_compile = renderer_module.compile_program

    def counting_compile(ctx, source):
        compiled.append(source)
        return real_compile(ctx, source)

    monkeypatch.setattr(renderer_module, "compile_program", counting_compile)
    state = FrameState(size=(24, 10))
    flat = supersampled_color("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.2, 0.5, 0.7, 1.0); }", state,
                              samples=4, ctx=session_ctx)
    assert len(compiled) == 1
    assert flat.shape == (10, 24, 3) and np.allclose(flat, [0.2, 0.5, 0.7], atol=1e-6)
    # Writes only .rgb: the colour still starts from zero, as on the site (the wrapper keeps that rule).
    linear = supersampled_color("void mainImage(out vec4 c, in vec2 p) { c.rg = p; }", state, samples=4,
                                ctx=session_ctx)
    x, y = np.meshgrid(np.arange(24) + 0.5, np.arange(10)[::-1] + 0.5)
    assert np.allclose(linear[..., 0], x, atol=1e-4) and np.allclose(linear[..., 1], y, atol=1e-4)
    assert np.all(linear[..., 2] == 0.0)
    assert sorted({dx for dx, _ in subpixel_offsets(4)}) == [-0.375, -0.125, 0.125, 0.375]


def _covered_area(a: float, b: float, c: float) -> float:
    """Exact area of {(u, v) in the unit square : a u + b v < c} (the square clipped by the line, shoelace)."""
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    kept = []
    for (px, py), (qx, qy) in zip(corners, corners[1:] + corners[:1], strict=True):
        fp, fq = a * px + b * py - c, a * qx + b * qy - c
        if fp < 0:
            kept.append((px, py))
        if (fp < 0) != (fq < 0):
            s = fp / (fp - fq)
            kept.append((px + s * (qx - px), py + s * (qy - py)))
    if len(kept) < 3:
        return 0.0
    xs, ys = np.array(kept).T
    return 0.5 * abs(float(np.dot(xs, np.roll(ys, -1)) - np.dot(ys, np.roll(xs, -1))))


@pytest.mark.parametrize("a, b, c", [(1.0, -0.25, 20.13), (0.37, 1.0, 21.71)])
def test_supersampled_half_plane_matches_exact_coverage(session_ctx, a, b, c):
    """The 4 x 4 mean over a half-plane's edge is its exact area coverage within 1/16 (for an edge that is not
    axis-aligned; at one sample per pixel an edge pixel is 0 or 1, up to 1/2 off)."""
    w, h = 40, 24
    inside = f"{a:.6f} * p.x + {b:.6f} * p.y < {c:.6f}"
    code = f"void mainImage(out vec4 o, in vec2 p) {{ o = vec4(vec3({inside} ? 1.0 : 0.0), 1.0); }}"
    state = FrameState(size=(w, h))
    exact = np.array([[_covered_area(a, b, c - a * x - b * (h - 1 - r)) for x in range(w)] for r in range(h)])
    assert 20 < np.count_nonzero((exact > 0.01) & (exact < 0.99))  # the edge crosses many pixels
    image = supersampled_color(code, state, samples=4, ctx=session_ctx)[..., 0]
    assert np.abs(image - exact).max() <= 1 / 16
    one = supersampled_color(code, state, samples=1, ctx=session_ctx)[..., 0]
    assert np.abs(one - exact).max() > 0.25  # what one sample per pixel gives


# ---- the score tells a good march from a bad one ----------------------------------------------------------------

GRAZING_SCENE = """
[camera]
position = [0, 0.6, -6]
target = [0, 0.3, 0]
[shadows]
enabled = false
[[objects]]
shape = "sphere"
args = [0.8]
position = [0, 0.9, 0]
[[objects]]
shape = "box"
args = [[4.0, 0.05, 6.0]]
position = [0, 0, 1]
"""


def test_aliasing_only_change_meets_the_target_and_a_broken_march_does_not(session_ctx, tmp_path):
    """A sphere over a plate seen at grazing angles, against its float64 twin at 96x54. The library's defaults
    differ from the reference in the hit threshold (0.1 against 0.01 pixel) and meet the target, as does the
    threshold moved to 0.05; at one sample per pixel the same defaults miss it on PSNR alone (edge pixels flip
    whole). RM_MAX_STEPS=8 runs out of steps on the grazing rays and misses the target."""
    scene = tmp_path / "s.toml"
    scene.write_text(GRAZING_SCENE)
    report = run_accuracy(scene, configs=[{}, {"RM_EPS_PIXELS": "0.05"}, {"RM_MAX_STEPS": "8"}], size=(96, 54),
                          timing_frames=1, ctx=session_ctx, include_baseline=False)
    defaults, moved, broken = (r.values for r in report.rows)
    assert defaults["samples"] == 4 and defaults["depth_excluded"] > 0
    assert defaults["meets_target"] and moved["meets_target"], (defaults, moved)
    assert not broken["meets_target"] and broken["error_score"] > 2 and broken["exhausted_pct"] > 5, broken
    centres = run_accuracy(scene, configs=[{}], size=(96, 54), timing_frames=1, ctx=session_ctx,
                           include_baseline=False, samples=1).rows[0].values
    assert not centres["meets_target"] and centres["psnr_db"] < QualityTarget().psnr_db < defaults["psnr_db"]


# ---- the plot ---------------------------------------------------------------------------------------------------

def test_pareto_plot_png_from_matplotlib(tmp_path):
    from PIL import Image

    points = [PlotPoint(23.7, 13.8, "classic baseline", front=False, meets=False, baseline=True)]
    points += [PlotPoint(20.0 + i * 0.3, 0.5 + 0.1 * i, f"eps={0.05 * (i + 1):.2f} omega=1.{i}", front=True,
                         meets=i < 5) for i in range(8)]  # a crowded front
    points += [PlotPoint(30.0, 4.0, "eps=1.0 omega=1.5")]
    path = tmp_path / "pareto.png"
    layout = pareto_plot(points, path, title="scene.toml: cost against error (float64 twin, 320x180, "
                         "llvmpipe (LLVM 15.0.6, 256 bits)), a title long enough to need a second line",
                         xlabel="map() evaluations per pixel", ylabel="error score (1 = quality target)")
    with Image.open(path) as png:
        assert png.format == "PNG" and png.size == (960, 640)
        assert png.info.get("Software", "").startswith("Matplotlib")
        rgb = np.asarray(png.convert("RGB")).astype(int)
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) > 100  # antialiased text and lines
    # Ticks with labels on both log axes, spanning the data.
    assert len(layout.x_ticks) >= 2 and len(layout.y_ticks) >= 2
    assert layout.x_ticks[0][0] <= 23.7 <= layout.x_ticks[-1][0] * 1.3 and ("1", "10") <= tuple(
        label for _, label in layout.y_ticks if label in ("1", "10"))
    # The quality-target line is drawn green across the axes at y = 1.
    x0, y0, x1, y1 = layout.axes_box
    row = rgb[int(round(layout.target_row)), int(x0) + 5:int(x1) - 5]
    green = (row[:, 1] > 120) & (row[:, 0] < 120) & (row[:, 2] < 120)
    assert 0.3 < green.mean() < 0.9  # dashed
    # Each point's mark is drawn where the layout says; the baseline is a dark square.
    bx, by = layout.points[0]
    assert rgb[int(by) - 4:int(by) + 5, int(bx) - 4:int(bx) + 5].min() < 60
    # Labels: only the front and the baseline; none overlaps another, all inside the axes.
    assert "eps=1.0 omega=1.5" not in layout.labels and "classic baseline" in layout.labels
    boxes = list(layout.labels.values())
    assert len(boxes) + len(layout.unlabelled) == 9 and len(boxes) >= 5
    for i, (ax0, ay0, ax1, ay1) in enumerate(boxes):
        assert x0 <= ax0 and ax1 <= x1 and y0 <= ay0 and ay1 <= y1
        for bx0, by0, bx1, by1 in boxes[i + 1:]:
            assert ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0, "labels overlap"
