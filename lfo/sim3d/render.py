"""Offscreen rendering of the scene: colour and depth frames, captions, a top-down inset, clips.

Frames come from ``mujoco.Renderer`` (EGL on a GPU, OSMesa on a CPU; see :mod:`lfo.sim3d.gl`).
With OSMesa, shadows (and the reflection pass) are off by default: shadows cost about three times
the frame time in software.
Clips are rendered from recorded states (``qpos`` per frame) one frame at a time, streaming into
:func:`lfo.utils.video.write_mp4`, so a long clip never sits in memory and a failure leaves no
partial file.
"""

from __future__ import annotations

import math
import os
from typing import Iterable, Iterator, Sequence

from lfo.sim3d import gl  # noqa: F401  (sets MUJOCO_GL before mujoco loads)

# isort: split
import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np

from lfo.core.constants import FPS  # noqa: E402
from lfo.sim3d.scene import Scene  # noqa: E402
from lfo.utils.video import write_mp4  # noqa: E402

WIDTH, HEIGHT = 640, 480
#: Block colours in clips and insets (RGB), the cubes' edge bands (see markers.json).
BLOCK_RGB = ((255, 170, 60), (70, 150, 255))


class Renderer:
    """An offscreen renderer bound to a scene.

    Args:
        scene: the scene to draw (its current ``data``).
        width, height: image size in pixels.
        shadows: draw shadows (default: only with EGL).
    """

    def __init__(self, scene: Scene, width: int = WIDTH, height: int = HEIGHT, shadows: bool | None = None):
        self.scene = scene
        self.width, self.height = int(width), int(height)
        self.shadows = (os.environ.get("MUJOCO_GL") == "egl") if shadows is None else bool(shadows)
        self._r = mujoco.Renderer(scene.model, self.height, self.width)
        # A new context's first picture differs from every later one of the same state (by up to 5
        # levels over half the pixels, OSMesa and EGL alike): drawn once here and dropped, the
        # first clip of a batch is what it would be anywhere in the batch, on any Ray worker.
        self.rgb()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Free the GL context (call it; garbage collection at exit is unreliable with OSMesa)."""
        if self._r is not None:
            self._r.close()
            self._r = None

    def _update(self, camera: str) -> None:
        self._r.update_scene(self.scene.data, camera=camera)
        self._r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        self._r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.shadows  # no mirror-like materials here

    def rgb(self, camera: str = "colour") -> np.ndarray:
        """Colour image (H, W, 3) uint8 from the named camera."""
        self._update(camera)
        return self._r.render().copy()

    def depth(self, camera: str = "colour") -> np.ndarray:
        """Depth image (H, W) float32: distance along the optical axis, metres."""
        self._r.enable_depth_rendering()
        try:
            self._update(camera)
            return self._r.render().astype(np.float32)
        finally:
            self._r.disable_depth_rendering()

    def intrinsics(self, camera: str = "colour") -> tuple[float, float, float, float]:
        """Pinhole intrinsics ``(fx, fy, cx, cy)`` in pixels of this renderer's images."""
        fovy = float(self.scene.model.camera(camera).fovy[0])
        fy = (self.height / 2) / math.tan(math.radians(fovy) / 2)
        return fy, fy, self.width / 2, self.height / 2

    def camera_pose(self, camera: str = "colour") -> tuple[np.ndarray, np.ndarray]:
        """The camera's position and MuJoCo rotation (camera->table; it looks along -z)."""
        cam = self.scene.model.camera(camera).id
        return self.scene.data.cam_xpos[cam].copy(), self.scene.data.cam_xmat[cam].reshape(3, 3).copy()

    def project(self, points, camera: str = "colour") -> np.ndarray:
        """Pixel coordinates ``(N, 2)`` (u right, v down) of table-frame points ``(N, 3)``.

        Points behind the camera get NaN.
        """
        pts = np.asarray(points, float).reshape(-1, 3)
        pos, rot = self.camera_pose(camera)
        cam = (pts - pos) @ rot  # into the camera frame (x right, y up, -z forward)
        fx, fy, cx, cy = self.intrinsics(camera)
        z = -cam[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack([cx + fx * cam[:, 0] / z, cy - fy * cam[:, 1] / z], axis=1)
        uv[z <= 0] = np.nan
        return uv


def caption(img: np.ndarray, text: str | None) -> np.ndarray:
    """The frame with ``text`` on a dark band along its bottom edge (drawn with cv2.putText)."""
    if not text:
        return img
    out = np.ascontiguousarray(img).copy()
    h, w = out.shape[:2]
    band = max(28, h // 14)
    out[h - band:] = (out[h - band:].astype(np.uint16) * 2 // 7).astype(np.uint8)
    scale = band / 42
    (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 2)
    org = (max(4, (w - tw) // 2), h - (band - th) // 2)
    cv2.putText(out, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 2, cv2.LINE_AA)
    return out


def topdown(poses, table, block_size: float, moving: int | None = None, size: int = 160,
            trail: np.ndarray | None = None) -> np.ndarray:
    """A schematic top-down view (size x size RGB) of the table and both blocks.

    Args:
        poses: (2, 3) block poses in the table frame.
        table: ``[xmin, ymin, xmax, ymax]``.
        block_size: cube side (metres).
        moving: index of the moving block (drawn with a white outline), or None.
        trail: optional (T, 2) past positions of the moving block, drawn as a line.
    """
    xmin, ymin, xmax, ymax = (float(v) for v in table)
    pad = 0.08 * max(xmax - xmin, ymax - ymin)
    span = max(xmax - xmin, ymax - ymin) + 2 * pad
    s = size / span
    cx0, cy0 = (xmin + xmax) / 2, (ymin + ymax) / 2

    def px(xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        return np.stack([(xy[:, 0] - cx0) * s + size / 2, size / 2 - (xy[:, 1] - cy0) * s], axis=1)

    img = np.full((size, size, 3), 60, np.uint8)
    corners = px([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]])
    cv2.fillPoly(img, [np.round(corners * 16).astype(np.int32)], (184, 154, 115), cv2.LINE_AA, shift=4)
    if trail is not None and len(trail) > 1:
        cv2.polylines(img, [np.round(px(trail) * 16).astype(np.int32)], False, (255, 255, 255), 1, cv2.LINE_AA, shift=4)
    half = block_size / 2
    local = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    for b, (x, y, th) in enumerate(np.asarray(poses, float).reshape(2, 3)):
        c, sn = math.cos(th), math.sin(th)
        pts = px(local @ np.array([[c, sn], [-sn, c]]) + [x, y])
        poly = np.round(pts * 16).astype(np.int32)
        cv2.fillPoly(img, [poly], BLOCK_RGB[b], cv2.LINE_AA, shift=4)
        if moving == b:
            cv2.polylines(img, [poly], True, (255, 255, 255), 1, cv2.LINE_AA, shift=4)
    return img


def with_inset(img: np.ndarray, inset: np.ndarray, margin: int = 8) -> np.ndarray:
    """``img`` with ``inset`` pasted in its top-right corner, framed."""
    out = img.copy()
    h, w = inset.shape[:2]
    y0, x0 = margin, out.shape[1] - w - margin
    out[y0:y0 + h, x0:x0 + w] = inset
    cv2.rectangle(out, (x0 - 1, y0 - 1), (x0 + w, y0 + h), (255, 255, 255), 1)
    return out


def side_by_side(img: np.ndarray, panel: np.ndarray) -> np.ndarray:
    """``img`` with a square ``panel`` (resized to its height) to its right."""
    h = img.shape[0]
    panel = cv2.resize(panel, (h, h), interpolation=cv2.INTER_AREA)
    return np.concatenate([img, panel], axis=1)


def render_states(renderer: Renderer, states: Sequence[np.ndarray], text: str | None = None,
                  inset: bool = False, moving: int | None = None, beside: bool = False,
                  camera: str = "colour") -> Iterator[np.ndarray]:
    """Frames of recorded states (full ``qpos`` vectors), drawn kinematically, one at a time.

    Args:
        renderer: the renderer (its scene's data is overwritten).
        states: one ``qpos`` per frame.
        text: caption for every frame.
        inset: paste a top-down view in the top-right corner.
        moving: the moving block (outlined in the top-down view).
        beside: put a full-height top-down view beside the camera view instead.
        camera: which camera to draw from.
    """
    sc = renderer.scene
    trail = []
    for qpos in states:
        sc.data.qpos[:] = qpos
        mujoco.mj_kinematics(sc.model, sc.data)
        mujoco.mj_camlight(sc.model, sc.data)
        poses = sc.block_poses()
        img = renderer.rgb(camera)
        if inset or beside:
            if moving is not None:
                trail.append(poses[moving, :2])
            view = topdown(poses, sc.table, sc.block_size, moving, size=renderer.height if beside else max(32, renderer.height // 3),
                           trail=np.asarray(trail) if trail else None)
            img = side_by_side(img, view) if beside else with_inset(img, view)
        yield caption(img, text)


def write_clip(path, frames: Iterable[np.ndarray], fps: float = FPS) -> int:
    """Encode frames as an H.264 MP4 at ``fps``, atomically; return the frame count."""
    return write_mp4(path, frames, fps=fps)


__all__ = ["Renderer", "caption", "topdown", "with_inset", "side_by_side", "render_states", "write_clip"]
