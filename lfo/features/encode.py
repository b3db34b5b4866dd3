"""Per-frame feature vectors for learning: quantitative columns and one-hot QSRs, batched.

``extract`` turns poses (T, 2, 3) or (N, T, 2, 3) into float32 (T, D) or (N, T, D). Every
frame's row depends only on that frame and the one before it, so a continuation given the
previous frame (``prev``) equals the tail of the whole sequence exactly -- what incremental
scoring by the agents relies on.

Qualitative columns (A = moving block, B = static block), after the quantitative ones when
``feature_set="both"``; one-hot groups are all 0 where undefined (first frame without ``prev``
for mos, QTC and the changes):

======================  =====  ==============================================================
name                    n      meaning
======================  =====  ==============================================================
cardir=<l>              9      QSRLib cardir of A relative to B, l in n ne e se s sw w nw eq
argd=<l>                k      QSRLib argd label (default close, near, far; sorted by value)
mos.A=m, mos.A=s        2      A moving / static (threshold ``mos`` m/frame)
mos.B=m, mos.B=s        2      B moving / static
qtc.q1=- / 0 / +        3      QTC_C q1: A toward (-) / away from (+) B
qtc.q2=- / 0 / +        3      q2: B toward / away from A
qtc.q4=- / 0 / +        3      q4: A moves left (-) / right (+) of the line A->B
qtc.q5=- / 0 / +        3      q5: B moves left / right of the line B->A
d.cardir=ccw/same/cw/   4      cardir change since the previous frame: 1-3 sectors
  other                        counter-clockwise / none / clockwise (n->ne->e is clockwise,
                               seen from above) / to or from eq, or a jump of 4 sectors
d.argd=closer/same/     3      argd change: to a smaller / the same / a larger bin
  farther
======================  =====  ==============================================================

``feature_set="qual_rel"`` adds the relations of the end state (how the cubes stand to each
other, which "next to" is about), after the qualitative columns:

======================  =====  ==============================================================
orient=<l>              k      relative yaw mod 90 degrees: aligned (<= 20) / oblique / diagonal
rcc=dc/ec/po            3      footprints disconnected / touching (within ``touch``) / overlapping
======================  =====  ==============================================================

``feature_set="qual_inv"`` is ``qual_rel`` without ``cardir``: the compass direction of A from B
is fixed to the table, so the same action performed elsewhere on the table or facing another way
reads differently. Its ``d.cardir`` counts the sectors of B's own faces (A's offset turned by
B's yaw), so a take turned or shifted on the table reads exactly the same; in a mirror QTC's side
(``qtc.q4``) and ``d.cardir``'s sense turn over (the rigid copies in training teach that).

``feature_set="qual_start"`` measures the scene from where the take began, so that what a set of
takes has in common is an action rather than the table's compass or one person's distances:
``cardir`` becomes ``side``, the same eight sectors and ``eq`` of A's offset from B turned so that
A's offset at the take's first frame points east (``side=e`` is "where A started", ``side=w`` "the
far side of B"), ``d.cardir`` counts those sectors, and one more group comes last:

======================  =====  ==============================================================
side=<l>                9      the sector of A from B, turned by A's bearing at the take's start
reld=<l>                5      centre distance over the take's start distance (at least one
                               block size): halved <= 0.5 < nearer <= 0.8 < same <= 1.25 <
                               farther <= 2 < doubled
======================  =====  ==============================================================

``qual_start_rel`` is ``qual_start`` with the end-state relations of ``qual_rel`` (before ``reld``).
A take turned or shifted on the table reads exactly the same; a mirrored one reads as a fixed
swap of columns (``side`` n<->s, ne<->se, nw<->sw; QTC's sides; ``d.cardir``'s sense). The
take's first frame is ``poses[..., 0]``, or ``start`` when the poses continue a take (``prev``).

``qual_reld`` is ``qual`` (the table's ``cardir`` kept) with ``reld`` last; ``qual_reld_orient``
adds ``orient`` before it, without ``rcc``: 80 % of the shared performer's next-to takes end
touching by ``rcc``, 31 % of the scripted styles' (which stop 0.07-0.2 block sizes short), so a
model that reads ``rcc`` learns one person's touch.

Changes of mos and QTC are not included: they are accelerations, need two frames of history,
and would break the one-frame ``prev`` continuation; the sequence model sees consecutive
frames anyway.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfo.core.constants import BLOCK_SIZE
from lfo.features import quantitative
from lfo.features.qsr import (
    CARDIR_EQ,
    CARDIR_LABELS,
    RCC_LABELS,
    QSRParams,
    argd_index,
    cardir_index,
    orient_index,
    qtc_symbols,
    rcc_index,
)
from lfo.utils.errors import InputError

#: Selectable feature sets (``features=`` in the train config).
FEATURE_SETS: tuple[str, ...] = ("qual", "quant", "both", "qual_rel", "qual_inv", "qual_start", "qual_start_rel",
                                 "qual_reld", "qual_reld_orient")
#: The sets with qualitative columns, and those that also have the end-state relations.
_QUALITATIVE = tuple(s for s in FEATURE_SETS if s != "quant")
_RELATIONAL = ("qual_rel", "qual_inv", "qual_start_rel", "qual_reld_orient")
#: The relational sets with the relative yaw (``orient``) but not the footprints' contact (``rcc``).
_NO_CONTACT = ("qual_reld_orient",)
#: The sets without the table-fixed compass direction of A from B (``cardir``): only relations
#: between the two cubes, so a take turned on the table reads nearly the same (the change of
#: direction, ``d.cardir``, still steps where a sector boundary is crossed).
_TURN_FREE = ("qual_inv",)
#: The sets without continuous columns, that :func:`extract_distinct` serves.
DISTINCT_SETS: tuple[str, ...] = tuple(s for s in _QUALITATIVE if s != "both")
#: The sets measured from the take's first frame (``start``): its distance there (``reld``), and for
#: ``_SIDE`` A's bearing there (``side`` for the table's ``cardir``).
_FROM_START = ("qual_start", "qual_start_rel", "qual_reld", "qual_reld_orient")
_SIDE = ("qual_start", "qual_start_rel")
#: ``reld``: the centre distance over the start distance, upper bounds of its bins (the last open).
RELD_LABELS: tuple[str, ...] = ("halved", "nearer", "same", "farther", "doubled")
RELD_BOUNDS: tuple[float, ...] = (0.5, 0.8, 1.25, 2.0)

#: Frames per chunk: keeps every temporary in cache (about 4x faster than whole batches).
_CHUNK_FRAMES = 4096
_QTC_SLOTS = ("q1", "q2", "q4", "q5")
_SYMBOLS = ("-", "0", "+")
_D_CARDIR = ("ccw", "same", "cw", "other")
_D_ARGD = ("closer", "same", "farther")


def qualitative_names(params: QSRParams | None = None, relations: bool = False, compass: bool = True,
                      side: bool = False, reld: bool = False, contact: bool = True) -> list[str]:
    """Names of the qualitative columns for ``params`` (argd labels vary with it); ``relations``:
    with the end-state relations (orient, rcc) after them; ``compass``: with ``cardir`` first;
    ``side``: the sector from the start bearing for ``cardir``; ``reld``: the distance from the start's last;
    ``contact=False``: the end-state relations without ``rcc``."""
    params = params or QSRParams()
    names = [f"{'side' if side else 'cardir'}={c}" for c in CARDIR_LABELS] if compass else []
    names += [f"argd={c}" for c in params.argd_labels]
    names += [f"mos.{blk}={c}" for blk in ("A", "B") for c in ("m", "s")]
    names += [f"qtc.{q}={s}" for q in _QTC_SLOTS for s in _SYMBOLS]
    names += [f"d.cardir={c}" for c in _D_CARDIR]
    names += [f"d.argd={c}" for c in _D_ARGD]
    if relations:
        names += [f"orient={c}" for c in params.orient_labels]
        names += [f"rcc={c}" for c in RCC_LABELS] if contact else []
    if reld:
        names += [f"reld={c}" for c in RELD_LABELS]
    return names


class _Groups(NamedTuple):
    """The qualitative groups a feature set has (the arguments of :func:`qualitative_names`)."""

    relations: bool  # orient, and rcc where ``contact``
    compass: bool  # cardir (or side) first
    side: bool  # cardir turned to the start bearing
    reld: bool  # the distance over the start distance: the sets measured from the take's start
    contact: bool


def _groups(feature_set: str) -> _Groups:
    return _Groups(feature_set in _RELATIONAL, feature_set not in _TURN_FREE, feature_set in _SIDE,
                   feature_set in _FROM_START, feature_set not in _NO_CONTACT)


def check_set(feature_set: str) -> str:
    """``feature_set`` if it is one of :data:`FEATURE_SETS`; InputError otherwise."""
    if feature_set not in FEATURE_SETS:
        raise InputError(f"unknown feature set {feature_set!r}; expected one of {', '.join(FEATURE_SETS)}")
    return feature_set


def feature_names(feature_set: str = "both", params: QSRParams | None = None) -> list[str]:
    """Column names of :func:`extract`'s output for ``feature_set`` (length D)."""
    check_set(feature_set)
    names = []
    if feature_set in ("quant", "both"):
        names += list(quantitative.NAMES)
    if feature_set in _QUALITATIVE:
        names += qualitative_names(params, **_groups(feature_set)._asdict())
    return names


def shared_columns(subset: str, superset: str, params: QSRParams | None = None) -> list[int] | None:
    """Where ``subset``'s columns sit in ``superset``'s, when ``extract(superset)[..., cols]`` equals
    ``extract(subset)`` exactly; None otherwise.

    Why: a model read through several views (:mod:`lfo.models.views`) extracts a set that holds
    another's columns once (``qual`` within ``qual_reld``). The names alone do not promise equal
    values: the sets without ``cardir`` measure ``d.cardir`` in B's faces, and ``side`` turns the
    sectors, so the two sets must also agree on the compass and the side.
    """
    a, b = _groups(check_set(subset)), _groups(check_set(superset))
    if (a.compass, a.side) != (b.compass, b.side):
        return None
    sub, sup = feature_names(subset, params), feature_names(superset, params)
    if not set(sub) <= set(sup):
        return None
    return [sup.index(n) for n in sub]


def group_sizes(params: QSRParams | None = None, relations: bool = False, compass: bool = True,
                reld: bool = False, contact: bool = True) -> list[int]:
    """Symbols per qualitative one-hot group, in column order (their sum is the qualitative width)."""
    params = params or QSRParams()
    sizes = [len(CARDIR_LABELS), len(params.argd_values), 2, 2, 3, 3, 3, 3, len(_D_CARDIR), len(_D_ARGD)]
    sizes += ([len(params.orient_values)] + ([len(RCC_LABELS)] if contact else [])) if relations else []
    sizes += [len(RELD_LABELS)] if reld else []
    return sizes if compass else sizes[1:]


def _relations(ext: np.ndarray, block_size: float, params: QSRParams, faces_yaw: np.ndarray | None = None) -> np.ndarray:
    """Cardinal direction and argd bin of every frame of ``ext`` (..., T+1, 2, 3), mover first: int8
    (2, ..., T+1). Computed once per frame: each is both a frame's relation and the next frame's
    previous one. ``faces_yaw`` (..., T+1): the direction's sectors are those of a square of this
    yaw (A's offset turned by it) instead of the compass's."""
    a, b = ext[..., 0, :2], ext[..., 1, :2]
    dist = np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
    if faces_yaw is not None:
        c, s = np.cos(faces_yaw), np.sin(faces_yaw)
        dx, dy = a[..., 0] - b[..., 0], a[..., 1] - b[..., 1]
        a = np.stack([c * dx + s * dy, c * dy - s * dx], axis=-1)
        b = np.zeros_like(a)
    return np.stack([cardir_index(a, b), argd_index(dist, np.asarray(params.argd_values) * block_size)])


def _qualitative_codes(cur, before, has_prev, relations, params: QSRParams, block_size: float | None = None,
                       start_dist: np.ndarray | None = None, contact: bool = True,
                       motion: np.ndarray | None = None) -> np.ndarray:
    """Each frame's symbol in every group of :func:`group_sizes`: int8 (groups, frames), -1 where undefined.

    ``relations`` (2, 2, frames): :func:`_relations` of these frames and of their previous ones.
    ``block_size``: given, the end-state relations (orient, and rcc unless not ``contact``) too.
    ``start_dist`` (frames,): the centre distance at each frame's take start (at least a block size),
    for ``reld``. ``motion`` (6, frames): the mos and QTC symbols (groups 2-7) already computed for
    these frames, which no feature set changes (:func:`extract_distinct_sets`).
    """
    a, b = cur[..., 0, :2], cur[..., 1, :2]
    pa, pb = before[..., 0, :2], before[..., 1, :2]
    unknown = has_prev <= 0
    sizes = group_sizes(params, block_size is not None, reld=start_dist is not None, contact=contact)
    codes = np.empty((len(sizes), len(cur)), dtype=np.int8)
    (cd, ai), (pcd, pai) = relations
    codes[0], codes[1] = cd, ai
    if motion is not None:
        codes[2:8] = motion
    else:
        for g, (p, pp) in enumerate(((a, pa), (b, pb)), start=2):
            codes[g] = np.hypot(p[..., 0] - pp[..., 0], p[..., 1] - pp[..., 1]) <= params.mos  # 0 = m, 1 = s
        codes[4:8] = qtc_symbols(pa, pb, a, b, params.qtc) + 1  # -1, 0, 1 -> 0, 1, 2
    step = (cd.astype(np.int16) - pcd) % 8
    d_cardir = np.select([step == 0, step <= 3, step >= 5], [1, 2, 0], 3)  # ccw same cw other
    eq = (cd == CARDIR_EQ) | (pcd == CARDIR_EQ)
    codes[8] = np.where(eq, np.where(cd == pcd, 1, 3), d_cardir)
    codes[9] = np.sign(ai.astype(np.int16) - pai) + 1
    codes[2:10, unknown] = -1
    if block_size is not None:  # both depend on this frame alone: defined on a first frame too
        codes[10] = orient_index(cur[..., 0, 2], cur[..., 1, 2], params.orient_values)
        if contact:
            codes[11] = rcc_index(cur[..., 0, :], cur[..., 1, :], block_size, params.touch)
    if start_dist is not None:
        dist = np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
        codes[-1] = argd_index(dist / start_dist, RELD_BOUNDS + (np.inf,))
    return codes


def _onehot(codes: np.ndarray, sizes: list[int], out: np.ndarray) -> None:
    """Fill ``out`` (sum(sizes), frames) with the one-hot columns of ``codes`` (an undefined -1 is all 0)."""
    off = 0
    for code, n in zip(codes, sizes):
        for k in range(n):
            out[off + k] = code == k
        off += n
    assert off == len(out), "every qualitative column is written"


def _validate(poses, moving, prev, start=None):
    try:
        poses = np.asarray(poses, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("poses: expected numbers of shape (T, 2, 3) or (N, T, 2, 3)") from None
    if poses.ndim not in (3, 4) or poses.shape[-2:] != (2, 3):
        raise InputError(f"poses: expected shape (T, 2, 3) or (N, T, 2, 3), got {poses.shape}")
    if not np.all(np.isfinite(poses)):
        raise InputError("poses: contains NaN or infinite values")
    mov = np.asarray(moving)
    if mov.dtype.kind not in "iub" or not np.all((mov == 0) | (mov == 1)):
        raise InputError(f"moving: expected 0 or 1 (per sequence), got {moving!r}")
    if mov.ndim > 0 and (poses.ndim != 4 or mov.shape != poses.shape[:1]):
        raise InputError(f"moving: expected an int, or one per sequence of a (N, T, 2, 3) batch; "
                         f"got shape {mov.shape} for poses {poses.shape}")
    if prev is not None:
        prev = np.asarray(prev, dtype=np.float64)
        want = poses.shape[:-3] + (2, 3)
        if prev.shape != want:
            raise InputError(f"prev: expected shape {want} (the frame before poses[..., 0, :, :]), got {prev.shape}")
        if not np.all(np.isfinite(prev)):
            raise InputError("prev: contains NaN or infinite values")
    if start is not None:
        start = np.asarray(start, dtype=np.float64)
        want = poses.shape[:-3] + (2, 3)
        if start.shape != want:
            raise InputError(f"start: expected shape {want} (the take's first frame), got {start.shape}")
        if not np.all(np.isfinite(start)):
            raise InputError("start: contains NaN or infinite values")
    return poses, mov, prev, start


def _mover_first(poses: np.ndarray, mov: np.ndarray) -> np.ndarray:
    """Reorder the block axis so the moving block comes first."""
    if mov.ndim == 0:
        m = int(mov)
        return poses[..., [m, 1 - m], :]
    flip = (mov == 1).reshape((-1,) + (1,) * (poses.ndim - 1))
    return np.where(flip, poses[..., ::-1, :], poses)


def extract(poses, moving, block_size: float = BLOCK_SIZE, feature_set: str = "both",
            params: QSRParams | None = None, prev=None, start=None) -> np.ndarray:
    """Per-frame feature vectors.

    Args:
        poses: (T, 2, 3) or (N, T, 2, 3) poses (x, y, theta) in the table frame.
        moving: index of the moving block: an int, or (N,) ints for a batch.
        block_size: block side in metres (argd thresholds are in block sizes).
        feature_set: ``qual``, ``quant`` or ``both`` (quantitative columns first).
        params: QSR thresholds; default :class:`QSRParams`.
        prev: the poses one frame before ``poses[..., 0, :, :]``, (2, 3) or (N, 2, 3), so that
            ``extract(b, prev=a[-1]) == extract(concat(a, b))[len(a):]`` exactly.
        start: the take's first frame, (2, 3) or (N, 2, 3), for the sets measured from it
            (``qual_reld*``, ``qual_start*``; default ``poses[..., 0]``, needed with ``prev``):
            ``extract(b, prev=a[-1], start=a[0])`` is then that tail too; other sets ignore it.

    Returns:
        float32 (T, D) or (N, T, D), D = ``len(feature_names(feature_set, params))``; all finite.

    Raises:
        InputError: bad shapes, NaN poses, a moving index other than 0/1, an unknown set.
    """
    check_set(feature_set)
    params = params or QSRParams()
    g = _groups(feature_set)
    cur, before, has_prev, lead, ext, origin = _frames(poses, moving, prev, block_size, start, g.reld)
    nq = len(quantitative.COLUMNS)
    quant = feature_set in ("quant", "both")
    dim = len(feature_names(feature_set, params))
    sizes = group_sizes(params, g.relations, g.compass, g.reld, g.contact)
    relations = (_pair_relations(ext, block_size, params, g.compass, origin if g.side else None)
                 if feature_set in _QUALITATIVE else None)
    # Every row depends only on (cur, before, has_prev) of its own frame, so the frames are
    # processed in cache-sized chunks, each written feature-axis first (contiguous column
    # writes) and transposed once into the output.
    out = np.empty((len(cur), dim), dtype=np.float32)
    for s in range(0, len(cur), _CHUNK_FRAMES):
        e = min(s + _CHUNK_FRAMES, len(cur))
        buf = np.empty((dim, e - s), dtype=np.float32)
        if quant:
            quantitative.compute(cur[s:e], before[s:e], has_prev[s:e], params.mos, buf)
        if feature_set in _QUALITATIVE:
            codes = _chunk_codes((cur, before, has_prev), relations, origin, s, e, params, block_size, g)
            _onehot(codes, sizes, buf[nq if quant else 0:])
        out[s:e] = buf.T
    return out.reshape(lead + (dim,))


def _chunk_codes(frames, relations, origin, s: int, e: int, params: QSRParams, block_size: float,
                 g: _Groups, motion: dict | None = None) -> np.ndarray:
    """:func:`_qualitative_codes` of frames ``s:e`` of ``frames`` (cur, before, has_prev) in the groups
    of ``g`` (without ``cardir`` for the turn-free sets): what :func:`extract` and
    :func:`extract_distinct` both encode. ``motion``: the chunks' mos and QTC symbols by ``s``, read
    where there and stored where not (several sets of one batch)."""
    cur, before, has_prev = frames
    codes = _qualitative_codes(cur[s:e], before[s:e], has_prev[s:e], relations[..., s:e], params,
                               block_size if g.relations else None, None if origin is None else origin[1][s:e],
                               g.contact, None if motion is None else motion.get(s))
    if motion is not None and s not in motion:
        motion[s] = codes[2:8].copy()
    return codes if g.compass else codes[1:]


def extract_distinct(poses, moving, block_size: float = BLOCK_SIZE, params: QSRParams | None = None,
                     prev=None, feature_set: str = "qual", start=None) -> tuple[np.ndarray, np.ndarray]:
    """The qualitative features as (their distinct rows (U, D) float32, every frame's row (..., T) int64).

    ``rows[index] == extract(poses, moving, block_size, feature_set, params, prev)`` exactly, without
    writing the one-hot row of every frame: a batch of agent continuations holds a few dozen
    distinct rows, and the progress model projects each once (:mod:`lfo.models.table_lstm`).
    ``feature_set``: one of :data:`DISTINCT_SETS` (the sets without continuous columns). Same
    arguments and errors as :func:`extract`.
    """
    return extract_distinct_sets(poses, moving, [feature_set], block_size, params, prev, start)[0]


def extract_distinct_sets(poses, moving, feature_sets, block_size: float = BLOCK_SIZE, params: QSRParams | None = None,
                          prev=None, start=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`extract_distinct` of one batch in each of ``feature_sets``; the frames and the motion
    symbols (mos, QTC), which no set changes, computed once (a model read through two views,
    :mod:`lfo.models.views`)."""
    for fs in feature_sets:
        if fs not in DISTINCT_SETS:
            raise InputError(f"extract_distinct: feature set {fs!r} has continuous columns; "
                             f"expected one of {', '.join(DISTINCT_SETS)}")
    params = params or QSRParams()
    cur, before, has_prev, lead, ext, origin = _frames(poses, moving, prev, block_size, start,
                                                       any(_groups(fs).reld for fs in feature_sets))
    motion: dict = {}
    return [_distinct((cur, before, has_prev), lead, ext, origin if _groups(fs).reld else None, fs, params, block_size,
                      motion) for fs in feature_sets]


def _distinct(frames, lead, ext, origin, feature_set: str, params: QSRParams, block_size: float,
              motion: dict) -> tuple[np.ndarray, np.ndarray]:
    """:func:`extract_distinct` of frames already validated (:func:`_frames`) in one set."""
    g = _groups(feature_set)
    relations = _pair_relations(ext, block_size, params, g.compass, origin if g.side else None)
    sizes = group_sizes(params, g.relations, g.compass, g.reld, g.contact)
    n = len(frames[0])
    keys = np.empty(n, dtype=np.int64)
    for s in range(0, n, _CHUNK_FRAMES):
        e = min(s + _CHUNK_FRAMES, n)
        codes = _chunk_codes(frames, relations, origin, s, e, params, block_size, g, motion)
        key = np.zeros(e - s, dtype=np.int64)
        for code, k in zip(codes[::-1], sizes[::-1]):  # mixed radix, symbol + 1 (0 = undefined)
            key *= k + 1
            key += code
            key += 1
        keys[s:e] = key
    distinct, index = np.unique(keys, return_inverse=True)
    codes = np.empty((len(sizes), len(distinct)), dtype=np.int8)
    rest = distinct.copy()
    for group, k in enumerate(sizes):
        codes[group] = rest % (k + 1) - 1
        rest //= k + 1
    rows = np.empty((sum(sizes), len(distinct)), dtype=np.float32)
    _onehot(codes, sizes, rows)
    return np.ascontiguousarray(rows.T), index.reshape(lead)


def _frames(poses, moving, prev, block_size, start=None, from_start: bool = False):
    """Validated frames, the mover first: (cur (M, 2, 3), before (M, 2, 3), has_prev (M,) flattened, lead
    shape, ext (..., T+1, 2, 3) = the frame before the first (or the first itself) + cur, origin).

    ``origin`` (``from_start`` only, else None): (A's bearing from B at the take's first frame for
    every frame of ``ext`` (..., T+1), the centre distance there, at least ``block_size``, (M,))."""
    poses, mov, prev, start = _validate(poses, moving, prev, start)
    if not (np.isfinite(block_size) and block_size > 0):
        raise InputError(f"block_size: expected a positive size in metres, got {block_size!r}")
    cur = _mover_first(poses, mov)
    first = cur[..., :1, :, :] if prev is None else _mover_first(prev, mov)[..., None, :, :]
    ext = np.concatenate([first, cur], axis=-3)
    before = ext[..., :-1, :, :] if cur.shape[-3] else cur
    has_prev = np.ones(cur.shape[:-2], dtype=np.float64)
    if prev is None and cur.shape[-3]:
        has_prev[..., 0] = 0.0
    lead = cur.shape[:-2]
    origin = None
    if from_start:
        if start is None and prev is not None:
            raise InputError("start: a continuation (prev) of a take measured from its start needs that start")
        s0 = ext[..., 0, :, :] if start is None else _mover_first(start, mov)
        off = s0[..., 0, :2] - s0[..., 1, :2]
        bearing = np.arctan2(off[..., 1], off[..., 0])
        dist = np.maximum(np.hypot(off[..., 0], off[..., 1]), block_size)
        origin = (np.broadcast_to(bearing[..., None], ext.shape[:-2]),
                  np.broadcast_to(dist[..., None], lead).reshape(-1))
    return cur.reshape(-1, 2, 3), before.reshape(-1, 2, 3), has_prev.reshape(-1), lead, ext, origin


def _pair_relations(ext: np.ndarray, block_size: float, params: QSRParams, compass: bool = True,
                    origin: tuple | None = None) -> np.ndarray:
    """:func:`_relations` of every frame and of its previous frame, flattened: int8 (2 [this, previous], 2, M).

    ``compass=False``: both in the sectors of B's faces *in this frame* (B's yaw is known modulo
    90 degrees, so one frame's sectors can sit two off the previous frame's; measured in the same
    ones, the change between the frames is A's alone). ``origin`` (:func:`_frames`): the sectors
    turned by A's bearing at the take's start, fixed along the take."""
    m = ext[..., 1:, 0, 0].size  # the frames after the first of ext
    if origin is not None:
        rel = _relations(ext, block_size, params, origin[0])
        return np.stack([rel[..., 1:].reshape(2, m), rel[..., :-1].reshape(2, m)])
    if not compass:
        faces = ext[..., 1:, 1, 2]
        this = _relations(ext[..., 1:, :, :], block_size, params, faces)
        before = _relations(ext[..., :-1, :, :], block_size, params, faces)
        return np.stack([this.reshape(2, m), before.reshape(2, m)])
    rel = _relations(ext, block_size, params)
    return np.stack([rel[..., 1:].reshape(2, m), rel[..., :-1].reshape(2, m)])


def extract_demos(demos, feature_set: str = "both", params: QSRParams | None = None,
                  speed: float | None = None) -> list[np.ndarray]:
    """Features of each :class:`~lfo.core.demonstration.Demonstration` (captured or performed).

    Uses ``demo.poses(speed)`` (frames, or the steps interpolated to frames), ``demo.moving`` and
    ``demo.block_size``; returns one float32 (T_i, D) array per demonstration.
    """
    return [extract(d.poses(speed), d.moving, d.block_size, feature_set, params) for d in demos]
