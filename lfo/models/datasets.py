"""Training sequences for the progress model and the classifier, built from demonstrations.

Why full sequences, not windows: the progress model is a causal LSTM over the whole prefix (the
agents feed it a start pose and then extend it move by move), so each training item is one
whole (possibly transformed) demonstration with a per-frame target. A causal model's output at
frame ``k`` *is* its score of the demonstration truncated at ``k``, so truncation is covered by
the per-frame targets; "truncated, then idle" is added explicitly (``stopped``).

Targets (the ramp): 0 before the annotated span starts, rising linearly to 1 at the span's end,
staying 1 after it (the action has been performed and stays performed while nothing moves).

Negatives, so that a trajectory that does not perform the action never reaches high progress:

- ``other``: the other actions' demonstrations, each with its own mover/static pair (the one
  its sentence names); target 0 on every frame: the label says the person did not perform it.
  But their *early* frames often do resemble the action (every "past", "next to" and "around"
  starts by approaching, which is what "closer" looks like half-way), so the loss weight of
  those frames rises with the other action's own ramp: ``other_floor`` (0.1) before its span,
  1 from its end on. The decisive frames -- where the other action is complete and the final
  progress is read -- count fully.
- ``reversed``: the demonstration played backwards; target 0 -- for the actions whose reversal
  is another action (closer <-> away, next to -> away). For ``past`` and ``around`` the reversal
  of a performance *is* a performance (passing or circling the other way; the real captures
  hold both senses), so there the reversed copy is a positive with the mirrored span
  (``reversed: auto``, the default; ``true``/``false`` force negatives / leave them out).
- ``wrong_direction``: the mover's displacement mirrored about its start (it moves the opposite
  way); target 0.
- ``departure`` and ``turned_back`` (for the actions listed in ``departures``, ``[past]`` in
  the config), target 0: the demonstration from the mover's closest approach to the static
  block on (a slide *away* from beside the block, not a pass), and the demonstration with
  its path after the closest approach mirrored back to the side it came from
  (:func:`turned_back`: as close as a pass, but it never gets past). Both are what search
  agents found that "past" models scored 0.9; the captured slides away start touching the
  block, so nothing else taught the model that.
- ``stopped``: the demonstration cut inside the span (between 15% and ``stopped_max`` = 60%
  of it) and then held still to its original length plus a random extra; target = the ramp up
  to the cut, then the progress at the cut. Cuts later than 60% are left out on purpose: for
  closer/away a performance stopped at 80% is geometrically a complete, shorter performance,
  and teaching it to end at 0.8 only pulls every real ending below 0.8.

Rest at the end (``rest_extra`` = 60 frames, for the models of ``rest_actions``: all but around;
around's held-out figures were the same with and without, but the search agents did worse with
its rested model, look-ahead 0.92 -> 0.83 over split seeds 0-2): every other sequence, positive or
negative, is also held still for a random 0-60 more frames at its end (target and weights
held), as the stopped copies are. Why: otherwise only the stopped copies rest for long, so a
long rest itself meant "not finished", and the networks learnt to let a completed performance's
progress sag while it rests (over split seeds 0-5, ``qual``: "final >= 0.8" for away 0.67 ->
0.83, closer 0.75 -> 0.81; AUC vs other up or equal for every action).

Augmentations of own-action demonstrations (target follows the frames they came from):
``warp<f>`` (resampled in time by factor f, as a faster or slower performer) and ``sparse``
(key poses every 8-25 frames turned into straight agent-style steps and re-interpolated with
:func:`lfo.core.demonstration.interpolate_steps`, so dense captures and sparse agent steps are
scored alike).

Scaled copies (``scale`` per demonstration of the ``scale_actions``, closer by default: its
meaning is the distance ratio; away and next to gained nothing on the agents' score and next to
lost separation; people passed and circled 1-3.5 block sizes off B, and scaled copies taught the
past model that a pass 4.5 block sizes off counts too; factors drawn from ``scale_range``): the mover's whole path stretched or shrunk about an
anchor, as if the same person had started nearer or further. The anchor is the static block (closer, away: relations
of the distance ratio) or, for "next to", the mover's final pose (its ending must stay
adjacent). Why: people started "closer" 2.6-7.3 block sizes apart (median 5.4) and ended
about 2.3 apart; trained only on that, the model reads "closer" as "end about 2.3 apart" and
accepts a slide from 2.8 to 2.3 on a new layout. A shrink that would bring the centres within
1.6 block sizes (:data:`SCALE_FLOOR`) where the original did not becomes a stretch by the
inverse factor. Scaled copies then get every augmentation and negative above.

Splits are always by demonstration (:func:`split_by_demo`), never by window or frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from lfo.core.actions import ACTIONS, parse_action
from lfo.core.demonstration import Demonstration, Step
from lfo.core.frame_runs import filled_mask
from lfo.models.config import AugmentationConfig
from lfo.utils.config import section
from lfo.utils.errors import InputError

#: Actions whose time reversal is still the same action (``reversed: auto`` makes it a positive).
REVERSIBLE: tuple[str, ...] = ("past", "around")

#: Scaled copies keep the centres at least this many block sizes apart (or as far as the
#: original came), so that a shrunk "closer" does not end almost touching B, which is what "next
#: to" looks like (the next-to model's separation was about as low with 1.1 as with 1.6; the
#: floor is a precaution, not a measured gain).
SCALE_FLOOR = 1.6

#: Classifier classes: the five actions, then "none of these".
CLASSES: tuple[str, ...] = ACTIONS + ("none",)
NONE = len(ACTIONS)


@dataclass
class Sequence:
    """One training item: dense poses, who moves, a per-frame target, and where it came from."""

    poses: np.ndarray  # (T, 2, 3)
    moving: int
    target: np.ndarray  # (T,) float32 progress target in [0, 1]
    kind: str  # own | other | reversed | wrong_direction | departure | turned_back | stopped | warp<f> | sparse | none-*
    demo: int  # index of the source demonstration in the list it was built from
    label: int = NONE  # class index in CLASSES (classifier)
    weight: float = 1.0
    frame_weight: np.ndarray | None = None  # (T,) per-frame loss weight of the progress target; None = 1
    features: np.ndarray | None = field(default=None, repr=False)  # (T, D), filled by the trainer


def check_poses(poses: np.ndarray, where: str = "trajectory") -> np.ndarray:
    """Return ``poses`` as float (T, 2, 3) or raise InputError on empty, NaN or a wrong shape."""
    arr = np.asarray(poses, dtype=float)
    if arr.ndim != 3 or arr.shape[1:] != (2, 3):
        raise InputError(f"{where}: expected poses of shape (T, 2, 3), got {arr.shape}")
    if len(arr) == 0:
        raise InputError(f"{where}: empty trajectory (no frames and no steps)")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise InputError(f"{where}: NaN or infinite pose at frame {bad}")
    return arr


def demo_poses(demo: Demonstration, speed: float, where: str = "trajectory") -> np.ndarray:
    """Checked dense poses of a demonstration (frames, or steps interpolated at ``speed``).

    A demonstration with neither frames nor steps is an empty trajectory: InputError.
    """
    if (demo.frames is None or not len(demo.frames)) and not demo.steps:
        raise InputError(f"{where}: empty trajectory (no frames and no steps)")
    return check_poses(demo.poses(speed=speed), where)


def span_frames(demo: Demonstration, n_frames: int | None = None) -> tuple[int, int]:
    """The annotated span as frame indices into ``demo.poses()`` (the whole demo if unannotated).

    ``n_frames``: the length of the poses the span indexes, where they are not ``demo.poses()``'s
    (a performed trajectory interpolated at a model's speed has its own frame count).
    """
    n = len(demo.poses()) if n_frames is None else int(n_frames)
    src = demo.source or {}
    if "span" in src and src["span"] is not None:
        s0, s1 = (int(v) for v in src["span"])
        f0 = int(src.get("frame0", s0))
        a, b = s0 - f0, s1 - f0
    else:
        a, b = 0, n - 1
    a = min(max(a, 0), n - 1)
    b = min(max(b, a), n - 1)
    return a, b


def ramp(n: int, s0: int, s1: int) -> np.ndarray:
    """0 up to ``s0``, linear to 1 at ``s1``, 1 after; float32 (n,)."""
    t = np.arange(n, dtype=float)
    return np.clip((t - s0) / max(s1 - s0, 1), 0.0, 1.0).astype(np.float32)


#: Of the training demonstrations, the fraction held back for the validation curve (tasks/model/lstm.yaml).
VAL_FRACTION = 0.1


def split_by_demo(demos: list[Demonstration], test_fraction: float, seed: int) -> tuple[list[int], list[int]]:
    """Indices (train, test), stratified by action, whole demonstrations only.

    Every action with at least two demonstrations keeps at least one on each side.
    """
    rng = np.random.default_rng(seed)
    train, test = [], []
    by_action: dict[str | None, list[int]] = {}
    for i, d in enumerate(demos):
        by_action.setdefault(d.action, []).append(i)
    for action in sorted(by_action, key=str):
        idx = np.array(by_action[action])
        rng.shuffle(idx)
        k = int(round(test_fraction * len(idx)))
        if len(idx) >= 2:
            k = min(max(k, 1), len(idx) - 1)
        else:
            k = 0
        test.extend(idx[:k].tolist())
        train.extend(idx[k:].tolist())
    return sorted(train), sorted(test)


def mean_speed(demo: Demonstration) -> float:
    """Mean speed (m/s) of the mover over the annotated span."""
    poses = demo.poses()
    s0, s1 = span_frames(demo)
    xy = poses[s0 : s1 + 1, demo.moving, :2]
    if len(xy) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum() / ((len(xy) - 1) / demo.fps))


def time_warp(poses: np.ndarray, factor: float) -> tuple[np.ndarray, np.ndarray]:
    """Resample poses as if performed ``factor`` times faster; return (poses, source frame times)."""
    n = len(poses)
    m = max(2, int(round((n - 1) / factor)) + 1)
    src = np.linspace(0.0, n - 1, m)
    theta = np.unwrap(poses[..., 2], axis=0, period=math.pi / 2)
    out = np.empty((m, 2, 3))
    for b in range(2):
        for k, series in enumerate((poses[:, b, 0], poses[:, b, 1], theta[:, b])):
            out[:, b, k] = np.interp(src, np.arange(n), series)
    return out, src


def sparsify(poses: np.ndarray, moving: int, s0: int, s1: int, every: int, speed: float, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Key poses every ``every`` frames of the span as agent steps, re-interpolated at ``speed``.

    Returns (dense poses of the steps, the source frame time of every new frame).
    """
    keys = list(range(s0, s1 + 1, max(1, every)))
    if keys[-1] != s1:
        keys.append(s1)
    steps = [Step(moving, tuple(poses[k, moving].tolist())) for k in keys[1:]]
    sparse = Demonstration(start=poses[s0].copy(), moving=moving, steps=steps, fps=fps)
    dense = sparse.poses(speed=max(speed, 1e-3))
    # Frame ends of each step -> source times.
    src = np.interp(np.arange(len(dense)), [0] + sparse.step_frame_ends(max(speed, 1e-3)), keys)
    return dense, src


#: Most rest frames added at the end of a stopped copy (the others rest up to ``rest_extra``).
REST_EXTRA = 60


def end_weights(target: np.ndarray, end_weight: float) -> np.ndarray | None:
    """Per-frame loss weights of a positive: ``end_weight`` on the frames where the action is
    complete (target 1), 1 elsewhere; None when ``end_weight`` is 1 (uniform).

    Why: the final progress is read at the last frame, which lies in that completed stretch;
    with uniform weights the network hedges there (held-out endings of 0.6-0.8) because the
    other actions' endings, weighted fully as negatives, look alike.
    """
    if end_weight == 1.0:
        return None
    return np.where(target >= 1.0, end_weight, 1.0).astype(np.float32)


def seen_weights(demo: Demonstration, n: int, filled_weight: float) -> np.ndarray | None:
    """Per-frame loss weights of a captured take: ``filled_weight`` where the mover was filled, not
    seen (:func:`lfo.core.frame_runs.filled_mask`), 1 elsewhere; None when uniform or unrecorded.

    Why: in 46 of the 110 real takes the mover is seen in under 30 % of the span, so much of what
    a model learns "closer" looks like is the filler's straight lines; 0 masks those frames."""
    if filled_weight == 1.0:
        return None
    mask = filled_mask(demo)
    if mask is None or len(mask) != n or not mask.any():
        return None
    return np.where(mask, filled_weight, 1.0).astype(np.float32)


def times(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    """The product of two optional per-frame weights (None = all ones)."""
    if a is None or b is None:
        return b if a is None else a
    return (a * b).astype(np.float32)


def resampled(weights: np.ndarray | None, src: np.ndarray) -> np.ndarray | None:
    """Per-frame weights read at the source frame times ``src`` of a resampled copy (nearest frame)."""
    if weights is None:
        return None
    return weights[np.clip(np.rint(src).astype(int), 0, len(weights) - 1)]


def scaled_demos(demos: list[Demonstration], k: int, lo: float, hi: float, rng: np.random.Generator) -> list[Demonstration]:
    """``k`` copies of each demonstration with the mover's path scaled (see the module docstring)."""
    out: list[Demonstration] = []
    for d in demos:
        if k <= 0 or d.frames is None or not len(d.frames):
            continue
        poses = d.poses()
        m, s = d.moving, 1 - d.moving
        anchor = poses[-1, m, :2] if d.action == "next_to" else poses[0, s, :2]
        dist = np.linalg.norm(poses[:, m, :2] - poses[:, s, :2], axis=1)
        floor = min(SCALE_FLOOR * d.block_size, float(dist.min()))
        for _ in range(k):
            f = float(rng.uniform(lo, hi))
            for f in (f, 1.0 / f):  # a shrink that brings the blocks too close becomes a stretch
                xy = anchor + f * (poses[:, m, :2] - anchor)
                if np.linalg.norm(xy - poses[:, s, :2], axis=1).min() >= floor - 1e-9:
                    break
            else:
                continue
            frames = poses.copy()
            frames[:, m, :2] = xy
            out.append(replace(d, frames=frames, start=frames[0].copy()))
    return out


def turned_back(poses: np.ndarray, moving: int, k: int) -> np.ndarray:
    """``poses`` with the mover's path after frame ``k`` mirrored about the line from the static
    block through the mover at ``k``: it comes as close as in a pass, then goes back to the side
    it came from. Every frame keeps its distance to the static block and its speed; the yaw is
    kept as it was (mirroring it too would jump at ``k``, up to 45 degrees in one frame)."""
    out = poses.copy()
    centre = poses[k, 1 - moving, :2]
    axis = poses[k, moving, :2] - centre
    norm = float(np.hypot(*axis))
    if norm < 1e-9:
        return out
    u = axis / norm
    rel = poses[k:, moving, :2] - centre
    out[k:, moving, :2] = centre + 2 * (rel @ u)[:, None] * u - rel
    return out


def progress_sequences(demos: list[Demonstration], action: str, rng: np.random.Generator,
                       cfg: AugmentationConfig | Mapping | None = None) -> list[Sequence]:
    """Positives, augmentations and negatives for the progress model of ``action`` (see module doc).

    ``cfg``: which copies and negatives (:class:`~lfo.models.config.AugmentationConfig`; a mapping
    overrides its defaults): time warps, sparse and stopped copies, reversed, wrong-direction and
    other-action negatives, scaled copies (:func:`scaled_demos`) of the ``scale_actions``,
    departures of the ``departures`` actions, the end weight of positives (:func:`end_weights`) and
    the rest at the end (``rest_extra`` frames at most, for the models of ``rest_actions``).
    """
    cfg = section(AugmentationConfig, cfg, "augmentation")
    out: list[Sequence] = []
    lo, hi = (float(v) for v in cfg.scale_range)
    items = list(enumerate(demos))
    scale_actions = _actions(cfg.scale_actions, "scale_actions")
    departures = _actions(cfg.departures, "departures")
    rest_actions = _actions(cfg.rest_actions, "rest_actions")
    filled_actions = _actions(cfg.filled_actions, "filled_actions")
    for i, d in list(items):
        if d.action in scale_actions:
            items += [(i, c) for c in scaled_demos([d], int(cfg.scale), lo, hi, rng)]
    for i, d in items:
        poses = d.poses()
        n = len(poses)
        s0, s1 = span_frames(d, n)
        if d.action != action:
            if cfg.other:
                w = float(cfg.other_weight)
                floor = float(cfg.other_floor)
                fw = (floor + (1 - floor) * ramp(n, s0, s1)).astype(np.float32)
                out.append(Sequence(poses, d.moving, np.zeros(n, np.float32), "other", i, weight=w, frame_weight=fw))
                if cfg.other_reversed:
                    out.append(Sequence(poses[::-1].copy(), d.moving, np.zeros(n, np.float32), "other_reversed", i, weight=w))
            continue
        target = ramp(n, s0, s1)
        ew = float(cfg.end_weight)
        seen_w = seen_weights(d, n, float(cfg.filled_weight)) if action in filled_actions else None
        out.append(Sequence(poses, d.moving, target, "own", i, frame_weight=times(end_weights(target, ew), seen_w)))
        for f in cfg.warps:
            wp, src = time_warp(poses, float(f))
            tw = np.interp(src, np.arange(n), target).astype(np.float32)
            out.append(Sequence(wp, d.moving, tw, f"warp{f}", i, frame_weight=times(end_weights(tw, ew), resampled(seen_w, src))))
        speed = mean_speed(d)
        for _ in range(int(cfg.sparse)):
            if s1 - s0 < 4 or speed <= 0:
                break
            sp, src = sparsify(poses, d.moving, s0, s1, int(rng.integers(8, 26)), speed, d.fps)
            tw = np.interp(src, np.arange(n), target).astype(np.float32)
            out.append(Sequence(sp, d.moving, tw, "sparse", i, frame_weight=times(end_weights(tw, ew), resampled(seen_w, src))))
        for _ in range(int(cfg.stopped)):
            if s1 - s0 < 4:
                break
            k = int(rng.integers(s0 + 0.15 * (s1 - s0), s0 + float(cfg.stopped_max) * (s1 - s0) + 1))
            extra = int(rng.integers(0, REST_EXTRA))
            out.append(rested(Sequence(poses[: k + 1], d.moving, target[: k + 1], "stopped", i), n - k - 1 + extra))
        rev = cfg.reversed
        if rev == "auto" and action in REVERSIBLE:
            tr = ramp(n, n - 1 - s1, n - 1 - s0)
            out.append(Sequence(poses[::-1].copy(), d.moving, tr, "reversed_positive", i, frame_weight=end_weights(tr, ew)))
        elif rev:
            out.append(Sequence(poses[::-1].copy(), d.moving, np.zeros(n, np.float32), "reversed", i))
        if action in departures and s1 - s0 >= 4:
            dist = np.linalg.norm(poses[s0 : s1 + 1, d.moving, :2] - poses[s0 : s1 + 1, 1 - d.moving, :2], axis=1)
            k = s0 + int(np.argmin(dist))
            if s1 - k >= 4:
                dep = poses[k:].copy()
                out.append(Sequence(dep, d.moving, np.zeros(len(dep), np.float32), "departure", i))
                out.append(Sequence(turned_back(poses, d.moving, k), d.moving, np.zeros(n, np.float32), "turned_back", i))
        if cfg.wrong_direction:
            wrong = poses.copy()
            wrong[:, d.moving, :2] = 2 * poses[0, d.moving, :2] - poses[:, d.moving, :2]
            out.append(Sequence(wrong, d.moving, np.zeros(n, np.float32), "wrong_direction", i))
    rest = int(cfg.rest_extra) if action in rest_actions else 0
    if rest > 0:  # the stopped copies have rested already
        out = [s if s.kind == "stopped" else rested(s, int(rng.integers(0, rest + 1))) for s in out]
    return out


def _actions(names, key: str) -> set[str]:
    """The canonical actions a config list names (aliases accepted; an unknown name is an InputError)."""
    try:
        return {parse_action(a) for a in names}
    except TypeError:
        raise InputError(f"{key}: expected a list of actions, got {names!r}") from None


def rested(seq: Sequence, extra: int) -> Sequence:
    """``seq`` held still for ``extra`` more frames at its end; target and frame weight held too."""
    if extra <= 0:
        return seq
    poses = np.concatenate([seq.poses, np.repeat(seq.poses[-1:], extra, axis=0)])
    target = np.concatenate([seq.target, np.full(extra, seq.target[-1], np.float32)])
    fw = None if seq.frame_weight is None else np.concatenate([seq.frame_weight, np.full(extra, seq.frame_weight[-1], np.float32)])
    return replace(seq, poses=poses, target=target, frame_weight=fw)


def classifier_sequences(demos: list[Demonstration], rng: np.random.Generator,
                         cfg: AugmentationConfig | Mapping | None = None) -> list[Sequence]:
    """Labelled sequences for the 6-way classifier.

    Each demonstration (plus its time warps and a sparse copy) carries its action as ``label``
    and the ramp as ``target``; the classifier is supervised at every frame from it (see
    :func:`frame_labels`): "none" before the span, the action once 60% of the span is done,
    no label in between (too early to tell). Extra "none" examples: the idle start of each
    demonstration plus the first 10% of its span. Demonstrations without a known action are
    skipped. ``cfg``: its ``warps``, ``sparse`` and ``none`` (:class:`~lfo.models.config.AugmentationConfig`).
    """
    cfg = section(AugmentationConfig, cfg, "augmentation")
    out: list[Sequence] = []
    for i, d in enumerate(demos):
        if d.action not in ACTIONS:
            continue
        label = ACTIONS.index(d.action)
        poses = d.poses()
        n = len(poses)
        s0, s1 = span_frames(d, n)
        target = ramp(n, s0, s1)
        out.append(Sequence(poses, d.moving, target, "own", i, label))
        for f in cfg.warps:
            wp, src = time_warp(poses, float(f))
            out.append(Sequence(wp, d.moving, np.interp(src, np.arange(n), target).astype(np.float32), f"warp{f}", i, label))
        speed = mean_speed(d)
        if cfg.sparse and s1 - s0 >= 4 and speed > 0:
            sp, src = sparsify(poses, d.moving, s0, s1, int(rng.integers(8, 26)), speed, d.fps)
            out.append(Sequence(sp, d.moving, np.interp(src, np.arange(n), target).astype(np.float32), "sparse", i, label))
        if cfg.none:
            early = s0 + max(1, int(0.1 * (s1 - s0)))
            seg = poses[: early + 1]
            if len(seg) >= 5:
                out.append(Sequence(seg.copy(), d.moving, np.zeros(len(seg), np.float32), "none-before", i, NONE))
    return out


#: Fraction of the span after which a frame is labelled with the action (before: unlabelled).
DECIDED = 0.6


def frame_labels(target: np.ndarray, label: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame class and weight from a ramp: none (before the span), -- (unlabelled), action."""
    cls = np.where(target >= DECIDED, label, NONE)
    weight = ((target <= 0) | (target >= DECIDED)).astype(np.float32)
    if label == NONE:
        cls, weight = np.full(len(target), NONE), np.ones(len(target), np.float32)
    return cls, weight


def rigid_transform(poses: np.ndarray, angle: float, shift: np.ndarray, mirror: bool, centre: np.ndarray) -> np.ndarray:
    """The whole scene rotated by ``angle`` about ``centre``, optionally mirrored, then shifted."""
    out = poses.copy()
    xy = poses[..., :2] - centre
    theta = poses[..., 2]
    if mirror:  # reflect across the x axis through the centre
        xy = xy * np.array([1.0, -1.0])
        theta = -theta
    c, s = math.cos(angle), math.sin(angle)
    out[..., 0] = c * xy[..., 0] - s * xy[..., 1] + centre[0] + shift[0]
    out[..., 1] = s * xy[..., 0] + c * xy[..., 1] + centre[1] + shift[1]
    out[..., 2] = theta + angle
    return out


def rigid_copies(seqs: list[Sequence], k: int, rng: np.random.Generator, max_shift: float = 0.2) -> list[Sequence]:
    """``k`` copies of every sequence with the scene rotated (any angle, about the static block's
    first position), mirrored (half of them) and shifted by up to ``max_shift`` m.

    Why: the five actions are relations between the blocks, invariant to moving the whole
    scene; without this the networks memorise where on the table each demonstration happened.
    Targets and labels are unchanged (a mirrored "around" still goes around).
    """
    out = []
    for s in seqs:
        centre = s.poses[0, 1 - s.moving, :2]
        for _ in range(k):
            p = rigid_transform(s.poses, rng.uniform(-math.pi, math.pi), rng.uniform(-max_shift, max_shift, 2),
                                bool(rng.integers(2)), centre)
            out.append(Sequence(p, s.moving, s.target, s.kind + "+rigid", s.demo, s.label, s.weight, s.frame_weight))
    return out
