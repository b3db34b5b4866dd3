"""A real Ray cluster for the cluster tests: a head and a second node, both on 127.0.0.1, made with ``ray start``.

Each node offers one CPU, so a two-job sweep runs one job on each. The second node also declares
one GPU: a task that asks for it renders with EGL (Mesa's software EGL on a machine without one).
``ray stop --force`` at the end stops every Ray process of this machine: the tests run alone.
"""

from __future__ import annotations

import os
import secrets
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

RAY = Path(sys.executable).with_name("ray")
NODE = ["--node-ip-address=127.0.0.1", "--num-cpus=1", "--object-store-memory=150000000", "--disable-usage-stats"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray(*args: str) -> None:
    r = subprocess.run([str(RAY), *args], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"})
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.fixture(scope="session")
def ray_cluster(tmp_path_factory):
    """``HOST:PORT`` of a two-node cluster on this machine (started once, stopped at the end).

    Ray 2.61's ``ray start`` wants token authentication, and on a machine without a token
    (``~/.ray/auth_token``) the head refuses to start. The nodes and every client, the tests'
    subprocesses included, read one token from a file of this session's own
    (``RAY_AUTH_TOKEN_PATH``), as docs/cluster.md tells users to share one; ``~/.ray`` is not touched.
    """
    token = tmp_path_factory.mktemp("ray-auth") / "auth_token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    port = _free_port()
    temp = tempfile.mkdtemp(prefix="/tmp/lfo-ray-")  # short: Ray's socket paths must fit in 107 bytes
    with pytest.MonkeyPatch.context() as env:  # the token for this session's processes, put back after
        env.setenv("RAY_AUTH_MODE", "token")
        env.setenv("RAY_AUTH_TOKEN_PATH", str(token))
        try:
            _ray("start", "--head", f"--port={port}", "--include-dashboard=false", f"--temp-dir={temp}", *NODE)
            _ray("start", f"--address=127.0.0.1:{port}", "--num-gpus=1", *NODE)
            yield f"127.0.0.1:{port}"
        finally:
            subprocess.run([str(RAY), "stop", "--force"], capture_output=True, timeout=120)

@pytest.fixture(scope="session")
def sweep_data(tmp_path_factory) -> Path:
    """A small synthetic capture set (3 takes per action) in ``<root>/data``."""
    root = tmp_path_factory.mktemp("cluster")
    r = subprocess.run([sys.executable, "-m", "lfo.synth", "out=data", "n=3", "seed=1"], cwd=root,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return root / "data"
