"""A pytest plugin that writes each failure's report to a file as it happens, for runs that may be cut short.

    PYTHONPATH=scripts python -m pytest -p pytest_failure_log --failure-log FAILURES.txt [pytest args]

pytest (and pytest-xdist) print the failures' tracebacks only at the end of the run: a run ended by a time limit
(a GPU machine's call, a CI step) names its failures but says nothing of why. This writes the test's id, its
phase and its full report to FAILURES.txt (appended, flushed) the moment the report reaches the controlling
process, workers' reports included.
"""

from __future__ import annotations

import time

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--failure-log", metavar="FILE", default=None,
                     help="append each failing test's report to FILE as it happens (scripts/pytest_failure_log.py)")


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    path = _path
    if path is None or not report.failed:
        return
    with open(path, "a", encoding="utf-8") as out:
        out.write(f"===== {time.strftime('%H:%M:%S')} {report.nodeid} ({report.when}) =====\n")
        out.write(f"{report.longreprtext}\n")
        for name, text in report.sections:
            out.write(f"----- {name} -----\n{text}\n")
        out.flush()


_path: str | None = None


def pytest_configure(config: pytest.Config) -> None:
    global _path
    if hasattr(config, "workerinput"):   # an xdist worker: the controller writes what the workers report
        return
    _path = config.getoption("--failure-log")
