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


class LookaheadAgent(SearchAgent):
    """Beam search over candidate moves.

    Args:
        width: beams kept per level; the others as :class:`~lfo.agents.base.SearchAgent` (per
            level: ``candidates`` per beam, ``min_gain`` and ``patience`` over levels).
    """

    kind = "lookahead"

    def __init__(self, discrete: bool = False, width: int = 4, candidates: int = 96, max_steps: int = 10,
                 min_gain: float | dict = MIN_GAIN, target: float = 0.98, patience: int = 1):
        super().__init__(discrete, candidates, max_steps, min_gain, target, patience)
        self.width = int(width)

    def perform(self, layout, model, sim, rng, time_budget=None):
        root = Episode.begin(layout, model, sim)
        min_gain = self.gain_needed(model)
        beams, best, waited = [root], root, 0
        for _ in range(self.max_steps):
            if best.progress >= self.target or over_budget(root, time_budget):
                break
            children = []  # (progress, beam index, candidate index)
            scored_all = []
            for b, ep in enumerate(beams):
                sc = ep.score(self.propose(ep, rng))
                scored_all.append(sc)
                children += [(float(p), b, i) for i, p in enumerate(sc.progress)]
            if not children:
                break
            children.sort(key=lambda c: -c[0])
            new_beams = []
            for _, b, i in children:
                parent, sc = beams[b], scored_all[b]
                target = sc.targets[i]
                if any(np.allclose(nb.mover, target, atol=0.25 * sim.block_size) for nb in new_beams):
                    continue  # keep the beams apart
                prog, state = parent.exact(sc, i)
                child = parent.fork()
                child.commit(target, prog, state)
                new_beams.append(child)
                if len(new_beams) >= self.width:
                    break
            if not new_beams:
                break
            level_best = max(new_beams, key=lambda e: e.progress)
            beams = new_beams
            if level_best.progress > best.progress + min_gain:
                best, waited = level_best, 0
            else:
                waited += 1
                if waited > self.patience:
                    break
        return best.demonstration(self.name)
