"""Which training captures count as an action's positives: those its own rule grades high enough.

Why: 5 of the 19 captured "around" demonstrations sweep less than 130 degrees round the other
block; as positives they taught the model that a short arc is a complete "around", and the
agents stopped there. Held-out demonstrations are never filtered.
"""

from __future__ import annotations

from typing import Mapping

from lfo.core.actions import parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate.heldout import demo_id
from lfo.evaluate.rules import evaluate
from lfo.utils.errors import InputError


def min_grades(setting: Mapping | None) -> dict:
    """The ``clean_positives`` setting as {action: lowest own-rule grade of a positive}."""
    raw = dict(setting or {})
    try:
        return {parse_action(a): float(v) for a, v in raw.items()}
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
