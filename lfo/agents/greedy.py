"""Greedy search: each step, score many candidate moves at once and take the best gain.

Continuous: candidates drawn around useful places (:func:`continuous_candidates`). Discrete:
every cell of the qualitative grid around the static block. Stops when no candidate gains more
than ``min_gain`` (after ``patience`` moves that did not beat the best so far: a move that gains
little can open the way to one that gains more), when progress reaches ``target``, after
``max_steps`` or at the time budget. Candidates, and the start, are valued after ``settle``
frames of rest (:mod:`lfo.agents.scoring`). The demonstration returned ends at its best
progress: moves after it are dropped.
"""

from __future__ import annotations

import numpy as np

from lfo.agents.base import MIN_GAIN, Episode, SearchAgent, over_budget
from lfo.agents.scoring import SETTLE


class GreedyAgent(SearchAgent):
    """Greedy search over candidate moves (arguments: :class:`~lfo.agents.base.SearchAgent`)."""

    kind = "greedy"

    def __init__(self, discrete: bool = False, candidates: int = 128, max_steps: int = 10,
                 min_gain: float | dict = MIN_GAIN, target: float = 0.98, patience: int = 2,
                 settle: int | None = SETTLE):
        super().__init__(discrete, candidates, max_steps, min_gain, target, patience, settle)

    def perform(self, layout, model, sim, rng, time_budget=None):
        ep = Episode.begin(layout, model, sim, self.settle)
        min_gain = self.gain_needed(model)
        best, best_len, waited = ep.value, 0, 0
        while len(ep.steps) < self.max_steps and best < self.target and not over_budget(ep, time_budget):
            scored = ep.score(self.propose(ep, rng), self.settle)
            if len(scored.progress) == 0:
                break
            i = int(np.argmax(scored.progress))
            prog, state = ep.exact(scored, i)  # the move's own frames, without the rest it was read after
            ep.commit(scored.targets[i], prog, state, scored.value(i, prog))
            if ep.value > best + min_gain:
                best, best_len, waited = ep.value, len(ep.steps), 0
            else:
                waited += 1
                if waited > self.patience:
                    break
        del ep.steps[best_len:]
        return ep.demonstration(self.name)
