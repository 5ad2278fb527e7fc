"""The course's reference scenes (examples/course/): each one loads, renders NaN-free, and matches its golden image
(shader_snapshot, 160x90, iTime 1; goldens made on llvmpipe); the files are what `scene import-course` makes of
the course's scene list, so the data and the files cannot drift apart."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shadertoy_local import FrameState
from shadertoy_local.course.convert import import_course
from shadertoy_local.output.headless import render

ROOT = Path(__file__).resolve().parent.parent
COURSE = ROOT / "examples" / "course"
COURSE_JSON = ROOT / "tests" / "course_scenes" / "course-scenes.json"  # vendored (MIT): see its FROM.md
TEMPLATE = ROOT / "tests" / "course_template"
SHARED = ROOT.parent / "shared"  # the project's own copies, beside the checkout where it has them
# Our completion of the template's TODO functions, and the note that says so (tests/course_template/FROM.md).
TEMPLATE_OURS = {"FROM.md", "src/shaders/raymarcher.wgsl", "src/shaders/shapes.wgsl"}
SCENES = sorted(COURSE.glob("*.toml"))
SIZE = (160, 90)


def test_all_course_scenes_and_ours_are_there():
    names = {p.stem for p in SCENES}
    expected = {"main", "sphere", "sky_and_hs", "multiple", "rotation", "soft_shadows", "animation", "union",
                "subtraction", "intersection", "blobs", "mod", "outline", "fractal", "weird", "original"}
    assert names == expected


def test_files_are_the_import_of_the_template(tmp_path):
    """examples/course/ is `scene import-course` of the template's own src/scenes.js (tests/course_template)."""
    written = import_course(TEMPLATE, tmp_path)
    assert len(written) == 15
    for path in written:
        assert (COURSE / path.name).read_text() == path.read_text(), f"{path.name} differs from the import"


def test_the_json_transcription_imports_the_same(tmp_path):
    for path in import_course(COURSE_JSON, tmp_path):
        assert (COURSE / path.name).read_text() == path.read_text(), f"{path.name} differs from the import"


@pytest.mark.skipif(not (SHARED / "specs" / "course-scenes.json").is_file(),
                    reason="no ../shared/specs/course-scenes.json to compare the vendored copy with")
def test_vendored_scene_list_is_the_projects():
    assert COURSE_JSON.read_bytes() == (SHARED / "specs" / "course-scenes.json").read_bytes()


@pytest.mark.skipif(not (SHARED / "course-template").is_dir(),
                    reason="no ../shared/course-template to compare the vendored copy with")
def test_vendored_template_is_the_projects_but_our_completion():
    """tests/course_template is the template file for file, apart from the TODO functions we completed."""
    def files(root: Path) -> dict[str, bytes]:
        return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}

    ours, theirs = files(TEMPLATE), files(SHARED / "course-template")
    assert sorted(ours) == sorted(theirs)
    assert [name for name in ours if ours[name] != theirs[name]] == sorted(TEMPLATE_OURS)


@pytest.mark.parametrize("scene", SCENES, ids=[p.stem for p in SCENES])
def test_course_scene(shader_snapshot, session_ctx, scene):
    img = render(str(scene), FrameState(size=SIZE, time=1.0), target="rgba32f", ctx=session_ctx)
    assert np.isfinite(img).all() and img[..., :3].std() > 0.01
    shader_snapshot(scene, time=1.0, size=SIZE)
