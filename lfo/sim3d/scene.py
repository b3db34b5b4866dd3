"""The capture scene, composed with ``dm_control.mjcf`` from the files in ``assets/mjcf/``.

``scene/scene.xml`` (table, hand, Kinect, floor, lights) is the arena; each block is one copy
of ``cube/cube.xml`` attached under its own namespace (``cube_a/``, ``cube_b/``) with a free
joint, and the second copy's face textures are swapped for its own markers. The hand grips a
cube through a weld equality (``grip_a``, ``grip_b``), added here because it names bodies of
both files. Everything is edited through the MJCF object model, never as XML text.

The world frame is the table frame (origin at the table-top centre, z up), so block poses
``(x, y, theta)`` read straight off the cubes' free joints.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from lfo.sim3d import gl  # noqa: F401  (sets MUJOCO_GL before mujoco/dm_control load)

# isort: split
import mujoco  # noqa: E402
import numpy as np
from dm_control import mjcf  # noqa: E402

from lfo.core.angles import wrap_quarter  # noqa: E402
from lfo.core.constants import BLOCK_SIZE, TABLE_EXTENT  # noqa: E402
from lfo.utils.errors import InputError  # noqa: E402

#: The asset tree: ``assets/mjcf`` at the repository root.
ASSETS_DIR = Path(__file__).resolve().parents[2] / "assets" / "mjcf"
#: Namespaces of the two blocks, in block-index order.
BLOCKS: tuple[str, str] = ("cube_a", "cube_b")
#: Hand joints (and their position actuators), in control order.
HAND_JOINTS: tuple[str, ...] = ("hand_x", "hand_y", "hand_z", "hand_yaw")
_FACES = ("right", "left", "up", "down", "front", "back")
_TOP_HALF_THICKNESS = 0.015
_LEG_INSET = 0.062  # leg centre to table edge


def asset_path(*parts: str, assets_dir: str | Path | None = None) -> Path:
    """Path of an asset file, or InputError naming it if it is missing."""
    path = Path(assets_dir or ASSETS_DIR).joinpath(*parts)
    if not path.is_file():
        raise InputError(f"missing asset {'/'.join(parts)} (expected under {Path(assets_dir or ASSETS_DIR)})", path)
    return path


def load_markers(assets_dir: str | Path | None = None) -> dict:
    """The cubes' markers file (``cube/markers.json``): dictionary, glyph side, ids per block/face."""
    path = asset_path("cube", "markers.json", assets_dir=assets_dir)
    return json.loads(path.read_text(encoding="utf-8"))


@dataclass(frozen=True)
class CameraPose:
    """A MuJoCo camera pose in the table frame: position and ``xyaxes`` (right, up)."""

    pos: tuple[float, float, float]
    xyaxes: tuple[float, float, float, float, float, float]

    @classmethod
    def look_at(cls, eye, target, up=(0.0, 0.0, 1.0)) -> "CameraPose":
        """The pose of a camera at ``eye`` looking at ``target`` with ``up`` roughly up."""
        eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
        back = eye - target
        back /= np.linalg.norm(back)
        right = np.cross(up, back)
        if np.linalg.norm(right) < 1e-9:
            raise InputError("camera looks straight along its up vector; cannot orient it")
        right /= np.linalg.norm(right)
        return cls(tuple(eye), tuple(np.concatenate([right, np.cross(back, right)])))

    @classmethod
    def from_kinect(cls, position, rotation) -> "CameraPose":
        """From a Kinect camera->table pose (x left, y up, z forward: Kinect camera space).

        A MuJoCo camera has x right, y up and looks along -z, so its axes in the table frame
        are ``R @ (-1, 0, 0)`` and ``R @ (0, 1, 0)``.
        """
        rot = np.asarray(rotation, float).reshape(3, 3)
        return cls(tuple(np.asarray(position, float).reshape(3)), tuple(np.concatenate([-rot[:, 0], rot[:, 1]])))

    def rotation(self) -> np.ndarray:
        """MuJoCo camera->table rotation (columns: camera x, y, z in the table frame)."""
        x, y = np.asarray(self.xyaxes[:3], float), np.asarray(self.xyaxes[3:], float)
        x /= np.linalg.norm(x)
        y -= x * (x @ y)
        y /= np.linalg.norm(y)
        return np.stack([x, y, np.cross(x, y)], axis=1)


def build_scene(table=TABLE_EXTENT, block_size: float = BLOCK_SIZE, camera: CameraPose | None = None,
                assets_dir: str | Path | None = None) -> mjcf.RootElement:
    """Compose the full scene: arena + table sized to ``table`` + two cubes + grip welds.

    Args:
        table: ``[xmin, ymin, xmax, ymax]`` of the table top in the table frame (metres).
        block_size: cube side (metres).
        camera: pose of the Kinect (both its cameras move with it); default = the asset's.
        assets_dir: the ``assets/mjcf`` folder (default: the repository's).

    Returns:
        The MJCF root; compile it with :func:`compile_model`.

    Raises:
        InputError: an asset file is missing, or the table extent is empty.
    """
    xmin, ymin, xmax, ymax = (float(v) for v in table)
    if not (xmax > xmin and ymax > ymin):
        raise InputError(f"table extent {list(table)} is empty; expected [xmin, ymin, xmax, ymax]")
    markers = load_markers(assets_dir)
    root = mjcf.from_path(str(asset_path("scene", "scene.xml", assets_dir=assets_dir)))
    _size_table(root, xmin, ymin, xmax, ymax)
    if camera is not None:
        kinect = root.find("body", "kinect")
        kinect.pos, kinect.xyaxes = list(camera.pos), list(camera.xyaxes)
    palm = root.find("body", "palm")
    half = block_size / 2
    for b, name in enumerate(BLOCKS):
        cube = mjcf.from_path(str(asset_path("cube", "cube.xml", assets_dir=assets_dir)))
        cube.model = name
        cube.find("joint", "free").remove()  # a free joint must sit on the attachment frame
        body = cube.find("body", "cube")
        body.pos = None
        for geom in body.geom:
            geom.size = [half, half, half]
        tex = cube.asset.texture[0]
        ids = markers["blocks"][b]["faces"]
        for face in _FACES:
            setattr(tex, f"file{face}", str(asset_path("cube", "assets", f"marker_{ids[face]}.png", assets_dir=assets_dir)))
        frame = root.attach(cube)
        frame.add("freejoint", name="free")
        frame.pos = [0.3 * (2 * b - 1), 0.0, half]
        root.equality.add("weld", name=f"grip_{name[-1]}", body1=palm, body2=body, active="false", solref=[0.008, 1])
    return root


def _size_table(root: mjcf.RootElement, xmin: float, ymin: float, xmax: float, ymax: float) -> None:
    """Resize the table top to the extent and move the legs under its corners."""
    cx, cy, hx, hy = (xmin + xmax) / 2, (ymin + ymax) / 2, (xmax - xmin) / 2, (ymax - ymin) / 2
    for name in ("top", "top_visual"):
        geom = root.find("geom", name)
        geom.size = [hx, hy, _TOP_HALF_THICKNESS]
        geom.pos = [cx, cy, -_TOP_HALF_THICKNESS]
    for i, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1)), start=1):
        leg = root.find("geom", f"leg_{i}")
        leg.pos = [cx + sx * max(hx - _LEG_INSET, 0.0), cy + sy * max(hy - _LEG_INSET, 0.0), leg.pos[2]]


def compile_model(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile an MJCF root with its assets into a MuJoCo model."""
    return mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())


def yaw_of(xmat: np.ndarray) -> float:
    """Yaw (mod pi/2, in [-pi/4, pi/4)) of a cube from its 3x3 rotation matrix.

    Takes the body axis nearest to vertical as the cube's up axis and measures the next axis's
    heading on the table plane, so a cube tipped onto another face still reads correctly.
    """
    rot = np.asarray(xmat, float).reshape(3, 3)
    up = int(np.argmax(np.abs(rot[2])))
    side = rot[:, (up + 1) % 3]
    return float(wrap_quarter(math.atan2(side[1], side[0])))


def yaw_quat(theta: float) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation by ``theta`` about z."""
    return np.array([math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)])


class Scene:
    """A compiled scene with name-based access to the blocks, the hand and the grips.

    Args:
        model: a model compiled from :func:`build_scene`.
        block_size: the cubes' side (for resting heights).
    """

    def __init__(self, model: mujoco.MjModel, block_size: float = BLOCK_SIZE, table=TABLE_EXTENT):
        self.model = model
        self.data = mujoco.MjData(model)
        self.block_size = float(block_size)
        self.table = tuple(float(v) for v in table)
        self._free = [model.joint(f"{b}/free/").id for b in BLOCKS]
        self._bodies = [model.body(f"{b}/").id for b in BLOCKS]
        self._grips = [model.equality(f"grip_{b[-1]}").id for b in BLOCKS]
        self._actuators = [model.actuator(j).id for j in HAND_JOINTS]
        self._hand_joints = [model.joint(j).id for j in HAND_JOINTS]
        self.palm = model.body("palm").id
        #: Table-frame position of the hand's joint zero (the hand body's home).
        self.hand_home = np.array(model.body("hand").pos, float)
        self._act_lo, self._act_hi = model.actuator_ctrlrange[self._actuators].T.copy()
        self.home()

    @classmethod
    def build(cls, table=TABLE_EXTENT, block_size: float = BLOCK_SIZE, camera: CameraPose | None = None,
              assets_dir: str | Path | None = None) -> "Scene":
        """Compose, compile and wrap the scene in one call."""
        return cls(compile_model(build_scene(table, block_size, camera, assets_dir)), block_size, table)

    # -- blocks ------------------------------------------------------------------------------
    def set_blocks(self, poses) -> None:
        """Place both blocks at rest at ``poses`` (2, 3) and run forward kinematics."""
        poses = np.asarray(poses, float).reshape(2, 3)
        for b in range(2):
            adr = self.model.jnt_qposadr[self._free[b]]
            dof = self.model.jnt_dofadr[self._free[b]]
            x, y, theta = poses[b]
            self.data.qpos[adr:adr + 7] = [x, y, self.block_size / 2, *yaw_quat(theta)]
            self.data.qvel[dof:dof + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def block_poses(self) -> np.ndarray:
        """Both blocks' table-plane poses ``(2, 3)`` (x, y, theta mod pi/2)."""
        out = np.zeros((2, 3))
        for b, body in enumerate(self._bodies):
            out[b, :2] = self.data.xpos[body][:2]
            out[b, 2] = yaw_of(self.data.xmat[body])
        return out

    def block_height(self, b: int) -> float:
        """Height of block ``b``'s centre above the table top."""
        return float(self.data.xpos[self._bodies[b]][2])

    def block_xmat(self, b: int) -> np.ndarray:
        """Block ``b``'s rotation matrix (body->table)."""
        return self.data.xmat[self._bodies[b]].reshape(3, 3).copy()

    def block_pos(self, b: int) -> np.ndarray:
        """Block ``b``'s centre in the table frame."""
        return self.data.xpos[self._bodies[b]].copy()

    def reset(self, poses=None) -> None:
        """Fresh data (time 0, no warnings), hand at home, blocks at ``poses`` if given."""
        mujoco.mj_resetData(self.model, self.data)
        self.home()
        if poses is not None:
            self.set_blocks(poses)

    # -- hand --------------------------------------------------------------------------------
    def home(self) -> None:
        """Hand at its home pose, at rest, no grip; blocks untouched."""
        for j, act in zip(self._hand_joints, self._actuators):
            self.data.qpos[self.model.jnt_qposadr[j]] = 0.0
            self.data.qvel[self.model.jnt_dofadr[j]] = 0.0
            self.data.ctrl[act] = 0.0
        for g in self._grips:
            self.data.eq_active[g] = 0
        mujoco.mj_forward(self.model, self.data)

    def hide_hand(self) -> None:
        """Make the hand invisible (for replays of captures, whose hands were not tracked)."""
        bodies = {self.model.body("hand").id, self.palm}
        for g in range(self.model.ngeom):
            if self.model.geom_bodyid[g] in bodies:
                self.model.geom_matid[g] = -1
                self.model.geom_rgba[g, 3] = 0.0

    def hand_pose(self) -> np.ndarray:
        """The palm's table-frame pose ``(x, y, z, yaw)`` (yaw unwrapped, the joint's value)."""
        q = [self.data.qpos[self.model.jnt_qposadr[j]] for j in self._hand_joints]
        return np.array([q[0] + self.hand_home[0], q[1] + self.hand_home[1], q[2] + self.hand_home[2], q[3]])

    def set_hand_target(self, x: float, y: float, z: float, yaw: float) -> None:
        """Command the hand's position actuators to a table-frame palm pose."""
        target = np.array([x - self.hand_home[0], y - self.hand_home[1], z - self.hand_home[2], yaw])
        self.data.ctrl[self._actuators] = np.clip(target, self._act_lo, self._act_hi)

    def grip(self, b: int) -> None:
        """Close the hand on block ``b``: weld it to the palm at their current relative pose."""
        g = self._grips[b]
        p1, p2 = self.data.xpos[self.palm], self.data.xpos[self._bodies[b]]
        r1 = self.data.xmat[self.palm].reshape(3, 3)
        q1_inv = np.zeros(4)
        mujoco.mju_negQuat(q1_inv, self.data.xquat[self.palm])
        rel_q = np.zeros(4)
        mujoco.mju_mulQuat(rel_q, q1_inv, self.data.xquat[self._bodies[b]])
        self.model.eq_data[g, 0:3] = 0.0  # anchor at body2's origin
        self.model.eq_data[g, 3:6] = r1.T @ (p2 - p1)
        self.model.eq_data[g, 6:10] = rel_q
        self.data.eq_active[g] = 1

    def release(self) -> None:
        """Open the hand: no block is welded to it."""
        for g in self._grips:
            self.data.eq_active[g] = 0

    def gripped(self) -> int | None:
        """Index of the gripped block, or None."""
        for b, g in enumerate(self._grips):
            if self.data.eq_active[g]:
                return b
        return None

    def step(self, n: int = 1) -> None:
        """Advance the physics ``n`` steps."""
        mujoco.mj_step(self.model, self.data, nstep=int(n))

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count), empty when there were none."""
        out = {}
        for i in range(len(self.data.warning)):
            n = int(self.data.warning[i].number)
            if n:
                out[mujoco.mjtWarning(i).name] = n
        return out
