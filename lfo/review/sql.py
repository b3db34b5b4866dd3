"""Every SQL statement of the review database, one small function each (nothing else writes SQL).

Only parameterised SQL: names and comments are stored verbatim, quotes and all. Functions take
the connection (``sqlite3.Connection`` with ``Row`` rows) and return rows or plain values; the
transactions are the caller's (:meth:`lfo.review.db.Database.transaction`).
"""

from __future__ import annotations

import sqlite3
from typing import Iterable, Sequence

Connection = sqlite3.Connection
Row = sqlite3.Row


# ------------------------------------------------------------------ connection, transactions, schema
def configure(db: Connection) -> str:
    """Busy timeout, WAL journal, full sync, foreign keys; returns the journal mode SQLite took."""
    db.execute("PRAGMA busy_timeout = 30000")
    mode = db.execute("PRAGMA journal_mode = WAL").fetchone()[0]
    db.execute("PRAGMA synchronous = FULL")
    db.execute("PRAGMA foreign_keys = ON")
    return str(mode)


def begin(db: Connection) -> None:
    db.execute("BEGIN IMMEDIATE")


def commit(db: Connection) -> None:
    db.execute("COMMIT")


def rollback(db: Connection) -> None:
    db.execute("ROLLBACK")


def schema_version(db: Connection) -> int:
    """The highest migration applied (0 for a new file; creates the bookkeeping table if absent)."""
    db.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL, "
               "applied TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))")
    return int(db.execute("SELECT MAX(version) FROM schema_version").fetchone()[0] or 0)


def record_version(db: Connection, version: int) -> None:
    db.execute("INSERT INTO schema_version (version) VALUES (?)", (version,))


def run_script(db: Connection, script: str) -> None:
    """Each ``;``-separated statement of a migration, inside the caller's transaction."""
    for statement in (s.strip() for s in script.split(";")):
        if statement:
            db.execute(statement)


def integrity_check(db: Connection) -> str:
    return str(db.execute("PRAGMA integrity_check").fetchone()[0])


# ------------------------------------------------------------------ raters
def upsert_rater(db: Connection, name: str, token: str) -> Row:
    """The raters row called ``name`` (id, name, token), created with ``token`` if new."""
    db.execute("INSERT INTO raters (name, token) VALUES (?, ?) ON CONFLICT(name) DO NOTHING", (name, token))
    return db.execute("SELECT id, name, token FROM raters WHERE name = ?", (name,)).fetchone()


def rater_by_name(db: Connection, name: str) -> Row | None:
    """(id, name, token, code_hash) of the rater called ``name``, or None."""
    return db.execute("SELECT id, name, token, code_hash FROM raters WHERE name = ?", (name,)).fetchone()


def set_rater_code(db: Connection, rater_id: int, code_hash: str) -> None:
    """Give the rater a (new) access code; the time of the invitation is kept."""
    db.execute("UPDATE raters SET code_hash = ?, invited = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?",
               (code_hash, rater_id))


def setting(db: Connection, key: str) -> str | None:
    row = db.execute("SELECT value FROM settings WHERE key = ?", (key,)).fetchone()
    return None if row is None else str(row[0])


def insert_setting(db: Connection, key: str, value: str) -> None:
    """Store ``value`` under ``key`` unless the key is already set (the first writer wins)."""
    db.execute("INSERT INTO settings (key, value) VALUES (?, ?) ON CONFLICT(key) DO NOTHING", (key, value))


def rater_by_token(db: Connection, token: str) -> Row | None:
    return db.execute("SELECT id, name, token FROM raters WHERE token = ?", (token,)).fetchone()


def raters(db: Connection) -> list[Row]:
    return db.execute("SELECT id, name, token FROM raters ORDER BY id").fetchall()


def rater_count(db: Connection) -> int:
    return int(db.execute("SELECT COUNT(*) FROM raters").fetchone()[0])


# ------------------------------------------------------------------ clips
CLIP_COLUMNS = ("id", "folder", "file", "action", "sentence", "layout", "agent", "model_version", "view", "frames",
                "progress", "evaluator", "trajectory")


def clip_origin(db: Connection, clip_id: str) -> Row | None:
    """(folder, file, model_version) of a registered clip, or None."""
    return db.execute("SELECT folder, file, model_version FROM clips WHERE id = ?", (clip_id,)).fetchone()


def upsert_clip(db: Connection, values: Sequence) -> None:
    """Insert a clip (values in :data:`CLIP_COLUMNS` order) or refresh the registered one."""
    updates = ", ".join(f"{c}=excluded.{c}" for c in CLIP_COLUMNS[1:])
    db.execute(f"INSERT INTO clips ({', '.join(CLIP_COLUMNS)}) VALUES ({', '.join('?' * len(CLIP_COLUMNS))}) "
               f"ON CONFLICT(id) DO UPDATE SET {updates}", tuple(values))


def clip(db: Connection, clip_id: str) -> Row | None:
    return db.execute("SELECT * FROM clips WHERE id = ?", (clip_id,)).fetchone()


def clip_exists(db: Connection, clip_id: str) -> bool:
    return db.execute("SELECT 1 FROM clips WHERE id = ?", (clip_id,)).fetchone() is not None


def clip_list(db: Connection) -> list[Row]:
    """Every clip's catalogue columns (no folder, no trajectory), by id."""
    return db.execute("SELECT id, file, action, sentence, layout, agent, model_version, view, frames, progress, "
                      "evaluator FROM clips ORDER BY id").fetchall()


def clip_ids_with_trajectory(db: Connection, action: str, model_version: str | None) -> list[str]:
    """Ids of the clips of ``action`` by ``model_version`` that carry a trajectory."""
    return [r[0] for r in db.execute("SELECT id FROM clips WHERE action = ? AND model_version IS ? "
                                     "AND trajectory IS NOT NULL", (action, model_version))]


# ------------------------------------------------------------------ experiments and items
def insert_experiment(db: Connection, name: str, kind: str, title: str, per_rater: int | None,
                      imported: bool = False) -> None:
    """Create the experiment unless one of that name exists."""
    db.execute("INSERT INTO experiments (name, kind, title, per_rater, imported) VALUES (?,?,?,?,?) "
               "ON CONFLICT(name) DO NOTHING", (name, kind, title, per_rater, int(imported)))


def experiment_by_name(db: Connection, name: str) -> Row | None:
    return db.execute("SELECT * FROM experiments WHERE name = ?", (name,)).fetchone()


def experiment_by_id(db: Connection, exp_id: int) -> Row | None:
    return db.execute("SELECT * FROM experiments WHERE id = ?", (exp_id,)).fetchone()


def experiments(db: Connection) -> list[Row]:
    return db.execute("SELECT * FROM experiments ORDER BY id").fetchall()


def insert_item(db: Connection, exp_id: int, clip_a: str, clip_b: str | None) -> None:
    """Add an item (a clip, or an A/B pair) unless the experiment has it."""
    db.execute("INSERT INTO items (experiment_id, clip_a, clip_b) VALUES (?,?,?) ON CONFLICT DO NOTHING",
               (exp_id, clip_a, clip_b))


def item_count(db: Connection, exp_id: int) -> int:
    return int(db.execute("SELECT COUNT(*) FROM items WHERE experiment_id = ?", (exp_id,)).fetchone()[0])


def item_ids(db: Connection, exp_id: int) -> list[int]:
    return [r[0] for r in db.execute("SELECT id FROM items WHERE experiment_id = ? ORDER BY id", (exp_id,))]


def single_item_id(db: Connection, exp_id: int, clip_id: str) -> int | None:
    """The id of the one-clip item showing ``clip_id`` in the experiment, or None."""
    row = db.execute("SELECT id FROM items WHERE experiment_id = ? AND clip_a = ? AND clip_b IS NULL",
                     (exp_id, clip_id)).fetchone()
    return None if row is None else int(row[0])


# ------------------------------------------------------------------ queues
def queue_rows(db: Connection, rater_id: int, exp_id: int) -> list[Row]:
    """A rater's queue for an experiment with each item's clips, in position order."""
    return db.execute(
        "SELECT q.id, q.item_id, q.position, q.swapped, i.clip_a, i.clip_b FROM queue q JOIN items i "
        "ON i.id = q.item_id WHERE q.rater_id = ? AND q.experiment_id = ? ORDER BY q.position",
        (rater_id, exp_id)).fetchall()


def queued_item_ids(db: Connection, rater_id: int, exp_id: int) -> set[int]:
    return {r[0] for r in db.execute("SELECT item_id FROM queue WHERE rater_id = ? AND experiment_id = ?",
                                     (rater_id, exp_id))}


def queue_counts(db: Connection, exp_id: int) -> dict[int, int]:
    """How many raters have been given each item of the experiment."""
    return dict(db.execute("SELECT item_id, COUNT(*) FROM queue WHERE experiment_id = ? GROUP BY item_id",
                           (exp_id,)).fetchall())


def next_position(db: Connection, rater_id: int, exp_id: int) -> int:
    return int(db.execute("SELECT COALESCE(MAX(position) + 1, 0) FROM queue WHERE rater_id = ? AND experiment_id = ?",
                          (rater_id, exp_id)).fetchone()[0])


def insert_queue(db: Connection, rows: Iterable[tuple[int, int, int, int, int]]) -> None:
    """Queue entries (rater, experiment, item, position, swapped)."""
    db.executemany("INSERT INTO queue (rater_id, experiment_id, item_id, position, swapped) VALUES (?,?,?,?,?)",
                   list(rows))


def queue_experiment(db: Connection, queue_id: int, rater_id: int) -> int | None:
    """The experiment of the rater's queue entry ``queue_id``, or None if it is not theirs."""
    row = db.execute("SELECT experiment_id FROM queue WHERE id = ? AND rater_id = ?", (queue_id, rater_id)).fetchone()
    return None if row is None else int(row[0])


_QUEUED_ITEM = ("SELECT q.item_id, q.swapped, i.clip_a, i.clip_b FROM queue q JOIN items i ON i.id = q.item_id "
                "WHERE q.rater_id = ? AND q.experiment_id = ? AND ")


def queued_item(db: Connection, rater_id: int, exp_id: int, item_id: int) -> Row | None:
    """The rater's queue entry for an item (item, swapped, clips), or None."""
    return db.execute(_QUEUED_ITEM + "q.item_id = ?", (rater_id, exp_id, item_id)).fetchone()


def queued_clip(db: Connection, rater_id: int, exp_id: int, clip_id: str) -> Row | None:
    """The rater's queue entry showing ``clip_id`` (grade and which-sentence), or None."""
    return db.execute(_QUEUED_ITEM + "i.clip_a = ?", (rater_id, exp_id, clip_id)).fetchone()


# ------------------------------------------------------------------ answers
def answered_item_ids(db: Connection, rater_id: int, exp_id: int) -> set[int]:
    return {r[0] for r in db.execute(
        "SELECT a.item_id FROM answers a JOIN items i ON i.id = a.item_id WHERE a.rater_id = ? "
        "AND i.experiment_id = ?", (rater_id, exp_id))}


def insert_answer(db: Connection, rater_id: int, item_id: int, grade: int | None, choice: str | None, comment: str,
                  wrong_step: int | None, swapped: int | None, source: str, seconds: float | None) -> int | None:
    """Store an answer unless the rater answered the item already; its id, or None if it was there."""
    cur = db.execute(
        "INSERT INTO answers (rater_id, item_id, grade, choice, comment, wrong_step, swapped, source, seconds) "
        "VALUES (?,?,?,?,?,?,?,?,?) ON CONFLICT(rater_id, item_id) DO NOTHING",
        (rater_id, item_id, grade, choice, comment, wrong_step, swapped, source, seconds))
    return cur.lastrowid if cur.rowcount else None


def answer_id(db: Connection, rater_id: int, item_id: int) -> int:
    return int(db.execute("SELECT id FROM answers WHERE rater_id = ? AND item_id = ?", (rater_id, item_id)).fetchone()[0])


def answer_count(db: Connection) -> int:
    return int(db.execute("SELECT COUNT(*) FROM answers").fetchone()[0])


def answer_rows(db: Connection) -> list[Row]:
    """Every answer joined with its rater, experiment and clips (for results and CSV)."""
    return db.execute(
        "SELECT a.id AS answer_id, e.id AS experiment_id, e.name AS experiment, e.kind, r.name AS rater, "
        "a.rater_id, a.item_id, i.clip_a, i.clip_b, a.grade, a.choice, a.comment, a.wrong_step, a.swapped, "
        "a.seconds, a.source, a.created, ca.action, ca.agent, ca.model_version, ca.progress, ca.evaluator, "
        "ca.layout, cb.model_version AS model_version_b, cb.agent AS agent_b "
        "FROM answers a JOIN items i ON i.id = a.item_id JOIN experiments e ON e.id = i.experiment_id "
        "JOIN raters r ON r.id = a.rater_id JOIN clips ca ON ca.id = i.clip_a "
        "LEFT JOIN clips cb ON cb.id = i.clip_b ORDER BY a.id").fetchall()


def answers_by_rater_name(db: Connection) -> list[Row]:
    """(id, rater name, item) of every answer: what a durability check compares with the acknowledged."""
    return db.execute("SELECT a.id, r.name, a.item_id FROM answers a JOIN raters r ON r.id = a.rater_id").fetchall()


def grades_of(db: Connection, action: str, model_version: str | None) -> list[Row]:
    """(clip id, trajectory, grade, wrong step) of every grade given to a clip of ``action``
    (and ``model_version`` unless None), by clip then answer."""
    return db.execute(
        "SELECT c.id, c.trajectory, a.grade, a.wrong_step FROM answers a JOIN items i ON i.id = a.item_id "
        "JOIN experiments e ON e.id = i.experiment_id JOIN clips c ON c.id = i.clip_a "
        "WHERE e.kind = 'grade' AND a.grade IS NOT NULL AND c.action = ? AND (? IS NULL OR c.model_version = ?) "
        "ORDER BY c.id, a.id", (action, model_version, model_version)).fetchall()


def graded_versions(db: Connection, action: str) -> dict[str | None, int]:
    """Model version -> grades given to its clips of ``action`` that carry a trajectory."""
    rows = db.execute(
        "SELECT c.model_version, COUNT(*) FROM answers a JOIN items i ON i.id = a.item_id JOIN experiments e "
        "ON e.id = i.experiment_id JOIN clips c ON c.id = i.clip_a WHERE e.kind = 'grade' AND c.action = ? "
        "AND c.trajectory IS NOT NULL GROUP BY c.model_version", (action,)).fetchall()
    return {r[0]: int(r[1]) for r in rows}
