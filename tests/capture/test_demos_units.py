"""The capture path's small steps against hand-computed values (session keys, markers, spans, motion)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lfo.capture import demos
from lfo.capture.table_frame import TableFrame
from lfo.core.constants import BLOCK_SIZE, TABLE_SIDE
from lfo.core.demonstration import Demonstration

HALF = TABLE_SIDE / 2


def test_session_key_is_action_and_session_folder():
    assert demos.session_key(Path("data/SlidePast/Session1/files.param")) == "SlidePast/Session1"
    assert demos.session_key(Path("Session1/files.param")) == "Session1"  # no action folder above it


def test_find_markers_looks_in_the_folder_and_three_ancestors(tmp_path):
    deep = tmp_path / "a" / "b" / "c" / "d"
    deep.mkdir(parents=True)
    (deep / "files.param").write_text("")
    (tmp_path / "a" / "markers.json").write_text("{}")
    assert demos.find_markers(deep / "files.param") == tmp_path / "a" / "markers.json"  # d, then c, b, a
    assert demos.find_markers(deep) == tmp_path / "a" / "markers.json"
    deeper = deep / "e"
    deeper.mkdir()
    (deeper / "files.param").write_text("")
    assert demos.find_markers(deeper / "files.param") is None  # a is four levels above e
    (deeper / "markers.json").write_text("{}")
    assert demos.find_markers(deeper) == deeper / "markers.json"  # a folder is searched itself first


def test_salience_is_each_blocks_largest_distance_from_its_first_pose():
    poses = np.zeros((3, 2, 3))
    poses[:, 0, :2] = [[1.0, 1.0], [1.3, 1.4], [1.1, 1.0]]  # 0.5 m at most from (1, 1)
    poses[:, 1, :2] = [[2.0, 0.0], [2.0, 0.1], [2.0, 0.2]]  # 0.2 m
    assert demos.salience(poses) == pytest.approx([0.5, 0.2])


def test_static_jitter_position_rms_and_quarter_circular_yaw_std():
    poses = np.zeros((4, 2, 3))
    poses[:, 1, :2] = [[0.0, 0.0], [0.02, 0.0], [0.0, 0.0], [0.02, 0.0]]  # 1 cm about the mean
    poses[:, 1, 2] = np.radians([2.0, -2.0, 2.0, -2.0])
    pos, yaw = demos.static_jitter(poses, static=1)
    # r = cos(8 deg) = 0.990268; sqrt(-2 ln r) / 4 = 0.0349635 rad = 2.00326 deg
    assert pos == pytest.approx(0.01)
    assert yaw == pytest.approx(2.00326, abs=1e-4)
    poses[:, 1, 2] = [0.3] * 4
    assert demos.static_jitter(poses, static=1)[1] == pytest.approx(0.0, abs=1e-6)


def _demo(n_frames: int, frame0: int, span: tuple[int, int]) -> Demonstration:
    frames = np.zeros((n_frames, 2, 3))
    frames[:, 0, 0] = np.arange(n_frames) * 0.01
    frames[:, 1, 0] = 0.5
    return Demonstration(start=frames[0].copy(), action="closer", sentence="Slide A closer to B",
                         block_size=BLOCK_SIZE, table=(-HALF, -HALF, HALF, HALF), moving=0, frames=frames,
                         fps=30, source={"span": list(span), "frame0": frame0})


def test_span_frames_keep_the_first_and_the_last_frame_of_the_span():
    demo = _demo(25, frame0=5, span=(10, 20))
    assert np.array_equal(demos.span_frames(demo), demo.frames[5:16])  # frames 10..20 of the session
    early = _demo(25, frame0=5, span=(3, 8))  # the span starts before the cut (no margin there)
    assert np.array_equal(demos.span_frames(early), early.frames[0:4])


def test_object_displacement_is_last_edge_mean_minus_first_edge_mean():
    poses = np.zeros((30, 2, 3))
    poses[:, 1, 0] = np.arange(30) * 0.001  # mean of frames 20..29 = 0.0245, of 0..9 = 0.0045
    assert demos.object_displacement(poses, static=1) == pytest.approx(0.02)
    assert demos.object_displacement(poses, static=1, edge=5) == pytest.approx(0.025)


def _frame(full: bool) -> TableFrame:
    return TableFrame(np.zeros(3), np.eye(3), (-HALF, -HALF, HALF, HALF), full_polygon=full)


def test_placed_centres_the_square_on_the_data_of_a_partial_polygon():
    placed = _frame(False).placed(np.array([[0.0, 0.0], [0.4, 0.2]]), np.array([[-0.1, -0.1]]))
    assert placed.origin == pytest.approx([0.15, 0.05, 0.0])
    assert placed.extent == pytest.approx((-HALF, -HALF, HALF, HALF)) and placed.notes == ()


def test_placed_grows_a_partial_square_only_on_the_axis_the_data_overflow():
    placed = _frame(False).placed(np.array([[-1.0, 0.0], [1.0, 0.1]]), np.zeros((0, 2)))
    assert placed.origin == pytest.approx([0.0, 0.05, 0.0])
    assert placed.extent == pytest.approx((-1.02, -HALF, 1.02, HALF))
    assert placed.notes == ("data span 2.000 m along x > table side 1.524 m: extent grown",)


def test_placed_keeps_a_full_polygons_extent_unless_a_pose_lies_outside():
    inside = _frame(True).placed(np.array([[0.7, -0.7]]), np.array([[HALF, HALF]]))
    assert inside.extent == pytest.approx((-HALF, -HALF, HALF, HALF)) and inside.notes == ()
    assert np.array_equal(inside.origin, np.zeros(3))
    grown = _frame(True).placed(np.array([[0.8, 0.0], [-0.9, -0.1]]), np.zeros((0, 2)))
    assert grown.extent == pytest.approx((-0.92, -HALF, 0.82, HALF))
    assert grown.notes == ("table extent grown to hold every pose",)


def test_shifted_moves_the_origin_along_the_tables_own_axes():
    turned = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # table x = camera y
    frame = TableFrame(np.array([1.0, 2.0, 3.0]), turned, (-HALF, -HALF, HALF, HALF), notes=("a",))
    moved = frame.shifted(0.5, 0.25, (-1, -2, 1, 2), notes=("b",))
    assert moved.origin == pytest.approx([1.0 - 0.25, 2.0 + 0.5, 3.0])
    assert moved.extent == (-1.0, -2.0, 1.0, 2.0) and all(isinstance(v, float) for v in moved.extent)
    assert moved.notes == ("a", "b") and np.array_equal(moved.rotation, turned)


def test_place_table_covers_every_footprint_corner_at_any_yaw():
    """Footprints count with their circumradius (a turned cube reaches BLOCK_SIZE / sqrt 2 out)."""
    poses = np.zeros((2, 2, 3))
    poses[:, 0, :2] = [0.7, 0.0]
    poses[:, 1, :2] = [0.0, -0.7]
    session = SimpleNamespace(table=[(0, np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]))])
    placed = demos._place_table(_frame(True), poses, session)
    r = BLOCK_SIZE / math.sqrt(2)
    assert placed.extent == pytest.approx((-HALF, -0.7 - r - 0.02, 0.7 + r + 0.02, HALF))


def test_placed_grows_only_the_side_a_pose_crosses_and_not_at_the_edge_itself():
    frame = TableFrame(np.zeros(3), np.eye(3), (-0.5, -0.7, 0.6, 0.8), full_polygon=True)
    grown = frame.placed(np.array([[-0.9, -0.69], [0.6, 0.79]]), np.zeros((0, 2)))
    # x crosses on the left only; y stays inside (within the 2 cm margin, but inside): unchanged
    assert grown.extent == pytest.approx((-0.92, -0.7, 0.6, 0.8))
    at_edge = frame.placed(np.array([[-0.5, -0.7], [0.6, 0.8]]), np.zeros((0, 2)))
    assert at_edge.extent == (-0.5, -0.7, 0.6, 0.8) and at_edge.notes == ()


def test_a_rhombus_with_the_tables_sides_is_not_the_full_table():
    from lfo.capture.table_frame import fit_table_frame

    s = TABLE_SIDE
    rhombus = np.array([[0, 0, 1.0], [s, 0, 1.0], [s * 1.5, s * math.sqrt(3) / 2, 1.0], [s * 0.5, s * math.sqrt(3) / 2, 1.0]])
    assert not fit_table_frame([rhombus]).full_polygon


def test_a_noisy_polygon_still_gives_an_orthonormal_frame_with_its_origin_on_the_plane():
    from lfo.capture.table_frame import fit_table_frame

    h = TABLE_SIDE / 2
    square = np.array([[-h, -h, 2.0], [h, -h, 2.0], [h, h, 2.0], [-h, h, 2.0]])
    square[1, 2] += 0.01  # one corner clicked 1 cm off the plane, the first edge tilted with it
    frame = fit_table_frame([square])
    np.testing.assert_allclose(frame.rotation @ frame.rotation.T, np.eye(3), atol=1e-12)
    assert abs((frame.origin - square.mean(0)) @ frame.normal) < 1e-12
    assert frame.normal @ -square.mean(0) > 0  # facing the camera at the origin
