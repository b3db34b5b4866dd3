"""The rule grades at every threshold they compare against, on quantities given directly, and the
quantities themselves on scenes measured by hand (block size 0.125 m, so every value is exact)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core.demonstration import Demonstration
from lfo.evaluate import rules

BS = 0.125
up, down = (lambda x: float(np.nextafter(x, math.inf))), (lambda x: float(np.nextafter(x, -math.inf)))


def q(**kw) -> dict:
    base = {"d0": 8.0, "d1": 8.0, "g0": 7.0, "g1": 7.0, "min_gap": 1.0, "contact": False, "overlap_end": False,
            "sweep_deg": 0.0, "u": 0.0, "lateral": 0.0, "beyond": 0.0, "length": 0.0, "yaw1_deg": 0.0}
    return base | kw


@pytest.mark.parametrize("d1, overlap, grade", [(7.0, False, 1.0), (7.0, True, 0.5), (up(7.0), False, 0.5),
                                                (9.0, False, 0.5), (up(9.0), False, 0.0), (2.0, True, 0.5)])
def test_closer(d1, overlap, grade):
    assert rules.grade(q(d0=10.0, d1=d1, overlap_end=overlap), "closer") == grade


@pytest.mark.parametrize("factor, grade", [(1 / 0.7, 1.0), (1 / 0.9, 0.5), (1.0, 0.0)])
def test_away(factor, grade):
    d0 = 3.0
    at = d0 / (0.7 if grade == 1.0 else 0.9) if grade else d0
    assert rules.grade(q(d0=d0, d1=at), "away") == grade
    if grade:
        assert rules.grade(q(d0=d0, d1=down(at)), "away") == grade - 0.5


@pytest.mark.parametrize("kw, grade", [
    ({"g0": 0.5}, 0.0), ({"g0": up(0.5)}, 1.0),  # adjacent before: not a "next to" at all
    ({"d1": 1.3}, 1.0), ({"d1": up(1.3)}, 0.5), ({"yaw1_deg": 20.0}, 1.0), ({"yaw1_deg": 20.01}, 0.5),
    ({"overlap_end": True}, 0.5), ({"d1": 2.0, "g1": 1.0}, 0.5), ({"d1": 2.0, "g1": up(1.0)}, 0.0),
])
def test_next_to(kw, grade):
    assert rules.grade(q(g0=3.0, d1=1.0, g1=0.0) | kw, "next_to") == grade


@pytest.mark.parametrize("kw, grade", [
    ({}, 1.0), ({"length": down(1.0)}, 0.0), ({"length": 1.0}, 1.0),
    ({"u": 0.0}, 0.0), ({"u": up(0.0)}, 1.0), ({"u": 1.0}, 0.5), ({"u": down(1.0)}, 1.0),
    ({"beyond": 1.0}, 1.0), ({"beyond": down(1.0)}, 0.5), ({"beyond": 0.0}, 0.0),
    ({"lateral": 3.0}, 1.0), ({"lateral": up(3.0)}, 0.5), ({"lateral": 5.0}, 0.5), ({"lateral": up(5.0)}, 0.0),
    ({"contact": True}, 0.5), ({"u": -0.1}, 0.0),
])
def test_past(kw, grade):
    assert rules.grade(q(length=8.0, u=0.5, beyond=4.0, lateral=2.0) | kw, "past") == grade


@pytest.mark.parametrize("sweep, contact, grade", [(300.0, False, 1.0), (-300.0, False, 1.0), (down(300.0), False, 0.5),
                                                   (300.0, True, 0.5), (180.0, False, 0.5), (-180.0, True, 0.5),
                                                   (down(180.0), False, 0.0)])
def test_around(sweep, contact, grade):
    assert rules.grade(q(sweep_deg=sweep, contact=contact), "around") == grade


def scene(mover_xy, static_xy=None, mover_yaw=None) -> np.ndarray:
    mover_xy = np.asarray(mover_xy, float)
    poses = np.zeros((len(mover_xy), 2, 3))
    poses[:, 0, :2] = mover_xy
    if static_xy is not None:
        poses[:, 1, :2] = static_xy
    if mover_yaw is not None:
        poses[:, 0, 2] = mover_yaw
    return poses


def test_measure_a_straight_approach():
    got = rules.measure(scene([[1.0, 0.0], [0.75, 0.0], [0.5, 0.0], [0.25, 0.0]]), moving=0, block_size=BS)
    want = {"d0": 8.0, "d1": 2.0, "g0": 7.0, "g1": 1.0, "min_gap": 1.0, "contact": False, "overlap_end": False,
            "sweep_deg": 0.0, "u": 4 / 3, "lateral": 0.0, "beyond": -2.0, "length": 6.0, "yaw1_deg": 0.0}
    assert got == pytest.approx(want)


def test_measure_a_pass_alongside_with_the_static_blocks_median():
    """The static block's position is its median: one flicker frame does not move it."""
    static = [[0.0, 0.0]] * 4 + [[0.4, 0.0]]
    got = rules.measure(scene(np.linspace([-0.5, 0.25], [0.5, 0.25], 5), static), moving=0, block_size=BS)
    assert (got["u"], got["lateral"], got["beyond"], got["length"]) == pytest.approx((0.5, 2.0, 4.0, 8.0))


def test_measure_the_mover_second_and_a_sweep_with_an_ending_yaw():
    angles = np.radians(np.arange(0, 271, 10))
    circle = np.stack([0.5 * np.cos(angles), 0.5 * np.sin(angles)], 1)
    poses = scene(circle, mover_yaw=math.radians(30))[:, ::-1]  # mover at index 1
    got = rules.measure(poses, moving=1, block_size=BS)
    assert got["sweep_deg"] == pytest.approx(270.0) and got["yaw1_deg"] == pytest.approx(30.0)
    assert got["d0"] == pytest.approx(4.0) and got["d1"] == pytest.approx(4.0)
    clockwise = rules.measure(poses[::-1], moving=1, block_size=BS)
    assert clockwise["sweep_deg"] == pytest.approx(-270.0)


def test_measure_contact_and_overlap_thresholds():
    touching = rules.measure(scene([[0.5, 0.0], [0.125 + 0.015 * BS, 0.0]]), moving=0, block_size=BS)
    assert touching["contact"] and touching["min_gap"] == pytest.approx(0.015)
    apart = rules.measure(scene([[0.5, 0.0], [0.125 + 0.03 * BS, 0.0]]), moving=0, block_size=BS)
    assert not apart["contact"]
    shallow = rules.measure(scene([[0.5, 0.0], [0.125 - 0.09 * BS, 0.0]]), moving=0, block_size=BS)
    deep = rules.measure(scene([[0.5, 0.0], [0.125 - 0.11 * BS, 0.0]]), moving=0, block_size=BS)
    assert not shallow["overlap_end"] and deep["overlap_end"]


def test_measure_a_mover_that_stays_put():
    got = rules.measure(scene([[0.5, 0.0], [0.5, 0.0]]), moving=0, block_size=BS)
    assert (got["u"], got["lateral"], got["beyond"], got["length"]) == pytest.approx((0.0, 4.0, 0.0, 0.0))
    one = rules.measure(scene([[0.5, 0.0]]), moving=0, block_size=BS)
    assert one["sweep_deg"] == 0.0


def _captured(n: int, frame0: int, span) -> Demonstration:
    x = np.linspace(1.0, 0.2, n)
    frames = scene(np.stack([x, np.zeros(n)], 1))
    return Demonstration(start=frames[0].copy(), action="closer", sentence="Slide A toward B", block_size=BS,
                         table=(-0.76, -0.76, 0.76, 0.76), moving=0, frames=frames, fps=30,
                         source={"span": list(span), "frame0": frame0})


def test_span_poses_cut_the_annotated_frames_and_fall_back_when_too_short():
    demo = _captured(20, frame0=5, span=(10, 14))
    assert np.array_equal(rules._span_poses(demo), demo.poses()[5:10])
    assert np.array_equal(rules._span_poses(_captured(20, 5, (10, 11))), _captured(20, 5, (10, 11)).poses()[5:7])
    short = _captured(20, frame0=5, span=(10, 10))  # one frame: the whole take is graded
    assert np.array_equal(rules._span_poses(short), short.poses())
    late = _captured(20, frame0=5, span=(20, 40))  # runs off the end: cut at the last frame
    assert np.array_equal(rules._span_poses(late), late.poses()[15:20])
    early = _captured(20, frame0=5, span=(0, 8))
    assert np.array_equal(rules._span_poses(early), early.poses()[0:4])


def test_measure_around_a_static_block_away_from_the_origin_and_turned():
    centre = np.array([0.3, -0.2])
    angles = np.radians(np.arange(0, 271, 10))
    poses = scene(centre + np.stack([0.5 * np.cos(angles), 0.5 * np.sin(angles)], 1), centre)
    poses[:, 1, 2] = 0.4  # the static block's yaw must not enter the bearing
    got = rules.measure(poses, moving=0, block_size=BS)
    assert got["sweep_deg"] == pytest.approx(270.0) and got["d0"] == pytest.approx(4.0)
    quarter = rules.measure(poses[[0, 9]], moving=0, block_size=BS)  # two frames: one 90-degree step
    assert quarter["sweep_deg"] == pytest.approx(90.0)


def test_evaluate_measures_in_the_demonstrations_block_size():
    """0.18 m centre to centre is 1.44 sizes of a 0.125 m block (not adjacent), 1.18 of the 0.1524 m cube."""
    def ending_at(block_size):
        frames = scene([[0.6, 0.0], [0.18, 0.0]])
        return Demonstration(start=frames[0].copy(), action="next_to", sentence="Slide A next to B",
                             block_size=block_size, table=(-0.76, -0.76, 0.76, 0.76), moving=0, frames=frames, fps=30)

    assert rules.evaluate(ending_at(0.125), "next_to") == 0.5
    assert rules.evaluate(ending_at(0.1524), "next_to") == 1.0


def test_span_poses_need_both_the_span_and_the_first_frame():
    demo = _captured(20, frame0=5, span=(10, 14))
    demo.source = {"frame0": 5}
    assert np.array_equal(rules._span_poses(demo), demo.poses())
    demo.source = {"span": [10, 14]}
    assert np.array_equal(rules._span_poses(demo), demo.poses())


def test_measure_a_slanted_pass():
    """Mover from (-0.4, 0.1) to (0.4, 0.5), static block at the origin; by hand: the line (0.8, 0.4) is
    0.8944 m long, the block's offset from the start (0.4, -0.1): u = 0.28 / 0.8 = 0.35, cross 0.24 m
    -> 0.2683 m off the line = 2.1466 sizes, 0.65 of the line beyond it = 4.6510 sizes."""
    got = rules.measure(scene(np.linspace([-0.4, 0.1], [0.4, 0.5], 6)), moving=0, block_size=BS)
    assert (got["u"], got["lateral"], got["beyond"], got["length"]) == pytest.approx((0.35, 2.146625, 4.651021, 7.155418),
                                                                                      abs=1e-6)


def test_measure_a_mover_that_stays_put_beside_a_block_off_the_origin():
    got = rules.measure(scene([[0.5, 0.0], [0.5, 0.0]], [0.1, 0.0]), moving=0, block_size=BS)
    assert got["lateral"] == pytest.approx(0.4 / BS) and got["length"] == 0.0
