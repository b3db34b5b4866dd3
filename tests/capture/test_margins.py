"""The margin after a take: the next take's motion is held at the take's end (lfo.capture.margins)."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.capture.margins import LEAVE_RADIUS, hold_next_take, next_take_start
from lfo.core.constants import BLOCK_SIZE, FPS

BS = BLOCK_SIZE


def take(path_x: list[float], static=(0.0, 0.3)) -> np.ndarray:
    """Frames (T, 2, 3): block 0 at x = path_x[t] (metres), y = 0; block 1 still at ``static``."""
    f = np.zeros((len(path_x), 2, 3))
    f[:, 0, 0] = path_x
    f[:, 1, :2] = static
    return f


def slide(a: float, b: float, n: int) -> list[float]:
    return list(np.linspace(a, b, n + 1)[1:])


def test_next_take_is_held_at_the_takes_end():
    # 10 rest, 30-frame slide (span ends at its last frame), 5 rest, then the next take slides back.
    x = [0.0] * 10 + slide(0.0, 0.6, 30) + [0.6] * 5 + slide(0.6, 0.2, 10)
    f = take(x)
    end = 39
    k = next_take_start(f, 0, end, BS, FPS)
    # the first frame more than LEAVE_RADIUS from the rest pose
    expect = end + 1 + 5 + int(np.argmax(0.6 - np.array(slide(0.6, 0.2, 10)) > LEAVE_RADIUS * BS))
    assert k == expect
    held, k2 = hold_next_take(f, 0, end, BS, FPS)
    assert k2 == k
    assert np.array_equal(held[:k], f[:k])  # the take and its rest untouched
    assert np.all(held[k:] == f[k - 1])  # then the scene as the take left it
    assert len(held) == len(f)
    assert abs(held[-1, 0, 0] - 0.6) <= LEAVE_RADIUS * BS


def test_a_slide_that_runs_past_the_span_is_kept():
    # the annotation ends 8 frames before the slide does; then the block rests.
    x = [0.0] * 10 + slide(0.0, 0.6, 30) + [0.6] * 12
    f = take(x)
    assert next_take_start(f, 0, 31, BS, FPS) is None
    held, k = hold_next_take(f, 0, 31, BS, FPS)
    assert k is None and held is f


def test_a_slow_drift_after_the_span_is_not_a_new_take():
    # the slide tails off at 0.8 block sizes a second for 15 frames: 0.4 block sizes, all under REST_SPEED
    drift = 0.8 * BS / FPS
    x = [0.0] * 10 + slide(0.0, 0.6, 30) + [0.6 + drift * (i + 1) for i in range(15)]
    f = take(x)
    assert next_take_start(f, 0, 39, BS, FPS) is None
    # the same drift, then a real move off: held where the mover leaves at slide speed
    g = take(x + slide(x[-1], x[-1] - 0.3, 8))
    k = next_take_start(g, 0, 39, BS, FPS)
    assert k is not None and k >= 55


def test_never_at_rest_or_jitter_only_is_not_held():
    moving = take([0.0] * 10 + slide(0.0, 0.9, 40))
    assert next_take_start(moving, 0, 30, BS, FPS) is None  # still sliding at the margin's end
    rng = np.random.default_rng(0)
    still = take([0.6] * 40)
    still[:, 0, :2] += rng.normal(0, 0.02 * BS, (40, 2))  # tracker jitter at rest
    assert next_take_start(still, 0, 20, BS, FPS) is None
    assert next_take_start(still, 0, 39, BS, FPS) is None  # the span ends at the last frame


def test_static_block_is_held_too_and_the_mover_is_the_one_watched():
    x = [0.0] * 10 + slide(0.0, 0.6, 30) + [0.6] * 5 + slide(0.6, 0.2, 10)
    f = take(x)[:, ::-1].copy()  # the mover is block 1 now
    k = next_take_start(f, 1, 39, BS, FPS)
    f[41:, 0, 0] += 0.05  # the other block is nudged while the mover rests (the performer's hand)
    assert k is not None and next_take_start(f, 1, 39, BS, FPS) == k
    held, _ = hold_next_take(f, 1, 39, BS, FPS)
    assert np.all(held[k:] == f[k - 1])


@pytest.mark.shared_data
def test_real_captures_hold_the_next_take(shared_data):
    plain = load_captures(shared_data / "ecat" / "SlideNext", hold_next_take=False)
    held = load_captures(shared_data / "ecat" / "SlideNext")
    by_id = {d.source["annotation"]: d for d in plain.demos}
    marked = [d for d in held.demos if "held_from" in d.source]
    assert marked, "no take was held in SlideNext"
    assert sum(r.frames_held for r in held.reports) == sum(
        len(d.frames) - (d.source["held_from"] - d.source["frame0"]) for d in marked)
    for d in held.demos:
        p = by_id[d.source["annotation"]]
        assert d.frames.shape == p.frames.shape
        k = d.source.get("held_from", d.source["frame0"] + len(d.frames)) - d.source["frame0"]
        assert k > d.source["span"][1] - d.source["frame0"]  # never inside the span
        assert np.array_equal(d.frames[:k], p.frames[:k])
    # a15 comes up beside the other cube, rests, and is slid 1.3 block sizes away in the margin
    a15, p15 = next(d for d in held.demos if d.source["annotation"] == "a15"), by_id["a15"]
    dist = lambda fr: np.linalg.norm(fr[-1, 0, :2] - fr[-1, 1, :2]) / BS
    assert dist(p15.frames) > 2.0 and dist(a15.frames) < 1.3


# Exact binary units: block 0.125 m at 32 fps, so a step of 1/256 m is exactly 1 block size per second
# (the rest speed) and 0.25 block sizes (a radius given below) is exactly 1/32 m.
EXACT_BS, EXACT_FPS, STEP = 0.125, 32.0, 1 / 256


def test_hold_copies_and_repeats_the_last_frame_before_the_next_take():
    x = [0.0] * 5 + [0.2] * 5 + [0.2 + 0.01 * k for k in range(1, 11)]  # rests at 0.2, then slides 1 cm/frame
    f = take(x)
    original = f.copy()
    held, k = hold_next_take(f, 0, 5, BS, FPS)
    assert np.array_equal(f, original)  # the caller's frames are left alone
    assert k == 12 and held[k - 1, 0, 0] != held[k - 2, 0, 0]  # 2 cm out is the first past 0.15 bs
    assert np.all(held[k:] == f[k - 1])


def test_the_span_ending_at_the_last_or_next_to_last_frame():
    f = take([0.0] * 4 + [0.5, 0.5])
    assert next_take_start(f, 0, len(f) - 1, BS, FPS) is None  # nothing after the span
    assert next_take_start(take([0.0, 0.0, 0.0, 0.3]), 0, 2, BS, FPS) is None  # at rest, then one jump: no rest after


def test_moving_at_exactly_the_rest_speed_is_not_at_rest():
    # after the span the mover creeps at exactly 1 block size per second for 4 frames, stops, then leaves fast
    x = [0.0, STEP, 2 * STEP, 3 * STEP, 4 * STEP] + [4 * STEP] * 3 + [4 * STEP + 0.01 * k for k in range(1, 6)]
    k = next_take_start(take(x), 0, 0, EXACT_BS, EXACT_FPS)
    assert k == 9  # the rest is at frame 4 (the creep is not rest), the next take's first frame past 0.15 bs
    held, _ = hold_next_take(take(x), 0, 0, EXACT_BS, EXACT_FPS)
    assert held[-1, 0, 0] == 4 * STEP + 0.01  # the frame before it


def test_leaving_by_exactly_the_radius_is_not_leaving():
    r = 0.25 * EXACT_BS  # 1/32 m
    x = [0.0] * 3 + [r / 2, r] + [r] * 3
    assert next_take_start(take(x), 0, 0, EXACT_BS, EXACT_FPS, radius=0.25) is None
    y = [0.0] * 3 + [r / 2, r + STEP] + [r + STEP] * 3
    assert next_take_start(take(y), 0, 0, EXACT_BS, EXACT_FPS, radius=0.25) == 4


def test_a_move_at_exactly_the_rest_speed_counts_as_the_next_take():
    """A slow drift is no new take; moving at the rest speed (exactly) is, once far enough."""
    x = [0.0] * 3 + [STEP * k for k in range(1, 12)]
    k = next_take_start(take(x), 0, 1, EXACT_BS, EXACT_FPS, radius=0.25)
    assert k == 2 + 9  # 9 steps of 1/256 m pass 1/32 m (8 steps reach it exactly)


def test_turning_in_place_at_rest_is_not_motion():
    f = take([0.0] * 6 + [0.0] * 6)
    f[6:, 0, 2] = np.linspace(0.1, 0.6, 6)  # the mover only turns
    assert next_take_start(f, 0, 2, BS, FPS) is None


def test_the_options_reach_the_detector():
    x = [0.0] * 5 + [0.2] * 5 + [0.2 + 0.01 * k for k in range(1, 11)]
    f = take(x)
    for kw in ({"rest_speed": 3.0}, {"radius": 1.0}, {"rest_speed": 0.5, "radius": 0.5}):
        held, k = hold_next_take(f, 0, 5, BS, 60.0, **kw)
        assert k == next_take_start(f, 0, 5, BS, 60.0, **kw)
    assert hold_next_take(f, 0, 5, BS, FPS, radius=1.0)[1] != hold_next_take(f, 0, 5, BS, FPS)[1]
    assert hold_next_take(f, 0, 5, BS, 2.0)[1] != hold_next_take(f, 0, 5, BS, FPS)[1]  # fps is read
