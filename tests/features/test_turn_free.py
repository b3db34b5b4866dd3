"""``qual_inv``: the qualitative relations without the table's compass, so the same take turned or
shifted on the table reads the same, and mirrored reads as a fixed swap of columns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.features import extract, extract_distinct, feature_names
from lfo.models.datasets import rigid_transform
from tests.helpers.handmade import make_demos


def _takes():
    return [d for d in make_demos(2, seed=5)]


def test_columns_are_qual_rel_without_cardir():
    rel, inv = feature_names("qual_rel"), feature_names("qual_inv")
    assert inv == [n for n in rel if not n.startswith("cardir=")] and len(rel) - len(inv) == 9


@pytest.mark.parametrize("angle", [0.3, math.pi / 2, 2.5, -1.2])
def test_a_turned_and_shifted_take_reads_exactly_the_same(angle):
    compass_changed = 0
    for d in _takes():
        p = d.poses()
        q = rigid_transform(p, angle, np.array([0.07, -0.04]), False, p[0, 1 - d.moving, :2])
        assert np.array_equal(extract(q, d.moving, feature_set="qual_inv"), extract(p, d.moving, feature_set="qual_inv"))
        compass_changed += not np.array_equal(extract(q, d.moving, feature_set="qual_rel"),
                                              extract(p, d.moving, feature_set="qual_rel"))
    assert compass_changed > 0  # the compass set does change: the check above could fail


def test_a_mirrored_take_swaps_the_side_and_the_sense_of_turning():
    names = feature_names("qual_inv")
    swap = {"qtc.q4=-": "qtc.q4=+", "qtc.q4=+": "qtc.q4=-", "d.cardir=ccw": "d.cardir=cw", "d.cardir=cw": "d.cardir=ccw"}
    perm = [names.index(swap.get(n, n)) for n in names]
    changed = 0
    for d in _takes():
        p = d.poses()
        q = rigid_transform(p, 0.4, np.zeros(2), True, p[0, 1 - d.moving, :2])
        a, b = extract(p, d.moving, feature_set="qual_inv"), extract(q, d.moving, feature_set="qual_inv")
        assert np.array_equal(b, a[:, perm])
        changed += int(not np.array_equal(a, b))
    assert changed > 0


def test_distinct_rows_and_continuations_agree():
    d = _takes()[0]
    p = d.poses()
    rows, index = extract_distinct(p, d.moving, feature_set="qual_inv")
    full = extract(p, d.moving, feature_set="qual_inv")
    assert np.array_equal(rows[index], full)
    k = len(p) // 2
    assert np.array_equal(extract(p[k:], d.moving, feature_set="qual_inv", prev=p[k - 1]), full[k:])


def test_a_static_cube_near_45_degrees_flipping_its_yaw_turns_nothing():
    """B's yaw is known modulo 90 degrees: noise round 45 flips it to -45. A still A must read
    "same" direction in every frame, not a jump of two sectors."""
    n = 20
    poses = np.zeros((n, 2, 3))
    poses[:, 0, :2] = [0.5, 0.2]
    poses[:, 1, 2] = np.where(np.arange(n) % 2, math.radians(44.9), math.radians(-44.9))
    names = feature_names("qual_inv")
    f = extract(poses, 0, feature_set="qual_inv")
    assert (f[1:, names.index("d.cardir=same")] == 1).all()
