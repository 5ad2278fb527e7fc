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


def pytest_configure(config: pytest.Config) -> None:
    path = config.getoption("--failure-log")
    if path and not hasattr(config, "workerinput"):   # an xdist worker: the controller writes what it reports
        config.pluginmanager.register(FailureLog(path), "shadertoy-local-failure-log")


class FailureLog:
    """Appends each failed report to its file."""

    def __init__(self, path: str) -> None:
        self.path = path

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if not report.failed:
            return
        with open(self.path, "a", encoding="utf-8") as out:
            out.write(f"===== {time.strftime('%H:%M:%S')} {report.nodeid} ({report.when}) =====\n")
            out.write(f"{report.longreprtext}\n")
            for name, text in report.sections:
                out.write(f"----- {name} -----\n{text}\n")
            out.flush()
