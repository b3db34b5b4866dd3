"""``python -m lfo.train`` end to end on a tiny budget: every stage's outputs, sweeps, bad input."""

import json
import subprocess
import sys

import imageio.v3 as iio
import pytest

TINY_MODEL = ["model.training.max_epochs=2", "model.training.batches_per_epoch=2", "model.augmentation.rigid=0",
              "model.training.max_seconds=20"]
TINY_AGENTS = ["agents.n_layouts=2", "agents.train_seconds=1", "agents.agents=[greedy_continuous,reinforce_discrete]",
               "agents.clips=1", "agents.clips_per_agent=0"]


def lfo(*args, cwd, timeout=600):
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("train")
    r = lfo("lfo.synth", "out=data", "n=3", "seed=1", cwd=root)
    assert r.returncode == 0, r.stderr
    return root


@pytest.mark.slow
def test_whole_pipeline_writes_models_report_plots_and_clips(data):
    r = lfo("lfo.train", "task=closer", "data=data", "artifacts=art", *TINY_MODEL, *TINY_AGENTS, cwd=data)
    assert r.returncode == 0, r.stderr[-2000:]
    art = data / "art"
    for name in ("config.yaml", "summary.json", "metrics.json", "report.md", "report.json",
                 "progress/model.json", "progress/model.pt", "classifier/model.json", "clips/manifest.json"):
        assert (art / name).is_file(), name
    assert list((art / "plots").glob("*.png")), "no plots"
    report = json.loads((art / "report.json").read_text())
    assert {"lookahead_continuous", "greedy_continuous", "reinforce_discrete"} <= set(report["agents"])
    manifest = json.loads((art / "clips" / "manifest.json").read_text())
    clip = manifest["clips"][0]
    assert manifest["format"] == "lfo.clips/1" and clip["action"] == "closer"
    assert all(c["diagnostic"] for c in manifest["clips"])  # they draw the progress bar: not for raters
    assert sum(1 for _ in iio.imiter(art / "clips" / clip["file"])) == clip["frames"] > 0
    summary = json.loads((art / "summary.json").read_text())
    assert summary["data"]["demonstrations"] == 15 and "closer" in r.stdout


@pytest.mark.slow
def test_sweep_writes_one_folder_per_job(data):
    r = lfo("lfo.train", "-m", "task=away,past", "data=data", "stage=models", *TINY_MODEL, cwd=data)
    assert r.returncode == 0, r.stderr[-2000:]
    for task in ("away", "past"):
        assert (data / "artifacts" / "multirun" / f"{task}-seed0" / "progress" / "model.json").is_file()


@pytest.mark.slow  # each case starts lfo.train: Hydra and torch, about 10 s
@pytest.mark.parametrize("args, problem", [
    (["task=jump"], "jump"),
    ([], "task"),
    (["task=around", "data=missing_folder"], "missing_folder"),
    (["task=around", "stage=sometimes"], "stage"),
    (["task=around", "colour=blue"], "colour"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, problem):
    r = lfo("lfo.train", *args, cwd=tmp_path, timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and problem in lines[0]
    assert not (tmp_path / "artifacts" / "around" / "progress").exists()


@pytest.mark.slow
def test_models_are_ranked_against_peoples_grades(data, shared_data):
    ratings = shared_data / "human_grades" / "ratings.json"
    r = lfo("lfo.train", "task=around", "data=data", "stage=models", "artifacts=graded", f"generalisation.ratings={ratings}",
            "generalisation.styles=[]", "generalisation.cross_session=false", *TINY_MODEL, cwd=data)
    assert r.returncode == 0, r.stderr[-2000:]
    metrics = json.loads((data / "graded" / "metrics.json").read_text())
    around = metrics["grades"]["around"]
    assert around["n"] == 30 and -1 <= around["spearman"] <= 1 and around["ci95"][0] <= around["spearman"]
    assert 0.5 < around["raters"] <= 1  # the two raters' own agreement, the ceiling
    assert "ρ vs people's grades" in r.stdout
    held = metrics["progress"]["around"]
    assert -1 <= held["voc_median"] <= 1 and held["gap_rule"] is not None
