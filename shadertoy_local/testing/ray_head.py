"""A private Ray head on 127.0.0.1 for tests and benchmarks of `record --cluster`.

`ray start --head --block` keeps the head in the foreground: ending that one process ends this cluster and its
workers only (`ray stop` would end every Ray cluster on the machine, another test run's included). Ray's token
authentication (on by default since 2.5x) needs RAY_AUTH_TOKEN_PATH or ~/.ray/auth_token set before the start:
the caller sets it.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path


def free_port() -> int:
    """A TCP port nothing listens on now, on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def ray_head(folder: Path, *, extra: Sequence[str] = (), timeout: float = 180.0) -> Iterator[str]:
    """Start a Ray head (its log under `folder`, its files in a short temporary folder removed at the end), yield
    its address HOST:PORT once it runs, end it.

    `extra`: more `ray start` options (e.g. "--num-cpus=2"). RuntimeError with the head's log if it does not
    start within `timeout` seconds."""
    port = free_port()
    log = folder / "head.log"
    # Ray's sockets live under its temp dir, and a Unix socket's path has at most 107 bytes: pytest-xdist's
    # folders (.../pytest-N/popen-gwK/...) plus Ray's session path went over, so the dir is a short one of its own.
    ray_dir = tempfile.mkdtemp(prefix="stl-ray-")
    with log.open("w") as out:
        head = subprocess.Popen([sys.executable, "-m", "ray.scripts.scripts", "start", "--head", "--block",
                                 f"--port={port}", "--node-ip-address=127.0.0.1", "--include-dashboard=false",
                                 "--disable-usage-stats", f"--temp-dir={ray_dir}", *extra],
                                stdout=out, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + timeout
        while "Ray runtime started" not in log.read_text():
            if head.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"ray start --head did not start within {timeout:g} s: {log.read_text()}")
            time.sleep(0.2)
        yield f"127.0.0.1:{port}"
    finally:
        head.terminate()
        try:
            head.wait(timeout=120)
        except subprocess.TimeoutExpired:
            head.kill()
            head.wait()
        shutil.rmtree(ray_dir, ignore_errors=True)
