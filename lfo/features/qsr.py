"""Qualitative spatial relations with QSRLib's semantics, vectorised over frames (pure numpy).

QSRLib (strands-project/strands_qsr_lib) computes relations one timestep at a time in Python;
here every primitive is elementwise over any leading shape, so a (N, T) batch costs one call.
The primitives take plain points, so they serve any pair (block-block, hand-block).

Relations (A = first point, B = second point; +y north, +x east; "A is n of B"):

=========  ==============================================================================
cardir     ``n ne e se s sw w nw eq``: 45-degree sectors centred on the compass directions,
           from the centres of the two footprints (QSRLib ``cardir``: the angle of the
           B - A vector, offset by 22.5 degrees, floored into 8 bins). ``eq`` when the centres
           coincide within ``eq_tol`` metres (QSRLib: exactly equal).
mos        ``m``/``s`` per point: moved more than ``threshold`` metres since the previous frame
           (QSRLib ``mos`` with its quantisation factor; strict ``>``). No value on the first
           frame (no previous frame).
argd       the label of the smallest threshold the centre distance does not exceed
           (QSRLib ``argd``: ``d <= threshold``, thresholds sorted by value), the largest label
           for distances beyond every threshold.
qtccs      QTC_C ``q1,q2,q4,q5`` in {-1, 0, +1}: q1 (q2) = does A (B) move toward (-) or away
           from (+) the other's previous position, q4 (q5) = does A (B) move to the left (-)
           or right (+) of the directed line A->B (B->A) through the previous positions; a
           component is 0 unless the point moved more than ``quantum`` metres off the double
           cross's line (QSRLib ``qtccs`` with ``quantisation_factor``; strict ``>``).
orient     ``aligned oblique diagonal``: the yaw of A relative to B modulo 90 degrees (a square
           looks the same every quarter turn), 0-45 degrees, binned like argd (the smallest
           threshold it does not exceed: aligned <= 20, oblique <= 35, diagonal beyond).
           Not in QSRLib (it has no relation of the blocks' orientations).
rcc        ``dc ec po``: the two *footprints* (oriented squares), in RCC8's vocabulary:
           disconnected, externally connected (the gap between them, or how far they
           interpenetrate, within ``touch`` block sizes: tracking noise of two touching cubes),
           partially overlapping (deeper). QSRLib's ``rcc8`` relates axis-aligned bounding
           boxes; two rotated squares' boxes touch while the squares are apart, so the exact
           footprints are used, and eq / tpp / ntpp (and inverses) cannot happen between two
           solid cubes of one size (they would be inside one another), so they are po here.
=========  ==============================================================================

Decisions where QSRLib is subtle (documented in docs/features.md):

* First frame: QSRLib emits QTC and mos from the second timestep on; we keep one entry per
  frame and mark the first ``None`` (``null`` in JSON) unless the caller gives the frame before
  (``prev``), which makes a continuation equal to the whole sequence.
* No collapsing of equal adjacent QTC states and no "validate" insertion of intermediate
  states (QSRLib's ``no_collapse=True, validate=False``): frames stay aligned with poses.
* Coincident previous positions (the double cross is undefined): every QTC component is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from lfo.core import footprints
from lfo.core.constants import BLOCK_SIZE
from lfo.utils.errors import InputError

#: QSRLib's cardir relations, in its order (index = code returned by :func:`cardir_index`).
CARDIR_LABELS: tuple[str, ...] = ("n", "ne", "e", "se", "s", "sw", "w", "nw", "eq")
#: QSRLib's bin order for floor((atan2(dx, dy) deg + 22.5) / 45) with (dx, dy) = B - A.
_CARDIR_BIN_TO_INDEX = np.array([4, 5, 6, 7, 0, 1, 2, 3], dtype=np.int8)  # s sw w nw n ne e se
#: Index of ``eq`` in :data:`CARDIR_LABELS`.
CARDIR_EQ = 8
#: Centres closer than this (metres) are the same place (``eq``); QSRLib tests exact equality.
EQ_TOLERANCE = 1e-9
#: QTC symbols for the codes -1, 0, +1.
QTC_SYMBOLS = {-1: "-", 0: "0", 1: "+"}
#: mos labels.
MOS_LABELS: tuple[str, str] = ("m", "s")
#: rcc labels (RCC8's names for the relations two solid cubes can be in).
RCC_LABELS: tuple[str, str, str] = ("dc", "ec", "po")


@dataclass
class QSRParams:
    """Thresholds of the qualitative relations.

    Attributes:
        argd: label -> distance threshold in block sizes (QSRLib ``qsr_relations_and_values``,
            scaled by the block size); sorted by value when used.
        mos: moving-or-static threshold, metres per frame.
        qtc: QTC_C quantisation factor, metres per frame.
        orient: label -> upper bound of the relative yaw mod 90 degrees (degrees, up to 45).
        touch: block sizes of gap (or interpenetration) within which two footprints touch (rcc ``ec``).
    """

    argd: dict[str, float] = field(default_factory=lambda: {"close": 1.5, "near": 3.0, "far": 6.0})
    mos: float = 0.005
    qtc: float = 0.005
    orient: dict[str, float] = field(default_factory=lambda: {"aligned": 20.0, "oblique": 35.0, "diagonal": 45.0})
    touch: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.argd, Mapping) or not self.argd:
            raise InputError(f"argd: expected a mapping label -> threshold in block sizes, got {self.argd!r}")
        argd = {}
        for label, value in self.argd.items():
            v = _number(value, f"argd.{label}")
            if not v > 0:
                raise InputError(f"argd.{label}: expected a positive threshold in block sizes, got {value!r}")
            argd[str(label)] = v
        values = sorted(argd.values())
        if len(set(values)) != len(values):
            raise InputError(f"argd: thresholds must be distinct, got {argd}")
        self.argd = argd
        if not isinstance(self.orient, Mapping) or not self.orient:
            raise InputError(f"orient: expected a mapping label -> degrees (0-45], got {self.orient!r}")
        orient = {str(k): _number(v, f"orient.{k}") for k, v in self.orient.items()}
        bounds = sorted(orient.values())
        if len(set(bounds)) != len(bounds) or bounds[0] <= 0 or bounds[-1] < 45:
            raise InputError(f"orient: distinct bounds in (0, 45] degrees, the last 45 (every yaw has a label), "
                             f"got {orient}")
        self.orient = orient
        for name in ("mos", "qtc", "touch"):
            v = _number(getattr(self, name), name)
            if not v >= 0:
                raise InputError(f"{name}: expected a threshold >= 0 in metres per frame, got {v!r}")
            setattr(self, name, v)

    @property
    def argd_labels(self) -> tuple[str, ...]:
        """argd labels sorted by threshold (QSRLib's order)."""
        return tuple(k for k, _ in sorted(self.argd.items(), key=lambda kv: kv[1]))

    @property
    def argd_values(self) -> tuple[float, ...]:
        """argd thresholds in block sizes, ascending."""
        return tuple(sorted(self.argd.values()))

    @property
    def orient_labels(self) -> tuple[str, ...]:
        """orient labels sorted by bound."""
        return tuple(k for k, _ in sorted(self.orient.items(), key=lambda kv: kv[1]))

    @property
    def orient_values(self) -> tuple[float, ...]:
        """orient bounds in degrees, ascending."""
        return tuple(sorted(self.orient.values()))

    def to_json(self) -> dict:
        """The ``params`` object of ``lfo.qsr/1``."""
        return {"argd": {k: self.argd[k] for k in self.argd_labels}, "mos": self.mos, "qtc": self.qtc,
                "orient": {k: self.orient[k] for k in self.orient_labels}, "touch": self.touch}

    @classmethod
    def from_mapping(cls, cfg: Mapping | None) -> "QSRParams":
        """Build from a config mapping with keys ``argd``, ``mos``, ``qtc`` (missing = default)."""
        if cfg is None:
            return cls()
        kw = {}
        for name in ("argd", "orient"):
            if cfg.get(name) is not None:
                kw[name] = dict(cfg[name])
        for name in ("mos", "qtc", "touch"):
            if cfg.get(name) is not None:
                kw[name] = cfg[name]
        return cls(**kw)


def _number(value, where: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{where}: expected a finite number, got {value!r}")
    return v


# --------------------------------------------------------------------------- cardinal direction
def cardir_index(a_xy, b_xy, eq_tol: float = EQ_TOLERANCE) -> np.ndarray:
    """Cardinal direction of A relative to B as codes into :data:`CARDIR_LABELS`.

    Args:
        a_xy, b_xy: centres, shape (..., 2), metres.
        eq_tol: centres within this distance are ``eq``.

    Returns:
        int8 array of shape (...), 0..8.
    """
    a_xy, b_xy = np.asarray(a_xy, float), np.asarray(b_xy, float)
    dx = b_xy[..., 0] - a_xy[..., 0]
    dy = b_xy[..., 1] - a_xy[..., 1]
    angle = np.degrees(np.arctan2(dx, dy)) + 22.5
    angle = np.where(angle < 0.0, angle + 360.0, angle)
    bins = np.floor(angle / 45.0).astype(np.int64) % 8
    out = _CARDIR_BIN_TO_INDEX[bins]
    return np.where(np.hypot(dx, dy) <= eq_tol, np.int8(CARDIR_EQ), out).astype(np.int8)


def cardir(a_xy, b_xy, eq_tol: float = EQ_TOLERANCE) -> np.ndarray:
    """Cardinal direction of A relative to B ("A is n of B") as QSRLib labels, shape (...)."""
    return np.asarray(CARDIR_LABELS)[cardir_index(a_xy, b_xy, eq_tol)]


# --------------------------------------------------------------------------- qualitative distance
def argd_index(dist, thresholds: Sequence[float]) -> np.ndarray:
    """Index of the smallest threshold ``dist`` does not exceed; the last index beyond all.

    Args:
        dist: distances, any shape.
        thresholds: ascending thresholds, same unit as ``dist``.
    """
    th = np.asarray(thresholds, float)
    if th.ndim != 1 or th.size == 0 or np.any(np.diff(th) <= 0):
        raise InputError(f"argd thresholds: expected distinct ascending numbers, got {list(thresholds)}")
    idx = np.searchsorted(th, np.asarray(dist, float), side="left")  # first th >= d, i.e. d <= th
    return np.minimum(idx, th.size - 1).astype(np.int8)


def argd(dist, thresholds: Mapping[str, float] | Sequence[tuple[str, float]]) -> np.ndarray:
    """QSRLib argd labels for distances; ``thresholds`` maps label -> value (same unit)."""
    items = sorted(dict(thresholds).items(), key=lambda kv: kv[1])
    labels = np.asarray([k for k, _ in items])
    return labels[argd_index(dist, [v for _, v in items])]


# --------------------------------------------------------------------------- moving or static
def _previous(xy: np.ndarray, prev) -> tuple[np.ndarray, bool]:
    """The point one frame earlier for every frame (frame 0: ``prev`` or itself)."""
    first = xy[..., :1, :] if prev is None else np.asarray(prev, float)[..., None, :]
    return np.concatenate([first, xy[..., :-1, :]], axis=-2), prev is not None


def moving_code(xy, threshold: float, prev=None) -> np.ndarray:
    """1 = moving, 0 = static, -1 = unknown (first frame without ``prev``); shape (..., T).

    Args:
        xy: positions (..., T, 2), metres.
        threshold: metres per frame; moving means displacement > threshold.
        prev: the position before ``xy[..., 0, :]``, shape (..., 2), if known.
    """
    xy = np.asarray(xy, float)
    before, known = _previous(xy, prev)
    code = (np.hypot(*np.moveaxis(xy - before, -1, 0)) > threshold).astype(np.int8)
    if not known and code.shape[-1]:
        code[..., 0] = -1
    return code


def mos(xy, threshold: float, prev=None) -> np.ndarray:
    """QSRLib mos labels ``m``/``s`` per frame; ``""`` on a first frame without ``prev``."""
    return np.asarray(["s", "m", ""])[moving_code(xy, threshold, prev)]  # code -1 -> ""


# --------------------------------------------------------------------------- QTC_C
def qtc_pairwise(a0, b0, a1, b1, quantum: float) -> np.ndarray:
    """QTC_C (q1, q2, q4, q5) for a move of A from a0 to a1 and B from b0 to b1.

    The double cross is built on the previous positions (a0, b0), as QSRLib does. All inputs
    (..., 2); returns int8 (..., 4).
    """
    return np.moveaxis(qtc_symbols(a0, b0, a1, b1, quantum), 0, -1)


def qtc_symbols(a0, b0, a1, b1, quantum: float) -> np.ndarray:
    """:func:`qtc_pairwise` with the four symbols first: int8 (4, ...), each -1, 0 or 1."""
    a0, b0, a1, b1 = (np.asarray(v, float) for v in (a0, b0, a1, b1))
    d = b0 - a0
    norm = np.hypot(d[..., 0], d[..., 1])
    ok = norm > 0
    safe = np.where(ok, norm, 1.0)
    ux, uy = d[..., 0] / safe, d[..., 1] / safe
    da, db = a1 - a0, b1 - b0
    # Distance constraints: displacement along the A->B line. A toward B = -, B toward A = -.
    along_a = da[..., 0] * ux + da[..., 1] * uy
    along_b = -(db[..., 0] * ux + db[..., 1] * uy)
    # Side constraints: cross(u, displacement) > 0 is left of the directed line = -.
    side_a = ux * da[..., 1] - uy * da[..., 0]  # line A->B
    side_b = -(ux * db[..., 1] - uy * db[..., 0])  # line B->A
    out = np.empty((4,) + norm.shape, dtype=np.int8)
    for j, v in enumerate((along_a, along_b, side_a, side_b)):
        np.subtract(v < -quantum, v > quantum, out=out[j], dtype=np.int8)  # > quantum: -, < -quantum: +
    out[:, ~ok] = 0
    return out


def qtc_c(a_xy, b_xy, quantum: float, prev_a=None, prev_b=None) -> np.ndarray:
    """QTC_C per frame for points A (k) and B (l): int8 (..., T, 4) = (q1, q2, q4, q5).

    Frame t relates the move from t-1 to t; frame 0 uses ``prev_a``/``prev_b`` when given
    (both or neither) and is all 0 otherwise (callers show it as ``None``).
    """
    a_xy, b_xy = np.asarray(a_xy, float), np.asarray(b_xy, float)
    if (prev_a is None) != (prev_b is None):
        raise ValueError("qtc_c: give both prev_a and prev_b, or neither")
    a0, _ = _previous(a_xy, prev_a)
    b0, _ = _previous(b_xy, prev_b)
    return qtc_pairwise(a0, b0, a_xy, b_xy, quantum)


def qtc_strings(codes) -> list[str]:
    """QSRLib's ``qtccs`` strings (``"-,0,+,0"``) for codes (..., 4), flattened to a list."""
    codes = np.asarray(codes).reshape(-1, 4)
    return [",".join(QTC_SYMBOLS[int(c)] for c in row) for row in codes]


# --------------------------------------------------------------------------- relative orientation
def relative_yaw(theta_a, theta_b) -> np.ndarray:
    """|yaw of A - yaw of B| modulo 90 degrees, in degrees [0, 45] (a square repeats every quarter turn)."""
    d = (np.asarray(theta_a, float) - np.asarray(theta_b, float) + math.pi / 4) % (math.pi / 2) - math.pi / 4
    return np.degrees(np.abs(d))


#: Degrees of float noise a relative yaw may exceed a bound by and still be within it (wrapping
#: the yaw difference to a quarter turn rounds: 20 degrees can come out as 20.000000000000004).
ORIENT_EPS = 1e-9


def orient_index(theta_a, theta_b, bounds: Sequence[float]) -> np.ndarray:
    """Index of the smallest bound (degrees, ascending) the relative yaw does not exceed: int8 (...)."""
    b = np.asarray(bounds, float)
    idx = np.searchsorted(b, relative_yaw(theta_a, theta_b) - ORIENT_EPS, side="left")
    return np.minimum(idx, b.size - 1).astype(np.int8)


def orient(theta_a, theta_b, params: QSRParams | None = None) -> np.ndarray:
    """orient labels (``aligned``, ...) of A relative to B, shape (...)."""
    params = params or QSRParams()
    return np.asarray(params.orient_labels)[orient_index(theta_a, theta_b, params.orient_values)]


# --------------------------------------------------------------------------- contact (RCC)
def rcc_index(pose_a, pose_b, size: float, touch: float = 0.1) -> np.ndarray:
    """RCC of the two footprints as codes into :data:`RCC_LABELS` (0 dc, 1 ec, 2 po): int8 (...).

    Touching (``ec``) = the squares' separation along their best separating axis
    (:func:`lfo.core.footprints.separation`) within ``touch`` block sizes either way: a gap that
    small, or an interpenetration that shallow (tracking noise of two touching cubes). Deeper is
    ``po``, further ``dc``. (Corner to corner the exact gap can be up to 1.41 times the axis gap.)

    Args:
        pose_a, pose_b: (..., 3) poses (x, y, theta) of two squares of side ``size`` (metres).
        touch: block sizes of gap, or of interpenetration, that still count as touching.
    """
    pose_a, pose_b = np.broadcast_arrays(np.asarray(pose_a, float), np.asarray(pose_b, float))
    tol = touch * size
    d = np.hypot(pose_a[..., 0] - pose_b[..., 0], pose_a[..., 1] - pose_b[..., 1])
    # Beyond sqrt(2) size + tol no two squares of this size come within tol; within size - tol
    # their inscribed circles already overlap by more than tol, and the squares contain them.
    out = np.where(d < size - tol, np.int8(2), np.int8(0))
    near = (d >= size - tol) & (d <= size * math.sqrt(2) + tol)
    if near.any():
        sep = footprints.separation(pose_a[near], pose_b[near], size)
        out[near] = np.where(sep < -tol, 2, np.where(sep <= tol, 1, 0))
    return out


def rcc(pose_a, pose_b, size: float, touch: float = 0.1) -> np.ndarray:
    """RCC labels ``dc``/``ec``/``po`` of two footprints, shape (...)."""
    return np.asarray(RCC_LABELS)[rcc_index(pose_a, pose_b, size, touch)]


# --------------------------------------------------------------------------- lfo.qsr/1
def relations(poses, moving: int, block_size: float = BLOCK_SIZE, params: QSRParams | None = None) -> dict:
    """One ``lfo.qsr/1`` object (without ``index``) for a demonstration's poses.

    Args:
        poses: (T, 2, 3) per-frame poses in the table frame.
        moving: index of the moving block (A); the other is B.
        block_size: block side in metres (argd thresholds are in block sizes).
        params: thresholds; default :class:`QSRParams`.

    Returns:
        ``{"format", "params", "cardir", "mos": {"A", "B"}, "argd", "qtccs", "orient", "rcc"}``
        with one entry per frame; mos and qtccs are ``None`` on the first frame.
    """
    params = params or QSRParams()
    poses = np.asarray(poses, float)
    if poses.ndim != 3 or poses.shape[1:] != (2, 3) or len(poses) == 0:
        raise InputError(f"poses: expected shape (T>=1, 2, 3), got {poses.shape}")
    if not np.all(np.isfinite(poses)):
        raise InputError("poses: contains NaN or infinite values")
    if moving not in (0, 1):
        raise InputError(f"moving: {moving!r} is not 0 or 1")
    a, b = poses[:, moving, :2], poses[:, 1 - moving, :2]
    dist = np.hypot(*(a - b).T)
    th = np.asarray(params.argd_values) * block_size
    labels = np.asarray(params.argd_labels)[argd_index(dist, th)]
    mos_a, mos_b = moving_code(a, params.mos), moving_code(b, params.mos)
    qtc = qtc_strings(qtc_c(a, b, params.qtc))
    qtc[0] = None

    def mos_list(code):
        return [None if c < 0 else ("m" if c else "s") for c in code.tolist()]

    return {
        "format": "lfo.qsr/1",
        "params": params.to_json(),
        "cardir": cardir(a, b).tolist(),
        "mos": {"A": mos_list(mos_a), "B": mos_list(mos_b)},
        "argd": labels.tolist(),
        "qtccs": qtc,
        "orient": orient(poses[:, moving, 2], poses[:, 1 - moving, 2], params).tolist(),
        "rcc": rcc(poses[:, moving], poses[:, 1 - moving], block_size, params.touch).tolist(),
    }
