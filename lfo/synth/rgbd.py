"""Synthetic RGB-D captures: render the scripted performer, detect the markers, lift them to 3-D.

The capture path on images rather than numbers. For each frame of a scripted session
(:mod:`lfo.synth.performer`, true table-frame poses), the scene is posed kinematically — the
cubes at their poses (a cube the performer lifted off the table is out of view), the hand on
the cube it holds (so it hides the top marker and part of the sides, as a real hand does) — and
the Kinect's colour camera renders a colour image and a registered depth image. Then, as a
capture tool would:

1. detect ArUco markers in the colour image with ``cv2.aruco`` (sub-pixel corners);
2. take the depth pixels inside each marker, add sensor noise (growing with depth squared,
   quantised to millimetres like the Kinect's), back-project them with the intrinsics and fit
   the face's plane to them; intersect each corner's viewing ray with that plane;
3. express the corners in Kinect camera space (x left, y up, z forward), ordered so that
   ``(c1 - c0) x (c2 - c1)`` is the face's outward normal, as in the real files;
4. write an ECAT ``files.param`` (:mod:`lfo.synth.ecat_writer`) with every detected face under
   its block, the session's table polygon and annotations.

Marker ids name the block and face (``assets/mjcf/cube/markers.json``); each face is written with
the real cube's glyph code for that face (top/bottom -> the top glyph, +-x -> the +x glyph,
+-y -> the +y glyph, from :mod:`lfo.synth.kinect`), so :mod:`lfo.capture` verifies and reads
the rendered sessions exactly as it reads real ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lfo.sim3d import gl  # noqa: F401  (sets MUJOCO_GL before mujoco loads)

# isort: split
import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np

from lfo.core.constants import BLOCK_SIZE  # noqa: E402
from lfo.sim3d.physics import GRIP_CLEARANCE  # noqa: E402
from lfo.sim3d.render import Renderer  # noqa: E402
from lfo.sim3d.scene import CameraPose, Scene, load_markers  # noqa: E402
from lfo.synth.kinect import NoiseModel  # noqa: E402
from lfo.utils.errors import InputError  # noqa: E402

#: Face of the cube texture -> face of the real cube whose glyph code it is written with.
FACE_TO_GLYPH = {"front": "top", "back": "top", "right": "+x", "left": "+x", "up": "+y", "down": "+y"}
#: Where a lifted cube goes while the performer holds it off the table (out of every view).
OUT_OF_VIEW = np.array([0.0, 0.0, -10.0])


@dataclass
class DepthNoise:
    """Kinect-like depth noise: sigma = a + b z^2 (metres), quantised to ``step`` (the Kinect
    measures millimetres); a and b default to the geometric recorder's :class:`NoiseModel`."""

    a: float = NoiseModel.depth_sigma0
    b: float = NoiseModel.depth_sigma2
    step: float = 0.001

    def apply(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noisy, quantised copy of ``depth`` (any shape, metres)."""
        depth = np.asarray(depth, float)
        noisy = depth + rng.normal(0.0, 1.0, depth.shape) * (self.a + self.b * depth**2)
        return np.round(noisy / self.step) * self.step


@dataclass
class Detection:
    """One marker seen in one frame: its id and 4 corners in Kinect camera space (metres)."""

    marker: int
    corners: np.ndarray  # (4, 3), -inf where the face had no usable depth


class MarkerCamera:
    """Renders RGB-D frames of a scene and detects/lifts its markers.

    Args:
        scene: the scene (its Kinect at the capture's camera pose).
        width, height: image size.
        noise: depth noise model (None: exact depth).
    """

    def __init__(self, scene: Scene, width: int = 640, height: int = 480, noise: DepthNoise | None = DepthNoise()):
        self.scene = scene
        self.renderer = Renderer(scene, width, height)
        self.noise = noise
        meta = load_markers()
        self.dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, meta["dictionary"]))
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        # Two threshold scales instead of three: rendered images have clean contrast.
        params.adaptiveThreshWinSizeMin, params.adaptiveThreshWinSizeMax = 7, 17
        self.detector = cv2.aruco.ArucoDetector(self.dictionary, params)
        self.fx, self.fy, self.cx, self.cy = self.renderer.intrinsics()

    def close(self) -> None:
        self.renderer.close()

    def frame(self) -> tuple[np.ndarray, np.ndarray]:
        """Colour (H, W, 3) and exact depth (H, W) of the scene's current state."""
        return self.renderer.rgb(), self.renderer.depth()

    def capture(self, rng: np.random.Generator) -> list[Detection]:
        """Render the current state and return its detected markers (depth rendered only if any)."""
        quads = self.find(self.renderer.rgb())
        if not quads:
            return []
        depth = self.renderer.depth()
        return [Detection(m, self._lift(q, depth, rng)) for m, q in quads]

    def find(self, rgb: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """ArUco markers in a colour image: (id, (4, 2) sub-pixel corners in OpenCV pixels)."""
        corners, ids, _ = self.detector.detectMarkers(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
        if ids is None:
            return []
        return [(int(m), q.reshape(4, 2)) for q, m in zip(corners, ids.ravel().tolist())]

    def detect(self, rgb: np.ndarray, depth: np.ndarray, rng: np.random.Generator | None = None) -> list[Detection]:
        """Markers in a colour image, their corners lifted to Kinect camera space with ``depth``."""
        return [Detection(m, self._lift(q, depth, rng)) for m, q in self.find(rgb)]

    def _rays(self, uv: np.ndarray) -> np.ndarray:
        """Viewing rays (N, 3) in MuJoCo camera coordinates (x right, y up, -z forward), z = -1.

        OpenCV puts pixel centres at integers, OpenGL at half-integers: hence the + 0.5.
        """
        u, v = uv[:, 0] + 0.5, uv[:, 1] + 0.5
        return np.stack([(u - self.cx) / self.fx, -(v - self.cy) / self.fy, -np.ones_like(u)], axis=1)

    def _lift(self, quad: np.ndarray, depth: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """4 image corners -> 3-D corners in Kinect space via a plane fitted to the face's depth.

        The depth noise is drawn only for the pixels used (the same model as a whole noisy image).
        """
        h, w = depth.shape
        centre = quad.mean(axis=0)
        inner = centre + 0.8 * (quad - centre)  # stay inside the face, away from its edges
        x0, y0 = np.maximum(np.floor(inner.min(axis=0)).astype(int), 0)
        x1, y1 = np.minimum(np.ceil(inner.max(axis=0)).astype(int) + 1, [w, h])
        if x1 <= x0 or y1 <= y0:
            return np.full((4, 3), -np.inf)
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)  # the marker's bounding box only
        cv2.fillConvexPoly(mask, np.round(inner - [x0, y0]).astype(np.int32), 1)
        vs, us = np.nonzero(mask)
        vs, us = vs + y0, us + x0
        d = depth[vs, us].astype(float)
        if self.noise is not None and rng is not None:
            d = self.noise.apply(d, rng)
        ok = np.isfinite(d) & (d > 0.3)
        if ok.sum() < 12:
            return np.full((4, 3), -np.inf)
        pts = self._rays(np.stack([us[ok], vs[ok]], axis=1).astype(float)) * d[ok, None]
        mean = pts.mean(axis=0)
        normal = np.linalg.svd(pts - mean, full_matrices=False)[2][2]
        rays = self._rays(quad.astype(float))
        denom = rays @ normal
        if np.any(np.abs(denom) < 1e-6):
            return np.full((4, 3), -np.inf)
        corners = rays * ((mean @ normal) / denom)[:, None]  # MuJoCo camera frame
        kinect = np.stack([-corners[:, 0], corners[:, 1], -corners[:, 2]], axis=1)
        # Outward normal: (c1 - c0) x (c2 - c1) must point towards the camera (the origin).
        n = np.cross(kinect[1] - kinect[0], kinect[2] - kinect[1])
        if n @ (-kinect.mean(axis=0)) < 0:
            kinect = kinect[[0, 3, 2, 1]]
        return kinect


def pose_scene(scene: Scene, poses: np.ndarray, hand_on: np.ndarray | None = None,
               lifted: np.ndarray | None = None) -> None:
    """Set the scene kinematically: blocks at ``poses`` (2, 3), the hand on the held block."""
    scene.set_blocks(poses)
    model, data = scene.model, scene.data
    for b in range(2):
        if lifted is not None and lifted[b]:
            adr = model.jnt_qposadr[model.joint(f"{('cube_a', 'cube_b')[b]}/free/").id]
            data.qpos[adr:adr + 3] = OUT_OF_VIEW + [0.5 * b, 0.0, 0.0]
    hand = np.zeros(4)
    held = [b for b in range(2) if hand_on is not None and hand_on[b] and not (lifted is not None and lifted[b])]
    if held:
        x, y, theta = poses[held[0]]
        hand = [x - scene.hand_home[0], y - scene.hand_home[1],
                scene.block_size + GRIP_CLEARANCE - scene.hand_home[2], theta]
    for name, value in zip(("hand_x", "hand_y", "hand_z", "hand_yaw"), hand):
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)


def marker_faces() -> dict[int, tuple[int, str]]:
    """Marker id -> (block index, texture face name), from ``markers.json``."""
    meta = load_markers()
    return {int(i): (b, face) for b, block in enumerate(meta["blocks"]) for face, i in block["faces"].items()}


def glyph_codes(names, markers: dict | None = None) -> list[dict[str, np.ndarray]]:
    """Per block, texture face -> the real cube's 25-bit glyph code for that face."""
    from lfo.synth.kinect import face_glyphs
    from lfo.synth.kinect import load_markers as load_glyphs

    markers = markers or load_glyphs()
    out = []
    for name in names:
        if name not in markers:
            raise InputError(f"block {name!r} has no glyphs in markers.json (known: {', '.join(markers)})")
        faces = face_glyphs(name, markers)
        out.append({face: np.frombuffer(markers[name][faces[g]].encode("ascii"), np.uint8) - ord("0")
                    for face, g in FACE_TO_GLYPH.items()})
    return out


def render_session(session, folder, rng: np.random.Generator, width: int = 640, height: int = 480,
                   noise: DepthNoise | None = DepthNoise(), progress=None) -> Path:
    """Render a scripted session as RGB-D frames, detect its markers and write ``files.param``.

    Args:
        session: a :class:`lfo.synth.sessions.SyntheticSession` (script, camera, table, annotations).
        folder: the session folder to write ``files.param`` into.
        rng: random generator for the depth noise.
        width, height: rendered image size.
        noise: depth noise (None: exact).
        progress: optional wrapper of the frame iterator (e.g. ``tqdm``).

    Returns:
        The ``files.param`` path.
    """
    from lfo.synth.ecat_writer import BlockRecord, SessionRecord, write_session

    script = session.script
    camera = CameraPose.from_kinect(session.camera.position, session.camera.rotation)
    h = getattr(session, "table_side", 1.524) / 2
    scene = Scene.build(table=(-h, -h, h, h), block_size=getattr(session, "block_size", BLOCK_SIZE), camera=camera)
    faces = marker_faces()
    codes = glyph_codes(session.names)
    rows: list[list[tuple[int, np.ndarray, np.ndarray]]] = [[], []]
    cam = MarkerCamera(scene, width, height, noise)
    try:
        frames = range(len(script.poses))
        for t in (progress(frames) if progress else frames):
            pose_scene(scene, script.poses[t], script.hand[t], script.lifted[t])
            for det in cam.capture(rng):
                if det.marker not in faces:
                    continue
                b, face = faces[det.marker]
                rows[b].append((t, det.corners, codes[b][face]))
    finally:
        cam.close()
    blocks = []
    for b, name in enumerate(session.names):
        r = rows[b]
        blocks.append(BlockRecord(
            name, np.array([f for f, _, _ in r], int),
            np.array([c for _, c, _ in r], float).reshape(-1, 4, 3),
            np.array([k for _, _, k in r], np.uint8).reshape(-1, 25)))
    record = SessionRecord(session.key.split("/")[-1], len(script.poses), blocks, session.table, session.annotations)
    return write_session(Path(folder) / "files.param", record, session.inf_token)
