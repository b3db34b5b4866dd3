"""Shared test fixtures: where ../shared/data is, and a skip marker for tests that need it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"

# Tests never load more threads than the machine has, and never open a display.
os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("OMP_NUM_THREADS", "2")


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """../shared/data, or skip the test with the reason."""
    if not (SHARED_DATA / "ecat").is_dir():
        pytest.skip(f"real captures not found at {SHARED_DATA} (../shared/data beside the repo)")
    return SHARED_DATA
