"""Features for the manner x path event recordings: hand and two blocks on an estimated support plane.

The scene on its estimated support plane comes from :mod:`lfo.capture.event_scene` (the
reconstruction from glyph faces is capture's job). The qualitative relations (cardinal
direction, qualitative distance, QTC_C, moving-or-static) for hand-block 0, hand-block 1 and
block 0-block 1 reuse the point primitives of :mod:`lfo.features.qsr`. Rolling is told from sliding by the glyph frame's vertical components
(edge a, edge b, normal): a slide only turns the face about the vertical, a roll tips it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo.capture.ecat_learning import LearningSession
from lfo.capture.event_scene import SceneTracks, scene_tracks
from lfo.core.constants import BLOCK_SIZE
from lfo.features.qsr import CARDIR_LABELS as CARDIR
from lfo.features.qsr import QSRParams, argd, cardir, mos, qtc_c
from lfo.utils.errors import InputError

#: The qualitative distance bins (block sizes) are the progress features' (``QSRParams().argd``).
_QSR = QSRParams()
_PAIRS = (("hand", "b0"), ("hand", "b1"), ("b0", "b1"))
#: The feature sets of the event recordings (the end-state relations of ``qual_rel`` are the
#: blocks' footprints on a table, which these scenes do not have).
EVENT_FEATURE_SETS: tuple[str, ...] = ("qual", "quant", "both")


def check_set(feature_set: str) -> str:
    """``feature_set`` if it is one of :data:`EVENT_FEATURE_SETS`; InputError otherwise."""
    if feature_set not in EVENT_FEATURE_SETS:
        raise InputError(f"unknown event feature set {feature_set!r}; expected one of {', '.join(EVENT_FEATURE_SETS)}")
    return feature_set


@dataclass(frozen=True)
class EventParams:
    """Thresholds of the qualitative relations (metres per frame where a rate)."""

    mos: float = 0.004
    qtc: float = 0.003
    roll: float = 0.15  # per frame change of the face frame's vertical components counted as "rolling"
    low_hand: float = 1.5  # block sizes: hand height counted as "low" (at the blocks)
    smooth: int = 5  # frames of the centred moving average over positions


# ----------------------------------------------------------------------------- feature vectors
def _onehot(labels: np.ndarray, vocab) -> np.ndarray:
    return (np.asarray(labels)[:, None] == np.asarray(vocab)[None, :]).astype(np.float32)


def _changed(labels: np.ndarray) -> np.ndarray:
    return np.r_[0.0, (labels[1:] != labels[:-1]).astype(np.float32)]


def _points(tr: SceneTracks) -> dict[str, np.ndarray]:
    return {"hand": tr.hand[:, :2], "b0": tr.blocks[:, 0, :2], "b1": tr.blocks[:, 1, :2]}


def _hand_side(tr: SceneTracks, threshold: float) -> np.ndarray:
    """Per block: +1 hand ahead of the moving block (pulling side), -1 behind it (pushing side), 0 block static."""
    out = []
    for blk in (0, 1):
        xy = tr.blocks[:, blk, :2]
        v = np.concatenate([np.zeros((1, 2)), np.diff(xy, axis=0)])
        side = np.sign(((tr.hand[:, :2] - xy) * v).sum(-1))
        out.append(np.where(np.linalg.norm(v, axis=-1) > threshold, side, 0.0))
    return np.stack(out, -1).astype(np.float32)


def roll_rate(tr: SceneTracks) -> np.ndarray:
    """Per block (T, 2): summed absolute change of the face frame's vertical components; frame 0 = 0."""
    return np.concatenate([np.zeros((1, 2)), np.abs(np.diff(tr.updirs, axis=0)).sum(-1)])


def _rotation_rate(normals: np.ndarray) -> np.ndarray:
    """Angle (rad/frame) between consecutive face normals, per block; frame 0 = 0."""
    cos = np.clip((normals[1:] * normals[:-1]).sum(-1), -1, 1)
    return np.concatenate([np.zeros((1, normals.shape[1])), np.arccos(cos)])


def qualitative(tr: SceneTracks, block_size: float = BLOCK_SIZE, params: EventParams = EventParams()) -> np.ndarray:
    """Qualitative relations per frame (T, D_qual) as one-hot / {-1,0,1} numbers."""
    pts = _points(tr)
    thr = {k: v * block_size for k, v in _QSR.argd.items()}
    cols = []
    for a, b in _PAIRS:
        cd = cardir(pts[a], pts[b])
        ad = argd(np.linalg.norm(pts[a] - pts[b], axis=-1), thr)
        cols += [_onehot(cd, CARDIR), _onehot(ad, _QSR.argd_labels),
                 qtc_c(pts[a], pts[b], params.qtc).astype(np.float32),  # frame 0: all 0
                 _changed(cd)[:, None], _changed(ad)[:, None]]
    for k in ("hand", "b0", "b1"):
        cols.append((mos(pts[k], params.mos) == "m").astype(np.float32)[:, None])  # frame 0 "" = static
    cols.append((roll_rate(tr) > params.roll).astype(np.float32))
    cols.append((tr.hand[:, 2:3] < params.low_hand * block_size).astype(np.float32))
    cols.append(_hand_side(tr, params.mos))
    return np.concatenate(cols, axis=1)


def quantitative(tr: SceneTracks, block_size: float = BLOCK_SIZE) -> np.ndarray:
    """Quantitative features per frame (T, D_quant), in block sizes (and per frame for rates)."""
    s = block_size
    pts = _points(tr)
    diff = lambda x: np.concatenate([np.zeros_like(x[:1]), np.diff(x, axis=0)])  # noqa: E731
    yaw4 = 4 * tr.blocks[..., 2]
    cols = [tr.hand / s, tr.blocks[:, 0, :2] / s, tr.blocks[:, 1, :2] / s,
            np.cos(yaw4), np.sin(yaw4), tr.normals[..., 2],
            diff(tr.hand) / s * 10, diff(tr.blocks[:, 0, :2]) / s * 10, diff(tr.blocks[:, 1, :2]) / s * 10,
            _rotation_rate(tr.normals) * 10]
    for a, b in _PAIRS:
        off = pts[a] - pts[b]
        dist = np.linalg.norm(off, axis=-1, keepdims=True)
        cols += [off / s, dist / s, diff(dist) / s * 10]
    cols += [tr.heights / s, diff(tr.heights) / s * 10, tr.normals[..., 0], tr.normals[..., 1], tr.tilt,
             tr.updirs[..., 0], tr.updirs[..., 1], roll_rate(tr) * 5]
    for blk in (0, 1):  # the hand's offset along / across the block's motion
        v = diff(tr.blocks[:, blk, :2])
        vn = v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-3)
        off = (tr.hand[:, :2] - tr.blocks[:, blk, :2]) / s
        cols.append(np.stack([(off * vn).sum(-1), off[:, 0] * vn[:, 1] - off[:, 1] * vn[:, 0]], -1))
    return np.concatenate(cols, axis=1).astype(np.float32)


def feature_names(feature_set: str = "both") -> list[str]:
    """Names of the columns :func:`session_features` returns for ``feature_set``."""
    check_set(feature_set)
    qual: list[str] = []
    for a, b in _PAIRS:
        p = f"{a}-{b}"
        qual += [f"{p}.cardir={c}" for c in CARDIR] + [f"{p}.argd={k}" for k in _QSR.argd_labels]
        qual += [f"{p}.qtc{q}" for q in (1, 2, 4, 5)] + [f"{p}.cardir_changed", f"{p}.argd_changed"]
    qual += ["hand.mos", "b0.mos", "b1.mos", "b0.rolling", "b1.rolling", "hand.low", "hand.ahead_of_b0",
             "hand.ahead_of_b1"]
    quant = ["hand.x", "hand.y", "hand.h", "b0.x", "b0.y", "b1.x", "b1.y", "b0.cos4yaw", "b1.cos4yaw",
             "b0.sin4yaw", "b1.sin4yaw", "b0.normal_up", "b1.normal_up", "hand.dx", "hand.dy", "hand.dh",
             "b0.dx", "b0.dy", "b1.dx", "b1.dy", "b0.rot_rate", "b1.rot_rate"]
    for a, b in _PAIRS:
        quant += [f"{a}-{b}.dx", f"{a}-{b}.dy", f"{a}-{b}.dist", f"{a}-{b}.ddist"]
    quant += ["b0.height", "b1.height", "b0.dheight", "b1.dheight", "b0.normal_x", "b1.normal_x", "b0.normal_y",
              "b1.normal_y", "b0.tilt", "b1.tilt", "b0.a_up", "b1.a_up", "b0.b_up", "b1.b_up",
              "b0.roll_rate", "b1.roll_rate", "hand-b0.along", "hand-b0.across", "hand-b1.along", "hand-b1.across"]
    return {"qual": qual, "quant": quant, "both": qual + quant}[feature_set]


def session_features(session: LearningSession, feature_set: str = "both", block_size: float = BLOCK_SIZE,
                     params: EventParams = EventParams()) -> np.ndarray:
    """Per-frame features (T, D) float32 of one session for ``feature_set`` in qual | quant | both."""
    check_set(feature_set)
    tr, _ = scene_tracks(session, block_size, params.smooth)
    parts = []
    if feature_set in ("qual", "both"):
        parts.append(qualitative(tr, block_size, params))
    if feature_set in ("quant", "both"):
        parts.append(quantitative(tr, block_size))
    return np.concatenate(parts, axis=1).astype(np.float32)
