"""Which frames were seen, and filled paths that never run through the other cube (item 5 of issue 18)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.capture.cleaning import CleaningParams, clean_blocks
from lfo.capture.occlusion import clear_of, clearance_radius
from lfo.core.constants import BLOCK_SIZE
from lfo.core.demonstration import Demonstration
from lfo.core.footprints import overlap, separation
from lfo.core.frame_runs import filled_mask, mostly_filled, runs, runs_to_mask, seen_share
from lfo.models.datasets import progress_sequences

S = BLOCK_SIZE


def test_runs_round_trip_and_edges():
    mask = np.array([1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert runs(mask) == [[0, 1], [4, 4], [6, 8]]
    assert np.array_equal(runs_to_mask(runs(mask), len(mask)), mask)
    assert runs(np.zeros(4, bool)) == [] and runs(np.ones(3, bool)) == [[0, 2]]


@pytest.mark.parametrize("yaw, other_yaw", [(0.0, 0.0), (math.radians(45), 0.0), (math.radians(30), math.radians(80))])
def test_clearance_radius_is_where_the_footprints_touch(yaw, other_yaw):
    """At the radius the closed-form separation is 0, the exact SAT test (corners) says touching,
    a hair inside they overlap and a hair outside they do not, on every bearing."""
    bearing = np.linspace(-math.pi, math.pi, 73)
    r = clearance_radius(bearing, np.full_like(bearing, yaw), np.full_like(bearing, other_yaw), S)
    other = np.array([0.1, -0.2, other_yaw])
    at = lambda k: np.column_stack([other[0] + k * r * np.cos(bearing), other[1] + k * r * np.sin(bearing),
                                    np.full_like(bearing, yaw)])
    np.testing.assert_allclose(separation(at(1.0), other, S), 0.0, atol=1e-12)
    assert overlap(at(0.999), other, S).all() and not overlap(at(1.001), other, S).any()
    assert (r >= S - 1e-12).all() and (r <= S * math.sqrt(2) * 1.5).all()


def test_a_fill_through_the_other_cube_is_moved_round_its_outline():
    """Seen left of the static cube, then right of it: the straight fill crosses it; cleared, no
    unseen frame overlaps it, the seen frames are exactly as they were and the path stays continuous."""
    n = 61
    x = np.linspace(-0.4, 0.4, n)
    truth = np.column_stack([x, np.full(n, 0.02), np.zeros(n)])
    raw = truth.copy()
    raw[10:51] = np.nan  # hidden the whole way past
    static = np.tile([0.0, 0.0, math.radians(10)], (n, 1))
    plain = clean_blocks({"mover": raw, "static": static}, CleaningParams(smooth=0, clear=False))["mover"]
    assert overlap(plain.poses, static, S).any()
    out = clean_blocks({"mover": raw, "static": static}, CleaningParams(smooth=0))["mover"]
    assert out.cleared > 0 and not overlap(out.poses, static, S, tol=1e-6).any()
    assert np.array_equal(out.seen, np.isfinite(raw[:, 0]))
    np.testing.assert_array_equal(out.poses[out.seen], plain.poses[plain.seen])
    step = np.linalg.norm(np.diff(out.poses[:, :2], axis=0), axis=1)
    assert step.max() < 0.05  # round the outline, no jump


def test_seen_frames_are_never_moved_even_when_overlapping():
    """A seen pose overlapping the other cube is a measurement (noise, a lifted cube): kept."""
    poses = np.array([[0.05, 0.0, 0.0], [0.06, 0.0, 0.0]])
    other = np.zeros((2, 3))
    out, moved = clear_of(poses, np.array([True, False]), other, S)
    assert moved == 1 and np.array_equal(out[0], poses[0]) and not overlap(out[1], other[1], S, tol=1e-6)


def test_a_filled_frame_on_the_other_centre_leaves_towards_the_last_sighting():
    poses = np.array([[-0.3, 0.0, 0.0], [0.0, 0.0, 0.0], [-0.3, 0.0, 0.0]])
    out, moved = clear_of(poses, np.array([True, False, True]), np.zeros((3, 3)), S)
    assert moved == 1 and out[1, 0] < -S / 2 and abs(out[1, 1]) < 1e-12


def _take(filled_runs, n=40, span=(10, 29)):
    frames = np.zeros((n, 2, 3))
    frames[:, 0, 0] = np.linspace(-0.5, -0.1, n)
    return Demonstration(start=frames[0].copy(), action="closer", moving=0, frames=frames, names=["a", "b"],
                         source={"span": list(span), "frame0": 0, "filled": {"a": filled_runs, "b": []}})


def test_seen_share_counts_the_span_only():
    take = _take([[0, 9], [10, 24]])  # 15 of the span's 20 frames filled
    assert seen_share(take) == pytest.approx(0.25) and mostly_filled(take)
    assert seen_share(_take([[0, 9]])) == 1.0 and not mostly_filled(_take([[0, 9]]))
    assert filled_mask(_take([])).sum() == 0
    scripted = Demonstration(start=np.zeros((2, 3)), moving=0, steps=[])
    assert filled_mask(scripted) is None and not mostly_filled(scripted)


def test_training_weighs_filled_frames_as_asked():
    take = _take([[12, 20]])
    rng = np.random.default_rng(0)
    plain = {s.kind: s for s in progress_sequences([take], "closer", rng, {"end_weight": 1.0, "rest_extra": 0,
                                                                          "filled_weight": 1.0})}
    assert plain["own"].frame_weight is None
    other_model = {s.kind: s for s in progress_sequences([take], "closer", rng, {"end_weight": 1.0, "rest_extra": 0,
                                                                                "filled_actions": ["next_to"]})}
    assert other_model["own"].frame_weight is None  # only the models of filled_actions weigh them
    masked = {s.kind: s for s in progress_sequences([take], "closer", rng,
                                                   {"end_weight": 1.0, "rest_extra": 0, "filled_weight": 0.0,
                                                    "filled_actions": ["closer"]})}
    w = masked["own"].frame_weight
    assert np.array_equal(w == 0, runs_to_mask([[12, 20]], 40))
    warp = masked["warp0.6"].frame_weight  # resampled with the warp
    assert warp is not None and 0 < (warp == 0).sum() < len(warp)


@pytest.mark.shared_data
def test_real_takes_record_what_was_seen(shared_data):
    """Every captured take says, per block, which frames were filled; the counts add up to the
    report's; no unseen frame of a mover overlaps the static cube; the mostly-filled count is
    the takes' own."""
    from lfo.capture.demos import load_captures

    result = load_captures(shared_data / "ecat")
    assert sum(r.mostly_filled for r in result.reports) == sum(mostly_filled(d) for d in result.demos) > 0
    assert sum(r.frames_cleared for r in result.reports) > 0
    for d in result.demos:
        assert set(d.source["filled"]) == set(d.names)
        mask = filled_mask(d)
        hit = overlap(d.frames[mask, d.moving], d.frames[mask, 1 - d.moving], d.block_size, tol=1e-6)
        assert not hit.any(), d.source
