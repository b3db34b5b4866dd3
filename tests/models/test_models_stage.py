"""The models stage end to end on hand-made demonstrations, in a tiny configuration."""

import json

import pytest

import numpy as np

from handmade import make_demo, make_demos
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


def test_positives_its_own_rule_rejects_are_left_out_of_that_action_only():
    import dataclasses

    from lfo.evaluate.rules import evaluate
    from lfo.stages.models import clean_positives, min_grades

    rng = np.random.default_rng(4)
    arounds = [make_demo("around", rng) for _ in range(3)]
    fake = dataclasses.replace(make_demo("closer", rng), action="around")  # labelled around, slides closer
    others = [make_demo("closer", rng), make_demo("past", rng)]
    assert all(evaluate(d, "around") >= 0.5 for d in arounds) and evaluate(fake, "around") == 0.0
    demos = arounds + [fake] + others
    keep, dropped = clean_positives(demos, "around", min_grades({"clean_positives": {"around": 0.5}}))
    assert len(keep) == len(demos) - 1 and all(d is not fake for d in keep) and len(dropped) == 1
    assert clean_positives(demos, "closer", {"around": 0.5}) == (demos, [])  # other actions: untouched
    assert clean_positives(demos, "around", {}) == (demos, [])
    with pytest.raises(InputError, match="clean_positives"):
        min_grades({"clean_positives": {"around": "lots"}})
    with pytest.raises(InputError):
        min_grades({"clean_positives": {"sideways": 0.5}})
