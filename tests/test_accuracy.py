"""The accuracy harness (shadertoy_local.measure.accuracy, metrics): metric functions on synthetic per-pixel data with
known answers, Pareto extraction, sweep parsing and its errors, and a tiny sweep end to end on llvmpipe with
every JSON field the issue names."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from shadertoy_local.errors import ProjectError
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
    depth_error_px,
    false_hits_pct,
    holes_pct,
    normal_error_deg,
    percentile,
    pixel_angle,
    warp_cost,
)
from shadertoy_local.measure.probe import MarchProbe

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
    assert error_score(shifted, QualityTarget()) == pytest.approx(2.0)  # depth: 1 px against 0.5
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
    relaxed = {r.config: r.values for r in report.rows}
    assert relaxed["omega=1.5"]["iterations_mean"] < relaxed["omega=1.0"]["iterations_mean"]
    from PIL import Image

    with Image.open(tmp_path / "out" / "pareto.png") as plot:
        assert plot.size == (960, 640)
