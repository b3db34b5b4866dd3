"""Quantitative feature values on hand-built trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.features import extract, feature_names

NAMES = feature_names("quant")


def col(out, name):
    return out[..., NAMES.index(name)]


def poses_of(a_xy, b_xy, yaw_a=0.0, yaw_b=0.0):
    a_xy, b_xy = np.broadcast_arrays(np.asarray(a_xy, float), np.asarray(b_xy, float))
    p = np.zeros((len(a_xy), 2, 3))
    p[:, 0, :2], p[:, 1, :2] = a_xy, b_xy
    p[:, 0, 2], p[:, 1, 2] = yaw_a, yaw_b
    return p


def test_straight_toward_distance_bearing_and_differences():
    x = np.linspace(-0.6, -0.2, 41)  # 0.01 m/frame toward B at the origin, from the west
    out = extract(poses_of(np.stack([x, np.zeros_like(x)], 1), [0.0, 0.0]), 0, feature_set="quant")
    np.testing.assert_allclose(col(out, "rel.dist"), -x, atol=1e-6)
    np.testing.assert_allclose(col(out, "rel.cos_bearing"), -1, atol=1e-6)  # M is west of S
    np.testing.assert_allclose(col(out, "rel.sin_bearing"), 0, atol=1e-6)
    np.testing.assert_allclose(col(out, "d.rel.dist")[1:], -0.01, atol=1e-6)
    np.testing.assert_allclose(col(out, "d.m.x")[1:], 0.01, atol=1e-6)
    np.testing.assert_allclose(col(out, "d.m.speed")[1:], 0.01, atol=1e-6)
    assert np.all(col(out, "d.s.speed") == 0)
    assert col(out, "has_prev")[0] == 0 and np.all(col(out, "has_prev")[1:] == 1)
    assert np.all(out[0, [NAMES.index(n) for n in NAMES if n.startswith("d.")]] == 0)
    # Salience: the mover carries all the motion and ranks first.
    assert np.all(col(out, "sal.rank")[1:] == 1) and np.all(col(out, "sal.s") == 0)
    np.testing.assert_allclose(col(out, "sal.m")[1:], 0.01 / (0.01 + 0.005), atol=1e-6)


def test_circling_counter_clockwise_bearing_rate():
    n = 73
    t = np.linspace(0, 2 * math.pi, n)
    out = extract(poses_of(0.3 * np.stack([np.cos(t), np.sin(t)], 1), [0.0, 0.0]), 0, feature_set="quant")
    np.testing.assert_allclose(col(out, "d.rel.bearing")[1:], 2 * math.pi / (n - 1), atol=1e-5)
    np.testing.assert_allclose(col(out, "rel.dist"), 0.3, atol=1e-6)
    np.testing.assert_allclose(col(out, "rel.sin_bearing"), np.sin(t), atol=1e-5)


def test_bearing_in_the_static_frame_and_relative_yaw():
    # S turned by 30 degrees; M straight east of S in table axes -> at -30 degrees in S's frame.
    yaw_s = math.radians(30)
    out = extract(poses_of([[0.4, 0.1]], [0.1, 0.1], yaw_a=math.radians(50), yaw_b=yaw_s), 0, feature_set="quant")
    # S's frame is its yaw wrapped into [-pi/4, pi/4): 30 degrees stays 30 degrees.
    np.testing.assert_allclose(col(out, "rel.u"), 0.3 * math.cos(yaw_s), atol=1e-6)
    np.testing.assert_allclose(col(out, "rel.v"), -0.3 * math.sin(yaw_s), atol=1e-6)
    np.testing.assert_allclose(col(out, "rel.sin_bearing_s"), -math.sin(yaw_s), atol=1e-6)
    np.testing.assert_allclose(col(out, "rel.sin4yaw"), math.sin(4 * math.radians(20)), atol=1e-6)


@pytest.mark.parametrize("turns", [1, 2, -1])
def test_yaw_features_are_invariant_to_quarter_turns(turns):
    rng = np.random.default_rng(turns + 5)
    p = np.cumsum(rng.normal(0, 0.01, (30, 2, 3)), axis=0)
    q = p.copy()
    q[:, :, 2] += turns * math.pi / 2  # the same squares, labelled with another face forward
    np.testing.assert_allclose(extract(p, 0), extract(q, 0), atol=2e-5)


def test_mover_comes_first_whatever_its_index():
    rng = np.random.default_rng(9)
    p = np.cumsum(rng.normal(0, 0.01, (20, 2, 3)), axis=0)
    np.testing.assert_array_equal(extract(p, 1), extract(p[:, ::-1], 0))
    assert not np.array_equal(extract(p, 1), extract(p, 0))


def test_static_block_moving_more_flips_the_salience_rank():
    x = np.linspace(0.0, 0.2, 21)
    out = extract(poses_of([[-0.4, 0.0]], np.stack([x, np.zeros_like(x)], 1)), 0, feature_set="quant")
    assert np.all(col(out, "sal.rank")[1:] == -1)
    still = extract(poses_of([[-0.4, 0.0]], [[0.1, 0.0]] * 5), 0, feature_set="quant")
    assert np.all(col(still, "sal.rank") == 0) and np.all(col(still, "sal.m") == 0)


def test_absolute_position_and_direction_stay_in_the_vector():
    """'next to' vs 'closer': same distance, different sides, must differ in the features."""
    east = extract(poses_of([[0.25, 0.0]], [0.0, 0.0]), 0, feature_set="quant")
    north = extract(poses_of([[0.0, 0.25]], [0.0, 0.0]), 0, feature_set="quant")
    assert col(east, "rel.dist") == pytest.approx(col(north, "rel.dist"))
    assert col(east, "rel.cos_bearing") == pytest.approx(1) and col(north, "rel.sin_bearing") == pytest.approx(1)
