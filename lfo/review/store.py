"""The review app's store: raters, the clip catalogue, experiments, queues and answers.

Every method validates before it writes and writes in one transaction (:mod:`lfo.review.db`);
the SQL is in :mod:`lfo.review.sql`, the queue dealing in :mod:`lfo.review.queue`, the value
checks in :mod:`lfo.review.validation`, imports from files in :mod:`lfo.review.imports`.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from lfo.core.clips import Clip, load_manifest, valid_clip_id
from lfo.review import access, sql
from lfo.review import queue as queues
from lfo.review.db import SCHEMA_VERSION, Database
from lfo.review.validation import (
    CHOICES,
    COMMENT_REQUIRED,
    EXPERIMENT_NAME,
    KINDS,
    clean_comment,
    clean_name,
    finite,
    parse_grade,
    parse_int,
    parse_seconds,
)
from lfo.utils.errors import InputError

__all__ = ["SCHEMA_VERSION", "Experiment", "NotFound", "QueueItem", "Rater", "Store", "Submission", "Unauthorized"]


class NotFound(InputError):
    """An unknown experiment, clip or queue item (the web app answers 404)."""


class Unauthorized(InputError):
    """A missing or unknown rater token (the web app answers 401)."""


@dataclass(frozen=True)
class Rater:
    id: int
    name: str
    token: str


@dataclass(frozen=True)
class Experiment:
    id: int
    name: str
    kind: str
    title: str
    per_rater: int | None
    imported: bool = False  # grades given elsewhere (lfo.ratings/1): results only, never queued to raters


@dataclass(frozen=True)
class QueueItem:
    """One item in a rater's queue: the clip (``clip_b`` too for A/B) in the order shown."""

    queue_id: int
    item_id: int
    position: int
    clip_a: str
    clip_b: str | None
    swapped: bool

    @property
    def shown(self) -> tuple[str, ...]:
        """Clip ids in display order (A/B: left, right)."""
        if self.clip_b is None:
            return (self.clip_a,)
        return (self.clip_b, self.clip_a) if self.swapped else (self.clip_a, self.clip_b)


@dataclass(frozen=True)
class Submission:
    answer_id: int
    created: bool  # False: this rater had already answered the item; the first answer is kept


def _natural_key(text: str | None) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", text or "")]


class Store(Database):
    """The review database at ``path`` (created and migrated on open; never wiped).

    Args:
        path: the SQLite file.
        seed: seeds the per-rater queue shuffles (:mod:`lfo.review.queue`).
    """

    def __init__(self, path: str | os.PathLike, seed: int = 0):
        self.seed = int(seed)
        super().__init__(path)

    # ------------------------------------------------------------------ raters
    def add_rater(self, name: str) -> Rater:
        """The rater called ``name``, created if new, without an access code: the answers of
        imported grades belong to such raters; they cannot sign in until invited."""
        name = clean_name(name)
        with self.transaction() as db:
            row = sql.upsert_rater(db, name, secrets.token_urlsafe(24))
        return Rater(row["id"], row["name"], row["token"])

    def invite(self, names: Iterable[str], reissue: bool = False) -> list[tuple[str, str | None]]:
        """Invite raters: (name, new access code) each, code None where the rater already had one
        (``reissue=True`` gives them a new one, and the old code stops working).

        Codes are returned once and stored hashed (:mod:`lfo.review.access`); all names are
        checked before anything is written.
        """
        names = [clean_name(n) for n in names]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise InputError(f"rater {dup!r} is listed twice")
        out = []
        with self.transaction() as db:
            for name in names:
                row = sql.upsert_rater(db, name, secrets.token_urlsafe(24))
                had = sql.rater_by_name(db, name)["code_hash"] is not None
                if had and not reissue:
                    out.append((name, None))
                    continue
                code = access.new_code()
                sql.set_rater_code(db, row["id"], access.hash_code(code))
                out.append((name, code))
        return out

    def sign_in(self, name: Any, code: Any) -> Rater:
        """The invited rater ``name`` if ``code`` is theirs; Unauthorized otherwise (the same
        answer, in about the same time, for an unknown name and a wrong code)."""
        try:
            name = clean_name(name)
        except InputError:
            name = ""
        row = sql.rater_by_name(self.db, name) if name else None
        if not access.check_code(code, None if row is None else row["code_hash"]):
            raise Unauthorized("unknown name or wrong access code")
        return Rater(row["id"], row["name"], row["token"])

    def rater(self, token: str | None) -> Rater:
        """The rater with this token; raise Unauthorized if there is none."""
        if not token or not isinstance(token, str) or len(token) > 200:
            raise Unauthorized("sign in first: no rater token")
        row = sql.rater_by_token(self.db, token)
        if row is None:
            raise Unauthorized("unknown rater token; sign in again")
        return Rater(row["id"], row["name"], row["token"])

    def raters(self) -> list[Rater]:
        return [Rater(r["id"], r["name"], r["token"]) for r in sql.raters(self.db)]

    def secret(self, key: str = "server_secret") -> bytes:
        """A random secret kept in the database (made on first use), so the CSRF tokens and the
        experimenter's cookie stay valid across restarts."""
        value = sql.setting(self.db, key)
        if value is None:
            with self.transaction() as db:
                sql.insert_setting(db, key, secrets.token_hex(32))
            value = sql.setting(self.db, key)
        return bytes.fromhex(value)

    # ------------------------------------------------------------------ clips
    def add_clips(self, clips: Iterable[Clip]) -> list[str]:
        """Insert or refresh clips (a re-rendered clip keeps its id and answers); return their ids."""
        clips = list(clips)
        for c in clips:
            if c.diagnostic:
                raise InputError(f"clip {c.id!r} is a diagnostic clip (it shows the model's progress, which would bias "
                                 "the raters); render clips for raters with python -m lfo.render", c.folder)
        ids = []
        with self.transaction() as db:
            for c in clips:
                old = sql.clip_origin(db, c.id)
                if old is not None and (old["folder"], old["file"], old["model_version"]) != (c.folder, c.file, c.model_version):
                    raise InputError(f"clip id {c.id!r} is already registered for {old['folder']}/{old['file']} "
                                     f"(model version {old['model_version']}); answers refer to it, so give the "
                                     "new clip another id (lfo.feedback adds the model version)", c.folder)
                sql.upsert_clip(db, (c.id, c.folder, c.file, c.action, c.sentence, c.layout, c.agent, c.model_version,
                                     c.view, c.frames, finite(c.progress), finite(c.evaluator),
                                     None if c.trajectory is None else json.dumps(c.trajectory)))
                ids.append(c.id)
        return ids

    def add_manifest(self, path: str | os.PathLike) -> list[str]:
        """Register every clip of an ``lfo.clips/1`` manifest (file or folder)."""
        return self.add_clips(load_manifest(path))

    def clip(self, clip_id: str) -> dict:
        """The clip's row as a dict (``trajectory`` parsed); raise NotFound for an unknown id."""
        if not isinstance(clip_id, str) or not valid_clip_id(clip_id):
            raise NotFound(f"no clip {clip_id!r}")
        row = sql.clip(self.db, clip_id)
        if row is None:
            raise NotFound(f"no clip {clip_id!r}")
        d = dict(row)
        d["trajectory"] = json.loads(d["trajectory"]) if d["trajectory"] else None
        return d

    def clip_file(self, clip_id: str) -> Path:
        """The clip's file, guaranteed inside its manifest's folder; NotFound otherwise."""
        c = self.clip(clip_id)
        folder = Path(c["folder"]).resolve()
        path = (folder / c["file"]).resolve()
        if not path.is_relative_to(folder) or not path.is_file():
            raise NotFound(f"no file for clip {clip_id!r}")
        return path

    def clips(self) -> list[dict]:
        return [dict(r) for r in sql.clip_list(self.db)]

    def clips_with_trajectory(self, action: str, model_version: str | None) -> list[dict]:
        """The clips of ``action`` by ``model_version`` that carry a trajectory (rows, ``trajectory`` parsed)."""
        return [self.clip(i) for i in sql.clip_ids_with_trajectory(self.db, action, model_version)]

    # ------------------------------------------------------------------ experiments
    def ensure_experiment(self, name: str, kind: str, items: Iterable[str | tuple[str, str]],
                          title: str | None = None, per_rater: int | None = None, imported: bool = False) -> Experiment:
        """Create the experiment if absent, and add any items it lacks (existing answers stay).

        ``items`` are clip ids (grade, which) or ``(old clip, new clip)`` pairs (ab).
        """
        if kind not in KINDS:
            raise InputError(f"unknown experiment kind {kind!r}; expected one of {', '.join(KINDS)}")
        if not isinstance(name, str) or not EXPERIMENT_NAME.match(name):
            raise InputError(f"experiment name {name!r} must match {EXPERIMENT_NAME.pattern}")
        if per_rater is not None and int(per_rater) < 1:
            raise InputError(f"per_rater must be a positive number of items or null, got {per_rater}")
        title = title or {"grade": "Grade", "which": "Which sentence", "ab": "A/B"}[kind]
        with self.transaction() as db:
            sql.insert_experiment(db, name, kind, title, per_rater, imported)
            row = sql.experiment_by_name(db, name)
            if row["kind"] != kind or bool(row["imported"]) != imported:
                raise InputError(f"experiment {name!r} exists as {'an imported ' if row['imported'] else 'a '}"
                                 f"{row['kind']!r} experiment; choose another name")
            for item in items:
                a, b = (item, None) if isinstance(item, str) else item
                if (kind == "ab") != (b is not None):
                    raise InputError(f"experiment {name!r} ({kind}): bad item {item!r}")
                for cid in (a, b):
                    if cid is not None and not sql.clip_exists(db, cid):
                        raise NotFound(f"experiment {name!r}: no clip {cid!r}; add its manifest first")
                sql.insert_item(db, row["id"], a, b)
        return _experiment(row)

    def ensure_default_experiments(self, clip_ids: Iterable[str], per_rater: int | None = None) -> list[Experiment]:
        """Grade and which-sentence over ``clip_ids``, and A/B over their old-vs-new pairs (if any)."""
        clip_ids = list(clip_ids)
        out = [self.ensure_experiment("grade", "grade", clip_ids, per_rater=per_rater),
               self.ensure_experiment("which", "which", clip_ids, per_rater=per_rater)]
        pairs = self.version_pairs(clip_ids)
        if pairs:
            out.append(self.ensure_experiment("ab", "ab", pairs, per_rater=per_rater))
        return out

    def version_pairs(self, clip_ids: Iterable[str], other_ids: Iterable[str] | None = None) -> list[tuple[str, str]]:
        """(old, new) pairs: same layout, action, view and agent, consecutive model versions.

        With ``other_ids``: pair each clip of ``clip_ids`` (old) with the matching one in ``other_ids`` (new).
        """
        def key(c):
            return (c["layout"], c["action"], c["view"], c["agent"])

        old = [self.clip(i) for i in clip_ids]
        if other_ids is not None:
            new = {key(c): c for c in (self.clip(i) for i in other_ids)}
            return [(c["id"], new[key(c)]["id"]) for c in old if c["layout"] is not None and key(c) in new
                    and new[key(c)]["id"] != c["id"]]
        groups: dict[tuple, list[dict]] = {}
        for c in old:
            if c["layout"] is not None and c["model_version"] is not None:
                groups.setdefault(key(c), []).append(c)
        pairs = []
        for group in groups.values():
            group.sort(key=lambda c: _natural_key(c["model_version"]))
            for a, b in zip(group, group[1:]):
                if a["model_version"] != b["model_version"]:
                    pairs.append((a["id"], b["id"]))
        return sorted(pairs)

    def queue_ab(self, old_manifest: str | os.PathLike, new_manifest: str | os.PathLike,
                 name: str | None = None, per_rater: int | None = None) -> Experiment:
        """Queue an A/B experiment old vs new from two manifests (what ``lfo.feedback`` does)."""
        old_ids = self.add_manifest(old_manifest)
        new_ids = self.add_manifest(new_manifest)
        pairs = self.version_pairs(old_ids, new_ids)
        if not pairs:
            raise InputError(f"no clip of {new_manifest} matches a clip of {old_manifest} "
                             "(same layout, action, view and agent)")
        if name is None:
            a, b = self.clip(pairs[0][0]), self.clip(pairs[0][1])
            name = f"ab-{a['action']}-{a['model_version'] or 'old'}-vs-{b['model_version'] or 'new'}"
            name = re.sub(r"[^A-Za-z0-9._-]", "_", name)[:80]
        return self.ensure_experiment(name, "ab", pairs, per_rater=per_rater)

    def experiments(self, raters: bool = False) -> list[Experiment]:
        """Every experiment (``raters=True``: only those raters answer, not the imported ones)."""
        return [e for e in (_experiment(r) for r in sql.experiments(self.db)) if not (raters and e.imported)]

    def experiment(self, key: int | str, raters: bool = False) -> Experiment:
        """By id (int or digits) or name; NotFound otherwise (and, with ``raters``, for an imported one)."""
        if isinstance(key, bool):
            row = None
        elif (isinstance(key, int) and 0 <= key < 2**31) or (isinstance(key, str) and re.fullmatch(r"[0-9]{1,9}", key)):
            row = sql.experiment_by_id(self.db, int(key))
        elif isinstance(key, str) and len(key) <= 80:
            row = sql.experiment_by_name(self.db, key)
        else:
            row = None
        if row is None or (raters and row["imported"]):
            raise NotFound(f"no experiment {key!r}")
        return _experiment(row)

    # ------------------------------------------------------------------ queues
    def queue(self, rater: Rater, experiment: Experiment) -> list[QueueItem]:
        """The rater's queue for the experiment, built (randomised, balanced) on first use."""
        rows = self._queue_rows(rater.id, experiment.id)
        target = queues.queue_length(sql.item_count(self.db, experiment.id), experiment.per_rater)
        if len(rows) >= target:
            return rows  # no write transaction on the common path
        with self.transaction() as db:
            self._fill_queue(db, rater.id, experiment)
        return self._queue_rows(rater.id, experiment.id)

    def queue_item(self, rater: Rater, queue_id: int) -> QueueItem:
        """The rater's own queue entry ``queue_id``; NotFound for anyone else's or an unknown one."""
        exp_id = sql.queue_experiment(self.db, queue_id, rater.id) if 0 <= queue_id < 2**31 else None
        if exp_id is None:
            raise NotFound(f"no queue item {queue_id} of yours")
        return next(q for q in self.queue(rater, self.experiment(exp_id)) if q.queue_id == queue_id)

    def _fill_queue(self, db: sqlite3.Connection, rater_id: int, exp: Experiment) -> None:
        queues.fill(db, self.seed, rater_id, exp.id, exp.kind, exp.per_rater)

    def _queue_rows(self, rater_id: int, exp_id: int) -> list[QueueItem]:
        return [QueueItem(r["id"], r["item_id"], r["position"], r["clip_a"], r["clip_b"], bool(r["swapped"]))
                for r in sql.queue_rows(self.db, rater_id, exp_id)]

    def status(self, rater: Rater, experiment: Experiment) -> tuple[int, int, QueueItem | None]:
        """(answered, queue length, first unanswered item or None) from one read of the queue."""
        queue = self.queue(rater, experiment)
        answered = sql.answered_item_ids(self.db, rater.id, experiment.id)
        nxt = next((q for q in queue if q.item_id not in answered), None)
        return sum(q.item_id in answered for q in queue), len(queue), nxt

    def next_item(self, rater: Rater, experiment: Experiment) -> QueueItem | None:
        """The first unanswered item of the rater's queue, or None when it is done."""
        return self.status(rater, experiment)[2]

    def progress(self, rater: Rater, experiment: Experiment) -> tuple[int, int]:
        """(answered, queue length) for "12 / 30"."""
        return self.status(rater, experiment)[:2]

    # ------------------------------------------------------------------ answers
    def submit(self, rater: Rater, experiment: Experiment, *, item: Any = None, clip: Any = None,
               grade: Any = None, choice: Any = None, comment: Any = None, wrong_step: Any = None,
               seconds: Any = None, source: str = "web") -> Submission:
        """Validate and store one answer (all checks before any write; one transaction).

        The item is named by ``item`` (its id) or, for grade and which-sentence, by ``clip``; it
        must be in the rater's queue. Grade: ``grade`` 0..10, ``comment`` required for 3..7,
        optional ``wrong_step`` (0-based index of the step where it went wrong). Which: ``choice``
        in CHOICES. A/B: ``choice`` = the id of the preferred clip, or "left"/"right" as shown. Raises InputError (bad
        value) or NotFound (unknown item/clip); nothing is stored then.
        """
        comment = clean_comment(comment)
        seconds = parse_seconds(seconds)
        with self.transaction() as db:
            self._fill_queue(db, rater.id, experiment)
            row = self._find_item(db, rater, experiment, item, clip)
            values = self._validate_answer(experiment, row, grade, choice, comment, wrong_step)
            new_id = sql.insert_answer(db, rater.id, row["item_id"], values["grade"], values["choice"], comment,
                                       values["wrong_step"], row["swapped"] if experiment.kind == "ab" else None,
                                       source, seconds)
            if new_id is not None:
                return Submission(new_id, True)
            return Submission(sql.answer_id(db, rater.id, row["item_id"]), False)

    def _find_item(self, db, rater: Rater, exp: Experiment, item: Any, clip: Any) -> sqlite3.Row:
        if item is not None and item != "":
            item_id = parse_int(item, "item")
            row = sql.queued_item(db, rater.id, exp.id, item_id)
            what = f"item {item_id}"
        elif clip is not None and clip != "":
            if exp.kind == "ab":
                raise InputError("an A/B answer names its item, not a clip")
            if not isinstance(clip, str) or not valid_clip_id(clip):
                raise NotFound(f"no clip {clip!r}")
            row = sql.queued_clip(db, rater.id, exp.id, clip)
            what = f"clip {clip!r}"
        else:
            raise InputError("name the item (or clip) being answered")
        if row is None:
            raise NotFound(f"{what} is not in your queue for experiment {exp.name!r}")
        return row

    def _validate_answer(self, exp: Experiment, row, grade, choice, comment: str, wrong_step) -> dict:
        out = {"grade": None, "choice": None, "wrong_step": None}
        if exp.kind == "grade":
            g = parse_grade(grade)
            if g in COMMENT_REQUIRED and not comment.strip():
                raise InputError(f"a comment is required for grades {COMMENT_REQUIRED[0]} to {COMMENT_REQUIRED[-1]}")
            out["grade"] = g
            if wrong_step is not None and wrong_step != "":
                k = parse_int(wrong_step, "wrong_step")
                n = len(self.steps(row["clip_a"]))
                if not 0 <= k < n:
                    raise InputError(f"wrong_step {k} is not a step of this clip (it has {n})")
                out["wrong_step"] = k
        elif exp.kind == "which":
            if not isinstance(choice, str) or choice not in CHOICES:
                raise InputError(f"choice {str(choice)[:40]!r} is not one of {', '.join(CHOICES)}")
            out["choice"] = choice
        else:
            if not isinstance(choice, str):
                raise InputError(f"choice must be text (a clip id, left or right), got {type(choice).__name__}")
            shown = (row["clip_b"], row["clip_a"]) if row["swapped"] else (row["clip_a"], row["clip_b"])
            choice = {"left": shown[0], "right": shown[1]}.get(choice, choice)  # the page names sides only
            if choice not in (row["clip_a"], row["clip_b"]):
                raise InputError(f"choice {str(choice)[:40]!r} is neither clip of this pair (nor left/right)")
            out["choice"] = choice
        return out

    def steps(self, clip_id: str) -> list:
        """The steps of the clip's trajectory (empty for a captured one)."""
        traj = self.clip(clip_id)["trajectory"] or {}
        return list(traj.get("steps") or [])

    def answer_count(self) -> int:
        return sql.answer_count(self.db)

    def answer_rows(self) -> list[dict]:
        """Every answer joined with its rater, experiment and clips (for results and CSV)."""
        return [dict(r) for r in sql.answer_rows(self.db)]

    def grades(self, action: str, model_version: str | None = None) -> list[dict]:
        """Every grade given to a clip of ``action`` (and ``model_version``): clip id, trajectory
        (JSON text or None), grade and wrong step, by clip then answer."""
        return [dict(r) for r in sql.grades_of(self.db, action, model_version)]

    def graded_versions(self, action: str) -> dict[str | None, int]:
        """Model version -> grades of its clips of ``action`` that carry a trajectory."""
        return sql.graded_versions(self.db, action)


def _experiment(row) -> Experiment:
    return Experiment(row["id"], row["name"], row["kind"], row["title"], row["per_rater"], bool(row["imported"]))
