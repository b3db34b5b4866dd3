"""Training copies of a take that go less far or further, kept only while the action's rule still grades them done.

Why: a model trained on ~20 takes of one person learns that person's distances. The shared
performer's "away" ends about 7 block sizes from the other cube, the scripted performers of
shorter reach 4-5, and the models called those unfinished (final >= 0.8 on 25 % of them); a
second performer's "away" ends about 5. The action does not say how far: the evaluator's rule
(:mod:`lfo.evaluate.rules`) says what counts. :func:`reach_copies` scales the mover's path about
*its own start* (where the take begins stays, where it ends moves), by factors drawn from a
range, and keeps a copy only when the action's rule grades it 1, so every copy still performs
the action by the project's own definition. They join the training takes as demonstrations of
their action: positives of its progress model, negatives of the others', examples for the
classifier. Held-out takes are never copied.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from lfo.core.actions import parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate.rules import evaluate
from lfo.models.datasets import span_frames
from lfo.utils.errors import InputError


def reach_copies(demos: list[Demonstration], actions, k: int, lo: float, hi: float,
                 rng: np.random.Generator) -> list[Demonstration]:
    """Up to ``k`` copies of each captured take of ``actions`` with the mover's path scaled about
    the mover's pose at the span's start by a factor drawn from [lo, hi] (tried up to 3k draws),
    each graded 1 by the action's rule. Their ``source`` says ``reach`` = the factor."""
    try:
        chosen = {parse_action(a) for a in (actions or [])}
    except (TypeError, ValueError):
        raise InputError(f"reach_actions: expected a list of actions, got {actions!r}") from None
    if not (0 < lo <= hi):
        raise InputError(f"reach_range: expected 0 < low <= high, got [{lo}, {hi}]")
    out: list[Demonstration] = []
    for d in demos:
        if d.action not in chosen or d.frames is None or len(d.frames) < 2 or k <= 0:
            continue
        s0, _ = span_frames(d)
        m = d.moving
        anchor = d.frames[s0, m, :2]
        made = 0
        for _ in range(3 * int(k)):
            if made >= k:
                break
            f = float(rng.uniform(lo, hi))
            frames = d.frames.copy()
            frames[:, m, :2] = anchor + f * (d.frames[:, m, :2] - anchor)
            copy = replace(d, frames=frames, start=frames[0].copy(), source={**(d.source or {}), "reach": round(f, 3)})
            if evaluate(copy, d.action) >= 1.0:
                out.append(copy)
                made += 1
    return out
