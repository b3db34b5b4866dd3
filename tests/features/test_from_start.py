"""``qual_start``: the relations measured from where the take began (A's bearing and distance at
its first frame), so that a take turned or shifted reads exactly the same, mirrored reads as a
fixed swap of columns, and two people's distances read alike when they are alike *relative* to
where each started."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core.constants import BLOCK_SIZE
from lfo.features import extract, extract_distinct, feature_names
from lfo.features.encode import RELD_LABELS
from lfo.models.datasets import rigid_transform
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demos


def _takes():
    return list(make_demos(2, seed=5))


def _column(name: str) -> int:
    return feature_names("qual_start").index(name)


def test_columns_are_qual_with_side_for_cardir_and_reld_last():
    qual, start = feature_names("qual"), feature_names("qual_start")
    assert start[:9] == [n.replace("cardir=", "side=") for n in qual[:9]]
    assert start[9:-len(RELD_LABELS)] == qual[9:]
    assert start[-len(RELD_LABELS):] == [f"reld={c}" for c in RELD_LABELS]


@pytest.mark.parametrize("angle", [0.3, math.pi / 2, 2.5, -1.2])
def test_a_turned_and_shifted_take_reads_exactly_the_same(angle):
    compass_changed = 0
    for d in _takes():
        p = d.poses()
        q = rigid_transform(p, angle, np.array([0.07, -0.04]), False, p[0, 1 - d.moving, :2])
        assert np.array_equal(extract(q, d.moving, feature_set="qual_start"),
                              extract(p, d.moving, feature_set="qual_start"))
        compass_changed += not np.array_equal(extract(q, d.moving, feature_set="qual"),
                                              extract(p, d.moving, feature_set="qual"))
    assert compass_changed > 0  # the compass set does change: the check above could fail


def test_a_mirrored_take_swaps_the_side_and_the_sense_of_turning():
    names = feature_names("qual_start")
    pairs = [("side=n", "side=s"), ("side=ne", "side=se"), ("side=nw", "side=sw"), ("qtc.q4=-", "qtc.q4=+"),
             ("qtc.q5=-", "qtc.q5=+"), ("d.cardir=ccw", "d.cardir=cw")]
    swap = {**dict(pairs), **{b: a for a, b in pairs}}
    perm = [names.index(swap.get(n, n)) for n in names]
    changed = 0
    for d in _takes():
        p = d.poses()
        q = rigid_transform(p, 0.4, np.zeros(2), True, p[0, 1 - d.moving, :2])
        a, b = extract(p, d.moving, feature_set="qual_start"), extract(q, d.moving, feature_set="qual_start")
        assert np.array_equal(b, a[:, perm])
        changed += int(not np.array_equal(a, b))
    assert changed > 0


def test_the_start_side_is_east_and_the_far_side_west():
    """A starts anywhere round B; passing to the other side of B reads ``side=w`` at the end."""
    for bearing in (0.0, 1.0, 2.2, -2.9):
        n = 30
        r = 3 * BLOCK_SIZE
        angles = bearing + np.linspace(0, math.pi, n)  # half way round B, at a constant distance
        poses = np.zeros((n, 2, 3))
        poses[:, 0, 0], poses[:, 0, 1] = r * np.cos(angles) + 0.1, r * np.sin(angles) - 0.2
        poses[:, 1, :2] = [0.1, -0.2]
        f = extract(poses, 0, feature_set="qual_start")
        assert f[0, _column("side=e")] == 1 and f[-1, _column("side=w")] == 1
        assert (f[:, _column("reld=same")] == 1).all()  # the distance never changed


@pytest.mark.parametrize("ratio, label", [(0.3, "halved"), (0.5, "halved"), (0.51, "nearer"), (1.0, "same"),
                                          (1.25, "same"), (1.3, "farther"), (2.0, "farther"), (2.1, "doubled")])
def test_reld_bins_the_distance_over_the_start_distance(ratio, label):
    d0 = 2.5 * BLOCK_SIZE
    poses = np.zeros((2, 2, 3))
    poses[0, 0, 0], poses[1, 0, 0] = d0, d0 * ratio
    f = extract(poses, 0, feature_set="qual_start")
    assert f[1, _column(f"reld={label}")] == 1 and f[1, [_column(f"reld={c}") for c in RELD_LABELS]].sum() == 1


def test_a_start_closer_than_a_block_size_counts_as_one_block_size():
    """A take that starts in contact must not read every later frame as "doubled"."""
    poses = np.zeros((2, 2, 3))
    poses[0, 0, 0], poses[1, 0, 0] = 0.2 * BLOCK_SIZE, 1.1 * BLOCK_SIZE
    assert extract(poses, 0, feature_set="qual_start")[1, _column("reld=same")] == 1


def test_continuations_need_the_start_and_then_equal_the_whole_take():
    d = _takes()[0]
    p = d.poses()
    full = extract(p, d.moving, feature_set="qual_start")
    rows, index = extract_distinct(p, d.moving, feature_set="qual_start")
    assert np.array_equal(rows[index], full)
    k = len(p) // 2
    assert np.array_equal(extract(p[k:], d.moving, feature_set="qual_start", prev=p[k - 1], start=p[0]), full[k:])
    rows, index = extract_distinct(p[k:], d.moving, feature_set="qual_start", prev=p[k - 1], start=p[0])
    assert np.array_equal(rows[index], full[k:])
    with pytest.raises(InputError, match="start"):
        extract(p[k:], d.moving, feature_set="qual_start", prev=p[k - 1])
    with pytest.raises(InputError, match="start: expected shape"):
        extract(p, d.moving, feature_set="qual_start", start=p[:2])


def test_a_batch_reads_each_take_from_its_own_start():
    takes = _takes()
    t = min(len(d.poses()) for d in takes)
    batch = np.stack([d.poses()[:t] for d in takes])
    moving = np.array([d.moving for d in takes])
    got = extract(batch, moving, feature_set="qual_start")
    for i, d in enumerate(takes):
        assert np.array_equal(got[i], extract(d.poses()[:t], d.moving, feature_set="qual_start"))


def test_qual_reld_is_qual_with_the_table_compass_and_reld_last():
    """``qual_reld`` keeps ``cardir`` as the table gives it and adds only the start-relative distance."""
    for d in _takes():
        p = d.poses()
        qual, reld = extract(p, d.moving, feature_set="qual"), extract(p, d.moving, feature_set="qual_reld")
        start = extract(p, d.moving, feature_set="qual_start")
        assert np.array_equal(reld[:, :qual.shape[1]], qual)
        assert np.array_equal(reld[:, -len(RELD_LABELS):], start[:, -len(RELD_LABELS):])
        k = len(p) // 3
        assert np.array_equal(extract(p[k:], d.moving, feature_set="qual_reld", prev=p[k - 1], start=p[0]), reld[k:])
    assert feature_names("qual_reld") == feature_names("qual") + [f"reld={c}" for c in RELD_LABELS]


def test_qual_reld_orient_adds_the_relative_yaw_but_not_the_contact():
    """``qual_reld_orient`` = ``qual_reld`` with ``orient`` before ``reld``; ``rcc`` left out."""
    orient = [n for n in feature_names("qual_rel") if n.startswith("orient=")]
    assert feature_names("qual_reld_orient") == feature_names("qual") + orient + [f"reld={c}" for c in RELD_LABELS]
    for d in _takes():
        p = d.poses()
        got = extract(p, d.moving, feature_set="qual_reld_orient")
        rel = extract(p, d.moving, feature_set="qual_rel")
        reld = extract(p, d.moving, feature_set="qual_reld")
        n = len(feature_names("qual"))
        assert np.array_equal(got[:, :n + len(orient)], rel[:, :n + len(orient)])
        assert np.array_equal(got[:, -len(RELD_LABELS):], reld[:, -len(RELD_LABELS):])
        rows, index = extract_distinct(p, d.moving, feature_set="qual_reld_orient")
        assert np.array_equal(rows[index], got)
