"""Fit the scene to a captured session: the table where it was, the camera where the Kinect stood.

The capture reader (:mod:`lfo.capture.table_frame`) fits the table plane and keeps the camera's
pose in the table frame (``TableFrame.camera_position``, ``.camera_rotation``, camera -> table,
Kinect camera space: x left, y up, z forward) and the table's extent. Since the scene's world
frame is the table frame, the fitted scene is the table sized to that extent and the Kinect body
moved to that pose; blocks are then placed at their captured poses frame by frame.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.constants import BLOCK_SIZE
from lfo.sim3d.scene import CameraPose, Scene
from lfo.utils.errors import InputError

#: Vertical field of view for replays (degrees): the Kinect colour camera's full 84.1 degree
#: width fits a 4:3 frame at this fovy, so whatever the Kinect saw is in the clip.
REPLAY_FOVY = 68.0


def camera_from_frame(frame) -> CameraPose:
    """The MuJoCo camera pose of a capture's Kinect, from its :class:`TableFrame`.

    Raises:
        InputError: the fitted camera is not above the table (the plane fit failed).
    """
    pos = np.asarray(frame.camera_position, float).reshape(3)
    rot = np.asarray(frame.camera_rotation, float).reshape(3, 3)
    if not np.all(np.isfinite(pos)) or not np.all(np.isfinite(rot)):
        raise InputError("the table frame holds non-finite values: the table could not be fitted")
    if abs(np.linalg.det(rot) - 1) > 1e-3:
        raise InputError(f"the table frame's rotation is not a rotation (det {np.linalg.det(rot):.3f})")
    if pos[2] <= 0.05:
        raise InputError(f"the fitted table puts the camera {pos[2]:.2f} m above the table top: "
                         "the table polygon cannot be fitted (expected the camera above the table)")
    forward = rot[:, 2]  # the Kinect's viewing direction in the table frame
    if forward[2] > -math.sin(math.radians(5)):
        raise InputError("the fitted camera does not look down at the table (the table polygon cannot be fitted)")
    return CameraPose.from_kinect(pos, rot)


def fit_scene(frame, block_size: float = BLOCK_SIZE, fovy: float | None = REPLAY_FOVY) -> Scene:
    """A scene whose table and camera are a captured session's.

    Args:
        frame: the session's ``TableFrame`` (extent, camera pose).
        block_size: cube side (metres).
        fovy: the colour camera's vertical field of view for the clip (None: the asset's).
    """
    extent = tuple(float(v) for v in frame.extent)
    if not (extent[2] > extent[0] and extent[3] > extent[1]):
        raise InputError(f"the fitted table extent {list(extent)} is empty: the table cannot be fitted")
    scene = Scene.build(table=extent, block_size=block_size, camera=camera_from_frame(frame))
    if fovy is not None:
        scene.model.cam_fovy[scene.model.camera("colour").id] = float(fovy)
    scene.hide_hand()
    return scene


def states_of(scene: Scene, poses: np.ndarray) -> list[np.ndarray]:
    """Full ``qpos`` per frame with the blocks at captured ``poses`` (T, 2, 3), resting on the table."""
    out = []
    for frame in np.asarray(poses, float):
        scene.set_blocks(frame)
        out.append(scene.data.qpos.copy())
    return out
