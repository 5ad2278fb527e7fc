"""Hot reload without a window: the watcher sees every save style; the reloader compiles each content once."""

from __future__ import annotations

import threading
import time

import pytest

from shadertoy_local.live.reload import ProgramReloader
from shadertoy_local.live.watch import DependencyWatcher
from shadertoy_local.testing.windows import SAVE_STYLES

GOOD = "void mainImage(out vec4 c, in vec2 p) {{ c = vec4({}); }}\n"


class Counter:
    def __init__(self) -> None:
        self.count = 0
        self.event = threading.Event()

    def __call__(self) -> None:
        self.count += 1
        self.event.set()

    def wait(self, timeout: float = 3.0) -> bool:
        ok = self.event.wait(timeout)
        self.event.clear()
        return ok


@pytest.fixture(params=["native", "polling"])
def watched(request, tmp_path):
    (tmp_path / "scene.glsl").write_text(GOOD.format("1.0"))
    (tmp_path / "inc.glsl").write_text("float f;\n")
    counter = Counter()
    watcher = DependencyWatcher(counter, force_polling=request.param == "polling")
    watcher.set_files([tmp_path / "scene.glsl", tmp_path / "inc.glsl"])
    assert counter.wait(), "the first look after starting"
    time.sleep(0.15)  # let a native watcher settle before the saves
    counter.event.clear()
    yield tmp_path, counter
    watcher.close()


@pytest.mark.parametrize("save", SAVE_STYLES)
def test_every_save_style_is_seen(watched, save):
    folder, counter = watched
    save(folder / "scene.glsl", GOOD.format("0.5"))
    assert counter.wait(), f"{save.__name__} was missed"
    save(folder / "inc.glsl", "float g;\n")
    assert counter.wait(), f"{save.__name__} of an included file was missed"


def test_other_files_in_the_folder_are_ignored(watched):
    folder, counter = watched
    (folder / "notes.txt").write_text("unrelated")
    assert not counter.wait(0.4)


def test_reloader_compiles_each_distinct_content_once(ctx, tmp_path):
    scene = tmp_path / "scene.glsl"
    scene.write_text(GOOD.format("1.0"))
    r = ProgramReloader(ctx, scene, glsl_version="300es")
    assert r.load().kind == "reloaded"
    first = r.renderer
    assert r.load().kind == "unchanged"  # a touch or an identical save compiles nothing
    scene.write_text(GOOD.format("0.5"))
    assert r.load().kind == "reloaded" and r.renderer is not first

    scene.write_text("void mainImage(out vec4 c, in vec2 p) {\n  c = vec4(nope);\n}\n")
    result = r.load()
    assert result.kind == "error" and r.failed and r.renderer is not None  # the last good program stays
    d = [d for d in result.diagnostics if d.severity == "error"][0]
    assert (d.path, d.line) == (str(scene), 2)
    assert r.load().kind == "unchanged"  # the same broken content is not compiled again

    scene.unlink()
    assert r.load().kind == "unreadable"
    assert r.load().kind == "unchanged"  # warned once
    scene.write_text(GOOD.format("0.25"))
    assert r.load().kind == "reloaded" and not r.failed
    r.release()


def test_reloader_watches_new_and_missing_includes(ctx, tmp_path):
    scene = tmp_path / "scene.glsl"
    scene.write_text('#include "lib/new.glsl"\n' + GOOD.format("f()"))
    r = ProgramReloader(ctx, scene, glsl_version="300es")
    assert r.load().kind == "error"
    assert (tmp_path / "lib" / "new.glsl").absolute() in r.dependencies  # where the missing include was sought
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "new.glsl").write_text("float f() { return 0.5; }\n")
    assert r.load().kind == "reloaded"
    assert (tmp_path / "lib" / "new.glsl").resolve() in r.dependencies
    r.release()


def test_watcher_notices_a_new_include_folder(tmp_path):
    counter = Counter()
    watcher = DependencyWatcher(counter)
    watcher.set_files([tmp_path / "scene.glsl", tmp_path / "lib" / "new.glsl"])
    assert counter.wait()
    time.sleep(0.15)
    counter.event.clear()
    (tmp_path / "lib").mkdir()
    assert counter.wait(), "creating the folder on the way to a watched file counts"
    watcher.set_files([tmp_path / "scene.glsl", tmp_path / "lib" / "new.glsl"])  # the caller re-sets after a look
    assert counter.wait()
    time.sleep(0.15)
    counter.event.clear()
    (tmp_path / "lib" / "new.glsl").write_text("float f;\n")
    assert counter.wait()
    watcher.close()


@pytest.mark.parametrize("mode", ["native", "polling"])
def test_a_new_include_earlier_on_the_search_path_is_seen_at_once(ctx, tmp_path, mode):
    """An include found late in its search order (beside the file, then each -I folder, then the library) is
    replaced by a file made earlier in that order: the watcher watches where such a file would be, so making one
    reloads at once (before, only a later save of a file the last build read did)."""
    from shadertoy_local import FrameState

    scene_dir, first, second = tmp_path / "scene", tmp_path / "first", tmp_path / "second"
    for folder in (scene_dir, first, second):
        folder.mkdir()
    scene = scene_dir / "scene.glsl"
    scene.write_text('#include "tint.glsl"\n#include <gain.glsl>\n'
                     "void mainImage(out vec4 c, in vec2 p) { c = vec4(tint(), gain(), 0.0, 1.0); }\n")
    (second / "tint.glsl").write_text("float tint() { return 0.2; }\n")
    (second / "gain.glsl").write_text("float gain() { return 0.2; }\n")
    r = ProgramReloader(ctx, scene, glsl_version="300es", include_dirs=[first, second])
    counter = Counter()
    watcher = DependencyWatcher(counter, force_polling=mode == "polling")

    def look() -> str:
        kind = r.load().kind
        watcher.set_files(r.dependencies)   # as the window does after every look
        time.sleep(0.3)                     # a new watch settles and makes its first look (READY_LOOK_MS)
        counter.event.clear()
        return kind

    def pixel() -> tuple[int, int]:
        assert r.renderer is not None
        r.renderer.draw(FrameState(size=(1, 1)))
        red, green = r.renderer.read((1, 1))[0, 0, :2]
        return int(red), int(green)

    try:
        assert look() == "reloaded" and pixel() == (51, 51)
        for made, expected in ((scene_dir / "tint.glsl", (204, 51)), (first / "gain.glsl", (204, 204))):
            assert made.absolute() in r.dependencies, r.dependencies
            made.write_text(f"float {made.stem}() {{ return 0.8; }}\n")
            assert counter.wait(), f"making {made} was not seen"
            assert look() == "reloaded" and pixel() == expected, made
        assert (first / "tint.glsl").absolute() not in r.dependencies   # after the file beside, nothing shadows
    finally:
        watcher.close()
        r.release()


@pytest.mark.parametrize("mode", ["native", "polling"])
def test_watcher_sees_the_file_a_link_points_to(tmp_path, mode):
    """A scene linked into the project folder from elsewhere: saving or deleting the linked-to file happens in a
    folder the link's own folder never hears of."""
    (tmp_path / "project").mkdir()
    (tmp_path / "elsewhere").mkdir()
    target = tmp_path / "elsewhere" / "scene.glsl"
    target.write_text(GOOD.format("1.0"))
    link = tmp_path / "project" / "scene.glsl"
    link.symlink_to(target)
    counter = Counter()
    watcher = DependencyWatcher(counter, force_polling=mode == "polling")
    watcher.set_files([link])
    assert counter.wait()
    time.sleep(0.15)
    counter.event.clear()
    try:
        target.write_text(GOOD.format("0.5"))
        assert counter.wait(), "a save of the linked-to file was missed"
        target.unlink()
        assert counter.wait(), "deleting the linked-to file was missed"
    finally:
        watcher.close()


def test_reloader_says_when_a_links_target_is_gone(ctx, tmp_path):
    target = tmp_path / "elsewhere.glsl"
    target.write_text(GOOD.format("1.0"))
    link = tmp_path / "scene.glsl"
    link.symlink_to(target)
    r = ProgramReloader(ctx, link, glsl_version="300es")
    assert r.load().kind == "reloaded"
    target.unlink()
    result = r.load()
    assert result.kind == "unreadable" and r.renderer is not None
    assert result.message == (f"{link.absolute()}: the shader links to {target}, which was deleted or renamed away; "
                              "keeping the last good program until it is back")
    assert r.load().kind == "unchanged"   # said once
    target.write_text(GOOD.format("0.5"))
    assert r.load().kind == "reloaded"
    r.release()
