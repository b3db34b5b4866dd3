"""How search agents score candidate moves: many at once, read after a rest, committed exactly.

Candidate moves of every episode in play (one for greedy search, every beam for look-ahead)
are checked by the simulator, then scored by the progress model in a few batched ``extend``
calls. Each move's progress is read ``settle`` frames after it ends (:data:`SETTLE`); moves of
similar length share a batch (:func:`length_buckets`), so little work goes into padding. The
move an agent takes is then re-run on its own frames (:func:`exact_many`), so the state it goes
on from is exactly that of its performed trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from lfo.envs.slide2d_v1 import SETTLE

__all__ = ["SETTLE", "Scored", "exact_many", "hold_last", "length_buckets", "score_many"]


class Episode(Protocol):
    """What scoring reads of an episode in play (:class:`lfo.agents.base.Episode` is one)."""

    poses: np.ndarray
    moving: int
    model: object
    sim: object
    state: object


# SETTLE (from lfo/Slide2D-v1, which reads its moves the same way; 6):
# frames of rest after a candidate move before the search agents read its progress (0.2 s at
# 30 fps). Why a rest at all: at a move's last frame the block is still sliding, and the learned
# progress of a block in motion is less reliable than once it has stopped (scored on its own
# frames, look-ahead "closer" fell from 0.80 to 0.42 on one split). Why the same for every
# candidate: padding each batch to its longest move gave short moves a long rest and the longest
# none, so scores depended on what else was in the batch. 6 and 12 frames were compared over 6
# trainings on the real captures (docs/agents.md, "How candidate moves are scored"); 6 was as
# good and faster.

#: Fixed costs of one batched scoring call and of one frame of it, in units of one sequence-frame
#: (measured for the default 3 x 64 LSTM ensemble on 2-core x86: ~0.6 ms a call, ~25 us a frame,
#: ~4.5 us a sequence-frame).
CALL_COST, STEP_COST = 130.0, 6.0


@dataclass
class Scored:
    """Candidate moves of one step: legal targets, their frames, progress and model states."""

    targets: np.ndarray  # (M, 3) legal targets only
    progress: np.ndarray  # (M,)
    states: object  # the model's batched states after the padded batch (None when read after a rest)
    lengths: np.ndarray  # (M,) frames of each move
    frames: np.ndarray | None = None  # (M, T, 2, 3) each move's frames, padded by holding its target

    def value(self, i: int, exact: float) -> float:
        """What a search compares for candidate ``i`` once taken: its read after the rest when
        scoring was settled, else its ``exact`` progress on its own frames."""
        return exact if self.states is not None else float(self.progress[i])


def score_many(episodes: list[Episode], targets: list[np.ndarray], settle: int | None = None) -> list[Scored]:
    """Score candidate ``targets[e]`` from each of ``episodes`` (same model and simulator).

    Illegal targets are dropped (one vectorised simulator check per episode). ``settle`` = None:
    one ``extend`` call per episode, shorter moves padded with a rest up to the episode's longest,
    progress read at the end of the batch. A number: every move's progress is read ``settle``
    frames after it ends, and the moves of all episodes are scored together, in batches of similar
    length (:func:`length_buckets`), each batch continuing its own mix of episode states.
    """
    legal, segs, lengths = [], [], []
    for ep, tg in zip(episodes, targets):
        tg = np.atleast_2d(np.asarray(tg, float))
        ok = ep.sim.check_moves(ep.poses, ep.moving, tg)
        legal.append(tg[ok])
        seg, n = ep.sim.move_frames(ep.poses, ep.moving, tg[ok]) if ok.any() else (None, np.zeros(0, int))
        segs.append(seg)
        lengths.append(n)
    if settle is None:
        out = []
        for ep, tg, seg, n in zip(episodes, legal, segs, lengths):
            if len(n) == 0:
                out.append(Scored(tg, np.zeros(0), None, n))
                continue
            prog, states = ep.model.extend(ep.state, seg)
            out.append(Scored(tg, np.asarray(prog, float), states, n, seg))
        return out
    owner = np.concatenate([np.full(len(n), e) for e, n in enumerate(lengths)]).astype(int)
    local = np.concatenate([np.arange(len(n)) for n in lengths]).astype(int)
    n_all = np.concatenate(lengths).astype(int)
    prog = np.zeros(len(n_all))
    model = episodes[0].model
    for group in length_buckets(n_all, settle):
        frames = int(n_all[group].max()) + settle
        parts, ids = [], []
        for e in np.unique(owner[group]):
            mine = group[owner[group] == e]
            parts.append(hold_last(segs[e][local[mine]], frames))
            ids.append(mine)
        ids = np.concatenate(ids)
        state = type(episodes[0].state).gather([ep.state for ep in episodes], owner[ids])
        prog[ids], _ = model.extend(state, np.concatenate(parts), at=n_all[ids] - 1 + settle)
    return [Scored(legal[e], prog[owner == e], None, lengths[e], segs[e]) for e in range(len(episodes))]


def exact_many(episodes: list[Episode], scored: list[Scored], chosen: list[tuple[int, int]]) -> list[tuple[float, object]]:
    """Progress and model state after each chosen move ``(episode, candidate)`` on its own frames.

    Scoring read progress after a rest, or after padding; the state a move is committed with
    must be the one at its own last frame. All chosen moves are run in one ``extend`` call
    (``lengths``) on the frames scoring made, except those whose batch state was already exact
    (the longest move of an unsettled batch).
    """
    out: list = [None] * len(chosen)
    todo = []
    for j, (e, i) in enumerate(chosen):
        sc = scored[e]
        if sc.states is not None and sc.lengths[i] == sc.lengths.max():
            out[j] = (float(sc.progress[i]), sc.states.select(i))
        else:
            todo.append(j)
    if todo:
        owners = np.array([chosen[j][0] for j in todo])
        lengths = np.array([scored[e].lengths[i] for e, i in (chosen[j] for j in todo)])
        longest = int(lengths.max())
        segs = np.concatenate([hold_last(scored[e].frames[i : i + 1], longest) for e, i in (chosen[j] for j in todo)])
        state = type(episodes[0].state).gather([ep.state for ep in episodes], owners)
        prog, states = episodes[0].model.extend(state, segs, lengths=lengths)
        for k, j in enumerate(todo):
            out[j] = (float(prog[k]), states.select(k))
    return out


def length_buckets(lengths: np.ndarray, extra: int = 0, most: int = 8) -> list[np.ndarray]:
    """Indices of ``lengths`` in groups of similar length, shortest first, for batched scoring.

    Why: a batch costs its size times its longest move (plus ``extra`` frames each), and
    candidate moves range from a few frames to ~80 (median 18), so one batch spends two thirds of
    its work on padding; but each call, and each frame of a call, also has a fixed cost
    (:data:`CALL_COST`, :data:`STEP_COST`). Of 1..``most`` equal-count groups, the split with the
    least estimated cost is taken.
    """
    order = np.argsort(lengths, kind="stable")
    if len(order) == 0:
        return []
    sorted_lengths = np.asarray(lengths)[order]

    def cost(k: int) -> float:
        parts = np.array_split(np.arange(len(order)), k)
        return sum(CALL_COST + (sorted_lengths[p[-1]] + extra) * (len(p) + STEP_COST) for p in parts if len(p))

    k = min(range(1, min(int(most), len(order)) + 1), key=cost)
    return [g for g in np.array_split(order, k) if len(g)]


def hold_last(segs: np.ndarray, frames: int) -> np.ndarray:
    """``segs`` (N, T, 2, 3) cut or extended to ``frames`` frames, extended by holding the last pose."""
    if segs.shape[1] >= frames:
        return segs[:, :frames]
    rest = np.repeat(segs[:, -1:], frames - segs.shape[1], axis=1)
    return np.concatenate([segs, rest], axis=1)
