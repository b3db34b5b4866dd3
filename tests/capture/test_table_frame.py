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


def _turned(deg: float, scale: float = 1.0, shift=(0.0, 0.0)) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return (SQUARE * scale) @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) + [*shift, 0]


def _x_angle(frame) -> float:
    axis = frame.rotation[0] @ camera_rotation().T
    return math.degrees(math.atan2(axis[1], axis[0]))


def test_axes_average_every_frames_polygon_not_the_first():
    """The first polygon clicked 1.5 degrees off, four others 0.375 off the other way: the mean is 30
    (the circular mean of the quarter-turn angles is within 0.001 degrees of the arithmetic one here)."""
    polys = [to_camera(_turned(31.5))] + [to_camera(_turned(29.625)) for _ in range(4)]
    assert _x_angle(fit_table_frame(polys)) == pytest.approx(30.0, abs=1e-3)
    assert _x_angle(fit_table_frame(polys[:1])) == pytest.approx(31.5, abs=1e-6)


def test_axes_weigh_edges_by_length():
    """A partial polygon's long edges count more than its short ones (length-weighted circular mean)."""
    long_side = np.array([[-0.6, -0.05, 0], [0.6, -0.05, 0], [0.6, 0.05, 0], [-0.6, 0.05, 0]])
    c, s = math.cos(math.radians(2)), math.sin(math.radians(2))
    askew_short = long_side.copy()
    askew_short[2] = [0.6 - 0.1 * s, -0.05 + 0.1 * c, 0]  # one short edge turned by 2 degrees
    angle = _x_angle(fit_table_frame([to_camera(askew_short)]))
    assert abs(angle) < 0.2  # dominated by the 1.2 m edges, which stay at 0


@pytest.mark.parametrize("scale, full", [(1.0, True), (1.09, True), (0.91, True), (1.11, False), (0.89, False)])
def test_full_table_within_ten_percent(scale, full):
    frame = fit_table_frame([to_camera(_turned(0.0, scale))])
    assert frame.full_polygon is full
    if full:
        np.testing.assert_allclose(frame.extent, [-H * scale, -H * scale, H * scale, H * scale], atol=1e-9)
        assert frame.notes == ()
    else:
        assert frame.extent == pytest.approx((-H, -H, H, H))
        assert frame.notes == ("table polygon is partial: table square placed over the data",)


def test_residual_is_the_rms_distance_from_the_plane():
    saddle = SQUARE + np.array([[0, 0, 0.004], [0, 0, -0.004], [0, 0, 0.004], [0, 0, -0.004]])
    assert fit_table_frame([to_camera(saddle)]).residual == pytest.approx(0.004, abs=1e-9)
    assert fit_table_frame([to_camera(SQUARE)]).residual == pytest.approx(0.0, abs=1e-9)


def test_partial_polygon_origin_is_the_corners_centroid_on_the_plane():
    part = np.array([[-0.5, -0.3, 0.0], [0.3, -0.3, 0.0], [0.3, 0.2, 0.0]])
    frame = fit_table_frame([to_camera(part)])
    np.testing.assert_allclose(frame.to_table(frame.origin), 0, atol=1e-12)
    np.testing.assert_allclose(frame.to_table(to_camera(part.mean(0))), 0, atol=1e-9)


def test_vectors_rotate_without_the_translation():
    frame = fit_table_frame([to_camera(_turned(30.0, shift=(0.2, 0.1)))])
    v_table = np.array([0.3, -0.1, 0.05])
    v_camera = to_camera(v_table) - to_camera(np.zeros(3))  # a direction: the difference of two points
    turned_back = frame.vectors_to_table(v_camera)
    np.testing.assert_allclose(np.linalg.norm(turned_back), np.linalg.norm(v_table), atol=1e-12)
    np.testing.assert_allclose(turned_back, frame.to_table(v_camera) - frame.to_table(np.zeros(3)), atol=1e-12)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    np.testing.assert_allclose(turned_back, [c * 0.3 + s * -0.1, -s * 0.3 + c * -0.1, 0.05], atol=1e-9)


def test_bad_polygons_name_the_problem():
    for polys, message in [([], "table polygon: need at least 3 finite corners in some frame"),
                           ([np.zeros((2, 3))], "table polygon: need at least 3 finite corners in some frame"),
                           ([np.array([[0, 0, 1.0], [0, 0, 1.0], [1, 0, 1.0], [0, 1, 1.0]])], "table polygon: repeated corners")]:
        with pytest.raises(InputError) as err:
            fit_table_frame(polys)
        assert err.value.message == message


def test_collinear_means_relative_to_the_polygons_size():
    """A third corner 2e-7 of the polygon's size off the line through the others is on it, at 0.2 m as at
    20 m; 1e-5 off, a 0.2 m polygon spans a plane (the test is relative: singular values 2 / 1 >= 1e-6)."""
    def corners(scale, off):
        return np.array([[0, 0, 1.0], [scale, 0, 1.0], [2 * scale, off * scale, 1.0]])

    for scale in (0.1, 10.0):
        with pytest.raises(InputError, match="collinear"):
            fit_table_frame([corners(scale, 2e-7)])
    assert fit_table_frame([corners(0.1, 1e-5)]).residual == pytest.approx(0.0, abs=1e-12)
