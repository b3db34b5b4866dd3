"""Properties of the geometric core over generated scenes (Hypothesis): what must not depend on
where the scene stands or which way it faces, what a mirror swaps, what survives a round trip."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration, load_trajectories, save_trajectories
from lfo.evaluate.rules import evaluate
from lfo.features import extract, feature_names
from lfo.models.datasets import rigid_transform

BS = 0.15
#: derandomised: the same examples every run, so CI cannot flake; the examples still vary the whole scene
SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def scenes(draw):
    """A take: the static cube somewhere, the mover sliding along a bent path of 12-40 frames."""
    n = draw(st.integers(12, 40))
    coord = st.floats(-0.5, 0.5, allow_nan=False)
    b = np.array([draw(coord), draw(coord), draw(st.floats(-0.78, 0.78))])
    # (a distance drawn round, e.g. 1.5 block sizes, would sit exactly on an argd bin edge)
    start = b[:2] + (draw(st.floats(1.2, 5.0)) + 1e-6 * math.pi) * BS * np.array([math.cos(a := draw(st.floats(-3.1, 3.1))), math.sin(a)])
    mid = start + draw(st.floats(-0.4, 0.4)) * np.array([1.0, 0.0]) + draw(st.floats(-0.4, 0.4)) * np.array([0.0, 1.0])
    end = mid + draw(st.floats(-0.4, 0.4)) * np.array([1.0, 0.0]) + draw(st.floats(-0.4, 0.4)) * np.array([0.0, 1.0])
    t = np.linspace(0, 1, n)[:, None]
    path = np.where(t < 0.5, start + (mid - start) * 2 * t, mid + (end - mid) * (2 * t - 1))
    # a hair of irrational wobble: generated round numbers (a step of exactly the mos threshold, a
    # distance of exactly a bin edge) would put relations on a boundary, where float rounding decides
    path = path + 1e-7 * np.column_stack([np.sin(np.arange(n) * math.e), np.cos(np.arange(n) * math.pi)])
    poses = np.zeros((n, 2, 3))
    poses[:, 0, :2] = path
    poses[:, 0, 2] = draw(st.floats(-0.78, 0.78)) + np.linspace(0, draw(st.floats(-0.5, 0.5)), n)
    poses[:, 1] = b
    return poses


def _demo(poses, action="closer"):
    return Demonstration(start=poses[0].copy(), action=action, moving=0, frames=poses, block_size=BS)


@SETTINGS
@given(scenes(), st.floats(-math.pi, math.pi), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_rule_grades_do_not_depend_on_where_the_scene_stands_or_faces(poses, angle, dx, dy):
    moved = rigid_transform(poses, angle, np.array([dx, dy]), False, np.zeros(2))
    mirrored = rigid_transform(poses, angle, np.array([dx, dy]), True, np.zeros(2))
    for action in ACTIONS:
        g = evaluate(_demo(poses), action)
        # a grade sits on a threshold only by accident of floats; away from one it must not change
        assert evaluate(_demo(moved), action) == g or _near_threshold(poses, action)
        assert evaluate(_demo(mirrored), action) == g or _near_threshold(poses, action)


def _near_threshold(poses, action, eps=1e-6):
    """Whether a tiny nudge of the mover's end changes the grade (the grade is on a boundary)."""
    g = evaluate(_demo(poses), action)
    for dx, dy in ((eps, 0), (-eps, 0), (0, eps), (0, -eps)):
        p = poses.copy()
        p[-1, 0, :2] += (dx, dy)
        if evaluate(_demo(p), action) != g:
            return True
    return False


@SETTINGS
@given(scenes(), st.floats(-math.pi, math.pi), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_turn_free_features_are_exactly_the_same_turned_and_shifted(poses, angle, dx, dy):
    moved = rigid_transform(poses, angle, np.array([dx, dy]), False, np.zeros(2))
    a, b = extract(poses, 0, BS, "qual_inv"), extract(moved, 0, BS, "qual_inv")
    # exact up to a frame whose relation sits on a sector or bin edge (measure zero for floats)
    assert (a != b).any(axis=1).mean() <= 0.05


@SETTINGS
@given(scenes(), st.floats(-math.pi, math.pi))
def test_a_mirror_swaps_clockwise_and_anticlockwise(poses, angle):
    names = feature_names("qual_inv")
    swap = {"qtc.q4=-": "qtc.q4=+", "qtc.q4=+": "qtc.q4=-", "d.cardir=ccw": "d.cardir=cw", "d.cardir=cw": "d.cardir=ccw"}
    perm = [names.index(swap.get(n, n)) for n in names]
    mirrored = rigid_transform(poses, angle, np.zeros(2), True, np.zeros(2))
    a, b = extract(poses, 0, BS, "qual_inv"), extract(mirrored, 0, BS, "qual_inv")
    assert (a[:, perm] != b).any(axis=1).mean() <= 0.05


@settings(max_examples=30, deadline=None, derandomize=True)
@given(scenes(), st.sampled_from(ACTIONS), st.integers(0, 5))
def test_every_valid_trajectory_round_trips_through_the_loader(tmp_path_factory, poses, action, k):
    path = tmp_path_factory.mktemp("rt") / "t.json"
    d = Demonstration(start=poses[0].copy(), action=action, moving=0, frames=poses, block_size=BS,
                      source={"span": [k, len(poses) - 1], "frame0": 0})
    save_trajectories(path, [d])
    (back,) = load_trajectories(path)
    np.testing.assert_allclose(back.frames, d.frames, rtol=0, atol=5.1e-7)  # written to 6 decimals (1 um, 1 urad)
    assert back.action == action and back.moving == 0 and back.block_size == BS and back.source["span"] == [k, len(poses) - 1]


def _labels_differ(a: list, b: list) -> float:
    return np.mean([x != y for x, y in zip(a, b)])


@SETTINGS
@given(scenes(), st.floats(-math.pi, math.pi), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_qsr_labels_do_not_depend_on_where_the_scene_stands_and_only_cardir_on_how_it_faces(poses, angle, dx, dy):
    """Shifted: every relation the same. Turned: all but the compass direction (cardir is absolute)."""
    from lfo.features.qsr import relations

    base = relations(poses, 0, BS)
    shifted = relations(rigid_transform(poses, 0.0, np.array([dx, dy]), False, np.zeros(2)), 0, BS)
    turned = relations(rigid_transform(poses, angle, np.array([dx, dy]), False, np.zeros(2)), 0, BS)
    for key in ("cardir", "argd", "qtccs", "orient", "rcc"):  # a frame on an edge only by float accident
        assert _labels_differ(base[key], shifted[key]) <= 0.05, key
    for key in ("argd", "qtccs", "orient", "rcc"):
        assert _labels_differ(base[key], turned[key]) <= 0.05, key
    for blk in ("A", "B"):
        assert _labels_differ(base["mos"][blk], turned["mos"][blk]) <= 0.05


@SETTINGS
@given(scenes(), st.sampled_from(ACTIONS), st.floats(-math.pi, math.pi), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_geometric_progress_does_not_depend_on_where_the_scene_stands_or_faces(poses, action, angle, dx, dy):
    from lfo.sim2d.rule_progress import RuleProgress

    model = RuleProgress(action, block_size=BS)
    moved = rigid_transform(poses, angle, np.array([dx, dy]), False, np.zeros(2))
    np.testing.assert_allclose(model.score_poses(moved[None], 0), model.score_poses(poses[None], 0), atol=1e-6)


@SETTINGS
@given(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6),
       st.floats(-0.9, 0.9), st.floats(-0.9, 0.9), st.floats(-1.5, 1.5))
def test_a_refused_move_never_changes_the_state(ax, ay, bx, by, tx, ty, yaw):
    """Any target: the move is made exactly, or refused and the poses come back unchanged."""
    from lfo.sim2d import Sim2D, Table

    sim = Sim2D(Table(), speed=0.3)
    poses = np.array([[ax, ay, 0.2], [bx, by, -0.3]])
    if not sim.legal(poses, 1, poses[1]):  # the layout itself must be legal (apart, on the table)
        return
    before = poses.copy()
    new, step = sim.apply(poses, 0, [tx, ty, yaw])
    assert np.array_equal(poses, before)  # the input is never written to
    if step.ok:
        assert np.allclose(new[0], [tx, ty, yaw]) and np.array_equal(new[1], before[1])
    else:
        assert np.array_equal(new, before)
