"""``python -m lfo.tune``: a real tiny Ray Tune search, its outputs, and ``lfo.train model=FILE.yaml``.

The search runs on a local Ray of its own (``RAY_ADDRESS=local``: not a cluster another test
left running), three trials over two searched keys, two split seeds, a two-epoch model.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import pytest
import yaml

from lfo.pipeline.commands import compose_config, upgrade_overrides
from lfo.utils.errors import InputError

TINY = ["model.training.max_epochs=2", "model.training.batches_per_epoch=2", "model.augmentation.rigid=0",
        "model.training.max_seconds=20"]
SEARCH = ["trials=3", "seeds=[0,1]", "space=[network.hidden,training.lr]", "model.network.ensemble=1",
          "styles=[short]", "takes=2", "max_concurrent=2"]


def lfo(args: list[str], cwd: Path, timeout: int = 300, local: bool = True) -> subprocess.CompletedProcess:
    """Run a command; ``local``: on a Ray of its own even where a cluster runs on this machine."""
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    if local:
        env["RAY_ADDRESS"] = "local"
    else:
        env.pop("RAY_ADDRESS", None)
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=env)


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> Path:
    """A folder holding ``data`` (3 takes per action) and ``tune/``, the outputs of one tiny search."""
    root = tmp_path_factory.mktemp("tune")
    r = lfo(["lfo.synth", "out=data", "n=3", "seed=1"], root)
    assert r.returncode == 0, r.stderr[-2000:]
    r = lfo(["lfo.tune", "task=around", "data=data", "out=tune", *SEARCH, *TINY], root)
    assert r.returncode == 0, r.stderr[-3000:]
    lines = r.stdout.strip().splitlines()
    assert sum(" split seed " in ln for ln in lines) >= 4, r.stdout  # one line per trial result
    assert len(lines) <= 12 and "best: trial" in r.stdout, r.stdout  # no pages of Tune's tables
    return root


@pytest.mark.slow
def test_every_trial_is_recorded_with_its_metric_per_rung(tuned):
    doc = json.loads((tuned / "tune" / "trials.json").read_text())
    assert doc["format"] == "lfo.tune/1" and doc["seeds"] == [0, 1] and len(doc["trials"]) == 3
    assert set(doc["space"]) == {"network.hidden", "training.lr"}
    assert doc["trials"][0]["baseline"] and doc["trials"][0]["config"] == {"network.hidden": 64, "training.lr": 0.003}
    for t in doc["trials"]:
        assert t["status"] in ("completed", "stopped early") and t["error"] is None
        assert t["stopped_early"] == (t["iterations"] < 2) and len(t["rungs"]) == t["iterations"] >= 1
        assert [r["split_seed"] for r in t["rungs"]] == [0, 1][: t["iterations"]]
        for r in t["rungs"]:
            assert 0 <= r["seed_score"] <= 1 and r["in_performer"]["final_ge_0.8"] is not None
            assert r["synthetic_style"]["auc_other"] is not None
        assert t["score"] == pytest.approx(sum(r["seed_score"] for r in t["rungs"]) / len(t["rungs"]))
    best = doc["best"]
    assert best["iterations"] == 2 and best["score"] == max(t["score"] for t in doc["trials"] if t["iterations"] == 2)
    rows = list(csv.DictReader((tuned / "tune" / "results.csv").open()))
    assert [int(r["trial"]) for r in rows] == [1, 2, 3] and all(r["status"] for r in rows)
    image = iio.imread(tuned / "tune" / "trials.png")
    assert image.ndim == 3 and min(image.shape[:2]) >= 100


@pytest.mark.slow
def test_a_trial_is_the_protocol_figure_of_its_config_and_reproduces(tuned):
    """Trial 1 (the base config) again, in this process: the same split-seed figure to the digit."""
    from omegaconf import OmegaConf

    from lfo.capture.demos import load_captures
    from lfo.pipeline.tune import seed_figures, style_takes, with_values

    doc = json.loads((tuned / "tune" / "trials.json").read_text())
    first = doc["trials"][0]
    cfg = compose_config("tune", ["task=around", *SEARCH, *TINY])
    model = with_values(OmegaConf.to_container(cfg.model, resolve=True), first["config"])
    demos = load_captures(tuned / "data").demos
    row = seed_figures(model, demos, style_takes(["short"], 2, [0])[0], "around", "qual", 0)
    assert row["seed_score"] == pytest.approx(first["rungs"][0]["seed_score"], abs=1e-9)


@pytest.mark.slow
def test_lfo_train_takes_the_best_yaml(tuned):
    best_file = tuned / "tune" / "best.yaml"
    best = yaml.safe_load(best_file.read_text())
    doc = json.loads((tuned / "tune" / "trials.json").read_text())
    assert best["network"]["hidden"] == doc["best"]["config"]["network.hidden"]
    assert best["training"]["lr"] == doc["best"]["config"]["training.lr"]
    r = lfo(["lfo.train", "task=around", "data=data", f"model={best_file}", "stage=models", "artifacts=art", *TINY,
             "model.classifier.ensemble=1", "generalisation.styles=[]", "generalisation.cross_session=false",
             "model.plots=false"], tuned)
    assert r.returncode == 0, r.stderr[-3000:]
    assert f"note: model={best_file} is model.network.hidden=" in r.stderr
    written = yaml.safe_load((tuned / "art" / "config.yaml").read_text())
    assert written["model"]["network"]["hidden"] == best["network"]["hidden"]
    assert written["model"]["training"]["lr"] == best["training"]["lr"]
    assert written["model"]["training"]["max_epochs"] == 2  # the overrides after the file still apply
    assert json.loads((tuned / "art" / "progress" / "model.json").read_text())["hyper"]["hidden"] == \
        best["network"]["hidden"]


@pytest.mark.slow
def test_the_trials_run_across_the_nodes_of_a_cluster(ray_cluster, tuned, tmp_path):
    """``ray.address``: two trials at once on the two one-CPU nodes of tests/cluster/conftest.py's cluster."""
    (tmp_path / "data").symlink_to(tuned / "data")
    r = lfo(["lfo.tune", "task=around", "data=data", "out=tune", f"ray.address={ray_cluster}", "trials=2", "seeds=[0]",
             "space=[network.hidden]", "model.network.ensemble=1", "styles=[short]", "takes=2", "max_concurrent=0",
             *TINY], tmp_path, local=False)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "2 at a time on 2 CPUs (2 nodes)" in r.stdout
    trials = json.loads((tmp_path / "tune" / "trials.json").read_text())["trials"]
    assert len(trials) == 2 and all(t["status"] == "completed" for t in trials)
    assert len({t["node"] for t in trials}) == 2, trials
    assert (tmp_path / "tune" / "best.yaml").is_file()


@pytest.mark.slow
def test_a_failing_trial_is_recorded_and_a_search_without_any_is_one_line(tuned, tmp_path):
    (tmp_path / "data").symlink_to(tuned / "data")
    r = lfo(["lfo.tune", "task=around", "data=data", "out=tune", "trials=1", "seeds=[0]", "styles=[]",
             "model.network.ensemble=abc", *TINY], tmp_path)  # refused by the training, inside the trial
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: no trial finished"), r.stderr
    assert "ensemble" in lines[0] and "trial 1/1 failed: " in r.stdout
    trial = json.loads((tmp_path / "tune" / "trials.json").read_text())["trials"][0]
    assert trial["status"] == "error" and "ensemble" in trial["error"] and trial["rungs"] == []
    assert not (tmp_path / "tune" / "best.yaml").exists()


BAD_FILES = [
    ("network:\n  hiden: 3\n", "network.hiden"),
    ("network:\n  hidden: abc\n", "network.hidden"),
    ("network: [1\n", "not YAML"),
    ("- 1\n", "expected a mapping"),
    ("colour: blue\n", "unknown model setting 'colour'"),
    ("training: 3\n", "training: expected a mapping"),
    ("augmentation: {rigid: 1.5}\n", "augmentation.rigid"),
]


@pytest.mark.parametrize("text, problem", BAD_FILES)
def test_a_bad_model_file_is_refused_naming_it(tmp_path, text, problem):
    path = tmp_path / "m.yaml"
    path.write_text(text)
    for command in ("train", "tune"):
        with pytest.raises(InputError, match="^" + str(path).replace(".", r"\.") + ": ") as err:
            upgrade_overrides(command, ["task=around", f"model={path}"])
        assert problem in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("command", ["lfo.train", "lfo.tune"])
def test_a_bad_model_file_is_one_line_and_exit_2(tmp_path, command):
    (tmp_path / "m.yaml").write_text("network:\n  hiden: 3\n")
    r = lfo([command, "task=around", "model=m.yaml"], tmp_path, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert lines[0].startswith("error: m.yaml: network.hiden")
    assert not (tmp_path / "artifacts").exists()


def test_trials_are_recorded_as_they_ended_and_the_best_ran_every_seed():
    from lfo.pipeline.tune import best_of, records

    def h(number, scores, error=None):
        return {"number": number, "id": f"t{number}", "config": {"network.hidden": 16 * number}, "error": error,
                "results": [{"training_iteration": i + 1, "score": s, "seed_score": s, "split_seed": i,
                             "trial_seconds": 1.0, "in_performer/final_ge_0.8": 1.0, "in_performer/auc_other": None}
                            for i, s in enumerate(scores)]}

    trials = records([h(1, [0.5, 0.6]), h(2, [0.9]), h(3, [], "RuntimeError: boom"), h(4, [0.7, 0.65])], [0, 1], True)
    assert [t["status"] for t in trials] == ["completed", "stopped early", "error", "completed"]
    assert trials[0]["baseline"] and not trials[3]["baseline"] and trials[2]["score"] is None
    assert trials[0]["rungs"][0]["in_performer"] == {"final_ge_0.8": 1.0, "auc_other": None}
    assert best_of(trials)["number"] == 4  # trial 2 scored higher, on one split seed only
    assert best_of(trials[2:3]) is None


def test_a_missing_model_file_is_named(tmp_path):
    with pytest.raises(InputError, match=r"nothere\.yaml: no such file"):
        upgrade_overrides("train", ["task=around", f"model={tmp_path / 'nothere.yaml'}"])


def test_a_model_file_is_its_dotted_overrides_and_later_ones_win(tmp_path):
    path = tmp_path / "wide.yml"
    path.write_text("defaults: [lstm_schema, _self_]\nnetwork: {hidden: 128, layers: 2}\ntraining: {lr: 1.0e-4}\n"
                    "augmentation: {warps: [0.5, 2.0], reversed: auto}\nclean_positives: {around: 0.7}\n")
    argv, notes = upgrade_overrides("tune", ["task=around", f"model={path}", "model.network.layers=1"])
    assert argv[1:] == ["model.network.hidden=128", "model.network.layers=2", "model.training.lr=0.0001",
                        "model.augmentation.warps=[0.5,2.0]", "model.augmentation.reversed='auto'",
                        "model.clean_positives={around:0.7}", "model.network.layers=1"]
    assert len(notes) == 1 and str(path) in notes[0]
    assert upgrade_overrides("train", ["task=around", f"model={path}"])[0] == argv[:-1]
    cfg = compose_config("tune", argv[:-1])
    assert cfg.model.network.hidden == 128 and cfg.model.training.lr == 1e-4 and cfg.model.clean_positives.around == 0.7
    assert list(cfg.model.augmentation.warps) == [0.5, 2.0] and cfg.model.augmentation.reversed == "auto"
    assert compose_config("tune", argv).model.network.layers == 1
    assert upgrade_overrides("score", ["task=around", "model=dir/x.yaml"])[0][1] == "model=dir/x.yaml"  # a folder there


def test_the_tune_settings_compose_and_bad_ones_are_refused():
    from lfo.pipeline.tune import SPACE, base_point, check

    cfg = compose_config("tune", ["task=toward", "model.network.hidden=32"])
    assert cfg.task.action == "closer" and list(cfg.space) == list(SPACE) and list(cfg.seeds) == [0, 1, 2]
    check(cfg)
    point = base_point({"network": {"hidden": 32}, "training": {"lr": 0.003}}, ["network.hidden", "training.lr"])
    assert point == {"network.hidden": 32, "training.lr": 0.003}
    assert base_point({"network": {"hidden": 20}}, ["network.hidden"]) is None  # outside the choices: no baseline
    for bad, problem in (("trials=0", "trials"), ("seeds=[1,1]", "seeds"), ("space=[network.width]", "space"),
                         ("styles=[lazy]", "lazy"), ("features=none", "none"), ("ray.num_cpus=0", "num_cpus"),
                         ("trial_seconds=-1", "trial_seconds")):
        with pytest.raises(InputError, match=problem):
            check(compose_config("tune", ["task=around", bad]))
    with pytest.raises(InputError, match="max_epochs"):
        compose_config("tune", ["task=around", "model.training.max_epochs=1.5"])


def test_tune_help_prints_its_settings(tmp_path):
    r = lfo(["lfo.tune", "task=around", "--help"], tmp_path, timeout=120)
    assert r.returncode == 0 and "trials: 16" in r.stdout and "hidden: 64" in r.stdout and "space:" in r.stdout
