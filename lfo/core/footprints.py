"""Footprints of the cubes on the table: oriented squares, their overlap and the gap between them.

Vectorised over any batch. Overlap uses the separating-axis theorem (exact for two squares,
unlike the original's crossing-chords test that missed containment); the gap is the exact
distance between the two footprints. The simulator's corridor checks, the evaluator's rules,
the scripted performer and the contact relation of the features all measure with these.
"""

from __future__ import annotations

import math

import numpy as np

#: Unit-square corner offsets (counter-clockwise), times the side gives the corners.
_UNIT = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]])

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


def edge_normals(theta: np.ndarray) -> np.ndarray:
    """The two edge normals ``(..., 2, 2)`` of a square with yaw ``theta``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)


def separated(pts_a: np.ndarray, pts_b: np.ndarray, axes: np.ndarray, margin) -> np.ndarray:
    """True where some axis separates point sets A and B by more than ``margin``.

    pts_a (..., P, 2), pts_b (..., Q, 2), axes (..., K, 2), margin broadcastable to (...).
    """
    at = np.swapaxes(axes, -1, -2)
    pa = np.matmul(pts_a, at)  # (..., P, K)
    pb = np.matmul(pts_b, at)
    gap = np.maximum(pb.min(-2) - pa.max(-2), pa.min(-2) - pb.max(-2))  # (..., K)
    return (gap > np.asarray(margin)[..., None]).any(-1)


def separation(a: np.ndarray, b: np.ndarray, size: float) -> np.ndarray:
    """How far apart squares ``a`` and ``b`` are along their best separating axis (metres): the
    gap between their projections on the edge normal that separates them most, negative when
    they overlap (minus the depth of the overlap along its shallowest axis). A lower bound of the
    exact gap (:func:`gap`), equal to it face to face; exact for the overlap depth.

    Closed form of the separating-axis test: along an edge normal of either square, the two
    half-extents sum to ``size / 2 * (1 + |cos d| + |sin d|)`` with ``d`` the relative yaw, the
    same for all four normals, so only the centres' offset along each normal differs.
    """
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    ca, sa, cb, sb = np.cos(a[..., 2]), np.sin(a[..., 2]), np.cos(b[..., 2]), np.sin(b[..., 2])
    offset = np.maximum(np.maximum(np.abs(dx * ca + dy * sa), np.abs(dy * ca - dx * sa)),
                        np.maximum(np.abs(dx * cb + dy * sb), np.abs(dy * cb - dx * sb)))
    rel = a[..., 2] - b[..., 2]
    return offset - 0.5 * size * (1 + np.abs(np.cos(rel)) + np.abs(np.sin(rel)))


def overlap(a: np.ndarray, b: np.ndarray, size: float, tol: float = TOUCH_TOL) -> np.ndarray:
    """Whether squares at poses ``a`` and ``b`` (broadcastable ``(..., 3)``) overlap (SAT, exact)."""
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    axes = np.concatenate([edge_normals(a[..., 2]), edge_normals(b[..., 2])], -2)
    return ~separated(corners(a, size), corners(b, size), axes, -tol)


def point_segment_distance(p: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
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
            dist = point_segment_distance(p[:, :, None, :], q[:, None, :, :], q1[:, None, :, :])  # (n, 4, 4)
            best = np.minimum(best, dist.min(axis=(-1, -2)))
        axes = np.concatenate([edge_normals(aa[:, 2]), edge_normals(bb[:, 2])], -2)
        touching = ~separated(ca, cb, axes, -TOUCH_TOL)
        out[idx] = np.where(touching, 0.0, best)
    return np.maximum(out, 0.0).reshape(shape)
