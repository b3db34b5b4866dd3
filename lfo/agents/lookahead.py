"""Look-ahead (beam) search: keep the ``width`` best partial demonstrations, extend each.

Each level scores ``candidates`` moves from every beam (one ``extend`` call per beam), keeps
the ``width`` best children by progress, and remembers the best demonstration seen. It stops
when ``patience`` levels in a row improve nothing by more than ``min_gain``, at ``target``, after
``max_steps`` levels or at the time budget; the best demonstration found is returned. Unlike greedy search,
it can take a move that gains little now for one that gains more later (around, past).
"""

from __future__ import annotations

import numpy as np

from lfo.agents.base import (MIN_GAIN, Agent, Episode, check_min_gain, continuous_candidates, discrete_candidates,
                             min_gain_for, over_budget)


class LookaheadAgent(Agent):
    """Beam search over candidate moves.

    Args:
        discrete: use the qualitative grid instead of sampled continuous targets.
        width: beams kept per level.
        candidates: continuous candidates per beam and level.
        max_steps: most moves per demonstration.
        min_gain: a level must improve the best progress by more than this (a number, or by action:
            :data:`lfo.agents.base.MIN_GAIN`).
        target: stop once progress reaches this.
        patience: levels without a new best before giving up.
    """

    def __init__(self, discrete: bool = False, width: int = 4, candidates: int = 96, max_steps: int = 10,
                 min_gain: float | dict = MIN_GAIN, target: float = 0.98, patience: int = 1):
        self.discrete = discrete
        self.width = int(width)
        self.candidates = int(candidates)
        self.max_steps = int(max_steps)
        self.min_gain = check_min_gain(min_gain)
        self.target = float(target)
        self.patience = int(patience)
        self.name = "lookahead-discrete" if discrete else "lookahead-continuous"

    def perform(self, layout, model, sim, rng, time_budget=None):
        root = Episode.begin(layout, model, sim)
        min_gain = min_gain_for(self.min_gain, getattr(model, "action", None))
        beams, best, waited = [root], root, 0
        for _ in range(self.max_steps):
            if best.progress >= self.target or over_budget(root, time_budget):
                break
            children = []  # (progress, beam index, scored, candidate index)
            scored_all = []
            for b, ep in enumerate(beams):
                cands = discrete_candidates(ep) if self.discrete else continuous_candidates(ep, rng, self.candidates)
                sc = ep.score(cands)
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
