"""A synthetic session round-trips: known poses -> ECAT files -> the capture reader -> the same poses.

Issue 2, "Must show": poses within 1 cm and 2 degrees of the truth (before the camera's noise)
in the frames where a block was seen, and every annotation recovered with its action and mover.
"""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.core.actions import ACTIONS
from lfo.synth.sessions import compare_to_truth, generate_dataset


@pytest.fixture(scope="module")
def roundtrip(tmp_path_factory):
    root = tmp_path_factory.mktemp("roundtrip")
    paths = generate_dataset(root, n_per_action=10, seed=7)
    result = load_captures(root)
    return root, paths, result, compare_to_truth(result.demos, root)


def test_every_annotation_comes_back(roundtrip):
    root, paths, result, rt = roundtrip
    assert len(paths) == 5 and len(result.demos) == 50
    assert rt.missing == [] and rt.wrong == []  # action, mover and span as generated
    assert sorted({d.action for d in result.demos}) == sorted(ACTIONS)
    assert {d.moving for d in result.demos} == {0, 1}
    assert all(r.salience_disagreements == 0 for r in result.reports)


def test_poses_within_a_centimetre_and_two_degrees(roundtrip):
    *_, rt = roundtrip
    s = rt.summary()
    assert s["frames"] > 5000
    assert s["position_mm"]["median"] < 4 and s["position_mm"]["p95"] < 10
    assert s["position_mm"]["within_10mm"] >= 0.998 and s["position_mm"]["max"] < 20
    assert s["yaw_deg"]["median"] < 1 and s["yaw_deg"]["p95"] < 2
    assert s["yaw_deg"]["within_2deg"] >= 0.99


def test_static_blocks_are_always_within_a_centimetre(roundtrip):
    *_, rt = roundtrip
    static = rt.summary("static")
    assert static["position_mm"]["max"] < 10 and static["yaw_deg"]["within_2deg"] >= 0.995
    moving = rt.summary("moving")
    assert moving["position_mm"]["p95"] < 10 and moving["yaw_deg"]["p95"] < 2


def test_demonstrations_keep_margins_and_stay_on_the_table(roundtrip):
    _, _, result, _ = roundtrip
    for d in result.demos:
        (a, b), margin = d.source["span"], 15
        assert d.source["frame0"] == a - margin and len(d.frames) == b - a + 1 + 2 * margin
        x0, y0, x1, y1 = d.table
        x, y = d.frames[..., 0], d.frames[..., 1]
        assert np.all((x > x0) & (x < x1) & (y > y0) & (y < y1))
        moved = np.hypot(*(d.frames[-1, d.moving, :2] - d.frames[0, d.moving, :2]))
        assert moved > 0.1 or d.action == "around"  # around ends near where it began
