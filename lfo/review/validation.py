"""What a rater or an import may send, checked before anything is written.

Names, grades, whole numbers and seconds arrive as form fields, JSON values or CSV cells; each
parser accepts exactly the valid forms and raises :class:`InputError` with what was expected.
"""

from __future__ import annotations

import math
import re
from typing import Any

from lfo.core.actions import ACTIONS, sentence_for
from lfo.utils.errors import InputError

#: Experiment kinds: grade 0..10, which sentence (five + none), A/B (old vs new).
KINDS = ("grade", "which", "ab")
#: What a rater may answer in "which sentence".
CHOICES = ACTIONS + ("none",)
MAX_COMMENT = 2000
MAX_NAME = 80
GRADE_MIN, GRADE_MAX = 0, 10
#: Grades for which a comment is required (the dissertation asks why for middling grades).
COMMENT_REQUIRED = range(3, 8)
#: Experiment names: what may appear in a URL and a file name.
EXPERIMENT_NAME = re.compile(r"^[A-Za-z0-9._-]{1,80}$")


def clean_name(name: Any) -> str:
    """A rater's name: 1..80 printable characters after trimming (kept verbatim otherwise)."""
    if not isinstance(name, str):
        raise InputError("name must be text")
    name = name.strip()
    if not name or len(name) > MAX_NAME or not name.isprintable():
        raise InputError(f"a name is 1 to {MAX_NAME} printable characters")
    return name


def clean_comment(comment: Any) -> str:
    """A comment: text of at most :data:`MAX_COMMENT` characters without NUL ("" for none)."""
    comment = "" if comment is None else comment
    if not isinstance(comment, str):
        raise InputError("comment must be text")
    if len(comment) > MAX_COMMENT:
        raise InputError(f"comment too long ({len(comment)} characters; at most {MAX_COMMENT})")
    if "\x00" in comment:
        raise InputError("comment contains a NUL character")
    return comment


def parse_int(value: Any, what: str) -> int:
    """A whole number from an int or a string of at most nine digits (booleans refused)."""
    if isinstance(value, bool):
        raise InputError(f"{what} must be a whole number, got {value!r}")
    if isinstance(value, int) and abs(value) < 10**9:
        return value
    if isinstance(value, str) and re.fullmatch(r"-?\d{1,9}", value.strip()):
        return int(value.strip())
    raise InputError(f"{what} must be a whole number, got {str(value)[:40]!r}")


def parse_grade(value: Any) -> int:
    """A grade from a form or a CSV cell: a whole number in GRADE_MIN..GRADE_MAX."""
    g = parse_int(value, "grade")
    if not GRADE_MIN <= g <= GRADE_MAX:
        raise InputError(f"grade {g} is outside {GRADE_MIN}..{GRADE_MAX}")
    return g


def parse_seconds(value: Any) -> float | None:
    """Seconds spent on a page: a finite number in 0..1e6, or None."""
    if value is None or value == "":
        return None
    try:
        s = float(value)
    except (TypeError, ValueError):
        raise InputError(f"seconds must be a number, got {str(value)[:40]!r}") from None
    if not math.isfinite(s) or s < 0 or s > 1e6:
        raise InputError(f"seconds {s} is out of range")
    return s


def finite(value: float | None) -> float | None:
    """``value``, or None where it is NaN or infinite (SQLite would store them as NULL anyway)."""
    return value if value is None or math.isfinite(value) else None


def default_sentences() -> list[tuple[str, str]]:
    """(choice, label) pairs for "which sentence": the five sentences, then "None of these"."""
    return [(a, sentence_for(a)) for a in ACTIONS] + [("none", "None of these")]
