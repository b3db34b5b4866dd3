"""The five actions, their aliases and the sentences that name them.

See ``../shared/docs/formats.md`` ("Action names").
"""

from __future__ import annotations

import re

from lfo.utils.errors import InputError

#: Canonical action names, in a fixed order used for class indices everywhere.
ACTIONS: tuple[str, ...] = ("closer", "away", "next_to", "past", "around")

#: What a user may type for an action.
ALIASES: dict[str, str] = {
    "closer": "closer", "toward": "closer", "towards": "closer", "closer_to": "closer",
    "away": "away", "away_from": "away",
    "next_to": "next_to", "next": "next_to", "nextto": "next_to",
    "past": "past",
    "around": "around",
}

#: The sentence template each action is performed from (A = moving block, B = static block).
SENTENCES: dict[str, str] = {
    "closer": "Slide {a} toward {b}",
    "away": "Slide {a} away from {b}",
    "next_to": "Slide {a} next to {b}",
    "past": "Slide {a} past {b}",
    "around": "Slide {a} around {b}",
}

# Prepositions as people wrote them in annotations, longest first so "next to" wins over "to".
_PREPOSITIONS: tuple[tuple[str, str], ...] = (
    ("closer to", "closer"), ("away from", "away"), ("next to", "next_to"),
    ("towards", "closer"), ("toward", "closer"), ("around", "around"), ("past", "past"),
)


def parse_action(name: str) -> str:
    """Return the canonical action for a typed name or alias, or raise InputError listing them."""
    key = str(name).strip().lower().replace("-", "_").replace(" ", "_")
    if key not in ALIASES:
        raise InputError(f"unknown action {name!r}; expected one of {', '.join(ACTIONS)} (aliases: toward, next)")
    return ALIASES[key]


def sentence_for(action: str, a: str = "A", b: str = "B") -> str:
    """The sentence that asks for ``action`` with mover ``a`` and static block ``b``."""
    return SENTENCES[parse_action(action)].format(a=a, b=b)


def parse_sentence(text: str, names: list[str] | tuple[str, ...]) -> tuple[str, int, int]:
    """Read ``Slide <subject> <preposition> <object>`` into (action, subject index, object index).

    ``names`` are the block names of the session (e.g. ``["Shell", "Stella Artois"]``); the
    subject is the moving block, the last-named block the static one. Trailing spaces and case
    are ignored. Raises InputError if no known preposition or block names are found.
    """
    clean = " ".join(str(text).split())
    low = clean.lower()
    for phrase, action in _PREPOSITIONS:
        m = re.search(rf"\b{re.escape(phrase)}\b", low)
        if not m:
            continue
        before, after = low[: m.start()], low[m.end():]
        subj = _find_name(before, names)
        obj = _find_name(after, names)
        if subj is None or obj is None or subj == obj:
            raise InputError(f"sentence {clean!r}: cannot tell the subject and object among {list(names)}")
        return action, subj, obj
    raise InputError(f"sentence {clean!r}: no known action (expected one of {', '.join(p for p, _ in _PREPOSITIONS)})")


def _find_name(fragment: str, names) -> int | None:
    """Index of the block name in ``fragment`` (longest match wins), or None."""
    best, best_len = None, 0
    for i, name in enumerate(names):
        n = str(name).lower().strip()
        if n and n in fragment and len(n) > best_len:
            best, best_len = i, len(n)
    return best
