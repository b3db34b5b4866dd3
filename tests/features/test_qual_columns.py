"""The qualitative one-hot columns read on two-frame scenes placed by hand: which column is hot."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.features import extract, feature_names
from lfo.features.qsr import QSRParams

PLACES = {"n": (0.0, 1.0), "ne": (0.7, 0.7), "e": (1.0, 0.0), "se": (0.7, -0.7), "s": (0.0, -1.0),
          "sw": (-0.7, -0.7), "w": (-1.0, 0.0), "nw": (-0.7, 0.7), "eq": (0.0, 0.0)}


def hot(poses: np.ndarray, group: str, params: QSRParams | None = None, moving: int = 0) -> list[str | None]:
    """Per frame, the label of the hot column of ``group`` (None where the group is all 0)."""
    names = feature_names("qual", params)
    cols = [i for i, n in enumerate(names) if n.split("=")[0] == group]
    rows = extract(poses, moving, feature_set="qual", params=params)[:, cols]
    assert np.all(rows.sum(1) <= 1)
    return [names[cols[int(r.argmax())]].split("=")[1] if r.any() else None for r in rows]


def two(a0, a1, b0=(0.0, 0.0), b1=None) -> np.ndarray:
    poses = np.zeros((2, 2, 3))
    poses[0, 0, :2], poses[1, 0, :2] = a0, a1
    poses[0, 1, :2], poses[1, 1, :2] = b0, (b0 if b1 is None else b1)
    return poses


@pytest.mark.parametrize("start, end, change", [
    ("n", "n", "same"), ("n", "ne", "cw"), ("n", "e", "cw"), ("n", "se", "cw"), ("n", "s", "other"),
    ("n", "sw", "ccw"), ("n", "nw", "ccw"), ("w", "n", "cw"), ("ne", "nw", "ccw"), ("nw", "se", "other"),
    ("e", "nw", "ccw"), ("eq", "eq", "same"), ("n", "eq", "other"), ("eq", "s", "other"),
])
def test_direction_change_by_sectors_turned(start, end, change):
    poses = two(PLACES[start], PLACES[end])
    assert hot(poses, "cardir") == [start, end]
    assert hot(poses, "d.cardir") == [None, change]


@pytest.mark.parametrize("r0, r1, change", [(1.0, 1.0, "same"), (1.0, 0.4, "closer"), (0.2, 0.9, "farther"),
                                            (1.0, 0.95, "same")])
def test_distance_change_by_bins(r0, r1, change):
    assert hot(two((r0, 0.0), (r1, 0.0)), "d.argd") == [None, change]


def test_static_means_at_most_the_mos_threshold():
    params = QSRParams(mos=1 / 256, qtc=1 / 512)
    step = two((0.5, 0.0), (0.5 + 1 / 256, 0.0))  # exactly the threshold: static
    assert hot(step, "mos.A", params) == [None, "s"] and hot(step, "mos.B", params) == [None, "s"]
    more = two((0.5, 0.0), (0.5 + 1 / 128, 0.0))
    assert hot(more, "mos.A", params) == [None, "m"]


def test_the_other_block_moving_shows_in_its_own_columns():
    poses = two((0.0, 0.0), (0.0, 0.0), b0=(1.0, 0.0), b1=(0.9, 0.05))  # B steps toward A and to the side
    assert hot(poses, "mos.A") == [None, "s"] and hot(poses, "mos.B") == [None, "m"]
    assert hot(poses, "qtc.q1") == [None, "0"] and hot(poses, "qtc.q2") == [None, "-"]
    assert hot(poses, "qtc.q4") == [None, "0"] and hot(poses, "qtc.q5") == [None, "+"]
    swapped = poses[:, ::-1]  # the same scene with the mover listed second
    assert hot(swapped, "qtc.q2", moving=1) == [None, "-"] and hot(swapped, "mos.B", moving=1) == [None, "m"]
