"""scripts/pytest_failure_log.py: each failure's report is in the file as soon as it happens, under xdist too."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parent.parent / "scripts"
TESTS = """
def test_passes():
    assert True

def test_fails():
    assert 6 * 7 == 41, "the answer moved"
"""


@pytest.mark.parametrize("workers", [None, "2"])
def test_a_failure_is_written_with_its_report(pytester, monkeypatch, workers):
    monkeypatch.syspath_prepend(str(SCRIPTS))
    pytester.makepyfile(test_sample=TESTS)
    log = pytester.path / "failures.txt"
    args = ["-p", "pytest_failure_log", "--failure-log", str(log)]
    if workers:
        args += ["-p", "xdist", "-n", workers]
        # the workers import the plugin too
        monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(SCRIPTS), os.environ.get("PYTHONPATH")])))
        result = pytester.runpytest_subprocess(*args)
    else:
        result = pytester.runpytest(*args)
    result.assert_outcomes(passed=1, failed=1)
    text = log.read_text()
    assert text.count("=====") == 2 and "test_sample.py::test_fails (call)" in text, text
    assert "the answer moved" in text and "test_passes" not in text, text
