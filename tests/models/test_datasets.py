"""Training sequences: ramp targets, negatives, augmentations, the split by demonstration."""

import numpy as np
import pytest

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration, Step
from lfo.models.datasets import (
    NONE,
    SCALE_FLOOR,
    check_poses,
    classifier_sequences,
    progress_sequences,
    ramp,
    scaled_demos,
    span_frames,
    sparsify,
    split_by_demo,
    time_warp,
)
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demo, make_demos


def test_ramp_is_zero_before_one_after_and_linear_inside():
    r = ramp(10, 2, 6)
    assert r[:3].tolist() == [0, 0, 0] and r[6:].tolist() == [1, 1, 1, 1]
    assert np.allclose(np.diff(r[2:7]), 0.25)


def test_span_frames_uses_frame0_of_the_capture():
    d = make_demo("closer", np.random.default_rng(0), frame0=500)
    s0, s1 = span_frames(d)
    assert s0 == 15 and s1 == len(d.frames) - 16


def test_split_is_by_demonstration_and_stratified():
    demos = make_demos(8, seed=1)
    train, test = split_by_demo(demos, 0.25, seed=0)
    assert not set(train) & set(test) and sorted(train + test) == list(range(len(demos)))
    for a in ACTIONS:
        assert sum(demos[i].action == a for i in test) == 2
    assert split_by_demo(demos, 0.25, seed=0) == (train, test)


def test_progress_sequences_hold_own_positives_and_every_negative_kind():
    demos = make_demos(2, seed=2)
    seqs = progress_sequences(demos, "closer", np.random.default_rng(0), {})
    kinds = {s.kind for s in seqs}
    assert {"own", "other", "reversed", "wrong_direction", "stopped", "sparse", "warp0.6", "warp1.6"} <= kinds
    for s in seqs:
        assert len(s.target) == len(s.poses) and s.target.min() >= 0 and s.target.max() <= 1
        if s.kind in ("other", "reversed", "wrong_direction"):
            assert s.target.max() == 0
        if s.kind in ("own", "sparse") or s.kind.startswith("warp"):
            assert s.target[-1] == pytest.approx(1.0) and s.target[0] == 0
    stopped = [s for s in seqs if s.kind == "stopped"]
    for s in stopped:  # held still after the cut: the target stays at the progress of the cut
        moving = np.abs(np.diff(s.poses[:, s.moving, :2], axis=0)).sum(-1) > 0
        cut = int(np.nonzero(moving)[0].max()) + 1
        assert np.all(s.target[cut:] == s.target[cut]) and 0 < s.target[cut] < 1


def test_reversal_of_around_is_a_positive_by_default_and_of_closer_a_negative():
    demos = make_demos(1, seed=2)
    around = progress_sequences(demos, "around", np.random.default_rng(0), {})
    rev = [s for s in around if s.kind == "reversed_positive"]
    assert len(rev) == 1 and rev[0].target[-1] == 1
    forced = progress_sequences(demos, "around", np.random.default_rng(0), {"reversed": True})
    assert [s.target.max() for s in forced if s.kind == "reversed"] == [0]


def test_departures_of_past_start_at_the_closest_approach_and_are_negatives():
    demos = [d for d in make_demos(2, seed=2) if d.action == "past"]
    plain = progress_sequences(demos, "past", np.random.default_rng(0), {"departures": []})
    assert not any(s.kind == "departure" for s in plain)
    seqs = progress_sequences(demos, "past", np.random.default_rng(0), {"departures": ["past"], "rest_extra": 0})
    dep = [s for s in seqs if s.kind == "departure"]
    back = [s for s in seqs if s.kind == "turned_back"]
    assert len(dep) == len(back) == len(demos)
    for s in dep:
        d = demos[s.demo]
        s0, s1 = span_frames(d)
        poses = d.poses()
        dist = np.linalg.norm(poses[:, d.moving, :2] - poses[:, 1 - d.moving, :2], axis=1)
        k = s0 + int(np.argmin(dist[s0 : s1 + 1]))
        assert np.array_equal(s.poses, poses[k:]) and s.target.max() == 0
        assert dist[k] < dist[s0] and dist[k] < dist[s1]  # mid-pass: nearer than at either end
    for s in back:  # as near as the pass at every frame, but it ends on the side it came from
        d = demos[s.demo]
        poses = d.poses()
        k = int(np.argmax(np.any(s.poses != poses, axis=(1, 2))))  # first mirrored frame (after the closest approach)
        rel = lambda p: p[:, d.moving, :2] - poses[k, 1 - d.moving, :2]  # about the static block where it was then
        assert np.allclose(np.linalg.norm(rel(s.poses), axis=1), np.linalg.norm(rel(poses), axis=1))
        assert s.target.max() == 0 and len(s.poses) == len(poses)
        assert np.array_equal(s.poses[:, d.moving, 2], poses[:, d.moving, 2])  # yaw untouched: no jump
        start, end, end_pass = rel(poses)[0], rel(s.poses)[-1], rel(poses)[-1]
        assert np.dot(end, start) > np.dot(end_pass, start)  # turned back towards its start side
    # Only the listed actions get them.
    closer = progress_sequences(make_demos(1, seed=2), "closer", np.random.default_rng(0), {"departures": ["past"]})
    assert not any(s.kind == "departure" for s in closer)


def test_scaled_copies_keep_the_relation_and_keep_the_blocks_apart():
    rng = np.random.default_rng(0)
    demos = make_demos(2, seed=4)
    pairs = [(d, c) for d in demos for c in scaled_demos([d], 3, 0.3, 1.6, rng)]
    assert len(pairs) >= 0.9 * 3 * len(demos)  # a copy that cannot keep the blocks apart is left out
    assert len({round(float(c.poses()[0, c.moving, 0]), 9) for _, c in pairs}) == len(pairs)  # all different
    for d, c in pairs:
        p, q = d.poses(), c.poses()
        m, s = d.moving, 1 - d.moving
        assert np.array_equal(q[:, s], p[:, s])  # the static block never moves
        assert c.action == d.action and c.source == d.source and len(q) == len(p)
        dist = np.linalg.norm(q[:, m, :2] - q[:, s, :2], axis=1)
        assert dist.min() >= min(SCALE_FLOOR * d.block_size, np.linalg.norm(p[:, m, :2] - p[:, s, :2], axis=1).min()) - 1e-9
        if d.action == "next_to":  # scaled about its end: still ends adjacent, at the same pose
            assert np.allclose(q[-1, m], p[-1, m])
        else:  # scaled about the static block: distance ratios (closer, away) are kept
            d0 = np.linalg.norm(p[[0, -1], m, :2] - p[0, s, :2], axis=1)
            d1 = np.linalg.norm(q[[0, -1], m, :2] - p[0, s, :2], axis=1)
            assert d1[1] / d1[0] == pytest.approx(d0[1] / d0[0], rel=1e-9)
    seqs = progress_sequences(demos, "closer", np.random.default_rng(0), {"scale": 1})
    own = [s for s in seqs if s.kind == "own"]
    assert len(own) == 2 * sum(d.action == "closer" for d in demos)  # originals and their copies


def test_time_warp_keeps_the_path_and_changes_the_duration():
    d = make_demo("past", np.random.default_rng(4))
    fast, src = time_warp(d.frames, 2.0)
    assert len(fast) == pytest.approx(len(d.frames) / 2, abs=1)
    assert np.allclose(fast[0], d.frames[0]) and np.allclose(fast[-1], d.frames[-1])
    assert src[0] == 0 and src[-1] == len(d.frames) - 1


def test_sparsify_goes_through_the_key_poses_at_the_given_speed():
    d = make_demo("closer", np.random.default_rng(5))
    s0, s1 = span_frames(d)
    dense, src = sparsify(d.frames, d.moving, s0, s1, 10, 0.3, 30)
    assert np.allclose(dense[0], d.frames[s0]) and np.allclose(dense[-1, d.moving], d.frames[s1, d.moving])
    step = np.linalg.norm(np.diff(dense[:, d.moving, :2], axis=0), axis=1)
    assert step.max() <= 0.3 / 30 + 1e-9
    assert src[0] == s0 and src[-1] == s1 and np.all(np.diff(src) >= 0)


def test_classifier_sequences_label_actions_and_idle_starts_as_none():
    demos = make_demos(1, seed=6)
    seqs = classifier_sequences(demos, np.random.default_rng(0), {})
    assert {s.label for s in seqs} == set(range(len(ACTIONS) + 1))
    for s in seqs:
        if s.label == NONE:
            assert np.linalg.norm(s.poses[-1, s.moving, :2] - s.poses[0, s.moving, :2]) < 0.1


def test_check_poses_rejects_empty_nan_and_bad_shapes():
    with pytest.raises(InputError, match="empty"):
        check_poses(np.zeros((0, 2, 3)))
    bad = np.zeros((5, 2, 3))
    bad[3, 1, 0] = np.nan
    with pytest.raises(InputError, match="frame 3"):
        check_poses(bad)
    with pytest.raises(InputError, match="shape"):
        check_poses(np.zeros((5, 3, 3)))


def test_performed_steps_become_frames_like_a_capture():
    d = Demonstration(start=np.array([[0.3, 0, 0], [0, 0, 0]]), steps=[Step(0, (0.15, 0.0, 0.0))], action="closer")
    assert span_frames(d) == (0, len(d.poses()) - 1)


def test_end_weight_weighs_the_completed_frames_of_positives_only():
    from lfo.models.datasets import end_weights

    assert end_weights(ramp(10, 2, 6), 1.0) is None
    w = end_weights(ramp(10, 2, 6), 3.0)
    assert w[:6].tolist() == [1] * 6 and w[6:].tolist() == [3] * 4
    demos = make_demos(1, seed=2)
    seqs = progress_sequences(demos, "closer", np.random.default_rng(0), {"end_weight": 3.0})
    for s in seqs:
        if s.kind in ("own", "sparse") or s.kind.startswith("warp"):
            assert s.frame_weight.max() == 3.0 and np.all(s.frame_weight[s.target < 1] == 1)
        if s.kind in ("reversed", "wrong_direction", "stopped"):
            assert s.frame_weight is None


def test_every_sequence_rests_at_its_end_as_long_as_the_stopped_copies_do():
    from lfo.models.datasets import REST_EXTRA, rested

    demos = make_demos(3, seed=4)
    plain = progress_sequences(demos, "away", np.random.default_rng(0), {"rest_extra": 0})
    seqs = progress_sequences(demos, "away", np.random.default_rng(0), {})
    n = {i: len(d.poses()) for i, d in enumerate(demos)}
    assert all(len(s.poses) == n[s.demo] for s in plain if s.kind in ("own", "other", "wrong_direction"))
    extras = []
    for s in seqs:
        if s.kind in ("own", "other", "wrong_direction"):
            k = len(s.poses) - n[s.demo]
            assert 0 <= k <= REST_EXTRA and len(s.target) == len(s.poses)
            if k:  # held still at the last pose, the target and the frame weight held too
                assert np.all(s.poses[-k:] == s.poses[-k - 1]) and np.all(s.target[-k:] == s.target[-k - 1])
                if s.frame_weight is not None:
                    assert len(s.frame_weight) == len(s.poses) and np.all(s.frame_weight[-k:] == s.frame_weight[-k - 1])
            extras.append(k)
    assert len(set(extras)) > 3  # random lengths, not one fixed padding
    own = next(s for s in seqs if s.kind == "own")
    assert rested(own, 0) is own
    # Only the models of rest_actions: around's sequences keep their lengths by default.
    around = progress_sequences(demos, "around", np.random.default_rng(0), {})
    assert all(len(s.poses) == n[s.demo] for s in around if s.kind in ("own", "other", "wrong_direction"))
    forced = progress_sequences(demos, "around", np.random.default_rng(0), {"rest_actions": ["around"]})
    assert any(len(s.poses) > n[s.demo] for s in forced if s.kind == "own")
    alias = progress_sequences(demos, "next_to", np.random.default_rng(0), {"rest_actions": ["next"]})
    assert any(len(s.poses) > n[s.demo] for s in alias if s.kind == "own")
    for key in ("rest_actions", "scale_actions", "departures"):  # every action list of the config
        with pytest.raises(InputError, match="sideways"):
            progress_sequences(demos, "away", np.random.default_rng(0), {key: ["sideways"]})
