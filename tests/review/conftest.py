"""Fixtures for the review app: generated clips (tiny H.264 MP4s + manifest) and stores."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pytest

from lfo.review.sample import make_sample_clips
from lfo.review.store import Store


@pytest.fixture(scope="session")
def clips_dir(tmp_path_factory) -> Path:
    """2 layouts x (around, closer) x (v1, v2) = 8 clips of 20 frames."""
    out = tmp_path_factory.mktemp("clips")
    make_sample_clips(out, layouts=2, actions=("around", "closer"), versions=("v1", "v2"), frames=20, size=64)
    return out


@pytest.fixture
def store(tmp_path, clips_dir) -> Store:
    s = Store(tmp_path / "review.sqlite")
    ids = s.add_manifest(clips_dir)
    s.ensure_default_experiments(ids)
    yield s
    s.close()


@pytest.fixture(scope="module")
def live_server(tmp_path_factory, clips_dir):
    """The real app under uvicorn on a free port, in a thread of this process (fast to start)."""
    import uvicorn

    from lfo.review.app import create_app
    from lfo.review.launch import free_port

    db = tmp_path_factory.mktemp("live") / "review.sqlite"
    s = Store(db)
    s.ensure_default_experiments(s.add_manifest(clips_dir))
    port = free_port()
    token = "experimenter-token-for-tests"
    server = uvicorn.Server(uvicorn.Config(create_app(s, experimenter_token=token), host="127.0.0.1", port=port, log_level="warning",
                                           access_log=False))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.02)
    assert server.started, "uvicorn did not start"
    yield {"url": f"http://127.0.0.1:{port}", "store": s, "port": port, "db": db, "token": token}
    server.should_exit = True
    thread.join(timeout=10)
