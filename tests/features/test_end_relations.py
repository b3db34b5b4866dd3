"""The end-state relations: how the cubes stand to each other (orient) and whether they touch (rcc).

Expectations are worked out by hand from the layouts (squares of side B, the static one at the
origin), not from the code under test; the closed-form separation is checked against the
separating-axis test done on the corners.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core import footprints
from lfo.features import extract, extract_distinct, feature_names
from lfo.features.qsr import QSRParams, orient, rcc, relations, relative_yaw
from lfo.utils.errors import InputError

B = 0.1524
ORIGIN = np.zeros(3)


@pytest.mark.parametrize("pose, expected", [
    ((B, 0.0, 0.0), "ec"),                       # side by side, faces flush
    ((B * 1.09, 0.0, 0.0), "ec"),                # a 0.09 B gap: within the 0.1 B tolerance
    ((B * 1.11, 0.0, 0.0), "dc"),                # 0.11 B: apart
    ((B * 0.92, 0.0, 0.0), "ec"),                # 0.08 B interpenetration: tracking noise of touching cubes
    ((B * 0.85, 0.0, 0.0), "po"),                # 0.15 B: overlapping
    ((0.0, 0.0, 0.3), "po"),                     # one on the other
    ((B * (0.5 + math.sqrt(2) / 2), 0.0, math.pi / 4), "ec"),  # a 45-degree cube touching with its corner
    ((B * (0.5 + math.sqrt(2) / 2) + 0.12 * B, 0.0, math.pi / 4), "dc"),
    ((B * 1.05, B * 1.05, 0.0), "ec"),           # corner to corner, 0.05 B apart along both axes
    ((3 * B, 0.0, 0.0), "dc"),
])
def test_rcc_on_hand_made_layouts(pose, expected):
    assert rcc(np.array(pose), ORIGIN, B).item() == expected
    assert rcc(ORIGIN, np.array(pose), B).item() == expected  # symmetric


@pytest.mark.parametrize("yaw_deg, label", [
    (0, "aligned"), (20, "aligned"), (20.5, "oblique"), (35, "oblique"), (36, "diagonal"), (45, "diagonal"),
    (89, "aligned"), (91, "aligned"), (90, "aligned"), (-89, "aligned"), (60, "oblique"), (135, "diagonal"),
])
def test_orient_is_the_relative_yaw_modulo_a_quarter_turn(yaw_deg, label):
    assert orient(np.array(math.radians(yaw_deg)), np.array(0.0)).item() == label
    if yaw_deg not in (20, 35):  # off the bounds, only the difference of the yaws counts
        assert orient(np.array(math.radians(yaw_deg) + 0.3), np.array(0.3)).item() == label


def test_relative_yaw_hand_values():
    np.testing.assert_allclose(relative_yaw(np.radians([45, 89, 91, 180, 44.9, -10]), 0.0), [45, 1, 1, 0, 44.9, 10],
                               atol=1e-9)


def test_closed_form_separation_equals_the_separating_axis_test_on_corners():
    rng = np.random.default_rng(7)
    a = np.column_stack([rng.uniform(-0.4, 0.4, (5000, 2)), rng.uniform(-4, 4, 5000)])
    b = np.column_stack([rng.uniform(-0.1, 0.1, (5000, 2)), rng.uniform(-4, 4, 5000)])
    normals = np.concatenate([footprints.edge_normals(a[:, 2]), footprints.edge_normals(b[:, 2])], -2)
    at = np.swapaxes(normals, -1, -2)
    pa, pb = footprints.corners(a, B) @ at, footprints.corners(b, B) @ at
    reference = np.maximum(pb.min(-2) - pa.max(-2), pa.min(-2) - pb.max(-2)).max(-1)
    np.testing.assert_allclose(footprints.separation(a, b, B), reference, atol=1e-12)
    exact = footprints.gap(a, b, B)
    sep = footprints.separation(a, b, B)
    assert np.all(sep <= exact + 1e-12) and np.all(exact <= np.maximum(sep, 0) * math.sqrt(2) + 1e-12)
    assert np.array_equal(sep <= -1e-7, footprints.overlap(a, b, B))


def test_qual_rel_columns_follow_the_relations_and_continue_exactly():
    poses = np.zeros((4, 2, 3))
    # the 50-degree cube reaches 0.70 B along x (0.5 B (cos 50 + sin 50)): at 1.25 B it is 0.05 B off
    poses[:, 0] = [(4 * B, 0, 0.0), (2 * B, 0, 0.2), (1.25 * B, 0, math.radians(50)), (1.0 * B, 0, math.radians(89))]
    x = extract(poses, 0, B, "qual_rel")
    names = feature_names("qual_rel")
    assert names[:len(feature_names("qual"))] == feature_names("qual")  # qual's columns come first, unchanged
    col = {n: i for i, n in enumerate(names)}
    assert [x[t, col["rcc=dc"]] for t in range(4)] == [1, 1, 0, 0]
    assert [x[t, col["rcc=ec"]] for t in range(4)] == [0, 0, 1, 1]
    assert [x[t, col["orient=aligned"]] for t in range(4)] == [1, 1, 0, 1]
    assert x[2, col["orient=diagonal"]] == 1  # 50 degrees is 40 degrees short of a quarter turn: beyond 35
    rows, index = extract_distinct(poses, 0, B, feature_set="qual_rel")
    np.testing.assert_array_equal(rows[index], x)
    np.testing.assert_array_equal(extract(poses[2:], 0, B, "qual_rel", prev=poses[1]), x[2:])


def test_lfo_qsr_objects_carry_the_new_keys_and_the_old_ones_unchanged():
    poses = np.zeros((3, 2, 3))
    poses[:, 0] = [(3 * B, 0, 0), (2 * B, 0, 0), (B, 0, 0.05)]
    obj = relations(poses, 0, B)
    assert obj["rcc"] == ["dc", "dc", "ec"] and obj["orient"] == ["aligned"] * 3
    assert obj["argd"] == ["near", "near", "close"] and obj["params"]["touch"] == 0.1
    assert obj["params"]["orient"] == {"aligned": 20.0, "oblique": 35.0, "diagonal": 45.0}


def test_orient_bounds_must_cover_every_yaw():
    with pytest.raises(InputError, match="orient"):
        QSRParams(orient={"aligned": 20.0, "oblique": 30.0})
    with pytest.raises(InputError, match="orient"):
        QSRParams(orient={"aligned": 0.0, "rest": 45.0})
