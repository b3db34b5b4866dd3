import math

import pytest

from lfo.utils import atomic


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(ValueError):
        atomic.write_json(target, {"x": math.nan})
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_existing_file_survives_a_failed_write(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old" and len(list(tmp_path.iterdir())) == 1
