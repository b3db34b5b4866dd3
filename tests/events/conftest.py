"""Fixtures for the events area."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.helpers.events_synth import LEARNING, synthetic_file


@pytest.fixture(scope="session")
def synthetic_dirs(tmp_path_factory) -> tuple[Path, Path]:
    """(train folder, test folder) of synthetic 'push to' / 'push from' files."""
    root = tmp_path_factory.mktemp("events_synth")
    train, test = root / "train", root / "test"
    train.mkdir()
    test.mkdir()
    synthetic_file(train / "pushto.xml", "To", 8, seed=1)
    synthetic_file(train / "pushfrom.xml", "From", 8, seed=2)
    synthetic_file(test / "pushto.xml", "To", 4, seed=3)
    synthetic_file(test / "pushfrom.xml", "From", 4, seed=4)
    return train, test


@pytest.fixture()
def real_learning() -> Path:
    if not LEARNING.is_dir():
        pytest.skip(f"ecat_learning recordings not found at {LEARNING} (../shared/data beside the repo)")
    return LEARNING
