"""QSRs on the real Kinect captures in ../shared/data (skipped where the folder is absent)."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.features import extract
from lfo.features.qsr import relations

pytestmark = pytest.mark.shared_data


@pytest.fixture(scope="module")
def demos(shared_data):
    return load_captures(shared_data / "ecat").demos


def q1_balance(demo):
    q1 = [q.split(",")[0] for q in relations(demo.poses(), demo.moving, demo.block_size)["qtccs"][1:]]
    return q1.count("-") - q1.count("+")


def test_static_block_is_static_and_mover_moves(demos):
    static, moving = [], []
    for d in demos:
        rel = relations(d.poses(), d.moving, d.block_size)
        static += rel["mos"]["B"][1:]
        moving += rel["mos"]["A"][1:]
    assert static.count("s") / len(static) >= 0.95  # default mos = 5 mm/frame is above the jitter
    assert moving.count("m") / len(moving) >= 0.4


def test_toward_approaches_and_away_recedes_in_qtc(demos):
    closer = [q1_balance(d) > 0 for d in demos if d.action == "closer"]
    away = [q1_balance(d) < 0 for d in demos if d.action == "away"]
    assert len(closer) >= 10 and len(away) >= 10
    assert np.mean(closer) >= 0.9 and np.mean(away) >= 0.9


def span_end(d):
    """Index of the annotation span's last frame (the margin after it may hold the next move)."""
    return d.source["span"][1] - d.source["frame0"]


def test_next_to_ends_close(demos):
    ends = [relations(d.poses(), d.moving, d.block_size)["argd"][span_end(d)] for d in demos if d.action == "next_to"]
    # Two of the 20 real cuts end with the blocks pushed together or the span closed early.
    assert len(ends) == 20 and ends.count("close") / len(ends) >= 0.85


def test_features_finite_on_every_capture(demos):
    for d in demos:
        x = extract(d.poses(), d.moving, d.block_size)
        assert x.shape[0] == len(d.poses()) and np.all(np.isfinite(x))
