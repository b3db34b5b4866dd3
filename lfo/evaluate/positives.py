"""Which training captures count as an action's positives (its own rule grades them high enough)
and as its negatives (its rule does not grade them done).

Why positives: 5 of the 19 captured "around" demonstrations sweep less than 130 degrees round the
other block; as positives they taught the model that a short arc is a complete "around", and the
agents stopped there. Why negatives: 95 % of the "next to" takes also end closer to the other cube
(its rule grades them 1); as negatives of "closer" they taught that ending in contact is not
"closer", and the 15-class recordings' pushes *to* a cube, which end touching it, scored low.
Held-out demonstrations are never filtered.
"""

from __future__ import annotations

from typing import Mapping

from lfo.core.actions import parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate.heldout import demo_id
from lfo.evaluate.rules import evaluate
from lfo.utils.errors import InputError


def min_grades(setting: Mapping | None) -> dict:
    """The ``clean_positives`` setting as {action: lowest own-rule grade of a positive} (null: no floor)."""
    raw = dict(setting or {})
    try:
        return {parse_action(a): float(v) for a, v in raw.items() if v is not None}
    except (TypeError, ValueError):
        raise InputError(f"clean_positives: expected a mapping of action to a grade in [0, 1], got {raw!r}") from None


def clean_positives(demos: list[Demonstration], action: str, min_grades: dict | None) -> tuple[list, list[str]]:
    """The training demonstrations for ``action``'s progress model, and the ids of those left out.

    ``min_grades`` maps an action to the lowest grade its own rule (:func:`lfo.evaluate.rules.evaluate`)
    must give a demonstration of it for it to be a positive; demonstrations of other actions are
    all kept (they are negatives).
    """
    floor = (min_grades or {}).get(action)
    if floor is None:
        return list(demos), []
    keep, dropped = [], []
    for d in demos:
        if d.action == action and evaluate(d, action) < float(floor):
            dropped.append(demo_id(d))
        else:
            keep.append(d)
    return keep, dropped


def clean_negatives(demos: list[Demonstration], action: str, actions) -> tuple[list, list[str]]:
    """For an ``action`` among ``actions`` (the ``clean_negatives`` setting): ``demos`` without the
    other actions' demonstrations that its own rule grades 1 (they perform it too, so they are not
    its negatives), and the ids of those left out; otherwise ``demos`` as they are."""
    try:
        chosen = {parse_action(a) for a in (actions or [])}
    except (TypeError, ValueError):
        raise InputError(f"clean_negatives: expected a list of actions, got {actions!r}") from None
    if action not in chosen:
        return list(demos), []
    keep, dropped = [], []
    for d in demos:
        if d.action != action and evaluate(d, action) >= 1.0:
            dropped.append(demo_id(d))
        else:
            keep.append(d)
    return keep, dropped
