"""Block projection (the dissertation's Algorithm 1, done well): glyph faces -> one table pose.

The original took one "most clearly observed" face per frame and rescaled it. Here every usable
face of a block in a frame votes, vectorised over all faces of a session:

1. **Verify**: the glyph code as read must match one of the block's prototypes
   (``markers.json``) under one of the 8 symmetries of the square (the native files store codes
   transposed, the converted ones rotated), within ``max_code_errors`` bits; a face whose code
   fits the *other* block better is rejected. The glyph must look like one: every edge within
   ``side_tolerance`` of :data:`GLYPH_SIDE`.
2. **Snap**: blocks slide on the table, so a face is either the top (outward normal = table z)
   or a side (outward normal horizontal). The measured normal only decides which; snapping it
   removes the depth noise that tilts a normal fitted to four Kinect corners.
3. **Centre**: glyph centre minus outward normal x BLOCK_SIZE/2, dropped onto the plane.
4. **Yaw** (mod pi/2): the glyph's two edge directions and its normal, each weighted by how
   horizontal it is (squared), averaged on the circle of period pi/2 (angles x 4).
5. **Fuse** per frame: weighted mean of the faces' centres (top faces weigh ``top_weight``, and
   every face cos(view angle) ** ``view_power``: Kinect depth on a face seen obliquely is the
   least reliable), yaw = circular mean of their votes. Then every face is checked against
   a temporal reference (the rolling median of those means over ``reference_window`` frames):
   faces farther than ``outlier_distance`` or turned more than ``outlier_yaw`` from it are
   dropped and the frame re-fused; a frame left with no face is filled later by cleaning.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.capture.ecat import CODE_BITS, BlockTrack
from lfo.capture.table_frame import TableFrame
from lfo.core.constants import BLOCK_SIZE, GLYPH_SIDE
from lfo.utils.errors import InputError

#: Cosine with the table normal above which a face is the block's top.
TOP_COSINE = math.cos(math.radians(45))


@dataclass(frozen=True)
class ProjectionParams:
    """Thresholds of the projection (defaults measured on the real sessions; docs/capture.md)."""

    max_code_errors: int = 2  #: glyph bits that may be misread and still verify a face
    side_tolerance: float = 0.2  #: relative deviation of any glyph edge from GLYPH_SIDE
    outlier_distance: float = 0.03  #: metres from the frame's first estimate to drop a face
    top_weight: float = 2.0  #: weight of a top face against a side face in the fusion
    height_tolerance: float = 0.04  #: metres the glyph centre may sit off its expected height
    outlier_yaw: float = math.radians(15)  #: yaw a face may differ from the temporal reference
    reference_window: int = 5  #: frames of the rolling median faces are checked against (9 lagged fast slides)
    view_power: float = 2.0  #: faces seen obliquely weigh cos(view angle) ** view_power


@dataclass
class BlockPoses:
    """Per-frame fused poses of one block.

    Attributes:
        poses: (L, 3) x, y, theta in the table frame; NaN in frames with no usable face.
        faces_used: (L,) faces that went into each frame's pose.
        faces_rejected: faces seen but rejected (code, shape, height or outlier).
        code_rejected: of those, rejected because the glyph code did not verify.
    """

    poses: np.ndarray
    faces_used: np.ndarray
    faces_rejected: int
    code_rejected: int


def load_markers(path: str | os.PathLike) -> dict[str, list[np.ndarray]]:
    """Read ``markers.json`` (block -> glyph id -> 25-bit string) into block -> list of (25,) bits."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
        return {
            name: [np.frombuffer(str(c).encode("ascii"), np.uint8) - ord("0") for c in ids.values()]
            for name, ids in data.items()
        }
    except (OSError, ValueError, AttributeError) as exc:
        raise InputError(f"cannot read glyph prototypes: {exc}", path) from None


def symmetries(code: np.ndarray) -> np.ndarray:
    """The 8 images (4 rotations, each also transposed) of a 5x5 code -> (8, 25)."""
    g = np.asarray(code).reshape(5, 5)
    return np.stack([np.rot90(m, k).ravel() for m in (g, g.T) for k in range(4)])


def code_distance(codes: np.ndarray, prototypes: list[np.ndarray]) -> np.ndarray:
    """Smallest Hamming distance of each read code (F, 25) to any symmetry of any prototype.

    Rows with an unknown code (-1) get distance 0 (nothing to contradict them).
    """
    if not prototypes:
        return np.full(len(codes), CODE_BITS)
    protos = np.concatenate([symmetries(p) for p in prototypes])  # (P, 25)
    d = (codes[:, None, :] != protos[None].astype(codes.dtype)).sum(-1).min(1)
    return np.where(codes[:, 0] < 0, 0, d)


def face_estimates(corners_t: np.ndarray, camera_t: np.ndarray, block_size: float = BLOCK_SIZE):
    """Per face: block centre xy, yaw vote (complex, period pi/2), is-top, glyph height, sides,
    and the cosine between the face's normal and its line of sight (1 = seen square-on).

    Args:
        corners_t: (F, 4, 3) glyph corners in the table frame.
        camera_t: (3,) camera position in the table frame (the visible side faces it).
        block_size: the cube's side.
    """
    c = corners_t
    g = c.mean(1)
    normal = np.cross(c[:, 2] - c[:, 0], c[:, 3] - c[:, 1])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-12
    normal *= np.sign(np.einsum("ij,ij->i", normal, camera_t - g))[:, None]
    top = normal[:, 2] > TOP_COSINE
    nh = normal[:, :2] / (np.linalg.norm(normal[:, :2], axis=1, keepdims=True) + 1e-12)
    centre = g[:, :2] - np.where(top[:, None], 0.0, nh * block_size / 2)
    u = (c[:, 1] - c[:, 0] + c[:, 2] - c[:, 3]) / 2
    v = (c[:, 3] - c[:, 0] + c[:, 2] - c[:, 1]) / 2
    vote = np.zeros(len(c), complex)
    for vec in (u, v):
        horiz = np.hypot(vec[:, 0], vec[:, 1])
        w = (horiz / (np.linalg.norm(vec, axis=1) + 1e-12)) ** 2
        vote += w * np.exp(4j * np.arctan2(vec[:, 1], vec[:, 0]))
    vote += np.where(top, 0.0, 1.0) * np.exp(4j * np.arctan2(nh[:, 1], nh[:, 0]))
    sides = np.linalg.norm(np.roll(c, -1, axis=1) - c, axis=2)
    cos_view = np.einsum("ij,ij->i", normal, _unit(camera_t - g))
    return centre, vote, top, g[:, 2], sides, cos_view


def project_block(track: BlockTrack, frame: TableFrame, length: int, prototypes: list[np.ndarray] | None = None,
                  other: list[np.ndarray] | None = None, params: ProjectionParams = ProjectionParams(),
                  block_size: float = BLOCK_SIZE, glyph_side: float = GLYPH_SIDE) -> BlockPoses:
    """Fuse every usable face of ``track`` into one pose per frame.

    Args:
        track: the block's faces (camera coordinates).
        frame: the table frame.
        length: number of frames in the session (poses are indexed by frame).
        prototypes: this block's glyph codes (None: codes are not checked).
        other: the other blocks' codes (a face that fits them better is rejected).
        params: thresholds.
        block_size: cube side (metres).
        glyph_side: glyph side (metres).

    Returns:
        The per-frame poses (NaN where unseen) and face counts.
    """
    length = max(int(length), int(track.frames.max()) + 1 if len(track.frames) else 0)
    poses = np.full((length, 3), np.nan)
    used = np.zeros(length, dtype=np.int64)
    n = len(track.frames)
    if n == 0:
        return BlockPoses(poses, used, 0, 0)
    frames = track.frames
    corners_t = frame.to_table(track.corners)
    centre, vote, top, height, sides, cos_view = face_estimates(corners_t, frame.camera_position, block_size)
    ok = np.all(np.abs(sides / glyph_side - 1) <= params.side_tolerance, axis=1)
    expected_h = np.where(top, block_size, block_size / 2)
    ok &= np.abs(height - expected_h) <= params.height_tolerance
    code_ok = np.ones(n, bool)
    if prototypes is not None:
        own = code_distance(track.codes, prototypes)
        code_ok = own <= params.max_code_errors
        if other:
            code_ok &= own <= code_distance(track.codes, other)
    ok &= code_ok
    ok &= frames >= 0
    weight = np.where(top, params.top_weight, 1.0) * ok * np.clip(cos_view, 0, 1) ** params.view_power
    f_idx = np.clip(frames, 0, length - 1)
    # Pass 1: per-frame weighted mean. Pass 2: a temporal reference (rolling median of pass 1 over
    # ``reference_window`` frames) judges each face; faces off the reference in place or yaw go.
    mean = _group_mean(f_idx, centre, weight, length)
    z = np.zeros(length, complex)
    np.add.at(z, f_idx, weight * vote)
    ref_xy = _rolling_nanmedian(mean, params.reference_window)
    ref_z = _rolling_nansum(np.where(np.abs(z) > 0, z / (np.abs(z) + 1e-12), 0), params.reference_window)
    dist = np.linalg.norm(centre - ref_xy[f_idx], axis=1)
    turn = np.abs(np.angle(vote * np.conj(ref_z[f_idx]))) / 4
    keep = ok & ~(dist > params.outlier_distance) & ~((turn > params.outlier_yaw) & (np.abs(ref_z[f_idx]) > 0))
    w2 = weight * keep
    mean = _group_mean(f_idx, centre, w2, length)
    z = np.zeros(length, complex)
    np.add.at(z, f_idx, w2 * vote)
    used = np.bincount(f_idx, keep, length).astype(np.int64)
    seen = (used > 0) & np.isfinite(mean[:, 0])
    poses[seen, :2] = mean[seen]
    poses[seen, 2] = np.angle(z[seen]) / 4
    return BlockPoses(poses, used, int(n - keep.sum()), int((~code_ok).sum()))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / (np.linalg.norm(v, axis=-1, keepdims=True) + 1e-12)


def _group_mean(idx: np.ndarray, values: np.ndarray, weight: np.ndarray, length: int) -> np.ndarray:
    w = np.bincount(idx, weight, length)
    out = np.stack([np.bincount(idx, weight * values[:, k], length) for k in range(values.shape[1])], 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return out / w[:, None]


def _rolling_nanmedian(values: np.ndarray, window: int) -> np.ndarray:
    """Centred rolling median of (L, k) values ignoring NaN (NaN where the window holds none)."""
    half = max(int(window), 1) // 2
    padded = np.pad(values, ((half, half), (0, 0)), constant_values=np.nan)
    win = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1, axis=0)  # (L, k, w)
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanmedian(win, axis=-1)


def _rolling_nansum(values: np.ndarray, window: int) -> np.ndarray:
    """Centred rolling sum of a 1-D (complex) array."""
    half = max(int(window), 1) // 2
    return np.convolve(values, np.ones(2 * half + 1), mode="same")
