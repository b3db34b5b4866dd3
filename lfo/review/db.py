"""The review database file: connections, transactions and the versioned schema.

Why it looks like this: a lab trusts it with a day of raters' work, so

- WAL journal, ``synchronous=FULL``, foreign keys on, every write in one ``BEGIN IMMEDIATE``
  transaction: an answer that was acknowledged is on disk, whatever kills the server after;
- the schema is versioned (``schema_version``) and migrated forward on open, never wiped;
  a database from a newer lfo is refused rather than guessed at;
- ``answers`` has ``UNIQUE (rater_id, item_id)``: a resubmitted answer (double click, retry
  after a lost response) is stored once and the first answer wins.

One connection per thread (the web server runs request handlers in a thread pool). The
statements themselves are in :mod:`lfo.review.sql`.
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
import threading
from pathlib import Path
from typing import Iterator

from lfo.review import sql
from lfo.utils.errors import InputError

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
    # 3: invited raters sign in with an access code (stored hashed); the server's persistent secrets.
    """
    ALTER TABLE raters ADD COLUMN code_hash TEXT;
    ALTER TABLE raters ADD COLUMN invited TEXT;
    CREATE TABLE settings (key TEXT PRIMARY KEY, value TEXT NOT NULL);
    """,
    # 4: experiments imported from files (grades people gave elsewhere): kept, never shown to raters.
    """
    ALTER TABLE experiments ADD COLUMN imported INTEGER NOT NULL DEFAULT 0 CHECK (imported IN (0, 1));
    """,
)
SCHEMA_VERSION = len(MIGRATIONS)


class Database:
    """The SQLite file at ``path``, created and migrated to :data:`SCHEMA_VERSION` on open (never wiped)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._local = threading.local()
        self._write_lock = threading.Lock()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot make the database's folder ({exc.strerror})", self.path) from None
        try:
            self._migrate()
        except sqlite3.DatabaseError as exc:  # not a database, a damaged one, a read-only folder
            self.close()
            raise InputError(f"not a usable review database ({exc})", self.path) from None

    def _connect(self) -> sqlite3.Connection:
        try:
            db = sqlite3.connect(self.path, timeout=30, isolation_level=None)
            db.row_factory = sqlite3.Row
            mode = sql.configure(db)
        except sqlite3.Error as exc:
            raise InputError(f"cannot open the review database ({exc})", self.path) from exc
        if mode.lower() != "wal":
            raise InputError(f"cannot switch the database to WAL (got {mode!r})", self.path)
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
            sql.begin(db)
            try:
                yield db
            except BaseException:
                sql.rollback(db)
                raise
            sql.commit(db)

    def _migrate(self) -> None:
        with self.transaction() as db:
            current = sql.schema_version(db)
            if current > SCHEMA_VERSION:
                raise InputError(f"database schema version {current} is newer than this lfo's "
                                 f"({SCHEMA_VERSION}); upgrade lfo instead of opening it with an old one", self.path)
            for version in range(current + 1, SCHEMA_VERSION + 1):
                sql.run_script(db, MIGRATIONS[version - 1])
                sql.record_version(db, version)

    def schema_version(self) -> int:
        """The database's schema version (== SCHEMA_VERSION after open)."""
        return sql.schema_version(self.db)

    def integrity_check(self) -> str:
        """``PRAGMA integrity_check`` ("ok" when the file is sound)."""
        return sql.integrity_check(self.db)
