"""Answers from files: grades given outside the review app, imported as named raters' answers.

All or nothing (one transaction); raters are created by name; importing the same file again
adds nothing (the first answer of a rater to an item wins, as on the web).
"""

from __future__ import annotations

import csv
import os
import secrets
from pathlib import Path

from lfo.core.clips import valid_clip_id
from lfo.review import sql
from lfo.review.validation import MAX_COMMENT, clean_name, parse_grade, parse_int
from lfo.utils.errors import InputError


def import_grades_csv(store, path: str | os.PathLike, experiment: str = "grade") -> dict:
    """Import grades from a CSV with columns ``rater, clip, grade[, comment][, wrong_step]`` into ``store``.

    Returns {"added": n, "already": m, "experiment": name}.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read grades CSV ({exc})", path) from exc
    reader = csv.DictReader(text.splitlines())
    header = [h.strip() for h in (reader.fieldnames or [])]
    if not {"rater", "clip", "grade"} <= set(header):
        raise InputError(f"expected a header with rater, clip, grade (got {header})", path)
    rows = list(reader)
    clip_ids = []
    for n, r in enumerate(rows, start=2):
        cid = (r.get("clip") or "").strip()
        if not valid_clip_id(cid) or not sql.clip_exists(store.db, cid):
            raise InputError(f"line {n}: unknown clip {cid!r}", path)
        clip_ids.append(cid)
    exp = store.ensure_experiment(experiment, "grade", sorted(set(clip_ids)))
    added = already = 0
    with store.transaction() as db:
        for n, (r, cid) in enumerate(zip(rows, clip_ids), start=2):
            try:
                name = clean_name(r.get("rater") or "")
                g = parse_grade((r.get("grade") or "").strip())
                comment = r.get("comment") or ""
                if len(comment) > MAX_COMMENT:
                    raise InputError(f"comment longer than {MAX_COMMENT} characters")
                ws = r.get("wrong_step")
                ws = None if ws is None or ws.strip() == "" else parse_int(ws.strip(), "wrong_step")
                if ws is not None and not 0 <= ws < len(store.steps(cid)):
                    raise InputError(f"wrong_step {ws} is not a step of clip {cid!r}")
            except InputError as exc:
                raise InputError(f"line {n}: {exc}", path) from None
            rid = sql.upsert_rater(db, name, secrets.token_urlsafe(24))["id"]
            item_id = sql.single_item_id(db, exp.id, cid)
            new = sql.insert_answer(db, rid, item_id, g, None, comment, ws, None, f"csv:{path.name}", None)
            added += new is not None
            already += new is None
    return {"added": added, "already": already, "experiment": exp.name}


def import_ratings(store, path: str | os.PathLike, ratings=None) -> dict:
    """Import an ``lfo.ratings/1`` file: each rating a clip (its demonstration, no video) in an
    *imported* grade experiment ``ratings-<file stem>`` (results only: never queued to raters),
    each grade the answer of the rater ``<file stem>:<rater>`` (names are per file) with source
    ``ratings:<file name>``. The file is checked whole first (:func:`lfo.core.ratings.load_ratings`);
    importing it again adds nothing. Grades are mapped from the file's scale onto 0..10.

    ``ratings``: the file already read (:class:`lfo.core.ratings.Ratings`), to skip reading it again.
    Returns {"added", "already", "clips", "experiment"}.
    """
    import re

    from lfo.core.clips import Clip
    from lfo.core.ratings import load_ratings

    path = Path(path).resolve()
    ratings = ratings or load_ratings(path)
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", path.stem)[:60]
    lo, hi = ratings.scale
    clips = [Clip(r.id, str(path.parent), "", r.action, r.sentence or r.demo.sentence or r.action, agent="ratings",
                  trajectory=r.demo.to_json()) for r in ratings.ratings]
    for c in clips:
        if not valid_clip_id(c.id):
            raise InputError(f"rating id {c.id!r} cannot be a clip id", path)
    store.add_clips(clips)
    exp = store.ensure_experiment(f"ratings-{stem}", "grade", [c.id for c in clips], title=f"Imported: {path.name}",
                                  imported=True)
    added = already = 0
    with store.transaction() as db:
        for r in ratings.ratings:
            item_id = sql.single_item_id(db, exp.id, r.id)
            for rater, grade in r.grades:
                rid = sql.upsert_rater(db, clean_name(f"{stem}:{rater}"), secrets.token_urlsafe(24))["id"]
                g = 10.0 * (grade - lo) / (hi - lo)
                new = sql.insert_answer(db, rid, item_id, g, None, "", None, None, f"ratings:{path.name}", None)
                added += new is not None
                already += new is None
    return {"added": added, "already": already, "clips": len(clips), "experiment": exp.name}
