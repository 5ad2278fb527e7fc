"""Dogfooding: the project's own shaders guarded by its own shader_snapshot fixture (goldens made on llvmpipe)."""

from __future__ import annotations

from pathlib import Path

from shadertoy_local.output.headless import default_demo_path

ROOT = Path(__file__).resolve().parents[1]


def test_default_demo(shader_snapshot):
    shader_snapshot(default_demo_path(), time=0.0)
    shader_snapshot(default_demo_path(), time=12.5, frame=750)


def test_multipass_example(shader_snapshot):
    # Frames 0..90 run in order, so Buffer A holds 1.5 s of ink, painted with the mouse held at (200, 90).
    shader_snapshot(ROOT / "examples" / "multipass", frame=90, time=1.5, mouse=(200.0, 90.0, 120.0, -60.0))


def test_build_project_example(shader_snapshot):
    import importlib.util

    spec = importlib.util.spec_from_file_location("build_project", ROOT / "examples" / "build_project.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    shader_snapshot(module.build(), frame=120, time=2.0)
