"""Vectorised geometry of moves on the table: swept corridors, the table's edges (the squares' footprints
 are :mod:`lfo.core.footprints`, re-exported here).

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
from lfo.core.footprints import TOUCH_TOL, corners, edge_normals, gap, overlap, point_segment_distance, separated

#: Pieces a turning slide is cut into: the yaw turns by at most pi/4, so pi/16 per piece.
SWEEP_PIECES = 4

def support(direction_angle: np.ndarray, theta: np.ndarray, size: float) -> np.ndarray:
    """Half-extent of a square with yaw ``theta`` along the unit direction at ``direction_angle``."""
    d = np.asarray(direction_angle) - np.asarray(theta)
    return 0.5 * size * (np.abs(np.cos(d)) + np.abs(np.sin(d)))


def sweep_poses(start: np.ndarray, targets: np.ndarray, pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Poses ``(N, pieces + 1, 3)`` along each straight slide, yaw turned as the interpolation turns it
    (``start`` one pose, or one per slide ``(N, 3)``)."""
    start = np.asarray(start, float)
    targets = np.atleast_2d(np.asarray(targets, float))
    t = np.linspace(0.0, 1.0, pieces + 1)[None, :, None]
    delta = targets - start
    delta[:, 2] = wrap_quarter(delta[:, 2])
    return (start[:, None, :] if start.ndim == 2 else start) + t * delta[:, None, :]


def corridor_clear(start: np.ndarray, targets: np.ndarray, obstacle: np.ndarray, size: float,
                   pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Whether the square sliding from ``start`` to each of ``targets`` ``(N, 3)`` misses ``obstacle``.

    ``start`` and ``obstacle`` are one pose, or one per slide ``(N, 3)`` (many scenes at once).
    Conservative: True guarantees no overlap at any instant of the slide. Slides whose centre
    path stays further from the obstacle's centre than the two circumradii are clear at once;
    only the rest go through the separating-axis test.
    """
    start = np.asarray(start, float)
    targets = np.atleast_2d(np.asarray(targets, float))
    obstacle = np.asarray(obstacle, float)
    clear = np.ones(len(targets), bool)
    seg_dist = point_segment_distance(np.atleast_2d(obstacle)[:, :2], np.atleast_2d(start)[:, :2], targets[:, :2])
    near = np.flatnonzero(seg_dist <= size * math.sqrt(2))
    if len(near):
        pick = (lambda a: a[near] if a.ndim == 2 else a)
        clear[near] = _sweep_sat(pick(start), targets[near], pick(obstacle), size, pieces)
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
    per_slide = obstacle.ndim == 2
    own = edge_normals(obstacle[..., 2])
    axes = np.concatenate([
        np.broadcast_to(own[:, None] if per_slide else own, (n, pieces, 2, 2)),
        edge_normals(path[:, :-1, 2]), edge_normals(path[:, 1:, 2]), along[..., None, :], perp[..., None, :],
    ], axis=-2)  # (N, K, 8, 2)
    box = corners(obstacle, size)
    obs = np.broadcast_to(box[:, None] if per_slide else box, (n, pieces, 4, 2))
    clear = separated(hull, obs, axes, (sagitta - TOUCH_TOL)[:, None])
    return clear.all(-1)


def inside_table(poses: np.ndarray, size: float, table, margin=0.0) -> np.ndarray:
    """Whether squares at ``poses`` ``(..., 3)`` lie wholly on ``table`` = (xmin, ymin, xmax, ymax)."""
    poses = np.asarray(poses, float)
    reach = 0.5 * size * (np.abs(np.cos(poses[..., 2])) + np.abs(np.sin(poses[..., 2]))) + np.asarray(margin)
    return _centres_within(poses, reach, table)


def _centres_within(poses: np.ndarray, reach, table) -> np.ndarray:
    """Whether the centres of ``poses`` (..., 3) lie at least ``reach`` inside every edge of ``table``."""
    x, y = poses[..., 0], poses[..., 1]
    return (x - reach >= table[0]) & (x + reach <= table[2]) & (y - reach >= table[1]) & (y + reach <= table[3])


def path_on_table(start: np.ndarray, targets: np.ndarray, size: float, table, pieces: int = SWEEP_PIECES) -> np.ndarray:
    """Whether every instant of each slide keeps the square on the (convex) table.

    A slide whose two ends keep a disc of radius ``r (2 - cos(pi / 8 pieces))`` (``r`` the square's
    half diagonal) on the table is on it without sweeping: its sampled centres lie on the segment
    between the ends, which the table shrunk by that radius holds, and at each of them the square
    with its sagitta margin (at most ``r (1 - cos(pi / 8 pieces))`` for a turn of at most 45°) lies
    in the disc. Only the other slides, near an edge, are swept (:func:`_swept_on_table`); the
    result is the sweep's for every slide (tested). The discrete policies' mask asks this of 160
    slides a scene at every move.
    """
    targets = np.atleast_2d(np.asarray(targets, float))
    start = np.broadcast_to(np.asarray(start, float), targets.shape)
    radius = size / math.sqrt(2) * (2.0 - math.cos(math.pi / (8 * pieces)))
    ok = _centres_within(start, radius, table) & _centres_within(targets, radius, table)
    rest = np.flatnonzero(~ok)
    if len(rest):
        ok[rest] = _swept_on_table(start[rest], targets[rest], size, table, pieces)
    return ok


def _swept_on_table(start: np.ndarray, targets: np.ndarray, size: float, table, pieces: int) -> np.ndarray:
    """:func:`path_on_table` by sweeping: the square at each sampled pose, with the sagitta of its turn."""
    path = sweep_poses(start, targets, pieces)
    dtheta = np.abs(wrap_quarter(path[:, 1, 2] - path[:, 0, 2]))
    sagitta = (size / math.sqrt(2)) * (1.0 - np.cos(dtheta / 2))
    return inside_table(path, size, table, sagitta[:, None] - 1e-12).all(-1)


__all__ = ["TOUCH_TOL", "corners", "corridor_clear", "gap", "inside_table", "overlap", "path_on_table", "support",
           "sweep_poses"]
