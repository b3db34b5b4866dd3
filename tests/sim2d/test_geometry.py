"""Geometry checks against shapely (the reference implementation of polygon predicates)."""

import math

import numpy as np
import pytest
from shapely.geometry import MultiPoint, Polygon
from shapely.ops import unary_union

from lfo.core.angles import wrap_quarter
from lfo.sim2d import geometry

BS = 0.1524


def poly(pose):
    return Polygon(geometry.corners(np.asarray(pose), BS))


def swept(start, target, samples=200):
    """Fine union of hulls of consecutive sampled squares (the true swept area, up to ~1e-5 m)."""
    start, target = np.asarray(start, float), np.asarray(target, float)
    d = target - start
    d[2] = wrap_quarter(d[2])
    t = np.linspace(0, 1, samples + 1)[:, None]
    c = geometry.corners(start + t * d, BS)
    return unary_union([MultiPoint(np.concatenate([c[i], c[i + 1]])).convex_hull for i in range(samples)])


def test_corners_are_a_square_of_the_block_size():
    c = geometry.corners(np.array([0.1, -0.2, 0.3]), BS)
    edges = np.linalg.norm(np.roll(c, -1, 0) - c, axis=1)
    assert np.allclose(edges, BS)
    assert np.allclose(c.mean(0), [0.1, -0.2])
    assert poly([0, 0, 0.3]).area == pytest.approx(BS * BS)


def test_overlap_matches_shapely_on_random_pairs():
    rng = np.random.default_rng(0)
    a = np.column_stack([rng.uniform(-0.3, 0.3, (4000, 2)), rng.uniform(-1, 1, 4000)])
    b = np.column_stack([rng.uniform(-0.3, 0.3, (4000, 2)), rng.uniform(-1, 1, 4000)])
    ours = geometry.overlap(a, b, BS)
    truth = np.array([poly(p).intersection(poly(q)).area > 1e-10 for p, q in zip(a, b)])
    assert 0.05 < truth.mean() < 0.95  # both outcomes well represented
    assert np.array_equal(ours, truth)


def test_containment_counts_as_overlap():
    # the original's crossing-chords test missed a square inside another; SAT does not
    assert geometry.overlap(np.array([0, 0, 0.0]), np.array([0.001, 0, 0.01]), BS)


def test_gap_matches_shapely_distance():
    rng = np.random.default_rng(1)
    a = np.column_stack([rng.uniform(-0.5, 0.5, (500, 2)), rng.uniform(-1, 1, 500)])
    b = np.column_stack([rng.uniform(-0.5, 0.5, (500, 2)), rng.uniform(-1, 1, 500)])
    ours = geometry.gap(a, b, BS)
    truth = np.array([poly(p).distance(poly(q)) for p, q in zip(a, b)])
    assert np.allclose(ours, truth, atol=1e-9)
    far = geometry.gap(a, b, BS, far=2 * BS)  # cheap lower bound far away, exact near
    assert np.all(far <= truth + 1e-9)
    near = np.hypot(*(a[:, :2] - b[:, :2]).T) <= 2 * BS
    assert np.allclose(far[near], truth[near], atol=1e-9)


def test_corridor_is_conservative_and_nearly_exact_against_shapely():
    rng = np.random.default_rng(2)
    obstacle = np.array([0.0, 0.0, 0.3])
    obs = poly(obstacle)
    start = np.column_stack([rng.uniform(-0.5, 0.5, (300, 2)), rng.uniform(-0.8, 0.8, 300)])
    target = np.column_stack([rng.uniform(-0.5, 0.5, (300, 2)), rng.uniform(-0.8, 0.8, 300)])
    keep = ~geometry.overlap(start, obstacle, BS) & ~geometry.overlap(target, obstacle, BS)
    start, target = start[keep], target[keep]
    ours = np.array([geometry.corridor_clear(s, t[None], obstacle, BS)[0] for s, t in zip(start, target)])
    truth_dist = np.array([swept(s, t).distance(obs) for s, t in zip(start, target)])
    truth = truth_dist > 1e-4
    assert 0.2 < truth.mean() < 0.9
    # never lets an overlapping slide through ...
    assert not np.any(ours & (truth_dist < 1e-6))
    # ... and refuses a clear one only when it grazes the obstacle within a few millimetres
    wrongly_refused = ~ours & truth
    assert np.all(truth_dist[wrongly_refused] < 5e-3)
    assert wrongly_refused.mean() < 0.03


def test_turning_slide_that_sweeps_a_corner_into_the_obstacle_is_refused():
    # pure translation along y passes 1 mm beside the obstacle; turning by 45 deg swings a corner into it
    start, target = np.array([-BS - 0.001, -0.4, 0.0]), np.array([-BS - 0.001, 0.4, 0.0])
    obstacle = np.array([0.0, 0.0, 0.0])
    assert geometry.corridor_clear(start, target[None], obstacle, BS)[0]
    turned = target.copy()
    turned[2] = -math.pi / 4 + 1e-3
    assert swept(start, turned).intersection(poly(obstacle)).area > 0
    assert not geometry.corridor_clear(start, turned[None], obstacle, BS)[0]


def test_straight_through_is_blocked():
    assert not geometry.corridor_clear(np.array([-0.5, 0, 0]), np.array([[0.5, 0, 0]]), np.zeros(3), BS)[0]


def test_path_on_table():
    table = (-0.762, -0.762, 0.762, 0.762)
    inside = np.array([[0.5, 0.5, 0.0]])
    assert geometry.path_on_table(np.zeros(3), inside, BS, table)[0]
    edge = np.array([[0.762 - BS / 2 + 0.001, 0.0, 0.0]])
    assert not geometry.path_on_table(np.zeros(3), edge, BS, table)[0]
    # fits at yaw 0 but turning to 45 deg sticks a corner over the edge
    snug = np.array([[0.762 - BS / 2 - 0.001, 0.0, math.pi / 4 - 0.01]])
    assert not geometry.path_on_table(np.zeros(3), snug, BS, table)[0]


def test_path_on_table_skips_the_sweep_only_where_it_would_say_yes():
    """The disc shortcut gives the sweep's answer on every slide, near the edges and far from them."""
    rng = np.random.default_rng(3)
    table = (-0.75, -0.6, 0.75, 0.6)
    n = 20_000
    start = np.column_stack([rng.uniform(-0.8, 0.8, n), rng.uniform(-0.65, 0.65, n), rng.uniform(-np.pi, np.pi, n)])
    ends = start + np.column_stack([rng.normal(0, 0.3, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    swept = geometry._swept_on_table(start, ends, BS, table, geometry.SWEEP_PIECES)
    fast = geometry.path_on_table(start, ends, BS, table)
    np.testing.assert_array_equal(fast, swept)
    assert 0.2 < swept.mean() < 0.8  # both answers are well represented
    one = geometry.path_on_table(start[0], ends[:50], BS, table)  # one start for many slides
    np.testing.assert_array_equal(one, geometry._swept_on_table(np.repeat(start[:1], 50, 0), ends[:50], BS, table,
                                                                 geometry.SWEEP_PIECES))
