"""The scene of a 15-class event recording on its support plane: hand and two blocks, from glyph faces.

These recordings have no table polygon, so the support plane is estimated from the blocks' visible
glyph faces: a cube resting on a table shows side faces (normal and one edge pair horizontal, the
other edge pair vertical) or its top face (normal vertical). The plane normal is the direction
most parallel to the "vertical" directions and most perpendicular to the "horizontal" ones
(largest eigenvector of ``sum v v^T - sum h h^T``, re-classifying edges and trimming outlier faces
for a few rounds), oriented up against gravity as the Kinect sees it (camera +y is up) and checked
against the rig (shoulders above the table). Block centres are the glyph centres pushed half a block
into the cube; the plane's height is the median centre height minus half a block.

Glyph corners with bad depth are repaired first (:func:`usable_faces`). The hand (the rig hand that
comes nearest to a block in the session) and the blocks are projected onto the plane
(:func:`scene_tracks`); :mod:`lfo.features.events` turns the tracks into feature vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo.capture.ecat_learning import HAND_JOINTS, LearningSession
from lfo.core.constants import BLOCK_SIZE

#: The Kinect v2 colour camera's centre in its (depth) camera coordinates, metres. Measured on
#: ecat_learning: the lines from a bad-depth glyph corner to its exact (parallelogram) repair meet
#: the z = 0 plane at x = -0.057 (IQR -0.063..-0.053), y = -0.003 (344 corners; see
#: :func:`colour_camera_centre` and tests/events/test_features_events.py).
COLOUR_CAMERA = np.array([-0.057, -0.003, 0.0])
#: Frames of the centred moving average over positions (:func:`scene_tracks`).
SMOOTH = 5


@dataclass(frozen=True)
class SupportPlane:
    """The estimated table plane in camera coordinates: ``origin`` + axes ``ex, ey`` (in plane), ``ez`` (up)."""

    origin: np.ndarray
    ex: np.ndarray
    ey: np.ndarray
    ez: np.ndarray

    def project(self, points: np.ndarray) -> np.ndarray:
        """Camera points (..., 3) -> plane coordinates (..., 3): x, y on the plane, height above it."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([d @ self.ex, d @ self.ey, d @ self.ez], axis=-1)


@dataclass
class SceneTracks:
    """Per-frame scene on the support plane (gaps filled, smoothed).

    Attributes:
        hand: (T, 3) x, y, height of the session's active hand.
        blocks: (T, 2, 3) x, y, yaw of each block's centre footprint.
        normals: (T, 2, 3) each visible face's outward normal in plane coordinates.
        heights: (T, 2) each block centre's height above the plane (rises while a cube tips over).
        tilt: (T, 2) sine of the angle between the face's most vertical edge and the plane normal.
        updirs: (T, 2, 3) vertical components of the face's glyph frame (edge a, edge b, normal):
            constant while a block slides (yaw only), changing while it rolls over an edge.
        seen: (T, 2) bool, the block's face was usable in that frame.
        hand_index: which rig joint is the active hand.
    """

    hand: np.ndarray
    blocks: np.ndarray
    normals: np.ndarray
    heights: np.ndarray
    tilt: np.ndarray
    updirs: np.ndarray
    seen: np.ndarray
    hand_index: int


# ----------------------------------------------------------------------------- geometry
def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def _glyph_side(glyphs: np.ndarray) -> float:
    """The session's glyph side: median edge over faces whose four edges and diagonals agree."""
    edges = np.linalg.norm(np.roll(glyphs, -1, axis=-2) - glyphs, axis=-1)
    finite = np.isfinite(edges).all(-1)
    if not finite.any():
        return 0.0875
    e = edges[finite]
    good = (np.abs(e / np.median(e, axis=-1, keepdims=True) - 1) < 0.15).all(-1)
    return float(np.median(e[good] if good.any() else e))


def clean_faces(glyphs: np.ndarray, tol: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """Repair glyph faces whose corners have bad depth (the Kinect mixes in the background).

    A corner is kept when its distances to other kept corners match a square of the session's
    glyph side (within ``tol``). Four consistent corners: the face as read. Three: the fourth is
    completed as a parallelogram (exact for a square). Two adjacent ones: an edge, completed later
    (see :func:`complete_edges`). Fewer: NaN.

    Returns:
        (faces (T, 2, 4, 3) with NaN where unusable or edge-only, edge_only mask (T, 2)).
    """
    g = np.array(glyphs, dtype=np.float64)
    side = _glyph_side(g)
    ok = _corner_fits(g, side, tol)  # (T,2,4,4)
    full = ok.all(axis=(-1, -2))
    out = np.where(full[..., None, None], g, np.nan)
    done = full.copy()
    for opp, tri, fourth in _triples(g, ok):  # three consistent corners: complete the opposite one
        tri = tri & ~done
        face = g.copy()
        face[..., opp, :] = fourth
        out = np.where(tri[..., None, None], face, out)
        done |= tri
    edge_only = np.zeros(g.shape[:-2], bool)
    for i in range(4):  # adjacent pairs: keep the two corners, mark for completion
        j = (i + 1) % 4
        pair = ~done & ok[..., i, j]
        face = np.full_like(g, np.nan)
        face[..., i, :], face[..., j, :] = g[..., i, :], g[..., j, :]
        out = np.where(pair[..., None, None], face, out)
        edge_only |= pair
        done |= pair
    return out, edge_only


def _triples(g: np.ndarray, ok: np.ndarray):
    """For each corner ``opp``: (opp, where the other three corners fit a square, the parallelogram's
    fourth corner from them) -- exact for a square."""
    for mid in range(4):
        a, c, opp = (mid - 1) % 4, (mid + 1) % 4, (mid + 2) % 4
        yield opp, ok[..., a, mid] & ok[..., mid, c] & ok[..., a, c], g[..., a, :] + g[..., c, :] - g[..., mid, :]


def _along_rays(corner: np.ndarray, neighbour: np.ndarray, side: float) -> np.ndarray:
    """Both points (2, 3) on the colour camera's ray through ``corner`` one glyph side from ``neighbour``.

    The glyphs are found in the colour image and lifted to camera space with the depth at that
    pixel, so a corner whose depth is the background is still on the right colour-camera ray
    ``C + z r``; only its depth is wrong: ``|C + z r - p| = side`` has two roots (the closest point
    twice where the ray misses that sphere).
    """
    with np.errstate(invalid="ignore", divide="ignore"):  # a non-finite corner gives NaN, rejected by the caller
        r = (corner - COLOUR_CAMERA) / corner[2]
        q = neighbour - COLOUR_CAMERA
        a, b, c = r @ r, -2 * (r @ q), q @ q - side**2
        disc = np.sqrt(max(b * b - 4 * a * c, 0.0))
        return COLOUR_CAMERA + np.outer([(-b - disc) / (2 * a), (-b + disc) / (2 * a)], r)


def square_from_rays(face: np.ndarray, i: int, side: float) -> np.ndarray:
    """Complete a face (4, 3) whose edge ``(i, i+1)`` is good by re-measuring the other two corners along their rays.

    Each far corner has two candidates (:func:`_along_rays`); the pair whose offsets from the
    good edge agree best is a square's, and their mean offset completes it. For faces seen head-on
    the depth of the far edge is poorly determined (block centres ~4 cm off, median, on the real
    recordings), so this is the fallback for a block that never shows a whole face.
    """
    j, a, b = (i + 1) % 4, (i + 2) % 4, (i - 1) % 4
    wa = _along_rays(face[a], face[j], side) - face[j]
    wb = _along_rays(face[b], face[i], side) - face[i]
    gap = np.linalg.norm(wa[:, None] - wb[None, :], axis=-1)
    ka, kb = np.unravel_index(int(np.argmin(gap)), gap.shape)
    w = (wa[ka] + wb[kb]) / 2
    out = np.array(face, dtype=np.float64)
    out[a], out[b] = face[j] + w, face[i] + w
    return out


def colour_camera_centre(glyphs: np.ndarray, min_error: float = 0.3) -> np.ndarray:
    """Where the lines from bad-depth corners to their exact repairs meet z = 0 (median x, y; z = 0).

    For faces with three consistent corners the fourth is known exactly (parallelogram); when its
    measured depth is off by more than ``min_error`` metres, the measured and the true corner lie
    on one colour-camera ray, which crosses z = 0 at the colour camera's centre. How
    :data:`COLOUR_CAMERA` was measured; NaN where no such corner exists.
    """
    g = np.asarray(glyphs, dtype=np.float64)
    ok = _corner_fits(g, _glyph_side(g), 0.25)
    hits = []
    for opp, tri, true in _triples(g, ok):
        tri = tri & ~ok[..., opp, (opp + 2) % 4]  # the fourth corner does not fit
        seen = g[..., opp, :]
        use = tri & np.isfinite(seen).all(-1) & (np.abs(seen[..., 2] - true[..., 2]) > min_error)
        t, u = true[use], seen[use] - true[use]
        hits.append(t - u * (t[:, 2:3] / u[:, 2:3]))
    pts = np.concatenate(hits)
    if not len(pts):
        return np.full(3, np.nan)
    return np.array([np.median(pts[:, 0]), np.median(pts[:, 1]), 0.0])


def _corner_fits(face: np.ndarray, side: float, tol: float) -> np.ndarray:
    """(..., 4, 4): whether corners k and l are as far apart as in a square of ``side`` (within ``tol``).

    The diagonal is True for finite corners; NaN corners fit nothing.
    """
    d = np.linalg.norm(face[..., :, None, :] - face[..., None, :, :], axis=-1)
    idx = np.arange(4)
    expected = np.where(np.abs(idx[:, None] - idx[None, :]) == 2, np.sqrt(2) * side, side)
    same = idx[:, None] == idx[None, :]
    return np.where(same, np.isfinite(d), np.abs(d / np.where(same, 1.0, expected) - 1) < tol)  # NaN -> False


def complete_edges(faces: np.ndarray, edge_only: np.ndarray, side: float | None = None,
                   raw: np.ndarray | None = None, tol: float = 0.25) -> np.ndarray:
    """Complete edge-only faces with the block's winding normal from the nearest full face in time.

    A block with no full face in the whole session (a static block whose glyph always has the same
    two background corners) is completed from the ``raw`` corners along their colour-camera rays
    (:func:`square_from_rays`), kept where the result fits a square within ``tol``.
    """
    f = np.array(faces)
    full = np.isfinite(f).all(axis=(-1, -2))
    if side is None:
        side = _glyph_side(np.where(full[..., None, None], f, np.nan))
    a = (f[..., 1, :] - f[..., 0, :]) + (f[..., 2, :] - f[..., 3, :])
    b = (f[..., 3, :] - f[..., 0, :]) + (f[..., 2, :] - f[..., 1, :])
    m = _unit(np.cross(a, b))  # winding normal of full faces
    for blk in range(f.shape[1]):
        have = full[:, blk]
        need = np.nonzero(edge_only[:, blk])[0]
        if not len(need):
            continue
        if not have.any():
            if raw is not None:
                for k in need:
                    i = _edge_start(f[k, blk])
                    face = square_from_rays(raw[k, blk], i, side)  # the edge's corners are the raw ones
                    if np.isfinite(face).all() and _corner_fits(face, side, tol).all():
                        f[k, blk] = face
            continue
        src = np.nonzero(have)[0]
        near = src[np.clip(np.searchsorted(src, need), 0, len(src) - 1)]
        near2 = src[np.clip(np.searchsorted(src, need) - 1, 0, len(src) - 1)]
        near = np.where(np.abs(near2 - need) < np.abs(near - need), near2, near)
        for k, tk in zip(need, near):
            i = _edge_start(f[k, blk])
            j = (i + 1) % 4
            e = _unit(f[k, blk, j] - f[k, blk, i])
            n = m[tk, blk] - (m[tk, blk] @ e) * e
            n = _unit(n)
            step = np.cross(n, e) * side
            f[k, blk, (j + 1) % 4] = f[k, blk, j] + step
            f[k, blk, (i - 1) % 4] = f[k, blk, i] + step
    return f


def _edge_start(face: np.ndarray) -> int:
    """The first corner i of an edge-only face's good edge (i, i+1)."""
    i = int(np.nonzero(np.isfinite(face[:, 0]))[0][0])
    return 3 if not np.isfinite(face[(i + 1) % 4, 0]) else i  # the pair (3, 0)


def usable_faces(glyphs: np.ndarray) -> np.ndarray:
    """Cleaned and completed faces (T, 2, 4, 3); NaN where a block's face is unusable."""
    faces, edge_only = clean_faces(glyphs)
    return complete_edges(faces, edge_only, _glyph_side(glyphs), raw=np.asarray(glyphs, dtype=np.float64))


def face_frames(glyphs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per face: centre, outward normal (towards the camera), and the two edge directions a, b."""
    a = _unit((glyphs[..., 1, :] - glyphs[..., 0, :]) + (glyphs[..., 2, :] - glyphs[..., 3, :]))
    b = _unit((glyphs[..., 3, :] - glyphs[..., 0, :]) + (glyphs[..., 2, :] - glyphs[..., 1, :]))
    c = glyphs.mean(axis=-2)
    n = _unit(np.cross(a, b))
    n = np.where((np.sum(n * c, axis=-1) > 0)[..., None], -n, n)  # visible faces face the camera
    return c, n, a, b


def estimate_plane(glyphs: np.ndarray, rig: np.ndarray | None = None, block_size: float = BLOCK_SIZE,
                   rounds: int = 4, trim: float = 0.2) -> SupportPlane:
    """Estimate the support plane from block faces (and orient it with the rig).

    Args:
        glyphs: (T, 2, 4, 3) face corners in camera coordinates (NaN = unusable), cleaned.
        rig: (T, 13, 3) joints, used to check the normal points to the performer's upper body side.
        block_size: cube side in metres.
        rounds: re-classification / trimming rounds.
        trim: fraction of worst-fitting faces dropped each round.

    Returns:
        The plane; falls back to the camera's own horizontal (y up) if there are no usable faces.
    """
    c, n, a, b = face_frames(glyphs)
    ok = np.isfinite(c).all(-1) & np.isfinite(n).all(-1)
    c, n, a, b = c[ok], n[ok], a[ok], b[ok]
    up = np.array([0.0, 1.0, 0.0])
    if len(c) < 3:
        centre = c.mean(0) if len(c) else np.array([0.0, 0.0, 1.5])
        return _frame(up, centre - up * block_size, rig)
    keep = np.ones(len(c), bool)
    for _ in range(rounds):
        vert, horiz, resid = _classify(n, a, b, up)
        m = np.einsum("ki,kj->ij", vert[keep], vert[keep]) - sum(
            np.einsum("ki,kj->ij", h[keep], h[keep]) for h in horiz)
        w, v = np.linalg.eigh(m)
        up = v[:, -1] * (1.0 if v[1, -1] >= 0 else -1.0)  # up against gravity: camera +y
        _, _, resid = _classify(n, a, b, up)
        keep = resid <= np.quantile(resid, 1.0 - trim)
    centres = c - n * (block_size / 2)  # outward normal -> into the cube
    height = float(np.median(centres[keep] @ up)) - block_size / 2
    origin = np.median(centres[keep], axis=0)
    origin = origin - (origin @ up - height) * up
    return _frame(up, origin, rig)


def _classify(n, a, b, up):
    """Split each face's directions into vertical and horizontal ones given ``up``; residual per face."""
    top = np.abs(n @ up) > np.cos(np.pi / 4)
    a_vert = np.abs(a @ up) >= np.abs(b @ up)
    vert_edge = np.where(a_vert[:, None], a, b)
    horiz_edge = np.where(a_vert[:, None], b, a)
    vert = np.where(top[:, None], n, vert_edge)
    h1 = np.where(top[:, None], a, horiz_edge)
    h2 = np.where(top[:, None], b, n)
    resid = (1 - np.abs(vert @ up)) + np.abs(h1 @ up) + np.abs(h2 @ up)
    return vert, (h1, h2), resid


def _frame(up: np.ndarray, origin: np.ndarray, rig: np.ndarray | None) -> SupportPlane:
    if rig is not None:
        shoulders = rig[:, [1, 7], :].reshape(-1, 3)
        shoulders = shoulders[np.isfinite(shoulders).all(-1)]
        if len(shoulders) and float(np.median((shoulders - origin) @ up)) < 0:
            up = -up  # the performer's shoulders are above the table
    ex = np.array([1.0, 0.0, 0.0]) - up[0] * up  # camera x projected on the plane
    ex = ex / np.linalg.norm(ex)
    ey = np.cross(up, ex)
    return SupportPlane(np.asarray(origin, float), ex, ey, np.asarray(up, float))


def _fill(x: np.ndarray) -> np.ndarray:
    """Linear interpolation over NaN frames, edge values held; all-NaN columns become 0."""
    x = np.array(x, dtype=np.float64)
    flat = x.reshape(len(x), -1)
    t = np.arange(len(x))
    for j in range(flat.shape[1]):
        good = np.isfinite(flat[:, j])
        flat[:, j] = np.interp(t, t[good], flat[good, j]) if good.any() else 0.0
    return flat.reshape(x.shape)


def _smooth(x: np.ndarray, k: int) -> np.ndarray:
    if k <= 1 or len(x) < 2:
        return x
    pad = k // 2
    xp = np.concatenate([np.repeat(x[:1], pad, 0), x, np.repeat(x[-1:], pad, 0)])
    c = np.cumsum(np.concatenate([np.zeros_like(x[:1]), xp]), axis=0)
    return (c[k:] - c[:-k])[: len(x)] / k


def scene_tracks(session: LearningSession, block_size: float = BLOCK_SIZE,
                 smooth: int = SMOOTH) -> tuple[SceneTracks, SupportPlane]:
    """Project a session's active hand and blocks onto its estimated support plane.

    ``smooth``: frames of the centred moving average over positions, yaws and heights.
    """
    glyphs = usable_faces(session.glyphs)
    plane = estimate_plane(glyphs, session.rig, block_size)
    c, n, a, b = face_frames(glyphs)
    seen = np.isfinite(c).all(-1) & np.isfinite(n).all(-1)
    centres = plane.project(c - n * (block_size / 2))  # (T,2,3)
    n_pl = np.stack([n @ plane.ex, n @ plane.ey, n @ plane.ez], axis=-1)
    # yaw from the more horizontal edge, projected on the plane (mod pi/2)
    a_pl = np.stack([a @ plane.ex, a @ plane.ey, a @ plane.ez], axis=-1)
    b_pl = np.stack([b @ plane.ex, b @ plane.ey, b @ plane.ez], axis=-1)
    h = np.where((np.abs(a_pl[..., 2]) <= np.abs(b_pl[..., 2]))[..., None], a_pl, b_pl)
    yaw4 = 4 * np.arctan2(h[..., 1], h[..., 0])
    yaw_vec = _smooth(_fill(np.stack([np.cos(yaw4), np.sin(yaw4)], -1)), smooth)
    yaw = np.arctan2(yaw_vec[..., 1], yaw_vec[..., 0]) / 4
    xy = _smooth(_fill(centres[..., :2]), smooth)
    blocks = np.concatenate([xy, yaw[..., None]], axis=-1)
    normals = _smooth(_fill(n_pl), 3)
    heights = _smooth(_fill(centres[..., 2]), smooth)
    v = np.where((np.abs(a_pl[..., 2]) > np.abs(b_pl[..., 2]))[..., None], a_pl, b_pl)
    tilt = _smooth(_fill(np.sqrt(np.clip(1 - v[..., 2] ** 2, 0, 1))), 3)
    updirs = _smooth(_fill(np.stack([a @ plane.ez, b @ plane.ez, n @ plane.ez], axis=-1)), 3)
    hands = plane.project(session.rig[:, list(HAND_JOINTS), :])  # (T,2,3)
    hands_f = _smooth(_fill(hands), smooth)
    d = np.linalg.norm(hands_f[:, :, None, :2] - xy[:, None, :, :], axis=-1).min(-1)  # (T,2 hands)
    k = int(np.argmin(np.median(d, axis=0))) if len(d) else 0
    return SceneTracks(hands_f[:, k], blocks, normals, heights, tilt, updirs, seen, HAND_JOINTS[k]), plane
