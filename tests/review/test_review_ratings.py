"""Grades given elsewhere (lfo.ratings/1): imported into the review store, and learnt by lfo.feedback."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from tests.review.test_review_feedback import ring_demo


def ratings_file(path, demos, grades, action="around"):
    """An lfo.ratings/1 file: each demonstration with two raters' grades."""
    path.write_text(json.dumps({"format": "lfo.ratings/1", "scale": [0, 10], "ratings": [
        {"id": f"study-{i:03d}", "action": action, "grades": [{"rater": "r1", "grade": float(g1)},
                                                               {"rater": "r2", "grade": float(g2)}],
         "trajectory": d.to_json()} for i, (d, (g1, g2)) in enumerate(zip(demos, grades))]}))
    return path


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    rng = np.random.default_rng(0)
    sweeps = np.linspace(0, 2 * np.pi, 10)
    demos = [ring_demo(s, rng) for s in sweeps]
    truth = 10 * sweeps / (2 * np.pi)  # how far around: what the raters grade, +-1
    grades = [(np.clip(round(t + rng.integers(-1, 2)), 0, 10), np.clip(round(t + rng.integers(-1, 2)), 0, 10))
              for t in truth]
    folder = tmp_path_factory.mktemp("study")
    return {"demos": demos, "truth": truth, "path": ratings_file(folder / "study.json", demos, grades)}


def review(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lfo.review", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


def test_importing_ratings_twice_stores_them_once_as_named_raters(tmp_path, study):
    from lfo.review.store import Store

    db = tmp_path / "r.sqlite"
    first = review(f"db={db}", f"ratings={study['path']}", "serve=false", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert "imported 20 grades of 10 demonstrations" in first.stdout
    again = review(f"db={db}", f"ratings={study['path']}", "serve=false", cwd=tmp_path)
    assert again.returncode == 0 and "imported 0 grades" in again.stdout and "20 already there" in again.stdout
    s = Store(db)
    rows = s.answer_rows()
    assert len(rows) == 20 and {r["rater"] for r in rows} == {"study:r1", "study:r2"}
    assert {r["source"] for r in rows} == {"ratings:study.json"} and {r["experiment"] for r in rows} == {"ratings-study"}
    assert s.experiments(raters=True) == [] and s.experiments()[0].imported  # results only: never queued to raters
    assert len(s.grades("around")) == 20 and s.clip("study-003")["trajectory"]["format"] == "lfo.trajectory/1"
    with pytest.raises(Exception):
        s.clip_file("study-003")  # no video to serve


BAD = {
    "format": lambda o: o.update(format="lfo.ratings/0"),
    "grade 11": lambda o: o["ratings"][0]["grades"][0].update(grade=11),
    "grade abc": lambda o: o["ratings"][0]["grades"][0].update(grade="abc"),
    "unknown action": lambda o: o["ratings"][0].update(action="hop"),
    "off the table": lambda o: o["ratings"][0]["trajectory"]["start"][0].__setitem__(0, 5.0),
    "duplicate ids": lambda o: o["ratings"][1].update(id=o["ratings"][0]["id"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_ratings_files_import_nothing(tmp_path, study, case):
    obj = json.loads(study["path"].read_text())
    BAD[case](obj)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(obj))
    out = review(f"db={tmp_path / 'r.sqlite'}", f"ratings={bad}", "serve=false", cwd=tmp_path)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2 and len(lines) == 1 and lines[0].startswith(f"error: {bad}: "), out.stderr
    assert not (tmp_path / "r.sqlite").exists()  # refused before the database is made


@pytest.mark.slow
def test_feedback_learns_the_grades_into_a_new_version(tmp_path, study):
    import torch

    from lfo.evaluate.metrics import spearman
    from lfo.models.progress import ProgressModel, train_progress

    torch.set_num_threads(1)
    artifacts = tmp_path / "artifacts" / "around"
    old, _ = train_progress(study["demos"], "around", hyper={"hidden": 16, "ensemble": 1}, train_cfg={"max_epochs": 1},
                            progress_bar=False)
    old.save(artifacts / "progress")
    old_bytes = {p.name: p.read_bytes() for p in (artifacts / "progress").iterdir()}
    run = subprocess.run([sys.executable, "-m", "lfo.feedback", "task=around", f"ratings={study['path']}",
                          "render=false", f"artifacts={artifacts}", "grade_epochs=8"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "updated to v2" in run.stdout
    assert {p.name: p.read_bytes() for p in (artifacts / "progress").iterdir() if p.is_file()} == old_bytes
    new = ProgressModel.load(artifacts / "progress" / "v2")
    report = json.loads((artifacts / "progress" / "v2" / "feedback.json").read_text())
    assert new.version == "v2" and report["ratings"] == 10 and report["parent"] == "v1"
    assert report["settings"]["success"] is None  # the linear grade-to-level map unless success= is given
    rho_old = spearman(old.final_progress(study["demos"]), study["truth"])
    rho_new = spearman(new.final_progress(study["demos"]), study["truth"])
    assert rho_new > max(rho_old + 0.1, 0.6), (rho_old, rho_new)
    assert report["in_sample"]["after"]["around"]["spearman"] == pytest.approx(
        spearman(new.final_progress(study["demos"]), [np.mean(r) for r in _grades(study)]), abs=1e-6)
    score = subprocess.run([sys.executable, "-m", "lfo.score", "task=around", f"artifacts={artifacts}", "version=v1",
                            f"trajectories={_trajectories(tmp_path, study)}"], capture_output=True, text=True,
                           cwd=tmp_path, timeout=300)
    assert score.returncode == 0 and json.loads(score.stdout)["model_version"] == "v1", score.stderr
    newest = subprocess.run([sys.executable, "-m", "lfo.score", "task=around", f"artifacts={artifacts}",
                             f"trajectories={_trajectories(tmp_path, study)}"], capture_output=True, text=True,
                            cwd=tmp_path, timeout=300)
    assert json.loads(newest.stdout)["model_version"] == "v2"


@pytest.mark.parametrize("knot", ["[7]", "[7,1.5]", "[12,0.8]", "[a,b]"])
def test_a_bad_success_knot_is_refused_before_anything_is_read(tmp_path, knot):
    run = subprocess.run([sys.executable, "-m", "lfo.feedback", "task=around", f"ratings={tmp_path / 'none.json'}",
                          f"success={knot}", f"artifacts={tmp_path / 'a'}"], capture_output=True, text=True,
                         cwd=tmp_path, timeout=300)
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1 and "success=" in lines[0], run.stderr
    assert not (tmp_path / "a").exists()


@pytest.mark.parametrize("k", ["1", "-2"])
def test_a_bad_guard_watch_is_refused_before_anything_is_read(tmp_path, k):
    run = subprocess.run([sys.executable, "-m", "lfo.feedback", "task=around", f"ratings={tmp_path / 'none.json'}",
                          f"guard_watch={k}", f"artifacts={tmp_path / 'a'}"], capture_output=True, text=True,
                         cwd=tmp_path, timeout=300)
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1 and "guard_watch=" in lines[0], run.stderr
    assert not (tmp_path / "a").exists()


def _grades(study):
    return [[g["grade"] for g in r["grades"]] for r in json.loads(study["path"].read_text())["ratings"]]


def _trajectories(tmp_path, study):
    path = tmp_path / "t.json"
    path.write_text(json.dumps([d.to_json() for d in study["demos"][:2]]))
    return path


@pytest.mark.slow
def test_the_cross_validation_script_predicts_every_rating_once(tmp_path, study):
    import importlib.util

    import torch

    from lfo.models.progress import train_progress

    torch.set_num_threads(1)
    artifacts = tmp_path / "artifacts"
    model, _ = train_progress(study["demos"], "around", hyper={"hidden": 16, "ensemble": 1},
                              train_cfg={"max_epochs": 1}, progress_bar=False)
    model.save(artifacts / "around" / "progress")
    spec = importlib.util.spec_from_file_location("grades_cv", "scripts/grades_cv.py")
    cv = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cv)
    res = cv.main(["--artifacts", str(artifacts), "--ratings", str(study["path"]), "--data", "synthetic",
                   "--actions", "around", "--folds", "2", "--seeds", "0", "--epochs", "2", "--out", str(tmp_path / "cv")])
    for side in ("before", "after"):
        assert res[side]["pooled"]["n"] == res[side]["around"]["n"] == 10  # each rating predicted by one fold
    b = res["per_seed"]["before"][0]["around"]
    from lfo.evaluate.metrics import spearman

    # "before" is the untouched model on every rating, whichever fold held it out
    assert b["spearman"] == pytest.approx(spearman(model.final_progress(study["demos"]),
                                                   [np.mean(g) for g in _grades(study)]), abs=1e-6)
    assert "before feedback" in (tmp_path / "cv" / "grades_cv.md").read_text()
    assert json.loads((tmp_path / "cv" / "grades_cv.json").read_text())["folds"] == 2
