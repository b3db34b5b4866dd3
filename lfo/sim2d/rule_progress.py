"""A geometric progress function with the ProgressModel incremental API (``begin`` / ``extend``).

:class:`RuleProgress` measures, per frame, how far the mover has got with an action using the
same quantities as the rule-based evaluator :mod:`lfo.evaluate.rules` (which re-exports it):

- closer: ``(1 - d / d0) / 0.4``: 1 at 0.6 of the start distance;
- away: ``(d / d0 - 1) / (1 / 0.68 - 1)``: 1 at 1.47 times the start distance;
- next_to: the centre distance closed from its start value down to 1.15 block sizes (adjacent:
  the rule wants 1.3), times a factor that falls from 1 to 0.6 as the relative yaw goes from 15
  to 30 degrees (mod 90: side by side means faces flush), halved while the footprints overlap;
- past: the distance travelled along the start->B direction, out to 1.5 block sizes beyond B,
  times a factor that falls from 1 to 0 as B lies 2.5..4 block sizes off the motion line;
- around: the net bearing swept round B over 330°.

Past and around are halved after any contact (gap <= 0.02 block sizes). It reaches 1 a little
beyond each rule's threshold, so progress >= 0.95 means the rule grades 1. It lives in the
simulator layer so that environments can use it as their default reward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lfo.core import footprints
from lfo.core.actions import parse_action
from lfo.core.angles import wrap_pi, wrap_quarter
from lfo.core.constants import BLOCK_SIZE
from lfo.core.demonstration import Demonstration
from lfo.utils.errors import InputError

CONTACT = 0.02  # block sizes: a gap this small counts as touching
NEXT_TO_END = 1.15  # block sizes: the centre distance at which next_to's progress reaches 1
SKEW_FLOOR = 0.6  # next_to's progress factor for an ending 30 degrees or more askew


@dataclass
class RuleState:
    """Batched running state of :class:`RuleProgress` (arrays with a leading batch axis)."""

    p0: np.ndarray  # (N, 2) mover's start position
    s0: np.ndarray  # (N, 2) static block's start position
    d0: np.ndarray  # (N,) start centre distance (m)
    g0: np.ndarray  # (N,) start gap (m)
    bearing: np.ndarray  # (N,) last bearing of the mover seen from the static block
    sweep: np.ndarray  # (N,) net signed bearing swept so far (rad)
    min_gap: np.ndarray  # (N,) smallest gap so far (m)
    progress: np.ndarray  # (N,) progress at the last frame
    last: np.ndarray  # (N, 2, 3) last frame
    moving: int = 0

    def _map(self, fn) -> "RuleState":
        return RuleState(**{k: (fn(v) if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()})

    @classmethod
    def gather(cls, states: list["RuleState"], which: np.ndarray) -> "RuleState":
        """Entries ``which`` of ``states`` laid end to end (one batch continuing several prefixes)."""
        if len({s.moving for s in states}) != 1:
            raise InputError("gather: the states move different blocks")
        idx = np.asarray(which, np.int64)
        arrays = {k: np.concatenate([getattr(s, k) for s in states])[idx]
                  for k, v in states[0].__dict__.items() if isinstance(v, np.ndarray)}
        return cls(**arrays, moving=states[0].moving)

    def select(self, i: int) -> "RuleState":
        """The state of batch entry ``i`` (as a batch of one)."""
        return self._map(lambda v: v[i:i + 1].copy())

    def __len__(self) -> int:
        return len(self.p0)


class RuleProgress:
    """Geometric progress of one action, with the ProgressModel incremental API.

    Args:
        action: the action (or an alias).
        block_size: block side in metres.
    """

    version = "rules"

    def __init__(self, action: str, block_size: float = BLOCK_SIZE):
        self.action = parse_action(action)
        self.block_size = float(block_size)

    def __repr__(self) -> str:
        return f"RuleProgress({self.action!r})"

    def begin(self, poses: np.ndarray, moving: int) -> RuleState:
        """State after the frames ``poses`` ``(T, 2, 3)`` (T >= 1) of one demonstration."""
        poses = np.asarray(poses, float)
        if poses.ndim == 2:
            poses = poses[None]
        first = poses[0]
        m, s = first[moving], first[1 - moving]
        state = RuleState(
            p0=m[None, :2].copy(), s0=s[None, :2].copy(), d0=np.array([np.hypot(*(m[:2] - s[:2]))]),
            g0=np.array([float(footprints.gap(m, s, self.block_size))]),
            bearing=np.array([math.atan2(m[1] - s[1], m[0] - s[0])]), sweep=np.zeros(1),
            min_gap=np.array([np.inf]), progress=np.zeros(1), last=first[None].copy(), moving=int(moving),
        )
        _, state = self._run(state, poses[None], moving)
        return state

    def begin_many(self, poses: np.ndarray, moving: int) -> RuleState:
        """:meth:`begin` of ``N`` prefixes ``(N, T, 2, 3)``, as one batched state."""
        poses = np.asarray(poses, float)
        return RuleState.gather([self.begin(p, moving) for p in poses], np.arange(len(poses)))

    def extend(self, state: RuleState, segs: np.ndarray, at: np.ndarray | None = None,
               lengths: np.ndarray | None = None):
        """Continue ``state`` (one demonstration, or N) with each of ``segs`` ``(N, t, 2, 3)``.

        Returns ``(progress at each continuation's last frame (N,), or at its frame at[i], states)``;
        ``lengths``: continuation ``i`` is only its first ``lengths[i]`` frames (as
        :meth:`ProgressModel.extend <lfo.models.progress.ProgressModel.extend>`).
        """
        if at is not None and lengths is not None:
            raise InputError("extend: give 'at' or 'lengths', not both")
        segs = np.asarray(segs, float)
        n = len(segs)
        if len(state) == 1 and n != 1:
            state = state._map(lambda v: np.repeat(v, n, axis=0))
        if lengths is not None:
            lengths = np.asarray(lengths, int)
            prog, parts = np.zeros(n), []
            for t in np.unique(lengths):
                idx = np.flatnonzero(lengths == t)
                p, new = self._run(state._map(lambda v: v[idx]), segs[idx, :t], state.moving)
                prog[idx] = p[:, -1]
                parts.append((idx, new))
            order = np.argsort(np.concatenate([idx for idx, _ in parts]), kind="stable")
            return prog, RuleState.gather([new for _, new in parts], order)
        prog, new = self._run(state, segs, state.moving)
        if at is None:
            return prog[:, -1].copy(), new
        return prog[np.arange(n), np.asarray(at, int)].copy(), new

    def score_poses(self, poses: np.ndarray, moving: int) -> np.ndarray:
        """Per-frame progress ``(N, T)`` of whole sequences ``(N, T, 2, 3)``."""
        poses = np.asarray(poses, float)
        out = np.zeros(poses.shape[:2])
        for i, p in enumerate(poses):
            st = self.begin(p[:1], moving)
            out[i, 0] = st.progress[0]
            if len(p) > 1:
                prog, _ = self._run(st, p[None, 1:], moving)
                out[i, 1:] = prog[0]
        return out

    def progress(self, demos: Sequence[Demonstration]) -> list[np.ndarray]:
        """Per-frame progress of each demonstration."""
        return [self.score_poses(d.poses()[None], d.moving)[0] for d in demos]

    def final_progress(self, demos: Sequence[Demonstration]) -> np.ndarray:
        """Progress at the last frame of each demonstration."""
        return np.array([p[-1] for p in self.progress(demos)])

    # ------------------------------------------------------------------ the geometry

    def _run(self, st: RuleState, segs: np.ndarray, moving: int) -> tuple[np.ndarray, RuleState]:
        bs = self.block_size
        m, s = segs[:, :, moving], segs[:, :, 1 - moving]  # (N, t, 3)
        rel = m[..., :2] - s[..., :2]
        d = np.linalg.norm(rel, axis=-1)
        a = self.action
        if a in ("closer", "away", "next_to"):  # the gap never enters their progress: skip the costliest part
            g = None
            min_gap = np.broadcast_to(st.min_gap[:, None], d.shape)
        else:
            # Exact gaps only where they matter: for contact (past, around) beyond 1.5 block sizes
            # the lower bound (> 0.08 bs) already rules it out.
            g = footprints.gap(m, s, bs, far=1.5 * bs)
            min_gap = np.minimum(st.min_gap[:, None], np.minimum.accumulate(g, axis=1))
        bearing = np.arctan2(rel[..., 1], rel[..., 0])
        prev = np.concatenate([st.bearing[:, None], bearing[:, :-1]], axis=1)
        sweep = st.sweep[:, None] + np.cumsum(wrap_pi(bearing - prev), axis=1)
        d0 = st.d0[:, None]
        if a == "closer":
            p = (1 - d / np.maximum(d0, 1e-9)) / 0.4
        elif a == "away":
            p = (d / np.maximum(d0, 1e-9) - 1) / (1 / 0.68 - 1)
        elif a == "next_to":
            p = (d0 - d) / np.maximum(d0 - NEXT_TO_END * bs, 1e-9)
            p = np.where(d <= NEXT_TO_END * bs, 1.0, p)
            skew = np.degrees(np.abs(wrap_quarter(m[..., 2] - s[..., 2])))
            p = p * (1.0 - (1.0 - SKEW_FLOOR) * np.clip((skew - 15.0) / 15.0, 0.0, 1.0))
            p = np.where(footprints.separation(m, s, bs) < -0.1 * bs, 0.5 * p, p)
        elif a == "past":
            axis = st.s0 - st.p0
            axis = axis / np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-9)
            off = m[..., :2] - st.p0[:, None]
            along = (off * axis[:, None]).sum(-1)
            to_s = (st.s0 - st.p0)[:, None]
            length = np.linalg.norm(off, axis=-1)
            lateral = np.abs(off[..., 0] * to_s[..., 1] - off[..., 1] * to_s[..., 0]) / np.maximum(length, 1e-9)
            lateral = np.where(length > 1e-9, lateral, 0.0)
            p = np.clip(along / (d0 + 1.5 * bs), 0, 1) * np.clip((4 * bs - lateral) / (1.5 * bs), 0, 1)
        else:  # around
            p = np.abs(sweep) / math.radians(330)
        p = np.clip(p, 0.0, 1.0)
        if a in ("past", "around"):
            p = np.where(min_gap <= CONTACT * bs, 0.5 * p, p)
        new = RuleState(p0=st.p0, s0=st.s0, d0=st.d0, g0=st.g0, bearing=bearing[:, -1], sweep=sweep[:, -1],
                        min_gap=min_gap[:, -1], progress=p[:, -1], last=segs[:, -1], moving=st.moving)
        return p, new


__all__ = ["CONTACT", "RuleProgress", "RuleState"]
