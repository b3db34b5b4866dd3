"""Gaps of a block that went round the other block while hidden (lfo.capture.occlusion)."""

from __future__ import annotations

import math

import numpy as np

from lfo.capture.cleaning import CleaningParams, clean_blocks, fill_gaps
from lfo.capture.occlusion import reroute_gaps, turning_rate
from lfo.core.angles import wrap_pi

FPS = 30.0


def circling(turns: float = 1.0, frames: int = 150, radius: float = 0.3, sense: float = 1.0) -> np.ndarray:
    """A block going ``turns`` round the origin at constant speed, (frames, 3)."""
    a = sense * np.linspace(0, 2 * math.pi * turns, frames)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.zeros(frames)])


def swept_deg(poses: np.ndarray, centre=(0.0, 0.0)) -> float:
    b = np.arctan2(poses[:, 1] - centre[1], poses[:, 0] - centre[0])
    return math.degrees(float(np.sum(wrap_pi(np.diff(b)))))


def still(frames: int, xy=(0.0, 0.0)) -> np.ndarray:
    return np.tile([xy[0], xy[1], 0.0], (frames, 1))


def hidden(poses: np.ndarray, a: int, b: int) -> np.ndarray:
    out = poses.copy()
    out[a:b] = np.nan
    return out


def test_a_block_hidden_behind_the_other_while_circling_goes_the_long_way_round():
    truth = circling(1.0, 150, sense=1.0)  # counter-clockwise, 2.4 deg a frame, 0.38 m/s
    raw = hidden(truth, 30, 115)  # unseen for 208 deg of the circle: the short way is the other way
    filled, _ = fill_gaps(raw)
    assert swept_deg(filled) < 200  # the straight join cuts the circle short
    rerouted, n = reroute_gaps(filled, np.isfinite(raw[:, 0]), still(150))
    assert n == 1
    assert abs(swept_deg(rerouted) - 360) < 3
    np.testing.assert_allclose(rerouted, truth, atol=1e-6)  # constant radius and rate: the arc is exact
    # Clockwise as well.
    truth_cw = circling(1.0, 150, sense=-1.0)
    raw_cw = hidden(truth_cw, 30, 115)
    rerouted_cw, n = reroute_gaps(fill_gaps(raw_cw)[0], np.isfinite(raw_cw[:, 0]), still(150))
    assert n == 1 and abs(swept_deg(rerouted_cw) + 360) < 3


def test_gaps_whose_short_way_fits_the_motion_are_left_alone():
    truth = circling(1.0, 150)
    raw = hidden(truth, 40, 70)  # 72 deg hidden: the short way is the way it was turning
    filled, _ = fill_gaps(raw)
    rerouted, n = reroute_gaps(filled, np.isfinite(raw[:, 0]), still(150))
    assert n == 0 and np.array_equal(rerouted, filled)
    # A straight slide past the other block, hidden half-way: nothing turns the other way.
    t = np.linspace(0, 1, 90)
    slide = np.column_stack([-0.6 + 1.2 * t, np.full(90, 0.3), np.zeros(90)])
    raw = hidden(slide, 30, 60)
    filled, _ = fill_gaps(raw)
    assert reroute_gaps(filled, np.isfinite(raw[:, 0]), still(90))[1] == 0


def test_a_still_block_is_never_moved_round_a_moving_one():
    mover = circling(1.0, 150)
    static = still(150, (0.0, 0.0))
    raw = {"mover": mover, "static": hidden(static, 40, 110)}
    out = clean_blocks(raw, CleaningParams(smooth=0))
    assert out["static"].rerouted == 0 and out["mover"].rerouted == 0
    np.testing.assert_allclose(out["static"].poses[:, :2], 0.0, atol=1e-12)


def test_a_few_noisy_frames_never_become_a_circle():
    """Two unseen frames whose short way opposes the turning by noise: the long way would need
    tens of m/s, more than a hand slides a block (``max_speed``)."""
    rng = np.random.default_rng(0)
    truth = circling(0.2, 60) + np.r_[rng.normal(0, 0.002, (60, 2)).T, [np.zeros(60)]].T
    raw = truth.copy()
    raw[30:32] = np.nan
    raw[32, :2] = raw[29, :2] - (raw[29, :2] - raw[28, :2]) * 0.2  # reappears a hair behind
    filled, _ = fill_gaps(raw)
    out, n = reroute_gaps(filled, np.isfinite(raw[:, 0]), still(60), max_speed=2.0)
    assert n == 0 and np.array_equal(out, filled)


def test_clean_blocks_reroutes_a_session_and_counts_it():
    truth = circling(1.0, 150)
    raw = {"mover": hidden(truth, 30, 115), "static": still(150)}
    out = clean_blocks(raw, CleaningParams(smooth=0))
    assert out["mover"].rerouted == 1 and out["mover"].filled == 85
    assert abs(swept_deg(out["mover"].poses) - 360) < 3
    off = clean_blocks(raw, CleaningParams(smooth=0, reroute=False))
    assert off["mover"].rerouted == 0 and swept_deg(off["mover"].poses) < 200


def test_turning_rate_is_signed_radians_per_second():
    ccw = circling(0.25, 31)  # 90 deg in 30 frames = 1 s
    assert abs(turning_rate(ccw[:, :2], np.zeros(2), FPS) - math.pi / 2) < 1e-9
    assert abs(turning_rate(ccw[::-1, :2], np.zeros(2), FPS) + math.pi / 2) < 1e-9


def test_the_known_limit_two_hidden_stretches_three_frames_apart():
    """The turning is read on the filled track, so the short-way fill of one hidden stretch,
    3 frames from the next, spoils the turning measured for the other: one of the two is
    refilled, not both. Pinned so that a change of this behaviour is seen (docs/capture.md)."""
    truth = circling(1.6, 240)  # 2.4 deg a frame
    raw = truth.copy()
    raw[20:110] = np.nan  # 218 deg hidden
    raw[113:200] = np.nan  # 3 sightings later, 211 deg hidden
    filled, _ = fill_gaps(raw)
    out, n = reroute_gaps(filled, np.isfinite(raw[:, 0]), still(240))
    assert n == 1
    assert swept_deg(filled) < swept_deg(out) < 576 - 100


def test_gaps_at_the_ends_of_a_session_are_held_not_rerouted():
    truth = circling(1.0, 150)
    raw = truth.copy()
    raw[:40] = np.nan  # not seen yet
    raw[120:] = np.nan  # no longer seen
    filled, _ = fill_gaps(raw)
    out, n = reroute_gaps(filled, np.isfinite(raw[:, 0]), still(150))
    assert n == 0 and np.array_equal(out, filled)
