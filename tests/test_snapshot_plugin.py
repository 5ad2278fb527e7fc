"""The shader_snapshot plugin, through pytester (pytest inside pytest), and the compare API and command."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from shadertoy_local.output.comparison import compare, read_metadata, write_golden


def shader(r: float) -> str:
    return f"void mainImage(out vec4 c, in vec2 p) {{ c = vec4({r}, p / iResolution.xy, 1.0); }}"


def make_test(pytester, r: float = 0.5, extra: str = "", call: str = "") -> None:
    (pytester.path / "scene.glsl").write_text(shader(r))
    pytester.makepyfile(test_scene=f"""
import pytest
{extra}
def test_scene(shader_snapshot):
    shader_snapshot("scene.glsl", size=(32, 18){call})
""")


def test_missing_golden_fails_and_says_how_to_create_it(pytester):
    make_test(pytester)
    result = pytester.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*no golden image*__snapshots__/test_scene/test_scene.png*"
                                 "--shader-snapshot-update*"])


def test_update_writes_then_passes_and_lists_what_it_wrote(pytester):
    make_test(pytester)
    result = pytester.runpytest("--shader-snapshot-update")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*shader snapshots written: 1*", "*test_scene.png"])
    golden = pytester.path / "__snapshots__" / "test_scene" / "test_scene.png"
    meta = read_metadata(golden)
    assert meta["size"] == "32x18" and meta["frame"] == "0" and meta["glsl_version"] in ("300es", "330")
    assert "llvmpipe" in meta["renderer"] or meta["renderer"]
    pytester.runpytest().assert_outcomes(passed=1)


def test_visible_change_fails_with_metrics_and_images(pytester):
    make_test(pytester)
    pytester.runpytest("--shader-snapshot-update")
    (pytester.path / "scene.glsl").write_text(shader(0.9))
    result = pytester.runpytest()
    result.assert_outcomes(failed=1)
    out = result.stdout.str()
    assert "differs from" in out and "max difference 102/255" in out and "PSNR" in out
    failures = pytester.path / ".shader-snapshot-failures" / "test_scene"
    assert (failures / "test_scene-actual.png").is_file() and (failures / "test_scene-diff.png").is_file()
    assert str(failures / "test_scene-actual.png") in out


def test_change_within_tolerance_passes(pytester):
    make_test(pytester, 0.5)
    pytester.runpytest("--shader-snapshot-update")
    (pytester.path / "scene.glsl").write_text(shader(0.5 + 1.0 / 255.0))  # one level brighter
    pytester.runpytest().assert_outcomes(passed=1)


def test_ini_marker_and_call_thresholds(pytester):
    make_test(pytester, 0.5)
    pytester.runpytest("--shader-snapshot-update")
    (pytester.path / "scene.glsl").write_text(shader(0.55))  # 13/255 brighter
    pytester.runpytest().assert_outcomes(failed=1)
    pytester.makeini("[pytest]\nshader_snapshot_tolerance = 20\n")
    pytester.runpytest().assert_outcomes(passed=1)
    make_test(pytester, 0.55, extra="pytestmark = pytest.mark.shader_snapshot(tolerance=5)")
    pytester.runpytest().assert_outcomes(failed=1)  # the marker wins over the ini
    make_test(pytester, 0.55, call=", tolerance=30")
    pytester.runpytest().assert_outcomes(passed=1)  # the call wins over both
    pytester.makeini("[pytest]\nshader_snapshot_tolerance = 20\nshader_snapshot_min_psnr = 60\n")
    make_test(pytester, 0.55)
    pytester.runpytest().assert_outcomes(failed=1)  # a PSNR floor fails it


def test_failure_names_a_different_renderer(pytester):
    make_test(pytester)
    pytester.runpytest("--shader-snapshot-update")
    golden = pytester.path / "__snapshots__" / "test_scene" / "test_scene.png"
    rgb = np.asarray(Image.open(golden).convert("RGB"))
    write_golden(golden, (rgb // 2).astype(np.uint8), {**read_metadata(golden), "renderer": "NVIDIA Fake"})
    result = pytester.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*golden from NVIDIA Fake, compared on *"])


def test_several_snapshots_in_one_test_get_numbered_names(pytester):
    (pytester.path / "scene.glsl").write_text(shader(0.5))
    pytester.makepyfile(test_many="""
def test_many(shader_snapshot):
    shader_snapshot("scene.glsl", size=(8, 8), time=0.0)
    shader_snapshot("scene.glsl", size=(8, 8), time=1.0)
    shader_snapshot("scene.glsl", size=(8, 8), name="custom")
""")
    pytester.runpytest("--shader-snapshot-update").assert_outcomes(passed=1)
    names = sorted(p.name for p in (pytester.path / "__snapshots__" / "test_many").iterdir())
    assert names == ["custom.png", "test_many.png", "test_many_2.png"]


def test_runs_under_xdist(pytester):
    (pytester.path / "scene.glsl").write_text(shader(0.5))
    pytester.makepyfile(test_par="""
import pytest
@pytest.mark.parametrize("k", range(4))
def test_par(shader_snapshot, k):
    shader_snapshot("scene.glsl", size=(16, 8), time=float(k))
""")
    xdist = ("-p", "xdist.plugin", "-n", "2")  # inner runs load only our plugin by themselves (tests/conftest.py)
    pytester.runpytest_subprocess(*xdist, "--shader-snapshot-update").assert_outcomes(passed=4)
    pytester.runpytest_subprocess(*xdist).assert_outcomes(passed=4)
    assert len(list((pytester.path / "__snapshots__" / "test_par").iterdir())) == 4


def test_works_beside_xdist_coverage_and_benchmark(pytester):
    """A user's project runs its snapshots with pytest-xdist, pytest-cov and pytest-benchmark loaded and active."""
    for module in ("xdist", "pytest_cov"):
        pytest.importorskip(module, reason=f"{module} is not installed (the test extra has it)")
    # before 5.3.1 its benchmark fixture reads node._nodeid, which pytest 9 removed
    pytest.importorskip("pytest_benchmark", minversion="5.3.1",
                        reason="pytest-benchmark 5.3.1 or later is not installed (the test extra has it)")
    make_test(pytester)
    pytester.makepyfile(test_bench="""
def test_bench(benchmark):
    benchmark(sum, range(10))
""")
    plugins = ("-p", "xdist.plugin", "-p", "pytest_cov.plugin", "-p", "pytest_benchmark.plugin")
    run = (*plugins, "-n", "2", "--cov=shadertoy_local.testing", "--cov-report=term")
    pytester.runpytest_subprocess(*run, "--shader-snapshot-update").assert_outcomes(passed=2)
    result = pytester.runpytest_subprocess(*run)
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*coverage: *", "*pytest_plugin.py*"])


def test_html_report_loads_three_images_per_test_in_a_browser(pytester, tmp_path):
    make_test(pytester)
    pytester.runpytest("--shader-snapshot-update")
    (pytester.path / "scene.glsl").write_text(shader(0.8))
    report = pytester.path / "report.html"
    pytester.runpytest(f"--shader-snapshot-report={report}").assert_outcomes(failed=1)
    text = report.read_text()
    assert text.count('alt="expected"') == 2 and 'alt="diff"' in text and 'class="mix"' in text
    assert 'class="blinker"' in text
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:   # as the window tests skip without Xvfb
        pytest.skip("chromium is missing: apt-get install chromium (./dev.sh test does it)")
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={tmp_path}/u"]
    dom = subprocess.run([browser, *flags, "--virtual-time-budget=2000", "--dump-dom", report.as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    assert 'data-images="5"' in dom and 'data-loaded="5"' in dom, dom[-500:]
    shot = tmp_path / "report.png"
    subprocess.run([browser, *flags, f"--screenshot={shot}", "--window-size=1200,600", report.as_uri()],
                   capture_output=True, timeout=120)
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.std() > 5, "the screenshot shows the page, not a blank"

    # The four columns fit a 1280-pixel window (and wrap in a narrow one): nothing sticks out to the right.
    probe = report.with_name("report_width.html")
    probe.write_text(text.replace("</body>", _WIDTH_PROBE + "</body>"))
    for width in (1280, 600):
        dom = subprocess.run([browser, *flags, "--virtual-time-budget=2000", f"--window-size={width},800",
                              "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120).stdout
        found = [re.search(rf'data-{name}="([\d.]+)"', dom) for name in ("viewport", "scroll-width", "right")]
        assert all(found), dom[-500:]
        viewport, scroll_width, right = (float(m[1]) for m in found if m)
        assert viewport == width, f"the window was {viewport} px wide, not {width}"
        assert scroll_width <= width and right <= width, f"at {width} px: scrollWidth {scroll_width}, " \
                                                          f"rightmost image edge {right}"


# Appended to a copy of the report: the page's width as laid out, and the rightmost edge of any image.
_WIDTH_PROBE = """<script>
window.addEventListener("load", () => {
  const b = document.body;
  b.dataset.viewport = window.innerWidth;
  b.dataset.scrollWidth = document.documentElement.scrollWidth;
  b.dataset.right = Math.max(...[...document.images].map(i => i.getBoundingClientRect().right));
});
</script>"""


def test_compare_api_and_command(tmp_path):
    a = np.zeros((4, 4, 3), np.uint8)
    b = a.copy()
    b[1, 2] = (0, 40, 0)
    r = compare(a, b)
    assert not r.passed and r.max_diff == 40 and r.worst_pixel == (2, 1) and r.beyond == 1
    assert compare(a, b, max_fraction=0.1).passed and compare(a, a).psnr == float("inf")
    Image.fromarray(a).save(tmp_path / "a.png")
    Image.fromarray(b).save(tmp_path / "b.png")
    run = [sys.executable, "-m", "shadertoy_local", "compare"]
    same = subprocess.run([*run, str(tmp_path / "a.png"), str(tmp_path / "a.png")], capture_output=True, text=True)
    assert same.returncode == 0 and same.stdout.startswith("match")
    differ = subprocess.run([*run, str(tmp_path / "a.png"), str(tmp_path / "b.png"), "--diff",
                             str(tmp_path / "d.png")], capture_output=True, text=True)
    assert differ.returncode == 1 and "max difference 40/255" in differ.stdout
    assert np.asarray(Image.open(tmp_path / "d.png"))[1, 2].tolist() == [255, 0, 255]
    bad = subprocess.run([*run, str(tmp_path / "a.png"), str(tmp_path / "nope.png")], capture_output=True, text=True)
    assert bad.returncode == 2 and "no such image" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.parametrize("size", [(5, 4), (4, 5)])
def test_compare_size_mismatch(size):
    r = compare(np.zeros((4, 4, 3), np.uint8), np.zeros((*size[::-1], 3), np.uint8))
    assert not r.passed and "size differs" in r.summary()
