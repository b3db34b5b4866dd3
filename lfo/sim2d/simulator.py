"""The 2-D simulator: legal straight slides, refused moves, and frames as a camera would see them.

A move slides one block straight to a target pose, the yaw turning evenly along the slide (by
the shortest equivalent angle, as :func:`lfo.core.demonstration.interpolate_steps` turns it). It
is legal only if the block stays on the table and its swept corridor misses the other block at
every instant. Illegal moves are recorded with ``ok=False`` and leave the poses unchanged.
Frames are produced at the capture rate and at the speed people slid the blocks.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from lfo.core.angles import wrap_quarter
from lfo.core.constants import DEFAULT_SPEED, FPS
from lfo.core.demonstration import Demonstration, Step
from lfo.sim2d import geometry
from lfo.sim2d.table import Table


def measure_speed(demos: Sequence[Demonstration], min_speed: float = 0.02) -> float:
    """The performers' median sliding speed (m/s) in captured demonstrations.

    Per demonstration, the median frame-to-frame speed of the moving block over the frames in
    which it moves faster than ``min_speed`` (pauses and tracking jitter left out); the result
    is the median over demonstrations. Falls back to ``DEFAULT_SPEED`` when nothing moved.
    """
    per_demo = []
    for d in demos:
        if d.frames is None or len(d.frames) < 2:
            continue
        xy = np.asarray(d.frames, float)[:, d.moving, :2]
        v = np.linalg.norm(np.diff(xy, axis=0), axis=1) * d.fps
        v = v[v > min_speed]
        if len(v):
            per_demo.append(float(np.median(v)))
    return float(np.median(per_demo)) if per_demo else DEFAULT_SPEED


class Sim2D:
    """Legality checks and frame interpolation for two square blocks on a table.

    Args:
        table: the table and block size.
        speed: sliding speed in m/s (default ``DEFAULT_SPEED``; pass :func:`measure_speed`'s value).
        fps: frame rate of the produced frames (the capture rate by default).
    """

    def __init__(self, table: Table = Table(), speed: float | None = None, fps: float = FPS):
        self.table = table
        self.speed = float(speed or DEFAULT_SPEED)
        self.fps = float(fps)

    @property
    def block_size(self) -> float:
        return self.table.block_size

    def check_moves(self, poses: np.ndarray, obj: int, targets: np.ndarray) -> np.ndarray:
        """Which of the moves of block ``obj`` to ``targets`` ``(N, 3)`` are legal (``(N,)`` bool)."""
        poses = np.asarray(poses, float)
        return self._legal(poses[obj], poses[1 - obj], np.atleast_2d(np.asarray(targets, float)))

    def check_scenes(self, poses: np.ndarray, obj: int, targets: np.ndarray) -> np.ndarray:
        """:meth:`check_moves` of one move in each of many scenes: ``poses`` (N, 2, 3), ``targets`` (N, 3)."""
        poses = np.asarray(poses, float).reshape(-1, 2, 3)
        return self._legal(poses[:, obj], poses[:, 1 - obj], np.asarray(targets, float).reshape(len(poses), 3))

    def _legal(self, start: np.ndarray, other: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """On the table all the way and clear of ``other``: ``start``/``other`` one pose, or one per target."""
        if len(targets) == 0:
            return np.zeros(0, bool)
        ok = geometry.path_on_table(start, targets, self.block_size, self.table.extent)
        ok &= np.all(np.isfinite(targets), axis=1)
        idx = np.flatnonzero(ok)
        if len(idx):
            pick = (lambda a: a[idx] if a.ndim == 2 else a)
            ok[idx] = geometry.corridor_clear(pick(start), targets[idx], pick(other), self.block_size)
        return ok

    def legal(self, poses: np.ndarray, obj: int, target) -> bool:
        """Whether one move is legal."""
        return bool(self.check_moves(poses, obj, np.asarray(target, float)[None])[0])

    def apply(self, poses: np.ndarray, obj: int, target) -> tuple[np.ndarray, Step]:
        """Try one move: return the new poses and its :class:`Step` (``ok`` False = refused, poses unchanged)."""
        target = np.asarray(target, float).copy()
        ok = self.legal(poses, obj, target)
        new = np.array(poses, float)
        if ok:
            new[obj] = target
        return new, Step(int(obj), tuple(float(v) for v in target), ok)

    def n_frames(self, start: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Frames each slide takes (at least one), as :func:`interpolate_steps` counts them
        (``start`` one pose, or one per target)."""
        d = np.atleast_2d(np.asarray(targets, float))[:, :2] - np.asarray(start, float)[..., :2]
        dist = np.hypot(d[:, 0], d[:, 1])
        return np.maximum(1, np.ceil(dist / self.speed * self.fps)).astype(int)

    def move_frames(self, poses: np.ndarray, obj: int, targets: np.ndarray):
        """Frames of each candidate move, batched: ``(segs (N, T, 2, 3), lengths (N,))``.

        Frame ``k`` of a move of ``n`` frames is at fraction ``(k+1)/n`` of the slide, exactly as
        :func:`interpolate_steps` produces it. Shorter moves are padded to the longest by holding
        their final pose (the block rests at its target), so all can be scored in one batch.
        """
        targets = np.atleast_2d(np.asarray(targets, float))
        return self.scene_frames(np.broadcast_to(np.asarray(poses, float), (len(targets), 2, 3)), obj, targets)

    def scene_frames(self, poses: np.ndarray, obj: int, targets: np.ndarray):
        """:meth:`move_frames` of one move in each of many scenes ``poses`` (N, 2, 3) to ``targets`` (N, 3)."""
        poses = np.asarray(poses, float).reshape(-1, 2, 3)
        targets = np.asarray(targets, float).reshape(len(poses), 3)
        a = poses[:, obj]
        n = self.n_frames(a, targets)
        k = np.arange(1, (int(n.max()) if len(n) else 1) + 1)[None, :]
        frac = np.minimum(k / n[:, None], 1.0)  # (N, T)
        delta = targets - a
        delta[:, 2] = wrap_quarter(delta[:, 2])
        segs = np.repeat(poses[:, None], k.shape[1], axis=1)
        segs[:, :, obj, :] = a[:, None] + frac[..., None] * delta[:, None, :]
        segs[:, :, obj, 2] = np.where(k >= n[:, None], targets[:, None, 2], segs[:, :, obj, 2])
        return segs, n

    def demonstration(self, start: np.ndarray, moving: int, steps: list[Step], **kw) -> Demonstration:
        """A performed :class:`Demonstration` in this simulator (``sim="2d"``, its speed and table)."""
        return Demonstration(
            start=np.asarray(start, float), moving=int(moving), steps=list(steps), block_size=self.block_size,
            table=tuple(self.table.extent), fps=self.fps, speed=self.speed, sim="2d", **kw,
        )
