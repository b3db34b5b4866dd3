"""``lfo.ratings/1``: people's grades of demonstrations, from any source (``../shared/docs/formats.md``).

The review app's export, another lab's study or the original system's raters
(``../shared/data/human_grades/``) all arrive in this one format; the whole file is checked
before anything uses it, so a bad file imports nothing: wrong format tag, a scale that is not
two increasing numbers, a grade outside the scale or not a number, an unknown action, a
duplicate id, a trajectory that is not one (the one loader checks it) or that starts a cube off
the table or slides one more than :data:`OFF_TABLE_BLOCKS` block sizes beyond its edge (the
original simulator let a cube hang over the edge, by up to about one block).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lfo.core import limits
from lfo.core.actions import parse_action
from lfo.core.demonstration import Demonstration
from lfo.utils.errors import InputError

FORMAT = "lfo.ratings/1"
#: How far past the table's edge (in block sizes) a slide may take a cube's centre.
OFF_TABLE_BLOCKS = 2.0
#: Ratings in one file and grades per rating: what a small file may ask for (docs/limits.md).
MAX_RATINGS = 10_000
MAX_GRADES = 100
#: Ids and rater names: what may become a clip id and a rater's name in the review store.
ID_PATTERN = re.compile(r"^[A-Za-z0-9._-]{1,120}$")
MAX_RATER = 80


@dataclass(frozen=True)
class Rating:
    """One demonstration and the grades people gave it."""

    id: str
    action: str
    sentence: str | None
    grades: tuple[tuple[str, float], ...]  # (rater, grade) in file order
    demo: Demonstration

    @property
    def mean(self) -> float:
        return float(np.mean([g for _, g in self.grades]))


@dataclass(frozen=True)
class Ratings:
    path: Path
    scale: tuple[float, float]
    question: str | None
    ratings: tuple[Rating, ...]

    def of(self, action: str) -> list[Rating]:
        """The ratings of ``action`` (an alias is accepted); InputError naming the file if there are none."""
        action = parse_action(action)
        out = [r for r in self.ratings if r.action == action]
        if not out:
            have = sorted({r.action for r in self.ratings})
            raise InputError(f"no ratings of {action!r} (the file rates {', '.join(have)})", self.path)
        return out

    def raters(self) -> list[str]:
        return sorted({name for r in self.ratings for name, _ in r.grades})


def load_ratings(path: str | os.PathLike) -> Ratings:
    """Read and check an ``lfo.ratings/1`` file; any problem is one InputError naming the file and the entry."""
    path = Path(path)
    data = limits.read_json(path)
    try:
        return _parse(data, path)
    except InputError as exc:
        raise InputError(exc.message, path) from None


def _parse(data: Any, path: Path) -> Ratings:
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise InputError(f"expected an object with format {FORMAT!r}, got {str(got)[:40]!r}")
    scale = data.get("scale", [0, 10])
    if not (isinstance(scale, list) and len(scale) == 2):
        raise InputError(f"scale: expected [lowest, highest], got {str(scale)[:40]!r}")
    lo, hi = (limits.number(v, "scale", -1e6, 1e6) for v in scale)
    if not lo < hi:
        raise InputError(f"scale: expected lowest < highest, got {scale!r}")
    raw = data.get("ratings")
    if not isinstance(raw, list) or not raw:
        raise InputError("ratings: expected a non-empty list")
    if len(raw) > MAX_RATINGS:
        raise InputError(f"ratings: {len(raw)} entries is over {MAX_RATINGS} (docs/limits.md)")
    seen: set[str] = set()
    out = []
    for i, r in enumerate(raw):
        where = f"ratings[{i}]"
        if not isinstance(r, dict):
            raise InputError(f"{where}: expected an object with id, action, grades, trajectory")
        rid = r.get("id")
        if not isinstance(rid, str) or not ID_PATTERN.match(rid):
            raise InputError(f"{where}.id: expected 1-120 characters of A-Z a-z 0-9 . _ -, got {str(rid)[:40]!r}")
        if rid in seen:
            raise InputError(f"{where}.id: {rid!r} appears twice")
        seen.add(rid)
        action = parse_action(r.get("action")) if isinstance(r.get("action"), str) else None
        if action is None:
            raise InputError(f"{where}.action: expected an action name, got {str(r.get('action'))[:40]!r}")
        grades = _grades(r.get("grades"), f"{where}.grades", lo, hi)
        demo = Demonstration.from_json(r.get("trajectory"), where=f"{where}.trajectory")
        if demo.action is not None and demo.action != action:
            raise InputError(f"{where}: the trajectory's action {demo.action!r} is not the rating's {action!r}")
        _on_table(demo, f"{where}.trajectory")
        out.append(Rating(rid, action, r.get("sentence") if isinstance(r.get("sentence"), str) else None,
                          grades, demo))
    question = data.get("question") if isinstance(data.get("question"), str) else None
    return Ratings(path, (lo, hi), question, tuple(out))


def _grades(value: Any, where: str, lo: float, hi: float) -> tuple[tuple[str, float], ...]:
    if not isinstance(value, list) or not value or len(value) > MAX_GRADES:
        raise InputError(f"{where}: expected 1 to {MAX_GRADES} {{rater, grade}} objects")
    out, raters = [], set()
    for j, g in enumerate(value):
        if not isinstance(g, dict):
            raise InputError(f"{where}[{j}]: expected {{rater, grade}}")
        name = g.get("rater")
        if not isinstance(name, str) or not name.strip() or len(name) > MAX_RATER or not name.isprintable():
            raise InputError(f"{where}[{j}].rater: expected a name of 1 to {MAX_RATER} printable characters")
        if name in raters:
            raise InputError(f"{where}[{j}].rater: {name!r} grades this demonstration twice")
        raters.add(name)
        out.append((name.strip(), limits.number(g.get("grade"), f"{where}[{j}].grade", lo, hi)))
    return tuple(out)


def _on_table(demo: Demonstration, where: str) -> None:
    x0, y0, x1, y1 = demo.table
    start = np.asarray(demo.start, float)
    off = (start[:, 0] < x0) | (start[:, 0] > x1) | (start[:, 1] < y0) | (start[:, 1] > y1)
    if off.any():
        k = int(np.flatnonzero(off)[0])
        raise InputError(f"{where}.start[{k}]: ({start[k, 0]:g}, {start[k, 1]:g}) is off the table {list(demo.table)}")
    m = OFF_TABLE_BLOCKS * demo.block_size
    for i, s in enumerate(demo.steps):
        x, y = s.to[0], s.to[1]
        if x < x0 - m or x > x1 + m or y < y0 - m or y > y1 + m:
            raise InputError(f"{where}.steps[{i}].to: ({x:g}, {y:g}) is off the table {list(demo.table)}")
