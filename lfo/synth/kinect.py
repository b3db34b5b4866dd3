"""A Kinect-v2-like camera: what the capture tool would have recorded of true block poses.

The model follows what the real sessions show (``../shared/data/ecat``):

- Camera coordinates are Kinect camera space: metres, x to the sensor's left, y up, z the
  depth; the sensor stands on the far side of the table from the performer, 1.3-1.6 m from
  the table's centre, looking down at it.
- Each cube carries three glyphs (``markers.json``): one on its top and two on adjacent sides,
  as the real captures show (e.g. Shell: 521 on top, 426 and 303 on sides whose normals
  follow the right-hand rule about the top's). A face is seen only if it faces the camera,
  lies inside the field of view and is not hidden by the other cube; then it is detected with
  a probability that falls with the viewing angle, and less while a hand is on the cube.
  Detections persist for runs of frames, so faces drop in and out as in the captures.
- The 3-D corners are those of the glyph, a square of side :data:`GLYPH_SIDE` centred on the
  face, listed so that ``(c1 - c0) x (c2 - c1)`` is the outward normal (as in the real files),
  starting from a corner chosen by the face's orientation in the image; the 25 code bits are
  the glyph's prototype turned by the same number of quarter turns (codes as read are rotated).
- Noise: depth noise along the viewing ray growing with depth (about 1.5 mm at 1.2 m,
  2.5 mm at 2 m, as the real corners at rest), a fraction of a pixel of lateral noise, depth
  quantised to millimetres like the Kinect's; now and then a single-frame flicker (one
  corner or the whole face at a wrong depth) and corners with no depth (written ``-inf``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.core import constants
from lfo.core.constants import BLOCK_SIZE

#: Side of the square glyph on each cube face (metres). The real corners' edges measure
#: 0.0877 m (median over the SlideAround session); the capture reader may define it centrally.
GLYPH_SIDE: float = float(getattr(constants, "GLYPH_SIDE", 0.0875))

#: Kinect v2 field of view where depth and colour overlap: half-angles (rad), horizontal/vertical.
HALF_FOV = (math.radians(35.3), math.radians(26.9))
#: Nearest depth the Kinect v2 measures (metres).
MIN_DEPTH = 0.5
#: Colour camera focal length in pixels (1920 x 1080 image).
FOCAL_PX = 1060.0

#: Which glyph is on which face of each real cube, read from the captures (see module doc).
FACE_GLYPHS: dict[str, dict[str, str]] = {
    "Shell": {"top": "521", "+x": "426", "+y": "303"},
    "Stella Artois": {"top": "5", "+x": "477", "+y": "71"},
}

#: Face normals and in-face "up" directions in the cube's own frame.
_FACE_FRAMES = {
    "top": (np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])),
    "+x": (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])),
    "+y": (np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])),
}


#: The glyph prototypes (row-major 25 bits, 1 = white) of the two real cubes, as listed in the
#: capture tool's ``markers.json``; embedded so that synthetic data needs no shared files.
MARKERS: dict[str, dict[str, str]] = {
    "Shell": {"303": "1011110000010010111001110", "426": "1011101001010010100101001",
              "521": "0100110000100000100110111"},
    "Stella Artois": {"5": "1111100000110001100011000", "71": "0111110000110101101001010",
                      "477": "1010101010111111111110101"},
}


def load_markers(path: str | Path | None = None) -> dict[str, dict[str, str]]:
    """Glyph prototypes per block: ``markers.json`` at ``path``, else the embedded copy."""
    if path is None:
        return {k: dict(v) for k, v in MARKERS.items()}
    return json.loads(Path(path).read_text(encoding="utf-8-sig"))


def face_glyphs(name: str, markers: dict[str, dict[str, str]]) -> dict[str, str]:
    """The face -> glyph id assignment for block ``name`` (known cubes, else glyphs in order)."""
    if name in FACE_GLYPHS and set(FACE_GLYPHS[name].values()) <= set(markers.get(name, {})):
        return FACE_GLYPHS[name]
    ids = list(markers[name])
    if len(ids) < 3:
        raise ValueError(f"block {name!r} needs three glyphs in markers.json, has {ids}")
    return {"top": ids[0], "+x": ids[1], "+y": ids[2]}


@dataclass
class NoiseModel:
    """What goes wrong in a real capture, per face and frame (probabilities) or in metres."""

    depth_sigma0: float = 0.0009  # depth noise at zero depth (m) ...
    depth_sigma2: float = 0.0004  # ... plus this times depth squared
    pixel_sigma: float = 0.35  # lateral corner noise (pixels)
    flicker: float = 0.003  # a face at a wrong depth for one frame
    missing_depth: float = 0.006  # a face with one or two corners without depth (-inf)
    persistence: float = 0.8  # chance a face keeps last frame's detected/undetected state
    hand_top: float = 0.3  # detection factor for the top face while a hand is on the cube
    hand_side: float = 0.75  # ... and for the sides

    def depth_sigma(self, z: np.ndarray) -> np.ndarray:
        return self.depth_sigma0 + self.depth_sigma2 * np.asarray(z) ** 2


@dataclass
class Observation:
    """What the camera recorded of one block: one row per face seen (frames non-decreasing).

    ``corners`` are camera coordinates (metres) with ``-inf`` where depth was missing;
    ``codes`` are the 25 bits as read; ``glyphs`` the glyph id each face shows; ``truth``
    the noise-free corners; ``flicker`` marks the single-frame depth errors.
    """

    name: str
    frames: np.ndarray
    corners: np.ndarray
    codes: np.ndarray
    glyphs: list[str]
    truth: np.ndarray
    flicker: np.ndarray

    @property
    def missing_depth(self) -> np.ndarray:
        """(F,) bool: the face has a corner without depth."""
        return ~np.isfinite(self.corners).all(axis=(1, 2))


@dataclass
class KinectCamera:
    """A camera pose in the table frame plus the noise model.

    Attributes:
        position: (3,) camera centre in the table frame.
        rotation: (3, 3) camera -> table rotation; columns are the camera's x (left), y (up)
            and z (viewing direction) axes in table coordinates.
        noise: the noise model.
    """

    position: np.ndarray
    rotation: np.ndarray
    noise: NoiseModel = field(default_factory=NoiseModel)

    @classmethod
    def random(cls, rng: np.random.Generator, noise: NoiseModel | None = None) -> "KinectCamera":
        """A pose like the real set-up: opposite the performer (on the table's -y side),
        1.3-1.6 m from the table's centre, 28-36 degrees above it, the table in the middle of view."""
        dist = rng.uniform(1.3, 1.6)
        elev = math.radians(rng.uniform(28, 36))
        azim = math.radians(-90 + rng.normal(0, 8))
        pos = np.array([dist * math.cos(elev) * math.cos(azim), dist * math.cos(elev) * math.sin(azim),
                        dist * math.sin(elev)])
        yaw = azim + math.pi + math.radians(rng.normal(0, 3))  # look back at the table's centre
        pitch = elev + math.radians(rng.uniform(-4, 4))
        roll = math.radians(rng.normal(0, 1.5))
        fwd = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
        right = np.cross(fwd, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, fwd)
        right, up = right * math.cos(roll) + up * math.sin(roll), up * math.cos(roll) - right * math.sin(roll)
        rot = np.column_stack([-right, up, fwd])  # Kinect camera space: x left, y up, z forward
        return cls(pos, rot, noise or NoiseModel())

    # -- transforms -----------------------------------------------------------------------------
    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """Table-frame points (..., 3) -> camera coordinates (..., 3)."""
        return (np.asarray(points, float) - self.position) @ self.rotation

    def to_table(self, points: np.ndarray) -> np.ndarray:
        """Camera coordinates (..., 3) -> table-frame points (..., 3)."""
        return np.asarray(points, float) @ self.rotation.T + self.position

    def in_view(self, points: np.ndarray, margin: float = 0.9) -> np.ndarray:
        """(N,) bool: table points (N, 3) lie within ``margin`` of the field of view, not too near."""
        p = self.to_camera(points)
        z = p[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            ok = (z > MIN_DEPTH) & (np.abs(p[..., 0] / z) < math.tan(HALF_FOV[0] * margin))
            ok &= np.abs(p[..., 1] / z) < math.tan(HALF_FOV[1] * margin)
        return ok

    @property
    def ground_xy(self) -> np.ndarray:
        """(2,) the camera's position projected onto the table plane."""
        return self.position[:2].copy()

    def block_in_view(self, xy: np.ndarray, block_size: float = BLOCK_SIZE) -> np.ndarray:
        """(N,) bool: cubes standing at table points (N, 2) are comfortably in view."""
        xy = np.atleast_2d(xy)
        return self.in_view(np.column_stack([xy, np.full(len(xy), block_size / 2)]), margin=0.85)

    # -- observing --------------------------------------------------------------------------------
    def observe(self, name: str, poses: np.ndarray, other: np.ndarray, rng: np.random.Generator,
                markers: dict[str, dict[str, str]], hand: np.ndarray | None = None,
                hidden: np.ndarray | None = None, block_size: float = BLOCK_SIZE) -> Observation:
        """Record one block over a session.

        Args:
            name: the block's name (selects its glyphs).
            poses: (T, 3) true poses of this block; ``other``: (T, 3) of the other block.
            rng: random generator (noise and detections).
            markers: glyph prototypes per block (:func:`load_markers`).
            hand: (T,) bool, a hand is on this block; hidden: (T,) bool, it is not visible at all.
            block_size: cube side.

        Returns:
            The faces seen, frame by frame.
        """
        T = len(poses)
        hand = np.zeros(T, bool) if hand is None else np.asarray(hand, bool)
        hidden = np.zeros(T, bool) if hidden is None else np.asarray(hidden, bool)
        glyphs = face_glyphs(name, markers)
        rows = []
        for face, gid in glyphs.items():
            corners, normal = glyph_corners(poses, face, block_size)  # (T, 4, 3), (T, 3)
            centre = corners.mean(axis=1)
            ray = self.position - centre
            dist = np.linalg.norm(ray, axis=1)
            cos = (normal * ray).sum(axis=1) / dist
            visible = (cos > 0.15) & ~hidden & self.in_view(corners.reshape(-1, 3), margin=1.0).reshape(T, 4).all(1)
            visible &= ~ray_hits_cube(centre, self.position, other, block_size)
            p = np.clip((cos - 0.22) / 0.45, 0.0, 0.97)
            p = np.where(hand, p * (self.noise.hand_top if face == "top" else self.noise.hand_side), p)
            detected = visible & (p > 0) & _persistent(rng, p, self.noise.persistence)
            idx = np.flatnonzero(detected)
            if idx.size:
                rows.append((idx, corners[idx], gid))
        return self._record(name, rows, markers[name], rng)

    def _record(self, name, rows, prototypes, rng) -> Observation:
        if not rows:
            empty = np.zeros((0, 4, 3))
            return Observation(name, np.zeros(0, int), empty, np.zeros((0, 25), np.uint8), [], empty, np.zeros(0, bool))
        frames = np.concatenate([r[0] for r in rows])
        truth_tab = np.concatenate([r[1] for r in rows])
        gids = [g for r in rows for g in [r[2]] * len(r[0])]
        order = np.argsort(frames, kind="stable")
        frames, truth_tab = frames[order], truth_tab[order]
        gids = [gids[i] for i in order]
        truth = self.to_camera(truth_tab)
        # start the listing at the corner that is second from the top of the image
        top = np.argmax(truth[:, :, 1] / truth[:, :, 2], axis=1)
        shift = (top - 1) % 4
        idx = (np.arange(4)[None, :] + shift[:, None]) % 4
        truth = np.take_along_axis(truth, idx[:, :, None], axis=1)
        turned = {(g, k): np.rot90(_bits(prototypes[g]), k).ravel() for g in set(gids) for k in range(4)}
        codes = np.stack([turned[g, k] for g, k in zip(gids, shift.tolist())])
        noisy, flicker = self._noisy(truth, rng)
        return Observation(name, frames, noisy, codes.astype(np.uint8), gids, truth, flicker)

    def _noisy(self, truth: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Noisy corners (F, 4, 3) of true camera corners, and the flicker mask."""
        nm, F = self.noise, len(truth)
        z = truth[:, :, 2]
        ray = truth / z[:, :, None]
        ray[:, :, :2] += rng.normal(0, nm.pixel_sigma / FOCAL_PX, (F, 4, 2))
        depth = z + rng.normal(0, 1, (F, 4)) * nm.depth_sigma(z)
        flicker = rng.random(F) < nm.flicker
        whole = rng.random(F) < 0.5
        for i in np.flatnonzero(flicker):  # a wrong depth for one frame: the whole face or one corner
            if whole[i]:
                depth[i] += rng.uniform(0.06, 0.25) * rng.choice([-1, 1])
            else:
                depth[i, rng.integers(4)] += rng.uniform(0.08, 0.4)
        depth = np.round(depth, 3)  # the Kinect measures depth in millimetres
        out = ray * depth[:, :, None]
        missing = np.flatnonzero(rng.random(F) < nm.missing_depth)
        for i in missing:  # the first one or two corners fell on a pixel without depth
            out[i, : rng.integers(1, 3)] = -np.inf
        return out, flicker


def glyph_corners(poses: np.ndarray, face: str, block_size: float = BLOCK_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Table-frame glyph corners (T, 4, 3) and outward normals (T, 3) of one face of cubes at poses (T, 3).

    Corners run counter-clockwise seen from outside the face, starting top-left (the
    glyph's own orientation); ``(c1 - c0) x (c2 - c1)`` is the outward normal.
    """
    poses = np.asarray(poses, float)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    R = np.zeros((len(poses), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    n_loc, up_loc = _FACE_FRAMES[face]
    right_loc = np.cross(up_loc, n_loc)
    h = GLYPH_SIDE / 2
    local = np.stack([h * (-right_loc + up_loc), h * (-right_loc - up_loc), h * (right_loc - up_loc),
                      h * (right_loc + up_loc)]) + n_loc * block_size / 2 + np.array([0, 0, block_size / 2])
    corners = np.einsum("tij,kj->tki", R, local) + np.column_stack([poses[:, :2], np.zeros(len(poses))])[:, None, :]
    return corners, np.einsum("tij,j->ti", R, n_loc)


def ray_hits_cube(points: np.ndarray, eye: np.ndarray, cubes: np.ndarray, block_size: float = BLOCK_SIZE) -> np.ndarray:
    """(T,) bool: the segment from ``points`` (T, 3) to ``eye`` (3,) passes through the cube at poses (T, 3)."""
    c, s = np.cos(cubes[:, 2]), np.sin(cubes[:, 2])

    def local(p):
        d = p[..., :2] - cubes[:, :2]
        return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], p[..., 2] - block_size / 2], axis=-1)

    a, b = local(points), local(np.broadcast_to(eye, points.shape))
    d = b - a
    h = block_size / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-h - a) / d, (h - a) / d
    tmin = np.nanmax(np.where(d == 0, np.where(np.abs(a) <= h, -np.inf, np.inf), np.minimum(t1, t2)), axis=1)
    tmax = np.nanmin(np.where(d == 0, np.where(np.abs(a) <= h, np.inf, -np.inf), np.maximum(t1, t2)), axis=1)
    return (tmax >= np.maximum(tmin, 1e-6)) & (tmin <= 1.0)


def _persistent(rng: np.random.Generator, p: np.ndarray, keep: float) -> np.ndarray:
    """Bernoulli(p_t) detections that persist: each frame re-draws with chance 1 - ``keep``."""
    T = len(p)
    redraw = rng.random(T) >= keep
    redraw[0] = True
    draws = rng.random(T) < p
    last = np.maximum.accumulate(np.where(redraw, np.arange(T), 0))
    return draws[last]


def _bits(code: str) -> np.ndarray:
    return np.array([int(ch) for ch in code], dtype=np.uint8).reshape(5, 5)
