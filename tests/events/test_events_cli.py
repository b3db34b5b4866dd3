"""``python -m lfo.events`` on a tiny trained model, and ``run_events_stage`` end to end on synthetic files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.capture.ecat_learning import SLOTS, read_sessions
from lfo.models.events import EventHParams, EventModel, make_windows
from lfo.pipeline.stages.events import run_events_stage, session_folds

REPO = Path(__file__).resolve().parents[2]
TINY = {"hidden": 16, "epochs": 20, "batch": 32, "lr": 0.005, "context": 5, "steps": 12, "session_steps": 8}


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "lfo.events", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120)


@pytest.mark.slow
def test_cli_predicts_every_window(synthetic_dirs, tmp_path):
    train_dir, test_dir = synthetic_dirs
    hp = EventHParams(**TINY)
    w = make_windows(read_sessions(train_dir), "qual", hp.context, hp.steps, session_steps=hp.session_steps)
    EventModel.fit(w, "qual", hp, "crf", seed=0).save(tmp_path / "art" / "model")
    res = _run([f"path={test_dir}", "out=pred.json", "artifacts=art"], cwd=tmp_path)  # relative to the cwd
    assert res.returncode == 0, res.stderr
    rows = json.loads((tmp_path / "pred.json").read_text())
    n_windows = sum(len(s.events) for s in read_sessions(test_dir))
    assert len(rows) == n_windows
    assert set(rows[0]) == {"file", "session", "start", "end", "slots"} and list(rows[0]["slots"]) == list(SLOTS)
    right = sum(r["slots"]["Prep"] == ("To" if r["file"] == "pushto.xml" else "From") for r in rows)
    assert right / len(rows) >= 0.9


def test_cli_bad_inputs_exit_2_with_one_line(tmp_path, monkeypatch, capsys):
    from lfo.events import main
    from lfo.pipeline.commands import run_command

    monkeypatch.chdir(tmp_path)
    (tmp_path / "broken.xml").write_text("<project><session", encoding="utf-8")
    for argv, expected in ([["path=broken.xml", "out=x.json", "artifacts=nothing"], "no event model"],
                           [["out=x.json"], "path="]):
        with pytest.raises(SystemExit) as exc:
            run_command("events", main, argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and expected in err
    assert not (tmp_path / "x.json").exists()


@pytest.mark.slow
def test_cli_refuses_malformed_xml(synthetic_dirs, tmp_path, monkeypatch, capsys):
    from lfo.events import main
    from lfo.pipeline.commands import run_command

    hp = EventHParams(**{**TINY, "epochs": 1})
    w = make_windows(read_sessions(synthetic_dirs[0]), "quant", hp.context, hp.steps, session_steps=hp.session_steps)
    EventModel.fit(w, "quant", hp, "crf", seed=0).save(tmp_path / "art" / "model")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "broken.xml").write_text("<project><session", encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        run_command("events", main, ["path=broken.xml", "out=x.json", "artifacts=art"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "broken.xml" in err and "malformed" in err
    assert not (tmp_path / "x.json").exists()


def test_folds_split_sessions_not_windows(synthetic_dirs):
    sessions = read_sessions(synthetic_dirs[0])
    folds = session_folds(sessions, 4, seed=0)
    assert set(folds) == {s.key for s in sessions} and set(folds.values()) == {0, 1, 2, 3}
    for name in ("pushto.xml", "pushfrom.xml"):  # stratified: every fold holds sessions of every class
        assert {folds[s.key] for s in sessions if s.file.name == name} == {0, 1, 2, 3}


@pytest.mark.slow
def test_stage_writes_model_metrics_table_and_plots(synthetic_dirs, tmp_path):
    cfg = {"name": "events", "folds": 2, "split_seeds": 1, "feature_sets": ["qual"], "decoders": ["crf", "independent"],
           "hparams": {**TINY, "epochs": 10}, "progress": False}
    out = run_events_stage(synthetic_dirs[0], cfg, tmp_path / "events", seed=0)
    root = tmp_path / "events"
    assert (root / "model" / "model.pt").exists() and (root / "model" / "model.json").exists()
    metrics = json.loads((root / "metrics.json").read_text())
    assert set(metrics["configs"]) == {"qual/crf", "qual/independent"} and metrics["best"] == out["best"]
    assert len(metrics["configs"]["qual/crf"]["runs"]) == 2
    table = (root / "results.md").read_text()
    assert "60%" in table and "independent heads" in table and "CRF (joint, per window)" in table
    assert sorted(p.name for p in root.glob("confusion_*.png")) == sorted(f"confusion_{s}.png" for s in SLOTS)
    assert 0 <= out["whole"] <= 1


@pytest.mark.slow
def test_stage_figures_do_not_depend_on_the_number_of_workers(synthetic_dirs, tmp_path):
    cfg = {"folds": 2, "split_seeds": 1, "feature_sets": ["quant"], "decoders": ["crf_seq", "independent"],
           "hparams": {**TINY, "epochs": 3, "ensemble": 2}, "progress": False}
    one = run_events_stage(synthetic_dirs[0], {**cfg, "workers": 1}, tmp_path / "one", seed=3)
    two = run_events_stage(synthetic_dirs[0], {**cfg, "workers": 2}, tmp_path / "two", seed=3)
    runs = [json.loads((tmp_path / d / "metrics.json").read_text())["configs"] for d in ("one", "two")]
    assert runs[0] == runs[1] and one["whole"] == two["whole"]
