"""The review store: schema and migrations, queues, validation, idempotent answers, import, feedback."""

from __future__ import annotations

import sqlite3
from collections import Counter

import pytest

from lfo.review.db import MIGRATIONS, SCHEMA_VERSION
from lfo.review.imports import import_grades_csv
from lfo.review.sample import make_sample_clips
from lfo.review.store import NotFound, Store, Unauthorized
from lfo.utils.errors import InputError


def test_fresh_database_is_wal_with_foreign_keys_and_versioned(tmp_path):
    s = Store(tmp_path / "r.sqlite")
    assert s.schema_version() == SCHEMA_VERSION == len(MIGRATIONS)
    assert s.db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert s.db.execute("PRAGMA foreign_keys").fetchone()[0] == 1
    tables = {r[0] for r in s.db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"raters", "clips", "experiments", "items", "queue", "answers", "schema_version"} <= tables
    with pytest.raises(sqlite3.IntegrityError):  # foreign keys are enforced
        s.db.execute("INSERT INTO answers (rater_id, item_id, grade) VALUES (999, 999, 5)")
    assert s.integrity_check() == "ok"


def test_migrates_an_old_database_forward_keeping_its_data(tmp_path):
    path = tmp_path / "old.sqlite"
    db = sqlite3.connect(path)
    db.executescript("CREATE TABLE schema_version (version INTEGER NOT NULL, applied TEXT NOT NULL DEFAULT '');"
                     + MIGRATIONS[0] + "INSERT INTO schema_version (version) VALUES (1);"
                     "INSERT INTO raters (name, token) VALUES ('ann', 'tok');")
    db.close()
    s = Store(path)
    assert s.schema_version() == SCHEMA_VERSION
    assert s.rater("tok").name == "ann"
    cols = {r[1] for r in s.db.execute("PRAGMA table_info(answers)")}
    assert "seconds" in cols
    s.close()
    assert Store(path).schema_version() == SCHEMA_VERSION  # re-opening applies nothing twice


def test_refuses_a_database_from_a_newer_lfo(tmp_path):
    s = Store(tmp_path / "r.sqlite")
    s.db.execute("INSERT INTO schema_version (version) VALUES (?)", (SCHEMA_VERSION + 5,))
    s.close()
    with pytest.raises(InputError, match="newer"):
        Store(tmp_path / "r.sqlite")


def test_restart_keeps_every_answer(tmp_path, clips_dir):
    path = tmp_path / "r.sqlite"
    s = Store(path)
    exp = s.ensure_default_experiments(s.add_manifest(clips_dir))[0]
    r = s.add_rater("ann")
    first = s.next_item(r, exp)
    s.submit(r, exp, item=first.item_id, grade=9)
    s.close()
    s2 = Store(path)  # a restart: migrate on open, register the same manifest again
    s2.ensure_default_experiments(s2.add_manifest(clips_dir))
    assert s2.answer_count() == 1
    assert s2.progress(s2.add_rater("ann"), exp) == (1, 8)


def test_invited_raters_sign_in_with_their_code_only(store):
    (name, code), = store.invite(["Ann"])
    assert name == "Ann" and code and len(code) == 14
    row = store.db.execute("SELECT code_hash FROM raters WHERE name = 'Ann'").fetchone()
    assert row[0].startswith("scrypt$") and code not in row[0]  # stored hashed, never in clear
    ann = store.sign_in(" Ann ", code)
    assert store.sign_in("Ann", code.upper().replace("-", " ")) == ann  # typed loosely, still the code
    assert store.invite(["Ann"]) == [("Ann", None)]  # invited already: no new code, the old one works
    assert store.sign_in("Ann", code) == ann
    for bad_name, bad_code in (("Ann", "wrong-code-0000"), ("Ann", ""), ("Ann", None), ("Ann", ["x"]),
                               ("Nobody", code), ("", code), (None, None), ("Ann", "x" * 10_000)):
        with pytest.raises(Unauthorized, match="unknown name or wrong access code"):
            store.sign_in(bad_name, bad_code)
    imported = store.add_rater("Imported")  # a rater made by an import has no code: cannot sign in
    with pytest.raises(Unauthorized):
        store.sign_in("Imported", "")
    (_, new), = store.invite(["Ann"], reissue=True)
    assert new != code and store.sign_in("Ann", new) == ann
    with pytest.raises(Unauthorized):
        store.sign_in("Ann", code)  # the reissued code replaces the old one
    (_, later), = store.invite(["Imported"])
    assert store.sign_in("Imported", later) == imported  # keeps the imported rater's id (and answers)
    with pytest.raises(InputError, match="listed twice"):
        store.invite(["Bea", "Bea"])
    assert "Bea" not in {r.name for r in store.raters()}  # nothing written


def test_the_server_secret_is_made_once_and_kept(tmp_path):
    s = Store(tmp_path / "r.sqlite")
    key = s.secret()
    assert len(key) == 32 and s.secret() == key
    s.close()
    assert Store(tmp_path / "r.sqlite").secret() == key


def test_sign_in_by_name_returns_the_same_rater_and_tokens_are_checked(store):
    a = store.add_rater("  Ann ")
    assert store.add_rater("Ann") == a
    assert store.rater(a.token) == a
    with pytest.raises(Unauthorized):
        store.rater(None)
    with pytest.raises(Unauthorized):
        store.rater("forged")
    for bad in ("", "   ", "x" * 81, "tab\there", 7):
        with pytest.raises(InputError):
            store.add_rater(bad)


def test_queues_are_randomised_balanced_and_deterministic(tmp_path, clips_dir):
    s = Store(tmp_path / "r.sqlite", seed=3)
    ids = s.add_manifest(clips_dir)
    exp = s.ensure_experiment("half", "grade", ids, per_rater=4)
    ab = s.ensure_experiment("ab", "ab", s.version_pairs(ids))
    raters = [s.add_rater(f"r{i}") for i in range(4)]
    queues = [[q.clip_a for q in s.queue(r, exp)] for r in raters]
    assert all(len(q) == 4 and len(set(q)) == 4 for q in queues)
    counts = Counter(c for q in queues for c in q)
    assert set(counts) == set(ids) and set(counts.values()) == {2}  # every clip given to exactly 2 raters
    assert len({tuple(q) for q in queues}) > 1  # not one fixed order
    # A/B: half of each rater's pairs shown new-first
    for r in raters:
        q = s.queue(r, ab)
        assert len(q) == 4 and sum(x.swapped for x in q) == 2
        assert all(set(x.shown) == {x.clip_a, x.clip_b} for x in q)
    # same seed, same history -> same queues
    s2 = Store(tmp_path / "r2.sqlite", seed=3)
    ids2 = s2.add_manifest(clips_dir)
    exp2 = s2.ensure_experiment("half", "grade", ids2, per_rater=4)
    assert [[q.clip_a for q in s2.queue(s2.add_rater(f"r{i}"), exp2)] for i in range(4)] == queues


def test_version_pairs_are_old_then_new_of_the_same_layout_and_action(store):
    pairs = store.version_pairs([c["id"] for c in store.clips()])
    assert len(pairs) == 4
    for old, new in pairs:
        a, b = store.clip(old), store.clip(new)
        assert (a["layout"], a["action"]) == (b["layout"], b["action"])
        assert (a["model_version"], b["model_version"]) == ("v1", "v2")


def test_resubmission_is_idempotent_and_the_first_answer_wins(store):
    exp = store.experiment("grade")
    r = store.add_rater("ann")
    item = store.next_item(r, exp)
    first = store.submit(r, exp, item=item.item_id, grade=9)
    again = store.submit(r, exp, item=item.item_id, grade=1)
    assert first.created and not again.created and again.answer_id == first.answer_id
    rows = store.answer_rows()
    assert len(rows) == 1 and rows[0]["grade"] == 9
    assert store.progress(r, exp) == (1, 8)
    assert store.next_item(r, exp).item_id != item.item_id


@pytest.mark.parametrize("fields, error", [
    ({"grade": 11}, "outside"), ({"grade": -1}, "outside"), ({"grade": "abc"}, "whole number"),
    ({"grade": "5.5"}, "whole number"), ({"grade": 5.5}, "whole number"), ({"grade": True}, "whole number"),
    ({"grade": None}, "whole number"), ({"grade": 5}, "comment is required"), ({"grade": 5, "comment": "  "}, "required"),
    ({"grade": 9, "comment": "x" * 2001}, "too long"), ({"grade": 9, "wrong_step": 3}, "not a step"),
    ({"grade": 9, "wrong_step": "x"}, "whole number"), ({"grade": 9, "seconds": "nan"}, "out of range"),
])
def test_bad_grades_are_refused_and_nothing_is_stored(store, fields, error):
    exp = store.experiment("grade")
    r = store.add_rater("ann")
    item = store.next_item(r, exp)
    with pytest.raises(InputError, match=error):
        store.submit(r, exp, item=item.item_id, **fields)
    assert store.answer_count() == 0


def test_bad_items_choices_and_clips_are_refused(store):
    r = store.add_rater("ann")
    grade, which, ab = (store.experiment(n) for n in ("grade", "which", "ab"))
    other = store.next_item(r, which)
    with pytest.raises(NotFound):  # an item of another experiment
        store.submit(r, grade, item=other.item_id, grade=9)
    with pytest.raises(NotFound):
        store.submit(r, grade, clip="no-such-clip", grade=9)
    with pytest.raises(NotFound):
        store.submit(r, grade, clip="../../etc/passwd", grade=9)
    with pytest.raises(InputError, match="not one of"):
        store.submit(r, which, item=other.item_id, choice="Slide A around B")
    pair = store.next_item(r, ab)
    with pytest.raises(InputError, match="neither clip"):
        store.submit(r, ab, item=pair.item_id, choice="around-000-v9")
    with pytest.raises(InputError):
        store.submit(r, ab, clip=pair.clip_a, choice=pair.clip_a)
    assert store.answer_count() == 0
    assert store.submit(r, which, clip=other.clip_a, choice="none").created
    assert store.submit(r, ab, item=pair.item_id, choice=pair.clip_b).created
    assert store.answer_count() == 2


def test_sql_metacharacters_are_stored_verbatim(store):
    name = "Robert'); DROP TABLE answers;-- \"%_\\"
    comment = "it's 50% \"fine\"; DELETE FROM raters WHERE 1=1; -- ünïcode ✓"
    exp = store.experiment("grade")
    r = store.add_rater(name)
    store.submit(r, exp, item=store.next_item(r, exp).item_id, grade=5, comment=comment)
    row = store.answer_rows()[0]
    assert (row["rater"], row["comment"]) == (name, comment)
    assert store.db.execute("SELECT COUNT(*) FROM raters").fetchone()[0] == 1


def test_clip_files_stay_inside_their_manifest_folder(store, clips_dir):
    assert store.clip_file("around-000-v1") == (clips_dir / "around-000-v1.mp4").resolve()
    store.db.execute("UPDATE clips SET file = '../../../etc/passwd' WHERE id = 'around-000-v1'")
    with pytest.raises(NotFound):
        store.clip_file("around-000-v1")
    with pytest.raises(NotFound):
        store.clip_file("../clips")


def test_manifest_with_an_escaping_file_is_refused(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "secret.mp4").write_bytes(b"x")
    (tmp_path / "m" / "manifest.json").write_text(
        '{"format": "lfo.clips/1", "clips": [{"id": "a", "file": "../secret.mp4", "action": "around"}]}')
    with pytest.raises(InputError, match="relative path inside"):
        Store(tmp_path / "r.sqlite").add_manifest(tmp_path / "m")
    (tmp_path / "m" / "manifest.json").write_text(
        '{"format": "lfo.clips/1", "clips": [{"id": "a/b", "file": "a.mp4", "action": "around"}]}')
    with pytest.raises(InputError, match="must match"):
        Store(tmp_path / "r.sqlite").add_manifest(tmp_path / "m")


def test_queue_ab_from_two_manifests(tmp_path):
    old = make_sample_clips(tmp_path / "old", layouts=2, actions=("around",), versions=("v1",), frames=6, size=32)
    new = make_sample_clips(tmp_path / "new", layouts=2, actions=("around",), versions=("v2",), frames=6, size=32)
    s = Store(tmp_path / "r.sqlite")
    exp = s.queue_ab(old, new)
    assert exp.kind == "ab" and exp.name == "ab-around-v1-vs-v2"
    r = s.add_rater("ann")
    pairs = {(q.clip_a, q.clip_b) for q in s.queue(r, exp)}
    assert pairs == {("around-000-v1", "around-000-v2"), ("around-001-v1", "around-001-v2")}
    assert s.clip_file("around-000-v2").parent == (tmp_path / "new").resolve()
    assert s.queue_ab(old, new).id == exp.id  # queuing again adds nothing
    assert len(s.queue(r, exp)) == 2


def test_csv_import_is_all_or_nothing_and_idempotent(store, tmp_path):
    good = tmp_path / "grades.csv"
    good.write_text("rater,clip,grade,comment,wrong_step\n"
                    "ext1,around-000-v1,9,,\next2,around-000-v1,7,\"ok, mostly\",1\next1,closer-001-v2,2,bad,\n")
    assert import_grades_csv(store, good) == {"added": 3, "already": 0, "experiment": "grade"}
    assert import_grades_csv(store, good)["added"] == 0
    rows = store.answer_rows()
    assert sorted((r["rater"], r["clip_a"], r["grade"]) for r in rows) == [
        ("ext1", "around-000-v1", 9), ("ext1", "closer-001-v2", 2), ("ext2", "around-000-v1", 7)]
    assert {r["source"] for r in rows} == {"csv:grades.csv"}
    bad = tmp_path / "bad.csv"
    bad.write_text("rater,clip,grade\next3,around-001-v1,8\next3,around-001-v2,12\n")
    with pytest.raises(InputError, match="line 3"):
        import_grades_csv(store, bad)
    unknown = tmp_path / "unknown.csv"
    unknown.write_text("rater,clip,grade\next3,nope,8\n")
    with pytest.raises(InputError, match="unknown clip"):
        import_grades_csv(store, unknown)
    assert store.answer_count() == 3


def test_diagnostic_clips_that_show_the_models_progress_are_refused(tmp_path, clips_dir):
    import json

    from lfo.core.clips import load_manifest

    manifest = json.loads((clips_dir / "manifest.json").read_text())
    folder = tmp_path / "diag"
    folder.mkdir()
    for c in manifest["clips"][:2]:
        (folder / c["file"]).write_bytes((clips_dir / c["file"]).read_bytes())
    manifest["clips"] = manifest["clips"][:2]
    manifest["clips"][1]["diagnostic"] = True
    (folder / "manifest.json").write_text(json.dumps(manifest))
    assert [c.diagnostic for c in load_manifest(folder)] == [False, True]
    s = Store(tmp_path / "r.sqlite")
    with pytest.raises(InputError, match="diagnostic clip"):
        s.add_manifest(folder)
    assert s.clips() == []  # all or nothing: the plain clip is not registered either
    manifest["clips"][1]["diagnostic"] = "yes"
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="diagnostic must be true or false"):
        load_manifest(folder)
