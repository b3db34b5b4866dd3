"""The review app's SQLite store: raters, clips, experiments, per-rater queues and answers.

Why it looks like this: a lab trusts it with a day of raters' work, so

- WAL journal, ``synchronous=FULL``, foreign keys on, every write in one ``BEGIN IMMEDIATE``
  transaction: an answer that was acknowledged is on disk, whatever kills the server after;
- the schema is versioned (``schema_version``) and migrated forward on open, never wiped;
  a database from a newer lfo is refused rather than guessed at;
- ``answers`` has ``UNIQUE (rater_id, item_id)``: a resubmitted answer (double click, retry
  after a lost response) is stored once and the first answer wins;
- only parameterised SQL: names and comments are stored verbatim, quotes and all.

One connection per thread (the web server runs request handlers in a thread pool).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import json
import math
import os
import random
import re
import secrets
import sqlite3
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator

import numpy as np

from lfo.core.actions import ACTIONS, sentence_for
from lfo.review.manifest import Clip, load_manifest, valid_clip_id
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

MIGRATIONS: tuple[str, ...] = (
    # 1: the core tables.
    """
    CREATE TABLE raters (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        token TEXT NOT NULL UNIQUE,
        created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
    );
    CREATE TABLE clips (
        id TEXT PRIMARY KEY,
        folder TEXT NOT NULL,
        file TEXT NOT NULL,
        action TEXT NOT NULL,
        sentence TEXT NOT NULL,
        layout INTEGER, agent TEXT, model_version TEXT, view TEXT, frames INTEGER,
        progress REAL, evaluator REAL, trajectory TEXT,
        added TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
    );
    CREATE TABLE experiments (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        kind TEXT NOT NULL CHECK (kind IN ('grade', 'which', 'ab')),
        title TEXT NOT NULL,
        per_rater INTEGER CHECK (per_rater IS NULL OR per_rater > 0),
        created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
    );
    CREATE TABLE items (
        id INTEGER PRIMARY KEY,
        experiment_id INTEGER NOT NULL REFERENCES experiments(id),
        clip_a TEXT NOT NULL REFERENCES clips(id),
        clip_b TEXT REFERENCES clips(id)
    );
    CREATE UNIQUE INDEX items_unique ON items (experiment_id, clip_a, IFNULL(clip_b, ''));
    CREATE TABLE queue (
        id INTEGER PRIMARY KEY,
        rater_id INTEGER NOT NULL REFERENCES raters(id),
        experiment_id INTEGER NOT NULL REFERENCES experiments(id),
        item_id INTEGER NOT NULL REFERENCES items(id),
        position INTEGER NOT NULL,
        swapped INTEGER NOT NULL DEFAULT 0 CHECK (swapped IN (0, 1)),
        UNIQUE (rater_id, item_id),
        UNIQUE (rater_id, experiment_id, position)
    );
    CREATE TABLE answers (
        id INTEGER PRIMARY KEY,
        rater_id INTEGER NOT NULL REFERENCES raters(id),
        item_id INTEGER NOT NULL REFERENCES items(id),
        grade INTEGER CHECK (grade IS NULL OR grade BETWEEN 0 AND 10),
        choice TEXT,
        comment TEXT NOT NULL DEFAULT '' CHECK (length(comment) <= 2000),
        wrong_step INTEGER CHECK (wrong_step IS NULL OR wrong_step >= 0),
        swapped INTEGER,
        source TEXT NOT NULL DEFAULT 'web',
        created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
        UNIQUE (rater_id, item_id)
    );
    """,
    # 2: time spent on the page per answer, and lookup indexes for results.
    """
    ALTER TABLE answers ADD COLUMN seconds REAL CHECK (seconds IS NULL OR seconds >= 0);
    CREATE INDEX answers_item ON answers (item_id);
    CREATE INDEX queue_item ON queue (item_id);
    """,
)
SCHEMA_VERSION = len(MIGRATIONS)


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


@dataclass
class FeedbackSets:
    """Demonstrations to update a progress model with, from human answers."""

    positives: list = dataclasses.field(default_factory=list)
    negatives: list = dataclasses.field(default_factory=list)
    positive_clips: list[str] = dataclasses.field(default_factory=list)
    negative_clips: list[str] = dataclasses.field(default_factory=list)
    marked: list[tuple[str, int]] = dataclasses.field(default_factory=list)  # (clip, wrong step)
    mean_grades: dict[str, float] = dataclasses.field(default_factory=dict)


def _natural_key(text: str | None) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", text or "")]


class Store:
    """The review database at ``path`` (created and migrated on open; never wiped).

    Args:
        path: the SQLite file.
        seed: seeds the per-rater queue shuffles (a queue is a pure function of seed, experiment,
            rater and what others were given before).
    """

    def __init__(self, path: str | os.PathLike, seed: int = 0):
        self.path = Path(path)
        self.seed = int(seed)
        self._local = threading.local()
        self._write_lock = threading.Lock()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._migrate()

    # ------------------------------------------------------------------ connections
    def _connect(self) -> sqlite3.Connection:
        try:
            db = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        except sqlite3.Error as exc:
            raise InputError(f"cannot open the review database ({exc})", self.path) from exc
        db.row_factory = sqlite3.Row
        db.execute("PRAGMA busy_timeout = 30000")
        mode = db.execute("PRAGMA journal_mode = WAL").fetchone()[0]
        if mode.lower() != "wal":
            raise InputError(f"cannot switch the database to WAL (got {mode!r})", self.path)
        db.execute("PRAGMA synchronous = FULL")
        db.execute("PRAGMA foreign_keys = ON")
        return db

    @property
    def db(self) -> sqlite3.Connection:
        """This thread's connection."""
        db = getattr(self._local, "db", None)
        if db is None:
            db = self._local.db = self._connect()
        return db

    def close(self) -> None:
        """Close this thread's connection (others close when their threads end)."""
        db = getattr(self._local, "db", None)
        if db is not None:
            db.close()
            self._local.db = None

    @contextlib.contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """``BEGIN IMMEDIATE`` ... ``COMMIT`` (rollback on any error): one writer at a time.

        Writers of this process queue on a lock (no busy-wait sleeps under load); other
        processes (an import while the server runs) wait on SQLite's busy timeout.
        """
        db = self.db
        with self._write_lock:
            db.execute("BEGIN IMMEDIATE")
            try:
                yield db
            except BaseException:
                db.execute("ROLLBACK")
                raise
            db.execute("COMMIT")

    def _migrate(self) -> None:
        db = self.db
        with self.transaction():
            db.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL, "
                       "applied TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))")
            row = db.execute("SELECT MAX(version) FROM schema_version").fetchone()
            current = row[0] or 0
            if current > SCHEMA_VERSION:
                raise InputError(f"database schema version {current} is newer than this lfo's "
                                 f"({SCHEMA_VERSION}); upgrade lfo instead of opening it with an old one", self.path)
            for version in range(current + 1, SCHEMA_VERSION + 1):
                for statement in _statements(MIGRATIONS[version - 1]):
                    db.execute(statement)
                db.execute("INSERT INTO schema_version (version) VALUES (?)", (version,))

    def schema_version(self) -> int:
        """The database's schema version (== SCHEMA_VERSION after open)."""
        return int(self.db.execute("SELECT MAX(version) FROM schema_version").fetchone()[0])

    def integrity_check(self) -> str:
        """``PRAGMA integrity_check`` ("ok" when the file is sound)."""
        return str(self.db.execute("PRAGMA integrity_check").fetchone()[0])

    # ------------------------------------------------------------------ raters
    def sign_in(self, name: str) -> Rater:
        """The rater called ``name`` (created on first sign-in), so a rater can stop and come back."""
        name = clean_name(name)
        with self.transaction() as db:
            row = _upsert_rater(db, name)
        return Rater(row["id"], row["name"], row["token"])

    def rater(self, token: str | None) -> Rater:
        """The rater with this token; raise Unauthorized if there is none."""
        if not token or not isinstance(token, str) or len(token) > 200:
            raise Unauthorized("sign in first: no rater token")
        row = self.db.execute("SELECT id, name, token FROM raters WHERE token = ?", (token,)).fetchone()
        if row is None:
            raise Unauthorized("unknown rater token; sign in again")
        return Rater(row["id"], row["name"], row["token"])

    def raters(self) -> list[Rater]:
        return [Rater(r["id"], r["name"], r["token"]) for r in self.db.execute("SELECT * FROM raters ORDER BY id")]

    # ------------------------------------------------------------------ clips
    def add_clips(self, clips: Iterable[Clip]) -> list[str]:
        """Insert or refresh clips (a re-rendered clip keeps its id and answers); return their ids."""
        ids = []
        with self.transaction() as db:
            for c in clips:
                old = db.execute("SELECT folder, file, model_version FROM clips WHERE id = ?", (c.id,)).fetchone()
                if old is not None and (old["folder"], old["file"], old["model_version"]) != (c.folder, c.file, c.model_version):
                    raise InputError(f"clip id {c.id!r} is already registered for {old['folder']}/{old['file']} "
                                     f"(model version {old['model_version']}); answers refer to it, so give the "
                                     "new clip another id (lfo.feedback adds the model version)", c.folder)
                db.execute(
                    "INSERT INTO clips (id, folder, file, action, sentence, layout, agent, model_version, view, "
                    "frames, progress, evaluator, trajectory) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?) "
                    "ON CONFLICT(id) DO UPDATE SET folder=excluded.folder, file=excluded.file, "
                    "action=excluded.action, sentence=excluded.sentence, layout=excluded.layout, "
                    "agent=excluded.agent, model_version=excluded.model_version, view=excluded.view, "
                    "frames=excluded.frames, progress=excluded.progress, evaluator=excluded.evaluator, "
                    "trajectory=excluded.trajectory",
                    (c.id, c.folder, c.file, c.action, c.sentence, c.layout, c.agent, c.model_version, c.view,
                     c.frames, _finite(c.progress), _finite(c.evaluator),
                     None if c.trajectory is None else json.dumps(c.trajectory)),
                )
                ids.append(c.id)
        return ids

    def add_manifest(self, path: str | os.PathLike) -> list[str]:
        """Register every clip of an ``lfo.clips/1`` manifest (file or folder)."""
        return self.add_clips(load_manifest(path))

    def clip(self, clip_id: str) -> dict:
        """The clip's row as a dict (``trajectory`` parsed); raise NotFound for an unknown id."""
        if not isinstance(clip_id, str) or not valid_clip_id(clip_id):
            raise NotFound(f"no clip {clip_id!r}")
        row = self.db.execute("SELECT * FROM clips WHERE id = ?", (clip_id,)).fetchone()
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
        return [dict(r) for r in self.db.execute(
            "SELECT id, file, action, sentence, layout, agent, model_version, view, frames, progress, evaluator "
            "FROM clips ORDER BY id")]

    # ------------------------------------------------------------------ experiments
    def ensure_experiment(self, name: str, kind: str, items: Iterable[str | tuple[str, str]],
                          title: str | None = None, per_rater: int | None = None) -> Experiment:
        """Create the experiment if absent, and add any items it lacks (existing answers stay).

        ``items`` are clip ids (grade, which) or ``(old clip, new clip)`` pairs (ab).
        """
        if kind not in KINDS:
            raise InputError(f"unknown experiment kind {kind!r}; expected one of {', '.join(KINDS)}")
        if not isinstance(name, str) or not re.match(r"^[A-Za-z0-9._-]{1,80}$", name):
            raise InputError(f"experiment name {name!r} must match ^[A-Za-z0-9._-]{{1,80}}$")
        if per_rater is not None and int(per_rater) < 1:
            raise InputError(f"per_rater must be a positive number of items or null, got {per_rater}")
        title = title or {"grade": "Grade", "which": "Which sentence", "ab": "A/B"}[kind]
        with self.transaction() as db:
            db.execute("INSERT INTO experiments (name, kind, title, per_rater) VALUES (?,?,?,?) "
                       "ON CONFLICT(name) DO NOTHING", (name, kind, title, per_rater))
            row = db.execute("SELECT * FROM experiments WHERE name = ?", (name,)).fetchone()
            if row["kind"] != kind:
                raise InputError(f"experiment {name!r} exists with kind {row['kind']!r}, not {kind!r}")
            for item in items:
                a, b = (item, None) if isinstance(item, str) else item
                if (kind == "ab") != (b is not None):
                    raise InputError(f"experiment {name!r} ({kind}): bad item {item!r}")
                for cid in (a, b):
                    if cid is not None and db.execute("SELECT 1 FROM clips WHERE id = ?", (cid,)).fetchone() is None:
                        raise NotFound(f"experiment {name!r}: no clip {cid!r}; add its manifest first")
                db.execute("INSERT INTO items (experiment_id, clip_a, clip_b) VALUES (?,?,?) "
                           "ON CONFLICT DO NOTHING", (row["id"], a, b))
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

    def experiments(self) -> list[Experiment]:
        return [_experiment(r) for r in self.db.execute("SELECT * FROM experiments ORDER BY id")]

    def experiment(self, key: int | str) -> Experiment:
        """By id (int or digits) or name; NotFound otherwise."""
        if isinstance(key, bool):
            row = None
        elif (isinstance(key, int) and 0 <= key < 2**31) or (isinstance(key, str) and key.isdigit() and len(key) < 10):
            row = self.db.execute("SELECT * FROM experiments WHERE id = ?", (int(key),)).fetchone()
        elif isinstance(key, str) and len(key) <= 80:
            row = self.db.execute("SELECT * FROM experiments WHERE name = ?", (key,)).fetchone()
        else:
            row = None
        if row is None:
            raise NotFound(f"no experiment {key!r}")
        return _experiment(row)

    # ------------------------------------------------------------------ queues
    def queue(self, rater: Rater, experiment: Experiment) -> list[QueueItem]:
        """The rater's queue for the experiment, built (randomised, balanced) on first use."""
        rows = self._queue_rows(rater.id, experiment.id)
        n_items = self.db.execute("SELECT COUNT(*) FROM items WHERE experiment_id = ?", (experiment.id,)).fetchone()[0]
        target = n_items if experiment.per_rater is None else min(experiment.per_rater, n_items)
        if len(rows) >= target:
            return rows  # no write transaction on the common path
        with self.transaction() as db:
            self._ensure_queue(db, rater.id, experiment)
        return self._queue_rows(rater.id, experiment.id)

    def _ensure_queue(self, db: sqlite3.Connection, rater_id: int, exp: Experiment) -> None:
        items = [r[0] for r in db.execute("SELECT id FROM items WHERE experiment_id = ? ORDER BY id", (exp.id,))]
        queued = {r[0] for r in db.execute("SELECT item_id FROM queue WHERE rater_id = ? AND experiment_id = ?",
                                           (rater_id, exp.id))}
        target = len(items) if exp.per_rater is None else min(exp.per_rater, len(items))
        if len(queued) >= target:
            return
        # Balanced: the items fewest raters have been given go first; ties broken at random.
        counts = dict(db.execute("SELECT item_id, COUNT(*) FROM queue WHERE experiment_id = ? GROUP BY item_id",
                                 (exp.id,)).fetchall())
        rng = random.Random(f"lfo.review:{self.seed}:{exp.id}:{rater_id}:{len(queued)}")
        missing = [i for i in items if i not in queued]
        rng.shuffle(missing)
        missing.sort(key=lambda i: counts.get(i, 0))
        chosen = missing[: target - len(queued)]
        rng.shuffle(chosen)
        # A/B: half the pairs shown new-first, so position never tells which is which.
        flags = [k % 2 for k in range(len(chosen))]
        rng.shuffle(flags)
        start = db.execute("SELECT COALESCE(MAX(position) + 1, 0) FROM queue WHERE rater_id = ? AND experiment_id = ?",
                           (rater_id, exp.id)).fetchone()[0]
        db.executemany("INSERT INTO queue (rater_id, experiment_id, item_id, position, swapped) VALUES (?,?,?,?,?)",
                       [(rater_id, exp.id, item, start + k, int(exp.kind == "ab" and flag))
                        for k, (item, flag) in enumerate(zip(chosen, flags))])

    def _queue_rows(self, rater_id: int, exp_id: int) -> list[QueueItem]:
        rows = self.db.execute(
            "SELECT q.id, q.item_id, q.position, q.swapped, i.clip_a, i.clip_b FROM queue q JOIN items i "
            "ON i.id = q.item_id WHERE q.rater_id = ? AND q.experiment_id = ? ORDER BY q.position", (rater_id, exp_id))
        return [QueueItem(r["id"], r["item_id"], r["position"], r["clip_a"], r["clip_b"], bool(r["swapped"]))
                for r in rows]

    def status(self, rater: Rater, experiment: Experiment) -> tuple[int, int, QueueItem | None]:
        """(answered, queue length, first unanswered item or None) from one read of the queue."""
        queue = self.queue(rater, experiment)
        answered = self._answered(rater.id, experiment.id)
        nxt = next((q for q in queue if q.item_id not in answered), None)
        return sum(q.item_id in answered for q in queue), len(queue), nxt

    def next_item(self, rater: Rater, experiment: Experiment) -> QueueItem | None:
        """The first unanswered item of the rater's queue, or None when it is done."""
        return self.status(rater, experiment)[2]

    def progress(self, rater: Rater, experiment: Experiment) -> tuple[int, int]:
        """(answered, queue length) for "12 / 30"."""
        return self.status(rater, experiment)[:2]

    def _answered(self, rater_id: int, exp_id: int) -> set[int]:
        return {r[0] for r in self.db.execute(
            "SELECT a.item_id FROM answers a JOIN items i ON i.id = a.item_id WHERE a.rater_id = ? "
            "AND i.experiment_id = ?", (rater_id, exp_id))}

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
        comment = "" if comment is None else comment
        if not isinstance(comment, str):
            raise InputError("comment must be text")
        if len(comment) > MAX_COMMENT:
            raise InputError(f"comment too long ({len(comment)} characters; at most {MAX_COMMENT})")
        if "\x00" in comment:
            raise InputError("comment contains a NUL character")
        seconds = _parse_seconds(seconds)
        with self.transaction() as db:
            self._ensure_queue(db, rater.id, experiment)
            row = self._find_item(db, rater, experiment, item, clip)
            values = self._validate_answer(experiment, row, grade, choice, comment, wrong_step)
            cur = db.execute(
                "INSERT INTO answers (rater_id, item_id, grade, choice, comment, wrong_step, swapped, source, seconds) "
                "VALUES (?,?,?,?,?,?,?,?,?) ON CONFLICT(rater_id, item_id) DO NOTHING",
                (rater.id, row["item_id"], values["grade"], values["choice"], comment, values["wrong_step"],
                 row["swapped"] if experiment.kind == "ab" else None, source, seconds))
            if cur.rowcount:
                return Submission(cur.lastrowid, True)
            existing = db.execute("SELECT id FROM answers WHERE rater_id = ? AND item_id = ?",
                                  (rater.id, row["item_id"])).fetchone()
            return Submission(existing[0], False)

    def _find_item(self, db, rater: Rater, exp: Experiment, item: Any, clip: Any) -> sqlite3.Row:
        sql = ("SELECT q.item_id, q.swapped, i.clip_a, i.clip_b FROM queue q JOIN items i ON i.id = q.item_id "
               "WHERE q.rater_id = ? AND q.experiment_id = ? AND ")
        if item is not None and item != "":
            item_id = _parse_int(item, "item")
            row = db.execute(sql + "q.item_id = ?", (rater.id, exp.id, item_id)).fetchone()
            what = f"item {item_id}"
        elif clip is not None and clip != "":
            if exp.kind == "ab":
                raise InputError("an A/B answer names its item, not a clip")
            if not isinstance(clip, str) or not valid_clip_id(clip):
                raise NotFound(f"no clip {clip!r}")
            row = db.execute(sql + "i.clip_a = ?", (rater.id, exp.id, clip)).fetchone()
            what = f"clip {clip!r}"
        else:
            raise InputError("name the item (or clip) being answered")
        if row is None:
            raise NotFound(f"{what} is not in your queue for experiment {exp.name!r}")
        return row

    def _validate_answer(self, exp: Experiment, row, grade, choice, comment: str, wrong_step) -> dict:
        out = {"grade": None, "choice": None, "wrong_step": None}
        if exp.kind == "grade":
            g = _parse_grade(grade)
            if g in COMMENT_REQUIRED and not comment.strip():
                raise InputError(f"a comment is required for grades {COMMENT_REQUIRED[0]} to {COMMENT_REQUIRED[-1]}")
            out["grade"] = g
            if wrong_step is not None and wrong_step != "":
                k = _parse_int(wrong_step, "wrong_step")
                n = len(self._steps(row["clip_a"]))
                if not 0 <= k < n:
                    raise InputError(f"wrong_step {k} is not a step of this clip (it has {n})")
                out["wrong_step"] = k
        elif exp.kind == "which":
            if choice not in CHOICES:
                raise InputError(f"choice {str(choice)[:40]!r} is not one of {', '.join(CHOICES)}")
            out["choice"] = choice
        else:
            shown = (row["clip_b"], row["clip_a"]) if row["swapped"] else (row["clip_a"], row["clip_b"])
            choice = {"left": shown[0], "right": shown[1]}.get(choice, choice)  # the page names sides only
            if choice not in (row["clip_a"], row["clip_b"]):
                raise InputError(f"choice {str(choice)[:40]!r} is neither clip of this pair (nor left/right)")
            out["choice"] = choice
        return out

    def _steps(self, clip_id: str) -> list:
        traj = self.clip(clip_id)["trajectory"] or {}
        return list(traj.get("steps") or [])

    def answer_count(self) -> int:
        return int(self.db.execute("SELECT COUNT(*) FROM answers").fetchone()[0])

    def answer_rows(self) -> list[dict]:
        """Every answer joined with its rater, experiment and clips (for results and CSV)."""
        rows = self.db.execute(
            "SELECT a.id AS answer_id, e.id AS experiment_id, e.name AS experiment, e.kind, r.name AS rater, "
            "a.rater_id, a.item_id, i.clip_a, i.clip_b, a.grade, a.choice, a.comment, a.wrong_step, a.swapped, "
            "a.seconds, a.source, a.created, ca.action, ca.agent, ca.model_version, ca.progress, ca.evaluator, "
            "ca.layout, cb.model_version AS model_version_b, cb.agent AS agent_b "
            "FROM answers a JOIN items i ON i.id = a.item_id JOIN experiments e ON e.id = i.experiment_id "
            "JOIN raters r ON r.id = a.rater_id JOIN clips ca ON ca.id = i.clip_a "
            "LEFT JOIN clips cb ON cb.id = i.clip_b ORDER BY a.id")
        return [dict(r) for r in rows]

    # ------------------------------------------------------------------ grades import, feedback
    def import_grades_csv(self, path: str | os.PathLike, experiment: str = "grade") -> dict:
        """Import grades from a CSV with columns ``rater, clip, grade[, comment][, wrong_step]``.

        All or nothing (one transaction); raters are created by name; re-importing the same
        file adds nothing. Returns {"added": n, "already": m}.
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
            if not valid_clip_id(cid) or self.db.execute("SELECT 1 FROM clips WHERE id=?", (cid,)).fetchone() is None:
                raise InputError(f"line {n}: unknown clip {cid!r}", path)
            clip_ids.append(cid)
        exp = self.ensure_experiment(experiment, "grade", sorted(set(clip_ids)))
        added = already = 0
        with self.transaction() as db:
            for n, (r, cid) in enumerate(zip(rows, clip_ids), start=2):
                try:
                    name = clean_name(r.get("rater") or "")
                    g = _parse_grade((r.get("grade") or "").strip())
                    comment = r.get("comment") or ""
                    if len(comment) > MAX_COMMENT:
                        raise InputError(f"comment longer than {MAX_COMMENT} characters")
                    ws = r.get("wrong_step")
                    ws = None if ws is None or ws.strip() == "" else _parse_int(ws.strip(), "wrong_step")
                    if ws is not None and not 0 <= ws < len(self._steps(cid)):
                        raise InputError(f"wrong_step {ws} is not a step of clip {cid!r}")
                except InputError as exc:
                    raise InputError(f"line {n}: {exc}", path) from None
                rid = _upsert_rater(db, name)["id"]
                item_id = db.execute("SELECT id FROM items WHERE experiment_id = ? AND clip_a = ? AND clip_b IS NULL",
                                     (exp.id, cid)).fetchone()[0]
                cur = db.execute("INSERT INTO answers (rater_id, item_id, grade, comment, wrong_step, source) "
                                 "VALUES (?,?,?,?,?,?) ON CONFLICT(rater_id, item_id) DO NOTHING",
                                 (rid, item_id, g, comment, ws, f"csv:{path.name}"))
                added += cur.rowcount
                already += 1 - cur.rowcount
        return {"added": added, "already": already, "experiment": exp.name}

    def feedback_sets(self, action: str, positive_above: float = 7.0, negative_below: float = 3.0,
                      model_version: str | None = None, interactive: bool = True) -> FeedbackSets:
        """Human grades -> demonstrations: mean grade > ``positive_above`` positive, < ``negative_below``
        negative; a marked "went wrong at step k" makes the trajectory from step k on a negative.

        Only clips of ``action`` (and ``model_version`` if given) with a trajectory count;
        ``interactive=False`` ignores the step marks.
        """
        from lfo.core.demonstration import Demonstration

        rows = self.db.execute(
            "SELECT c.id, c.trajectory, a.grade, a.wrong_step FROM answers a JOIN items i ON i.id = a.item_id "
            "JOIN experiments e ON e.id = i.experiment_id JOIN clips c ON c.id = i.clip_a "
            "WHERE e.kind = 'grade' AND a.grade IS NOT NULL AND c.action = ? AND (? IS NULL OR c.model_version = ?) "
            "ORDER BY c.id, a.id", (action, model_version, model_version)).fetchall()
        grades: dict[str, list[int]] = {}
        marks: dict[str, set[int]] = {}
        trajs: dict[str, str | None] = {}
        for r in rows:
            grades.setdefault(r["id"], []).append(r["grade"])
            trajs[r["id"]] = r["trajectory"]
            if r["wrong_step"] is not None:
                marks.setdefault(r["id"], set()).add(r["wrong_step"])
        out = FeedbackSets()
        for cid, gs in grades.items():
            if trajs[cid] is None:
                continue
            demo = Demonstration.from_json(json.loads(trajs[cid]), where=f"clip {cid}")
            mean = float(np.mean(gs))
            out.mean_grades[cid] = mean
            if mean > positive_above:
                out.positives.append(demo)
                out.positive_clips.append(cid)
            elif mean < negative_below:
                out.negatives.append(demo)
                out.negative_clips.append(cid)
            for k in sorted(marks.get(cid, ()) if interactive else ()):
                seg = demonstration_from_step(demo, k)
                if seg is not None:
                    out.negatives.append(seg)
                    out.marked.append((cid, k))
        return out


def demonstration_from_step(demo, k: int):
    """The part of ``demo`` from step ``k`` on (start = the poses just before step k), or None."""
    if not 0 <= k < len(demo.steps):
        return None
    start = np.array(demo.start, dtype=float)
    for step in demo.steps[:k]:
        if step.ok:
            start[step.object] = step.to
    frames = None
    if demo.frames is not None and len(demo.frames):
        f0 = demo.step_frame_ends()[k - 1] if k > 0 else 0
        frames = demo.frames[f0:]
    source = dict(demo.source or {})
    source["wrong_step"] = k
    return dataclasses.replace(demo, start=start, steps=list(demo.steps[k:]), frames=frames, source=source)


def clean_name(name: Any) -> str:
    """A rater's name: 1..80 printable characters after trimming (kept verbatim otherwise)."""
    if not isinstance(name, str):
        raise InputError("name must be text")
    name = name.strip()
    if not name or len(name) > MAX_NAME or not name.isprintable():
        raise InputError(f"a name is 1 to {MAX_NAME} printable characters")
    return name


def default_sentences() -> list[tuple[str, str]]:
    """(choice, label) pairs for "which sentence": the five sentences, then "None of these"."""
    return [(a, sentence_for(a)) for a in ACTIONS] + [("none", "None of these")]


def _parse_int(value: Any, what: str) -> int:
    if isinstance(value, bool):
        raise InputError(f"{what} must be a whole number, got {value!r}")
    if isinstance(value, int) and abs(value) < 10**9:
        return value
    if isinstance(value, str) and re.fullmatch(r"-?\d{1,9}", value.strip()):
        return int(value.strip())
    raise InputError(f"{what} must be a whole number, got {str(value)[:40]!r}")


def _parse_grade(value: Any) -> int:
    """A grade from a form or a CSV cell: a whole number in GRADE_MIN..GRADE_MAX."""
    g = _parse_int(value, "grade")
    if not GRADE_MIN <= g <= GRADE_MAX:
        raise InputError(f"grade {g} is outside {GRADE_MIN}..{GRADE_MAX}")
    return g


def _upsert_rater(db: sqlite3.Connection, name: str) -> sqlite3.Row:
    """The raters row called ``name`` (id, name, token), created with a fresh token if new."""
    db.execute("INSERT INTO raters (name, token) VALUES (?, ?) ON CONFLICT(name) DO NOTHING",
               (name, secrets.token_urlsafe(24)))
    return db.execute("SELECT id, name, token FROM raters WHERE name = ?", (name,)).fetchone()


def _parse_seconds(value: Any) -> float | None:
    if value is None or value == "":
        return None
    try:
        s = float(value)
    except (TypeError, ValueError):
        raise InputError(f"seconds must be a number, got {str(value)[:40]!r}") from None
    if not math.isfinite(s) or s < 0 or s > 1e6:
        raise InputError(f"seconds {s} is out of range")
    return s


def _finite(value: float | None) -> float | None:
    return value if value is None or math.isfinite(value) else None


def _experiment(row) -> Experiment:
    return Experiment(row["id"], row["name"], row["kind"], row["title"], row["per_rater"])


def _statements(script: str) -> list[str]:
    return [s.strip() for s in script.split(";") if s.strip()]
