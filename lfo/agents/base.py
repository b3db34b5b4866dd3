"""What every agent shares: the interface, one episode's bookkeeping, and candidate moves.

An agent performs one layout with ``perform(layout, model, sim, rng, time_budget)`` and
returns a performed :class:`Demonstration` (steps with the progress after each, the planner's
name, the wall time). ``model`` is anything with the incremental progress API
(``begin`` / ``extend`` / ``score_poses``): a learned ProgressModel or ``RuleProgress``.

The speed of search agents comes from :mod:`lfo.agents.scoring`: all candidate moves of a step
are checked by the simulator in one vectorised call and scored by the model in a few batched
``extend`` calls.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from lfo.agents.scoring import SETTLE, Scored, exact_many, score_many
from lfo.core.actions import sentence_for
from lfo.core.demonstration import Demonstration, Step
from lfo.core.layouts import Layout
from lfo.sim2d import Sim2D
from lfo.sim2d.grid import QualitativeGrid
from lfo.utils.errors import InputError

#: The search agents' default minimum gain per move, per action ("default" for the rest).
#: Why 0.03: with the learned rewards, moves worth +0.01 after a performance undid it (past
#: split 0: 0.68 with 0.005, 1.00 with 0.03). Why less for "around": the last sectors of a circle
#: add only ~0.01 of learned progress each, and at 0.03 the agents stopped at 250-290 degrees,
#: short of the rule's 300 (around with learned rewards, 3 splits: 0.85 at 0.03, 0.93 at 0.003).
MIN_GAIN: dict[str, float] = {"default": 0.03, "around": 0.003}


def min_gain_for(setting, action: str | None) -> float:
    """A search agent's ``min_gain`` for ``action``: a number, or a mapping by action (actions it lacks, and
    "default", fall back to :data:`MIN_GAIN`)."""
    if isinstance(setting, Mapping):
        table = {**MIN_GAIN, **{str(k): float(v) for k, v in setting.items()}}
        return float(table.get(str(action), table["default"]))
    return float(setting)


def check_min_gain(setting):
    """``setting`` if it is a number or a mapping of numbers; InputError naming it otherwise."""
    try:
        min_gain_for(setting, None)
    except (TypeError, ValueError):
        raise InputError(f"min_gain: expected a number or a mapping of action to number, got {setting!r}") from None
    return dict(setting) if isinstance(setting, Mapping) else float(setting)


class Agent:
    """Base class: subclasses set ``name`` and implement :meth:`perform`."""

    name: str = "agent"
    #: True for agents that learn a policy (they train in :meth:`fit` before performing).
    learns: bool = False

    def perform(self, layout: Layout, model, sim: Sim2D, rng: np.random.Generator,
                time_budget: float | None = None) -> Demonstration:
        """Perform ``model.action`` from ``layout``; stop when nothing gains or the budget ends."""
        raise NotImplementedError(f"{type(self).__name__} must implement perform()")

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class SearchAgent(Agent):
    """What greedy and look-ahead search share: candidate moves, the stopping settings, the name.

    Args:
        discrete: use the qualitative grid instead of sampled continuous targets.
        candidates: continuous candidates per step (per beam for look-ahead).
        max_steps: most moves per demonstration.
        min_gain: a step (level) must gain more than this: a number, or by action (:data:`MIN_GAIN`).
        target: stop once progress reaches this.
        patience: steps (levels) without beating the best progress before giving up.
        settle: frames of rest after a candidate move at which its progress is read
            (:mod:`lfo.agents.scoring`); None pads every move to the longest of its batch instead.
    """

    kind = "search"  # the name's first part: greedy, lookahead

    def __init__(self, discrete: bool, candidates: int, max_steps: int, min_gain, target: float, patience: int,
                 settle: int | None = SETTLE):
        if settle is not None and (isinstance(settle, bool) or not isinstance(settle, int) or settle < 0):
            raise InputError(f"settle: expected a whole number of frames >= 0 or null, got {settle!r}")
        self.settle = settle
        self.discrete = discrete
        self.candidates = int(candidates)
        self.max_steps = int(max_steps)
        self.min_gain = check_min_gain(min_gain)
        self.target = float(target)
        self.patience = int(patience)
        self.name = f"{self.kind}-{'discrete' if discrete else 'continuous'}"

    def propose(self, ep: Episode, rng: np.random.Generator) -> np.ndarray:
        """Candidate targets for the mover from ``ep``'s current state."""
        return discrete_candidates(ep) if self.discrete else continuous_candidates(ep, rng, self.candidates)

    def gain_needed(self, model) -> float:
        """The minimum gain for ``model``'s action."""
        return min_gain_for(self.min_gain, getattr(model, "action", None))


@dataclass
class Episode:
    """One demonstration in the making: poses, model state, steps taken, progress so far.

    ``progress`` is the model's value at the last frame of the moves made; ``value`` is what
    the search compares: the same progress read ``settle`` frames later, as candidate moves are
    read (:mod:`lfo.agents.scoring`), so that a move's gain is measured against a start read
    the same way. (A learned model's value on a one-frame start can be far from its settled
    value: 0.37 against 0.01 on a "closer" model, which left the agents unable to beat the start.)
    """

    poses: np.ndarray
    moving: int
    model: object
    sim: Sim2D
    state: object = None
    progress: float = 0.0
    steps: list[Step] = field(default_factory=list)
    start: np.ndarray = None
    t0: float = field(default_factory=time.perf_counter)
    value: float = 0.0

    @classmethod
    def begin(cls, layout: Layout, model, sim: Sim2D, settle: int | None = None) -> "Episode":
        """The episode at ``layout``; its ``value`` is read after ``settle`` frames of rest (if given)."""
        poses = np.array(layout.blocks, float)
        state = model.begin(poses[None], int(layout.moving))
        progress = float(np.asarray(state.progress).reshape(-1)[0])
        value = progress
        if settle:
            value = float(model.extend(state, np.repeat(poses[None, None], settle, axis=1))[0][0])
        return cls(poses, int(layout.moving), model, sim, state, progress, start=poses.copy(), value=value)

    @property
    def static(self) -> np.ndarray:
        return self.poses[1 - self.moving]

    @property
    def mover(self) -> np.ndarray:
        return self.poses[self.moving]

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def score(self, targets: np.ndarray, settle: int | None = None) -> Scored:
        """Drop illegal targets, then score the legal moves (:func:`~lfo.agents.scoring.score_many`)."""
        return score_many([self], [targets], settle)[0]

    def fork(self) -> "Episode":
        """A copy that can be advanced independently (for look-ahead)."""
        return Episode(self.poses.copy(), self.moving, self.model, self.sim, self.state, self.progress,
                       list(self.steps), self.start, self.t0, self.value)

    def exact(self, scored: Scored, index: int) -> tuple[float, object]:
        """Progress and state of candidate ``index`` on its own frames (:func:`~lfo.agents.scoring.exact_many`)."""
        return exact_many([self], [scored], [(0, index)])[0]

    def commit(self, target: np.ndarray, progress: float, state, value: float | None = None) -> None:
        """Perform the move to ``target`` whose exact ``progress`` and model ``state`` are known
        (``value``: its progress as scoring read it, after the rest; default ``progress``)."""
        self.state, self.progress = state, float(progress)
        self.value = float(progress if value is None else value)
        self.poses = self.poses.copy()
        self.poses[self.moving] = np.asarray(target, float)
        self.steps.append(Step(self.moving, tuple(float(v) for v in target), True, float(progress)))

    def demonstration(self, planner: str) -> Demonstration:
        action = getattr(self.model, "action", None)
        return self.sim.demonstration(
            self.start, self.moving, self.steps, action=action, sentence=sentence_for(action) if action else None,
            planner=planner, seconds=round(self.elapsed(), 6),
        )


# --------------------------------------------------------------------------- candidates


def continuous_candidates(ep: Episode, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` target poses where a useful move is likely to end.

    A mixture, in block sizes ``bs``: rings around the static block (1.1-6 bs, any bearing),
    Gaussians around the mover (σ = 2 bs and 0.6 bs, for long and fine moves) and a few uniform
    over the table. Half keep the mover's yaw, a quarter take the static block's (square with it,
    as "next to" ends), a quarter draw a new one. (The original drew from one Gaussian with
    σ = 2 m on the static block: nearly uniform over the table.)
    """
    bs = ep.sim.block_size
    ext = np.array(ep.sim.table.extent)
    k = [int(n * 0.45), int(n * 0.25), int(n * 0.2)]
    k.append(n - sum(k))
    ang = rng.uniform(-math.pi, math.pi, k[0])
    rad = rng.uniform(1.1, 6.0, k[0]) * bs
    ring = ep.static[:2] + rad[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
    far = ep.mover[:2] + rng.normal(0, 2 * bs, (k[1], 2))
    near = ep.mover[:2] + rng.normal(0, 0.6 * bs, (k[2], 2))
    uni = rng.uniform(ext[:2], ext[2:], (k[3], 2))
    xy = np.concatenate([ring, far, near, uni])
    keep, drawn = rng.random(n), rng.uniform(-math.pi / 4, math.pi / 4, n)
    yaw = np.select([keep < 0.5, keep < 0.75], [ep.mover[2], ep.static[2]], drawn)
    return np.column_stack([xy, yaw])


def discrete_candidates(ep: Episode, grid: QualitativeGrid | None = None) -> np.ndarray:
    """Every cell of the qualitative grid around the static block."""
    grid = grid or QualitativeGrid(block_size=ep.sim.block_size)
    return grid.targets(ep.static)


def over_budget(ep: Episode, time_budget: float | None) -> bool:
    return time_budget is not None and ep.elapsed() >= time_budget
