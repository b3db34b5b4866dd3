"""The models stage end to end on hand-made demonstrations, in a tiny configuration."""

import json

import pytest

from handmade import make_demos
from lfo.models.classifier import ActionClassifier
from lfo.models.progress import ProgressModel
from lfo.stages.models import run_models_stage
from lfo.utils.errors import InputError

TINY_CFG = {"hidden": 16, "classifier_hidden": 16, "max_epochs": 2, "batches_per_epoch": 3, "rigid": 0,
            "warps": [], "all_actions": True}


def test_stage_writes_models_metrics_and_plots(tmp_path):
    demos = make_demos(4, seed=9)
    metrics = run_models_stage(demos, "next", "both", TINY_CFG, tmp_path / "art", seed=1, progress_bar=False)
    art = tmp_path / "art"
    assert ProgressModel.load(art / "progress").action == "next_to"
    assert ActionClassifier.load(art / "classifier").version == "v1"
    assert (art / "others" / "around" / "progress" / "model.json").is_file()
    saved = json.loads((art / "metrics.json").read_text())
    assert saved["action"] == "next_to" and saved["split"]["by"] == "demonstration"
    assert saved["split"]["train"] + saved["split"]["test"] == len(demos)
    pm = saved["progress_matrix"]
    assert pm["columns"][0] == "next_to" and len(pm["columns"]) == 5 and len(pm["rows"]) == 5
    assert set(saved["targets"]) == {"spearman_median", "final_ge_0.8_fraction", "auc_other", "auc_reversed",
                                     "classifier_accuracy", "train_seconds"}
    conf = saved["classifier"]["confusion"]
    assert sum(map(sum, conf)) == saved["classifier"]["n_test"] == saved["split"]["test"]
    for name in ("learning_curves.png", "progress_heldout.png", "confusion.png", "final_progress_matrix.png"):
        assert (art / "plots" / name).stat().st_size > 1000
    assert any((art / "tb").rglob("events.out.tfevents.*"))
    assert metrics["progress"]["next_to"]["n_own"] == 1


def test_stage_refuses_empty_input(tmp_path):
    with pytest.raises(InputError, match="no demonstrations"):
        run_models_stage([], "around", "both", TINY_CFG, tmp_path, 0)
