"""benchmarks/pipelines.py runs and reports: the multipass programs of the test kinds (buffers, Cube A, keyboard,
textures, derivatives) under both pipelines, and the watchdog part, on a tiny size, as a real subprocess."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "pipelines.py"
TINY = ["--size", "32x18", "--frames", "1", "--warmup", "1"]


def run(tmp_path: Path, *args: str) -> tuple[str, dict]:
    out = tmp_path / "result.json"
    done = subprocess.run([sys.executable, str(SCRIPT), *TINY, *args, "--json", str(out)], capture_output=True,
                          text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return done.stdout, json.loads(out.read_text())


def test_every_test_kind_program_renders_under_both_pipelines(tmp_path):
    stdout, result = run(tmp_path, "--only", "tests/", "--watchdog-frames", "0")
    names = [r["program"] for r in result["programs"]]
    assert names == ["tests/buffers", "tests/cube_a", "tests/keyboard", "tests/texture", "tests/texture_mipmap",
                     "tests/derivatives"]
    for r in result["programs"]:
        assert "error" not in r, r
        assert set(r["host_ms"]) == {"fragment", "compute"} and min(r["host_ms"].values()) > 0
        assert 0.0 <= r["equal_pct"] <= 100.0 and r["max_diff"] >= 0
        assert all(pipeline in ("fragment", "compute") for _, pipeline, _ in r["pipelines"])
        # A pass that stays in the fragment stage says why, in the table too.
        assert len(r["fallbacks"]) == sum(p != "compute" for _, p, _ in r["pipelines"])
    assert result["renderer"] in stdout and "| program | config | fragment ms |" in stdout
    assert result["watchdog"] == [] and result["course_wgsl"] is None


def test_the_watchdog_part_reports_both_pipelines(tmp_path):
    stdout, result = run(tmp_path, "--only", "demo", "--watchdog-frames", "2", "--repeats", "1")
    assert [r["program"] for r in result["programs"]] == ["demo"]
    rows = result["watchdog"]
    assert [(r["program"], r["pipeline"]) for r in rows] == [("demo", "fragment"), ("demo", "compute")]
    assert all(r["free_fps"] > 0 and r["guarded_fps"] > 0 for r in rows)
    assert "| program | pipeline | free fps | guarded fps |" in stdout
