"""Look-ahead (beam) search: keep the ``width`` best partial demonstrations, extend each.

Each level scores ``candidates`` moves from every beam (one ``extend`` call per beam), keeps
the ``width`` best children by progress, and remembers the best demonstration seen. It stops
when ``patience`` levels in a row improve nothing by more than ``min_gain``, at ``target``, after
``max_steps`` levels or at the time budget; the best demonstration found is returned. Unlike greedy search,
it can take a move that gains little now for one that gains more later (around, past).
"""

from __future__ import annotations

import numpy as np

from lfo.agents.base import MIN_GAIN, Episode, SearchAgent, over_budget
from lfo.agents.scoring import SETTLE, exact_many, score_many


class LookaheadAgent(SearchAgent):
    """Beam search over candidate moves.

    Args:
        width: beams kept per level; the others as :class:`~lfo.agents.base.SearchAgent` (per
            level: ``candidates`` per beam, ``min_gain`` and ``patience`` over levels).
    """

    kind = "lookahead"

    def __init__(self, discrete: bool = False, width: int = 4, candidates: int = 96, max_steps: int = 10,
                 min_gain: float | dict = MIN_GAIN, target: float = 0.98, patience: int = 1,
                 settle: int | None = SETTLE):
        super().__init__(discrete, candidates, max_steps, min_gain, target, patience, settle)
        self.width = int(width)

    def perform(self, layout, model, sim, rng, time_budget=None):
        root = Episode.begin(layout, model, sim, self.settle)
        min_gain = self.gain_needed(model)
        beams, best, waited = [root], root, 0
        for _ in range(self.max_steps):
            if best.value >= self.target or over_budget(root, time_budget):
                break
            scored_all = score_many(beams, [self.propose(ep, rng) for ep in beams], self.settle)
            children = [(float(p), b, i) for b, sc in enumerate(scored_all) for i, p in enumerate(sc.progress)]
            if not children:
                break
            children.sort(key=lambda c: -c[0])
            chosen = []  # (beam index, candidate index)
            for _, b, i in children:
                target = scored_all[b].targets[i]
                if any(np.allclose(scored_all[cb].targets[ci], target, atol=0.25 * sim.block_size) for cb, ci in chosen):
                    continue  # keep the beams apart
                chosen.append((b, i))
                if len(chosen) >= self.width:
                    break
            if not chosen:
                break
            new_beams = []
            for (b, i), (prog, state) in zip(chosen, exact_many(beams, scored_all, chosen)):
                child = beams[b].fork()
                child.commit(scored_all[b].targets[i], prog, state, scored_all[b].value(i, prog))
                new_beams.append(child)
            level_best = max(new_beams, key=lambda e: e.value)
            beams = new_beams
            if level_best.value > best.value + min_gain:
                best, waited = level_best, 0
            else:
                waited += 1
                if waited > self.patience:
                    break
        return best.demonstration(self.name)
