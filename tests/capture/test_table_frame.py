"""Table frame: plane fit over all polygon frames, axes, camera pose, extent placement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.capture.table_frame import fit_table_frame
from lfo.core.constants import TABLE_SIDE
from lfo.utils.errors import InputError
from tests.helpers.ecat_fixture import CAMERA_T, camera_rotation, to_camera

H = TABLE_SIDE / 2
SQUARE = np.array([[-H, -H, 0], [H, -H, 0], [H, H, 0], [-H, H, 0]])


def test_full_table_polygon_round_trips_exactly():
    frame = fit_table_frame([to_camera(SQUARE), to_camera(SQUARE)])
    assert frame.full_polygon
    np.testing.assert_allclose(frame.camera_position, CAMERA_T, atol=1e-9)
    np.testing.assert_allclose(frame.camera_rotation, camera_rotation(), atol=1e-9)
    np.testing.assert_allclose(frame.extent, [-H, -H, H, H], atol=1e-9)
    p = np.array([0.1, -0.3, 0.05])
    np.testing.assert_allclose(frame.to_table(to_camera(p)), p, atol=1e-9)


def test_axes_follow_corner0_to_corner1_not_the_camera():
    rot = math.radians(30)
    c, s = math.cos(rot), math.sin(rot)
    turned = SQUARE @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) + [0.2, 0.1, 0]
    frame = fit_table_frame([to_camera(turned)])
    x_axis_in_table = frame.rotation[0] @ camera_rotation().T  # camera-coords axis -> fixture table coords
    np.testing.assert_allclose(x_axis_in_table, [c, s, 0], atol=1e-9)
    np.testing.assert_allclose(frame.to_table(to_camera(np.array([0.2, 0.1, 0]))), 0, atol=1e-9)


def test_plane_uses_all_frames_and_normal_faces_camera():
    rng = np.random.default_rng(0)
    noisy = [to_camera(SQUARE + rng.normal(0, 0.004, SQUARE.shape)) for _ in range(6)]
    frame = fit_table_frame(noisy)
    tilt = math.degrees(math.acos(frame.normal @ (camera_rotation().T @ [0, 0, 1])))
    assert tilt < 0.5
    assert frame.camera_position[2] > 0.7


def test_partial_polygon_places_the_table_square_over_the_data():
    part = np.array([[-0.5, -0.3, 0], [0.3, -0.3, 0], [0.3, 0.2, 0], [-0.5, 0.2, 0]])
    frame = fit_table_frame([to_camera(part)])
    assert not frame.full_polygon
    pts = np.array([[-0.6, -0.5], [0.4, 0.5]])
    placed = frame.placed(pts, frame.to_table(to_camera(part))[:, :2])
    np.testing.assert_allclose(np.subtract(placed.extent[2:], placed.extent[:2]), [TABLE_SIDE, TABLE_SIDE])
    moved = frame.to_table(placed.origin)[:2]
    np.testing.assert_allclose(moved, [-0.1, 0.0], atol=1e-9)  # the data's span, centred
    wide = np.array([[-1.0, 0], [1.0, 0]])
    grown = frame.placed(wide, np.zeros((0, 2)))
    assert grown.extent[2] - grown.extent[0] > 2.0 and any("grown" in n for n in grown.notes)


def test_degenerate_polygons():
    with pytest.raises(InputError):
        fit_table_frame([])
    with pytest.raises(InputError, match="collinear"):
        fit_table_frame([np.array([[0, 0, 1.0], [1, 0, 1.0], [2, 0, 1.0]])])


def test_real_tables(shared_data):
    from lfo.capture.ecat import find_sessions, read_session

    for p in find_sessions(shared_data / "ecat"):
        s = read_session(p)
        frame = fit_table_frame([t for _, t in s.table])
        assert frame.residual < 0.01  # hand-clicked corners lie within 1 cm of one plane
        assert 0.5 < frame.camera_position[2] < 1.2  # the Kinect stood ~0.7 m above the table top
