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


#: Fixtures that hand a test ../shared/data (or skip it with the reason).
SHARED_FIXTURES = {"shared_data", "real_learning"}


def pytest_collection_modifyitems(config, items):
    """Every test that reads ../shared/data carries the ``shared_data`` marker, whatever its file says.

    Tests reach the real data only through the fixtures above (tests/test_hygiene.py checks that),
    so ``-m "not shared_data"`` is exactly the suite a machine without the data runs.
    """
    for item in items:
        if SHARED_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.shared_data)
