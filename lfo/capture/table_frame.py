"""The table frame: a plane fitted to the hand-drawn table polygon, with x/y on the table top.

Convention (``../shared/docs/formats.md``, ``docs/capture.md``): origin on the
table top, z up towards the camera side, metres, right-handed.

- **Plane**: least squares (SVD) over *all* polygon corners of *all* annotated frames — the
  original took one frame's polygon and inherited its clicking error.
- **Axes**: the polygon's edges follow the table's edges, so the edge directions (mod pi/2,
  length-weighted circular mean over every frame) give the table's orientation; +x is the
  representative nearest the first polygon's corner 0 -> corner 1 direction. For a polygon that
  is the full table top that is exactly corner 0 -> corner 1.
- **Origin and extent**: a polygon that is the full table top (4 corners, a square of about
  ``TABLE_SIDE``) gives its centre and its bounds. The real polygons are partial (the visible part
  of the table, clicked differently in different frames), so there the 5 ft table square is
  placed, axis-aligned, to contain the polygon corners and every block footprint with the
  largest margin on each side (:meth:`TableFrame.placed`); where the data span more than the
  square on an axis, the extent grows to the data (+ a margin) and a note says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from lfo.core.constants import TABLE_SIDE
from lfo.utils.errors import InputError

#: How far (relative) a 4-corner polygon may be from a TABLE_SIDE square to count as the full top.
FULL_TABLE_TOLERANCE = 0.1


@dataclass(frozen=True)
class TableFrame:
    """A rigid frame on the table top and the table's extent in it.

    Attributes:
        origin: (3,) the frame's origin in camera coordinates.
        rotation: (3, 3) rows = table x, y, z axes in camera coordinates (camera -> table rotation).
        extent: (xmin, ymin, xmax, ymax) of the table top in this frame, metres.
        residual: RMS distance of the polygon corners from the fitted plane, metres.
        full_polygon: whether the polygon was recognised as the full table top.
        notes: what was assumed or grown while fitting.
    """

    origin: np.ndarray
    rotation: np.ndarray
    extent: tuple[float, float, float, float]
    residual: float = 0.0
    full_polygon: bool = False
    notes: tuple[str, ...] = ()

    @property
    def normal(self) -> np.ndarray:
        """Unit table normal (z axis) in camera coordinates, pointing to the camera side."""
        return self.rotation[2]

    @property
    def camera_rotation(self) -> np.ndarray:
        """(3, 3) rotation taking camera-frame vectors to table-frame vectors."""
        return self.rotation

    @property
    def camera_position(self) -> np.ndarray:
        """(3,) the camera's optical centre in the table frame (z > 0: above the table)."""
        return self.to_table(np.zeros(3))

    def to_table(self, points: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) -> table-frame points (..., 3)."""
        return (np.asarray(points, float) - self.origin) @ self.rotation.T

    def vectors_to_table(self, vectors: np.ndarray) -> np.ndarray:
        """Camera-frame directions (..., 3) -> table-frame directions (no translation)."""
        return np.asarray(vectors, float) @ self.rotation.T

    def shifted(self, dx: float, dy: float, extent: tuple[float, float, float, float], notes=()) -> "TableFrame":
        """The same frame with its origin moved by (dx, dy) in table coordinates."""
        origin = self.origin + dx * self.rotation[0] + dy * self.rotation[1]
        return replace(self, origin=origin, extent=tuple(float(v) for v in extent), notes=self.notes + tuple(notes))

    def placed(self, points_xy: np.ndarray, polygon_xy: np.ndarray, side: float = TABLE_SIDE,
               margin: float = 0.02) -> "TableFrame":
        """Place the table square over the data and move the origin to its centre.

        Args:
            points_xy: (N, 2) table-frame points that must lie on the table (footprint corners).
            polygon_xy: (K, 2) table-frame polygon corners (also on the table).
            side: the table's side; the square is axis-aligned in this frame.
            margin: clearance kept when the data do not fit and the extent has to grow.

        Returns:
            A frame whose origin is the placed square's centre and whose extent is the square
            (grown on an axis where the data span more than ``side``).
        """
        if self.full_polygon:
            pts = np.concatenate([points_xy.reshape(-1, 2), polygon_xy.reshape(-1, 2)])
            lo = np.minimum(np.array(self.extent[:2]), pts.min(0) - margin * (pts.min(0) < self.extent[:2]))
            hi = np.maximum(np.array(self.extent[2:]), pts.max(0) + margin * (pts.max(0) > self.extent[2:]))
            notes = () if np.allclose([*lo, *hi], self.extent) else ("table extent grown to hold every pose",)
            return replace(self, extent=(*map(float, lo), *map(float, hi)), notes=self.notes + notes)
        pts = np.concatenate([points_xy.reshape(-1, 2), polygon_xy.reshape(-1, 2)])
        lo, hi = pts.min(0), pts.max(0)
        centre = (lo + hi) / 2  # largest margin both sides = the square centred on the data's span
        half = np.maximum(side / 2, (hi - lo) / 2 + margin)
        notes = tuple(
            f"data span {hi[i] - lo[i]:.3f} m along {'xy'[i]} > table side {side:.3f} m: extent grown"
            for i in range(2) if half[i] > side / 2
        )
        return self.shifted(float(centre[0]), float(centre[1]), (-half[0], -half[1], half[0], half[1]), notes)


def fit_table_frame(polygons: list[np.ndarray], side: float = TABLE_SIDE) -> TableFrame:
    """Fit the table frame to the polygon corners of every annotated frame.

    Args:
        polygons: per annotated frame, (K, 3) corners in camera coordinates (K >= 3).
        side: the real table's side (for recognising a full-table polygon).

    Returns:
        The frame; origin = the full polygon's centre, else the corners' centroid (provisional:
        :meth:`TableFrame.placed` moves it once the blocks' footprints are known).

    Raises:
        InputError: fewer than 3 corners or all corners on a line.
    """
    polys = [np.asarray(p, float).reshape(-1, 3) for p in polygons if len(p) >= 3]
    if not polys:
        raise InputError("table polygon: need at least 3 finite corners in some frame")
    pts = np.concatenate(polys)
    centroid = pts.mean(0)
    _, sv, vt = np.linalg.svd(pts - centroid)
    if sv[1] < 1e-6 * max(sv[0], 1e-12):
        raise InputError("table polygon: corners are collinear, no plane")
    normal = vt[2] if vt[2] @ (-centroid) >= 0 else -vt[2]  # camera at the camera-frame origin
    residual = float(sv[2] / math.sqrt(len(pts)))
    # In-plane basis to measure edge angles in.
    e0 = _in_plane(polys[0][1] - polys[0][0], normal)
    e1 = np.cross(normal, e0)
    angles, weights = [], []
    for p in polys:
        d = np.roll(p, -1, axis=0) - p
        u, v = d @ e0, d @ e1
        angles.append(np.arctan2(v, u))
        weights.append(np.hypot(u, v))
    a, w = np.concatenate(angles), np.concatenate(weights)
    quarter = float(np.angle(np.sum(w * np.exp(4j * a)))) / 4  # nearest representative to e0
    x_axis = math.cos(quarter) * e0 + math.sin(quarter) * e1
    rotation = np.stack([x_axis, np.cross(normal, x_axis), normal])
    full = all(_is_full_table(p, side) for p in polys) and all(len(p) == 4 for p in polys)
    if full:
        origin = np.mean([_project(p, centroid, normal).mean(0) for p in polys], axis=0)
    else:
        origin = _project(centroid[None], centroid, normal)[0]
    frame = TableFrame(origin, rotation, (-side / 2, -side / 2, side / 2, side / 2), residual, full)
    if full:
        xy = frame.to_table(pts)[:, :2]
        frame = replace(frame, extent=(*map(float, xy.min(0)), *map(float, xy.max(0))))
    else:
        frame = replace(frame, notes=("table polygon is partial: table square placed over the data",))
    return frame


def _in_plane(v: np.ndarray, normal: np.ndarray) -> np.ndarray:
    v = v - (v @ normal) * normal
    n = np.linalg.norm(v)
    if n < 1e-9:
        raise InputError("table polygon: repeated corners")
    return v / n


def _project(p: np.ndarray, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    return p - ((p - point) @ normal)[:, None] * normal


def _is_full_table(p: np.ndarray, side: float) -> bool:
    """A 4-corner polygon whose sides and diagonals are those of a ``side`` square (10 %)."""
    if len(p) != 4:
        return False
    sides = np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)
    diags = np.linalg.norm(p[[2, 3]] - p[[0, 1]], axis=1)
    tol = FULL_TABLE_TOLERANCE
    return bool(np.all(np.abs(sides / side - 1) < tol) and np.all(np.abs(diags / (side * math.sqrt(2)) - 1) < tol))
