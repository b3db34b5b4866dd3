"""Vectorised geometry of oriented squares: corners, overlap, gaps and swept corridors.

Everything works on batches so that an agent can check thousands of candidate moves in one
call. Overlap uses the separating-axis theorem (exact for two squares, unlike the original's
crossing-chords test that missed containment). A slide that also turns is checked as a
conservative union of short pieces: each piece's swept area lies inside the convex hull of the
square at both ends of the piece, grown by the sagitta of the corners' arcs, and that hull is
tested against the static square on a fixed set of candidate axes. A piece is reported clear
only if one axis separates, so the check never lets an overlapping move through; it may refuse
a move that grazes a corner by less than a millimetre.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.angles import wrap_quarter

#: Unit-square corner offsets (counter-clockwise), times the side gives the corners.
_UNIT = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]])

#: Pieces a turning slide is cut into: the yaw turns by at most pi/4, so pi/16 per piece.
SWEEP_PIECES = 4

#: Penetration (metres) below which two squares count as touching, not overlapping.
TOUCH_TOL = 1e-7


def corners(poses: np.ndarray, size: float) -> np.ndarray:
    """Corners ``(..., 4, 2)`` of squares of side ``size`` at ``poses`` ``(..., 3)``."""
    poses = np.asarray(poses, dtype=float)
    c, s = np.cos(poses[..., 2])[..., None], np.sin(poses[..., 2])[..., None]
    ux, uy = _UNIT[:, 0] * size, _UNIT[:, 1] * size
    x = poses[..., 0, None] + c * ux - s * uy
    y = poses[..., 1, None] + s * ux + c * uy
    return np.stack([x, y], -1)


def _axes(theta: np.ndarray) -> np.ndarray:
    """The two edge normals ``(..., 2, 2)`` of a square with yaw ``theta``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)


def _separated(pts_a: np.ndarray, pts_b: np.ndarray, axes: np.ndarray, margin) -> np.ndarray:
    """True where some axis separates point sets A and B by more than ``margin``.

    pts_a (..., P, 2), pts_b (..., Q, 2), axes (..., K, 2), margin broadcastable to (...).
    """
    at = np.swapaxes(axes, -1, -2)
    pa = np.matmul(pts_a, at)  # (..., P, K)
    pb = np.matmul(pts_b, at)
    gap = np.maximum(pb.min(-2) - pa.max(-2), pa.min(-2) - pb.max(-2))  # (..., K)
    return (gap > np.asarray(margin)[..., None]).any(-1)


def overlap(a: np.ndarray, b: np.ndarray, size: float, tol: float = TOUCH_TOL) -> np.ndarray:
    """Whether squares at poses ``a`` and ``b`` (broadcastable ``(..., 3)``) overlap (SAT, exact)."""
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    axes = np.concatenate([_axes(a[..., 2]), _axes(b[..., 2])], -2)
    return ~_separated(corners(a, size), corners(b, size), axes, -tol)


def _point_segment(p: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    d = s1 - s0
    t = np.clip(((p - s0) * d).sum(-1) / np.maximum((d * d).sum(-1), 1e-18), 0.0, 1.0)
    return np.linalg.norm(p - (s0 + t[..., None] * d), axis=-1)


def gap(a: np.ndarray, b: np.ndarray, size: float, far: float | None = None) -> np.ndarray:
    """Distance between the footprints of squares ``a`` and ``b`` (0 where they touch or overlap).

    With ``far`` (metres), pairs whose centres are further apart than ``far`` get the cheap
    lower bound ``centre distance - size * sqrt(2)`` instead of the exact distance.
    """
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    shape = a.shape[:-1]
    a, b = a.reshape(-1, 3), b.reshape(-1, 3)
    d = np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])
    out = d - size * math.sqrt(2)
    idx = np.flatnonzero(d <= far) if far is not None else np.arange(len(d))
    if len(idx):
        aa, bb = a[idx], b[idx]
        ca, cb = corners(aa, size), corners(bb, size)
        best = np.full(len(idx), np.inf)
        for p, q in ((ca, cb), (cb, ca)):
            q1 = np.roll(q, -1, axis=-2)
            dist = _point_segment(p[:, :, None, :], q[:, None, :, :], q1[:, None, :, :])  # (n, 4, 4)
            best = np.minimum(best, dist.min(axis=(-1, -2)))
        axes = np.concatenate([_axes(aa[:, 2]), _axes(bb[:, 2])], -2)
        touching = ~_separated(ca, cb, axes, -TOUCH_TOL)
        out[idx] = np.where(touching, 0.0, best)
    return np.maximum(out, 0.0).reshape(shape)


def support(direction_angle: np.ndarray, theta: np.ndarray, size: float) -> np.ndarray:
    """Half-extent of a square with yaw ``theta`` along the unit direction at ``direction_angle``."""
    d = np.asarray(direction_angle) - np.asarray(theta)
    return 0.5 * size * (np.abs(np.cos(d)) + np.abs(np.sin(d)))


def sweep_poses(start: np.ndarray, targets: np.ndarray, pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Poses ``(N, pieces + 1, 3)`` along each straight slide, yaw turned as the interpolation turns it."""
    start = np.asarray(start, float)
    targets = np.atleast_2d(np.asarray(targets, float))
    t = np.linspace(0.0, 1.0, pieces + 1)[None, :, None]
    delta = targets - start
    delta[:, 2] = wrap_quarter(delta[:, 2])
    return start + t * delta[:, None, :]


def corridor_clear(start: np.ndarray, targets: np.ndarray, obstacle: np.ndarray, size: float,
                   pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Whether the square sliding from ``start`` to each of ``targets`` ``(N, 3)`` misses ``obstacle``.

    Conservative: True guarantees no overlap at any instant of the slide. Slides whose centre
    path stays further from the obstacle's centre than the two circumradii are clear at once;
    only the rest go through the separating-axis test.
    """
    start = np.asarray(start, float)
    targets = np.atleast_2d(np.asarray(targets, float))
    obstacle = np.asarray(obstacle, float)
    clear = np.ones(len(targets), bool)
    seg_dist = _point_segment(obstacle[None, :2], start[None, :2], targets[:, :2])
    near = np.flatnonzero(seg_dist <= size * math.sqrt(2))
    if len(near):
        clear[near] = _sweep_sat(start, targets[near], obstacle, size, pieces)
    return clear


def _sweep_sat(start, targets, obstacle, size, pieces):
    path = sweep_poses(start, targets, pieces)  # (N, K+1, 3)
    n = path.shape[0]
    c = corners(path, size)  # (N, K+1, 4, 2)
    hull = np.concatenate([c[:, :-1], c[:, 1:]], axis=-2)  # (N, K, 8, 2): both ends of each piece
    dtheta = np.abs(wrap_quarter(path[:, 1, 2] - path[:, 0, 2]))  # per-piece turn
    sagitta = (size / math.sqrt(2)) * (1.0 - np.cos(dtheta / 2))  # corners' arc leaves the chord by this
    motion = path[:, 1:, :2] - path[:, :-1, :2]
    norm = np.linalg.norm(motion, axis=-1, keepdims=True)
    along = np.where(norm > 1e-12, motion / np.maximum(norm, 1e-12), np.array([1.0, 0.0]))
    perp = np.stack([-along[..., 1], along[..., 0]], -1)
    axes = np.concatenate([
        np.broadcast_to(_axes(obstacle[2]), (n, pieces, 2, 2)),
        _axes(path[:, :-1, 2]), _axes(path[:, 1:, 2]), along[..., None, :], perp[..., None, :],
    ], axis=-2)  # (N, K, 8, 2)
    obs = np.broadcast_to(corners(obstacle, size), (n, pieces, 4, 2))
    clear = _separated(hull, obs, axes, (sagitta - TOUCH_TOL)[:, None])
    return clear.all(-1)


def inside_table(poses: np.ndarray, size: float, table, margin=0.0) -> np.ndarray:
    """Whether squares at ``poses`` ``(..., 3)`` lie wholly on ``table`` = (xmin, ymin, xmax, ymax)."""
    poses = np.asarray(poses, float)
    reach = 0.5 * size * (np.abs(np.cos(poses[..., 2])) + np.abs(np.sin(poses[..., 2]))) + np.asarray(margin)
    x, y = poses[..., 0], poses[..., 1]
    return (x - reach >= table[0]) & (x + reach <= table[2]) & (y - reach >= table[1]) & (y + reach <= table[3])


def path_on_table(start: np.ndarray, targets: np.ndarray, size: float, table, pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Whether every instant of each slide keeps the square on the (convex) table."""
    path = sweep_poses(start, targets, pieces)
    dtheta = np.abs(wrap_quarter(path[:, 1, 2] - path[:, 0, 2]))
    sagitta = (size / math.sqrt(2)) * (1.0 - np.cos(dtheta / 2))
    return inside_table(path, size, table, sagitta[:, None] - 1e-12).all(-1)
