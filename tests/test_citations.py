"""What the code and the tests cite is in the repository: the ray-marching methods, hard cases and metrics are
docs/raymarching.md, not a document beside the checkout, and no comment sends a reader to an issue tracker."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Built from pieces so this file does not match itself.
OUTSIDE = re.compile(r"(?<!docs/)" + "raymarching" + r"\.md")
ISSUE = re.compile(r"\b[Ii]ssues?" + r" \d")
SUFFIXES = {".py", ".glsl", ".wgsl", ".toml", ".js"}


def test_code_and_tests_cite_only_what_the_repository_holds():
    found = []
    for folder in ("shadertoy_local", "tests", "benchmarks", "scripts", "examples"):
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix not in SUFFIXES or "course_template" in path.parts:   # the course's own code, verbatim
                continue
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if OUTSIDE.search(line) or ISSUE.search(line):
                    found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not found, "\n".join(found)
