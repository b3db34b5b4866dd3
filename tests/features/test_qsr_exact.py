"""lfo.qsr/1 on a scene worked out by hand, and the contact relation at its edges (exact binary sizes)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.features import qsr
from lfo.utils.errors import InputError

SIZE = 0.125  # block size; with touch 0.125 the tolerance is 1/64 m, every bound exact in binary


def scene(moving: int) -> np.ndarray:
    """B rests at the origin; A comes from 1 m east to 0.5 m, then steps to (0.3, 0.2) turning 30 degrees."""
    a = [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.3, 0.2, math.radians(30)]]
    poses = np.zeros((3, 2, 3))
    poses[:, moving] = a
    return poses


@pytest.mark.parametrize("moving", [0, 1])
def test_relations_of_the_hand_worked_scene(moving):
    got = qsr.relations(scene(moving), moving, block_size=SIZE)
    # argd thresholds 1.5 / 3 / 6 block sizes = 0.1875 / 0.375 / 0.75 m; distances 1.0, 0.5, 0.3606
    assert got["argd"] == ["far", "far", "near"]
    assert got["cardir"] == ["e", "e", "ne"]
    assert got["mos"] == {"A": [None, "m", "m"], "B": [None, "s", "s"]}
    # toward B along the line, then toward and to the right of the line A -> B (heading west, moving north)
    assert got["qtccs"] == [None, "-,0,0,0", "-,0,+,0"]
    assert got["orient"] == ["aligned", "aligned", "oblique"]
    assert got["rcc"] == ["dc", "dc", "dc"]
    assert got["format"] == "lfo.qsr/1" and got["params"] == qsr.QSRParams().to_json()


def test_relations_refuse_bad_poses_with_the_reason():
    for poses, moving, message in [
        (np.zeros((0, 2, 3)), 0, r"poses: expected shape \(T>=1, 2, 3\), got \(0, 2, 3\)"),
        (np.zeros((4, 3, 3)), 0, r"poses: expected shape \(T>=1, 2, 3\), got \(4, 3, 3\)"),
        (np.zeros((4, 2, 2)), 0, r"poses: expected shape \(T>=1, 2, 3\), got \(4, 2, 2\)"),
        (np.full((2, 2, 3), np.nan), 0, "poses: contains NaN or infinite values"),
        (np.zeros((2, 2, 3)), 2, "moving: 2 is not 0 or 1"),
    ]:
        with pytest.raises(InputError, match=f"^{message}$"):
            qsr.relations(poses, moving)


def pair(dx: float, dy: float = 0.0, yaw_a: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    return np.array([0.0, 0.0, yaw_a]), np.array([dx, dy, 0.0])


@pytest.mark.parametrize("dx, label", [
    (0.0625, "po"),  # half inside: deeper than size - tol
    (0.109375 - 1 / 1024, "po"),  # interpenetrating by more than the tolerance
    (0.109375, "ec"),  # exactly the tolerance deep
    (0.125, "ec"),  # face to face
    (0.140625, "ec"),  # exactly the tolerance apart
    (0.140625 + 1 / 1024, "dc"),
    (0.5, "dc"),
])
def test_rcc_face_to_face_at_the_touch_tolerance(dx, label):
    a, b = pair(dx)
    assert qsr.rcc(a, b, SIZE, touch=0.125).item() == label


@pytest.mark.parametrize("offset, label", [(0.125 + 0.0078125, "ec"), (0.125 + 0.0234375, "dc")])
def test_rcc_corner_to_corner_counts_the_axis_gap(offset, label):
    """Diagonal neighbours (0.19 m apart, beyond size + tol) are still tested: the axis gap decides."""
    a, b = pair(offset, offset)
    assert qsr.rcc(a, b, SIZE, touch=0.125).item() == label


@pytest.mark.parametrize("d, label", [(0.16, "ec"), (0.17, "dc"), (0.13, "po")])
def test_rcc_of_a_turned_square_uses_its_wider_shadow(d, label):
    """Turned 45 degrees, A's half-width along B's normal is size / sqrt 2: they meet at 0.1509 m."""
    a, b = pair(d, yaw_a=math.pi / 4)
    assert qsr.rcc(a, b, SIZE, touch=0.125).item() == label


def test_rcc_batches_and_broadcasts():
    a = np.zeros((3, 3))
    b = np.array([[0.05, 0.0, 0.0], [0.125, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert qsr.rcc_index(a, b, SIZE).tolist() == [2, 1, 0]
    assert qsr.rcc_index(np.zeros(3), b, SIZE).tolist() == [2, 1, 0]
    assert qsr.rcc_index(a, b, SIZE).dtype == np.int8


@pytest.mark.parametrize("yaw_deg, label", [(0, "aligned"), (20, "aligned"), (20.5, "oblique"), (35, "oblique"),
                                            (35.5, "diagonal"), (45, "diagonal"), (70, "aligned"), (90, "aligned"),
                                            (-20, "aligned"), (-21, "oblique"), (110, "aligned"), (125, "oblique")])
def test_orient_bins_the_quarter_turn_difference(yaw_deg, label):
    assert qsr.orient(math.radians(yaw_deg), 0.0).item() == label
    assert qsr.orient(math.radians(yaw_deg) + 1.0, 1.0).item() == label  # only the difference counts


def test_relative_yaw_folds_into_zero_to_45_degrees():
    got = qsr.relative_yaw(np.radians([0, 10, 44, 46, 80, 90, 100, -10, 135]), 0.0)
    np.testing.assert_allclose(got, [0, 10, 44, 44, 10, 0, 10, 10, 45], atol=1e-9)


def test_moving_code_first_frame_and_prev():
    xy = np.array([[0.0, 0.0], [0.006, 0.0], [0.006, 0.005], [0.006, 0.0]])
    assert qsr.moving_code(xy, 0.005).tolist() == [-1, 1, 0, 0]
    assert qsr.moving_code(xy, 0.005, prev=[0.0, -0.01]).tolist() == [1, 1, 0, 0]
    assert qsr.mos(xy, 0.005).tolist() == ["", "m", "s", "s"]
    assert qsr.moving_code(np.zeros((0, 2)), 0.005).tolist() == []


def test_qtc_first_frame_with_and_without_the_previous_positions():
    a = np.array([[0.0, 0.0], [0.1, 0.0]])
    b = np.array([[1.0, 0.0], [1.0, 0.0]])
    assert qsr.qtc_strings(qsr.qtc_c(a, b, 0.005)) == ["0,0,0,0", "-,0,0,0"]
    codes = qsr.qtc_c(a, b, 0.005, prev_a=[0.0, 0.1], prev_b=[1.2, 0.0])
    # frame 0, by hand: line A->B from (0, 0.1) to (1.2, 0); A steps 0.1 south (0.0083 toward B, to the
    # right), B 0.2 west (toward A, and to the left of the line B->A)
    assert qsr.qtc_strings(codes) == ["-,-,+,-", "-,0,0,0"]
    with pytest.raises(ValueError, match="give both prev_a and prev_b"):
        qsr.qtc_c(a, b, 0.005, prev_a=[0.0, 0.0])


def test_qtc_strings_flatten_any_batch():
    codes = np.array([[[-1, 0, 1, 0]], [[1, 1, -1, -1]]], dtype=np.int8)
    assert qsr.qtc_strings(codes) == ["-,0,+,0", "+,+,-,-"]


def test_rcc_corner_to_corner_beyond_the_circumradius_bound_is_apart():
    """Offset 0.9 tol along each axis past contact: the corners are 1.27 tol apart, so dc, though the gap
    along either axis alone (0.9 tol) is within the tolerance."""
    tol = 0.125 * 0.125
    offset = 0.125 + 0.9 * tol
    a, b = pair(offset, offset)
    assert qsr.rcc(a, b, SIZE, touch=0.125).item() == "dc"
