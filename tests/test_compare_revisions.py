"""`compare PROJECT --baseline REV [--candidate REV]`: a project at two git revisions of a repository made here,
rendered for real on the headless context, compared frame by frame, with the user's checkout left as it was."""

from __future__ import annotations

import base64
import io
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from runaway import SLOW_SIZE_ARG

pytestmark = pytest.mark.skipif(not __import__("shutil").which("git"), reason="git is not installed")

SCENE = """#include "colour.glsl"
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(COLOUR, 1.0);
}
"""
RED, GREEN, BLUE = "vec3(1.0, 0.0, 0.0)", "vec3(0.0, 1.0, 0.0)", "vec3(0.0, 0.0, 1.0)"

# A feedback program: Buffer A adds STEP to what it held last frame; the image shows it.
MANIFEST = """[image]
file = "image.glsl"
channel0 = { buffer = "A" }
[buffer.A]
file = "buffer_a.glsl"
channel0 = { buffer = "A", filter = "nearest" }
"""
BUFFER_A = """#include "step.glsl"
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = texelFetch(iChannel0, ivec2(fragCoord), 0) + vec4(STEP);
}
"""
IMAGE = """void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(texelFetch(iChannel0, ivec2(fragCoord), 0).rgb, 1.0);
}
"""


def git(repo: Path, *args: str) -> str:
    done = subprocess.run(["git", "-c", "user.name=test", "-c", "user.email=test@example.invalid", *args], cwd=repo,
                          capture_output=True, text=True, check=True)
    return done.stdout


def commit(repo: Path, files: dict[str, str], message: str) -> str:
    for name, text in files.items():
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        (repo / name).write_text(text)
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", message)
    return git(repo, "rev-parse", "HEAD").strip()


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    """A repository: `one` draws red, `two` (HEAD, tag v2) green, through an include in the shader's folder."""
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    commit(root, {"shaders/scene.glsl": SCENE, "shaders/colour.glsl": f"#define COLOUR {RED}\n"}, "one")
    commit(root, {"shaders/colour.glsl": f"#define COLOUR {GREEN}\n"}, "two")
    git(root, "tag", "v2")
    return root


def checkout_state(repo: Path) -> tuple[str, str, str, list[str]]:
    """What must not change: the status (uncommitted changes too), HEAD, the worktrees and .git/worktrees."""
    admin = repo / ".git" / "worktrees"
    return (git(repo, "status", "--porcelain", "--untracked-files=all"), git(repo, "rev-parse", "HEAD"),
            git(repo, "worktree", "list", "--porcelain"), sorted(os.listdir(admin)) if admin.exists() else [])


def compare(repo: Path, tmp_path: Path, *args: str, path: str | None = None) -> subprocess.CompletedProcess[str]:
    """The command as a user runs it, from the repository, with its temporary folders under tmp_path/tmp."""
    temp = tmp_path / "tmp"
    temp.mkdir(exist_ok=True)
    env = {**os.environ, "TMPDIR": str(temp)}
    if path is not None:
        env["PATH"] = path
    return subprocess.run([sys.executable, "-m", "shadertoy_local", "compare", *args], cwd=repo, env=env,
                          capture_output=True, text=True, timeout=300)


def assert_cleaned(tmp_path: Path) -> None:
    assert not list((tmp_path / "tmp").glob("shadertoy-local-*")), "a temporary checkout folder was left"


def report_images(report: Path) -> list[np.ndarray]:
    """The page's images in order (expected, actual, diff, then the two of the overlay), per case."""
    found = re.findall(r'src="data:image/png;base64,([^"]+)"', report.read_text(encoding="utf-8"))
    return [np.asarray(Image.open(io.BytesIO(base64.b64decode(b))).convert("RGB")) for b in found]


def test_the_same_frames_at_the_same_commit_match(repo, tmp_path):
    hook = repo / ".git" / "hooks" / "post-checkout"  # `git worktree add` would run it: ours must not
    hook.write_text(f"#!/bin/sh\ntouch {tmp_path / 'hook-ran'}\n")
    hook.chmod(0o755)
    before = checkout_state(repo)
    done = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD", "--candidate", "v2",
                   "--frames", "0,2", "--size", "16x8")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("shaders/scene.glsl: candidate v2 (") and "against baseline HEAD (" in lines[0]
    assert "the renderer is this shadertoy-local" in lines[0]
    assert [line.split(":")[0:2] for line in lines[1:]] == [["frame 0", " match"], ["frame 2", " match"]]
    assert "max difference 0/255" in lines[1]
    assert not (tmp_path / "hook-ran").exists()
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)


def test_a_changed_colour_differs_and_the_report_shows_it(repo, tmp_path):
    before = checkout_state(repo)
    report = tmp_path / "out" / "report.html"
    report.parent.mkdir()
    done = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD~1", "--candidate", "HEAD",
                   "--frames", "0,1", "--size", "16x8", "--report", str(report))
    assert done.returncode == 1, done.stderr
    assert [line.split(":")[:2] for line in done.stdout.splitlines()[1:3]] == [["frame 0", " differ"],
                                                                              ["frame 1", " differ"]]
    assert "max difference 255/255 (RGB)" in done.stdout and f"wrote {report} (2 frames, 2 differ)" in done.stdout
    text = report.read_text(encoding="utf-8")
    assert "0 passed, 2 failed" in text and "expected: baseline HEAD~1 (" in text and "actual: candidate HEAD (" in text
    images = report_images(report)
    assert len(images) == 10 and all(i.shape == (8, 16, 3) for i in images)
    expected, actual, diff = images[:3]
    assert (expected == (255, 0, 0)).all() and (actual == (0, 255, 0)).all()
    assert (diff == (255, 0, 255)).all()  # beyond the tolerance everywhere: magenta
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)
    # The report is never replaced without --force.
    again = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD~1", "--report", str(report))
    assert again.returncode == 2 and "--force" in again.stderr and "Traceback" not in again.stderr


def test_the_candidate_is_the_working_tree_as_it_is(repo, tmp_path):
    (repo / "shaders" / "colour.glsl").write_text(f"#define COLOUR {BLUE}\n")  # uncommitted
    (repo / "notes.txt").write_text("untracked\n")
    before = checkout_state(repo)
    assert " M shaders/colour.glsl" in before[0] and "?? notes.txt" in before[0]
    report = tmp_path / "report.html"
    done = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD", "--size", "16x8", "--report",
                   str(report))
    assert done.returncode == 1, done.stderr
    assert "candidate the working tree against baseline HEAD (" in done.stdout
    expected, actual = report_images(report)[:2]
    assert (expected == (0, 255, 0)).all() and (actual == (0, 0, 255)).all()  # HEAD's green, the edit's blue
    # A named candidate is that commit, whatever the working tree holds: HEAD is green, so it matches HEAD.
    same = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD", "--candidate", "HEAD", "--size",
                   "16x8")
    assert same.returncode == 0, same.stderr
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)


def test_the_frames_of_a_feedback_program_are_those_render_draws(tmp_path):
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    files = {"fx/shadertoy.toml": MANIFEST, "fx/image.glsl": IMAGE, "fx/buffer_a.glsl": BUFFER_A}
    commit(root, {**files, "fx/step.glsl": "#define STEP 0.125\n"}, "one")
    commit(root, {"fx/step.glsl": "#define STEP 0.25\n"}, "two")
    report = tmp_path / "report.html"
    done = compare(root, tmp_path, "fx", "--baseline", "HEAD~1", "--candidate", "HEAD", "--frames", "0,2",
                   "--size", "8x4", "--report", str(report), "--tolerance", "0")
    assert done.returncode == 1, done.stderr
    images = report_images(report)
    # Frame N has run frames 0..N: (N + 1) steps of 0.125 at the baseline, of 0.25 at the candidate.
    for case, frame in ((images[:5], 0), (images[5:], 2)):
        assert case[0][0, 0, 0] == round(min(1.0, (frame + 1) * 0.125) * 255)
        assert case[1][0, 0, 0] == round(min(1.0, (frame + 1) * 0.25) * 255)
    # ... as `render --frame 2` draws the working tree (HEAD).
    out = tmp_path / "frame2.png"
    render = subprocess.run([sys.executable, "-m", "shadertoy_local", "render", str(root / "fx"), "--frame", "2",
                             "--size", "8x4", "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert render.returncode == 0, render.stderr
    assert (np.asarray(Image.open(out).convert("RGB")) == images[6]).all()


def test_bad_input_is_one_line_naming_the_revision_and_the_path(repo, tmp_path):
    before = checkout_state(repo)
    cases = {
        ("--baseline", "nope"): "shadertoy-local compare: error: --baseline nope: no such revision in",
        ("--baseline", "HEAD", "--candidate", "v9"): "--candidate v9: no such revision in",
        ("--baseline", "--x"): "expected one argument",
    }
    for args, message in cases.items():
        done = compare(repo, tmp_path, "shaders/scene.glsl", *args)
        assert done.returncode == 2 and message in done.stderr, (args, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1 and not done.stdout, done.stderr
    # A file that the baseline does not hold.
    commit(repo, {"shaders/later.glsl": SCENE}, "three")
    before = checkout_state(repo)
    done = compare(repo, tmp_path, "shaders/later.glsl", "--baseline", "HEAD~2")
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert re.search(r"--baseline HEAD~2 \([0-9a-f]{12}\): shaders/later.glsl is not in that revision", done.stderr)
    # Not in a repository; no such project; no git.
    loose = tmp_path / "loose"
    loose.mkdir()
    (loose / "a.glsl").write_text(SCENE)
    outside = compare(loose, tmp_path, "a.glsl", "--baseline", "HEAD")
    assert outside.returncode == 2 and "a.glsl: not in a git repository" in outside.stderr, outside.stderr
    missing = compare(repo, tmp_path, "shaders/gone.glsl", "--baseline", "HEAD")
    assert missing.returncode == 2 and "shaders/gone.glsl: no such file or folder" in missing.stderr
    empty = tmp_path / "no-git"
    empty.mkdir()
    no_git = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD", path=str(empty))
    assert no_git.returncode == 2 and "git was not found on PATH" in no_git.stderr, no_git.stderr
    for done in (outside, missing, no_git):
        assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)


def test_the_two_forms_refuse_each_others_options(repo, tmp_path):
    image = tmp_path / "a.png"
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(image)
    cases = {
        (str(image),): "give two images (compare A.png B.png) or a project and a revision",
        (str(image), str(image), "--frames", "0"): "--frames is for comparing revisions",
        (str(image), str(image), "-D", "X=1"): "a build option (-I, -D",
        ("shaders/scene.glsl", str(image), "--baseline", "HEAD"): "with --baseline give one PROJECT",
        ("shaders/scene.glsl", "--baseline", "HEAD", "--diff", "d.png"): "--diff is for two images",
        ("shaders/scene.glsl", "--baseline", "HEAD", "--frames", "0,x"): "expected frame numbers",
        ("shaders/scene.glsl", "--baseline", "HEAD", "--report", "r.txt"): "unknown output type",
    }
    for args, message in cases.items():
        done = compare(repo, tmp_path, *args)
        assert done.returncode == 2 and message in done.stderr, (args, done.stderr)
    assert compare(repo, tmp_path, str(image), str(image)).returncode == 0


def test_a_failed_render_leaves_the_checkout_as_it_was(repo, tmp_path):
    commit(repo, {"shaders/colour.glsl": "#define COLOUR vec3(1.0, 0.0)\n"}, "broken")
    (repo / "shaders" / "colour.glsl").write_text(f"#define COLOUR {BLUE}\n")  # uncommitted, and fine
    before = checkout_state(repo)
    done = compare(repo, tmp_path, "shaders/scene.glsl", "--baseline", "HEAD~1", "--candidate", "HEAD",
                   "--size", "16x8")
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    head = git(repo, "rev-parse", "HEAD").strip()
    # The revision named, and its file as git names it (COMMIT:path), not by the removed temporary folder.
    assert done.stderr.startswith(f"--candidate HEAD ({head[:12]}): {head[:12]}:shaders/scene.glsl:"), done.stderr
    assert "shadertoy-local-revisions" not in done.stderr
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)


def test_ctrl_c_during_the_render_removes_the_checkouts(repo, tmp_path):
    slow = """#include "colour.glsl"
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float s = 0.0;
    for (int i = 0; i < 4000; i++) s += sin(float(i) + fragCoord.x) * 1e-6;
    fragColor = vec4(COLOUR + s, 1.0);
}
"""
    commit(repo, {"shaders/scene.glsl": slow}, "slow")
    before = checkout_state(repo)
    temp = tmp_path / "tmp"
    temp.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "shadertoy_local", "compare", "shaders/scene.glsl", "--baseline",
                             "HEAD~1", "--candidate", "HEAD", "--frames", ",".join(map(str, range(0, 4000, 50))),
                             "--size", "320x180"], cwd=repo, env={**os.environ, "TMPDIR": str(temp)},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while git(repo, "worktree", "list").count("\n") < 2 and proc.poll() is None:  # the baseline checked out
            assert time.monotonic() < deadline, "the checkout never appeared"
            time.sleep(0.05)
        time.sleep(1.0)  # rendering the baseline now (its frames take minutes)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)


def test_an_include_folder_inside_the_repository_comes_from_each_revision(tmp_path):
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    scene = SCENE.replace('#include "colour.glsl"', "#include <palette.glsl>")
    commit(root, {"a.glsl": scene, "lib/palette.glsl": f"#define COLOUR {RED}\n"}, "one")
    commit(root, {"lib/palette.glsl": f"#define COLOUR {GREEN}\n"}, "two")
    outside = tmp_path / "outside"  # a folder outside the repository is the same folder at both
    outside.mkdir()
    report = tmp_path / "report.html"
    done = compare(root, tmp_path, "a.glsl", "--baseline", "HEAD~1", "--candidate", "HEAD", "-I", "lib", "-I",
                   str(outside), "--size", "4x4", "--report", str(report))
    assert done.returncode == 1, done.stderr
    expected, actual = report_images(report)[:2]
    assert (expected == (255, 0, 0)).all() and (actual == (0, 255, 0)).all()
    assert_cleaned(tmp_path)


def test_a_frame_over_its_time_limit_stops_and_removes_the_checkouts(repo, tmp_path, slow):
    """The watchdog ends the process (the GPU work cannot be interrupted): the checkouts are removed first, and
    its message names the revision's file as git names it. The frame is long by this renderer's measure
    (tests/runaway.py), as a fixed loop count long enough for a GPU would hold it for minutes."""
    frame = slow()
    code = frame.shader.replace("iFrame < 3", "iFrame < 0")   # frame 0 is the slow one
    head = commit(repo, {"shaders/slow.glsl": code}, "slow")
    before = checkout_state(repo)
    done = compare(repo, tmp_path, "shaders/slow.glsl", "--baseline", "HEAD", "--frame-timeout", frame.limit,
                   "--size", SLOW_SIZE_ARG)
    assert done.returncode == 3, done.stderr
    assert f"{head[:12]}:shaders/slow.glsl (Image): frame 0 ran longer than {frame.limit} s" in done.stderr, \
        done.stderr
    assert "the 1 temporary checkout removed" in done.stderr and "shadertoy-local-revisions" not in done.stderr
    assert checkout_state(repo) == before
    assert_cleaned(tmp_path)
