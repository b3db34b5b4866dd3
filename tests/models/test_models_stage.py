"""The models stage end to end on hand-made demonstrations, in a tiny configuration."""

import json

import numpy as np
import pytest

from lfo.models.classifier import ActionClassifier
from lfo.models.progress import ProgressModel
from lfo.pipeline.stages.models import run_models_stage
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demo, make_demos

TINY_CFG = {"network": {"hidden": 16}, "classifier": {"hidden": 16}, "training": {"max_epochs": 2, "batches_per_epoch": 3},
            "augmentation": {"rigid": 0, "warps": []}, "all_actions": True}
#: Only the in-performer set (the others train more models or read more data; tested below).
NO_GENERALISATION = {"recordings": None, "styles": [], "cross_session": False}


def test_stage_writes_models_metrics_and_plots(tmp_path):
    demos = make_demos(4, seed=9)
    metrics = run_models_stage(demos, "next", "both", TINY_CFG, tmp_path / "art", seed=1, progress_bar=False,
                               generalisation=NO_GENERALISATION)
    art = tmp_path / "art"
    assert ProgressModel.load(art / "progress").action == "next_to"
    assert ActionClassifier.load(art / "classifier").version == "v1"
    assert (art / "others" / "around" / "progress" / "model.json").is_file()
    away = ProgressModel.load(art / "others" / "away" / "progress")  # the default: two views, the larger kept
    assert away.feature_set == "qual_reld+qual" and [v["ensemble"] for v in away.hyper["views"]] == [2, 1]
    saved = json.loads((art / "metrics.json").read_text())
    assert saved["action"] == "next_to" and saved["split"]["by"] == "demonstration"
    assert saved["split"]["train"] - saved["split"]["reach_copies"] + saved["split"]["test"] == len(demos)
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


def test_metrics_name_each_held_out_demo_with_its_rule_grade(tmp_path):
    """The misses can be traced to captures: ids and rule grades beside the finals, and the
    classifier's errors one by one (consistent with its confusion matrix)."""
    import dataclasses

    from lfo.evaluate.rules import evaluate

    demos = [dataclasses.replace(d, source={**d.source, "annotation": f"a{i}"}) for i, d in enumerate(make_demos(4, seed=9))]
    # "closer" demonstrations that do not move at all: the rule grades them 0 (as the real past #a11).
    for i, d in enumerate(demos):
        if d.action == "closer" and i % 2:
            demos[i] = dataclasses.replace(d, frames=np.repeat(d.frames[:1], len(d.frames), axis=0))
    metrics = run_models_stage(demos, "closer", "qual", {**TINY_CFG, "plots": False}, tmp_path / "art", seed=0,
                               progress_bar=False, generalisation=NO_GENERALISATION)
    held = metrics["split"]["test_demos"]
    by_id = {f"{d.source['session']}#{d.source['annotation']}": d for d in demos}
    closer = metrics["progress"]["closer"]  # split seed 0 holds out one closer: a still one
    assert closer["own_rule_grades"] == [0.0] and closer["final_ge_0.8_fraction_rule_1"] is None
    for a, p in metrics["progress"].items():
        assert len(p["own_ids"]) == len(p["own_rule_grades"]) == len(p["final_own"]) == p["n_own"]
        assert set(p["own_ids"]) <= set(held)
        assert p["own_rule_grades"] == [evaluate(by_id[i], a) for i in p["own_ids"]]
        full = [f for f, g in zip(p["final_own"], p["own_rule_grades"]) if g >= 1]
        expect = float(np.mean(np.array(full) >= 0.8)) if full else None
        assert p["final_ge_0.8_fraction_rule_1"] == expect
    c = metrics["classifier"]
    conf = np.array(c["confusion"])
    assert len(c["errors"]) == conf.sum() - np.trace(conf)
    assert all(e["true"] != e["predicted"] and e["id"] in held and e["rule_grade"] in (0.0, 0.5, 1.0) for e in c["errors"])
    full = [i for i in held if evaluate(by_id[i], by_id[i].action) >= 1]
    wrong = [e for e in c["errors"] if e["rule_grade"] >= 1]
    assert full and c["accuracy_rule_1"] == pytest.approx(1 - len(wrong) / len(full))


def test_stage_refuses_empty_input(tmp_path):
    with pytest.raises(InputError, match="no demonstrations"):
        run_models_stage([], "around", "both", TINY_CFG, tmp_path, 0)


def test_positives_its_own_rule_rejects_are_left_out_of_that_action_only():
    import dataclasses

    from lfo.evaluate.positives import clean_positives, min_grades
    from lfo.evaluate.rules import evaluate

    rng = np.random.default_rng(4)
    arounds = [make_demo("around", rng) for _ in range(3)]
    fake = dataclasses.replace(make_demo("closer", rng), action="around")  # labelled around, slides closer
    others = [make_demo("closer", rng), make_demo("past", rng)]
    assert all(evaluate(d, "around") >= 0.5 for d in arounds) and evaluate(fake, "around") == 0.0
    demos = arounds + [fake] + others
    keep, dropped = clean_positives(demos, "around", min_grades({"around": 0.5}))
    assert len(keep) == len(demos) - 1 and all(d is not fake for d in keep) and len(dropped) == 1
    assert clean_positives(demos, "closer", {"around": 0.5}) == (demos, [])  # other actions: untouched
    assert clean_positives(demos, "around", {}) == (demos, [])
    # the default lists every action, null for no floor: only around's is applied
    from lfo.models.config import ModelConfig

    assert min_grades(ModelConfig().clean_positives) == {"around": 0.5}
    assert clean_positives(demos, "around", min_grades({"around": None, "closer": 1.0})) == (demos, [])
    with pytest.raises(InputError, match="clean_positives"):
        min_grades({"around": "lots"})
    with pytest.raises(InputError):
        min_grades({"sideways": 0.5})


def test_generalisation_rows_cross_session_and_synthetic_styles(tmp_path, monkeypatch):
    """Two sessions of closer: each held out in turn, retrained on the other; a style set scored."""
    monkeypatch.setenv("LFO_CACHE", str(tmp_path / "cache"))
    demos = make_demos(4, seed=2)
    for k, d in enumerate(d for d in demos if d.action == "closer"):
        d.source = {**d.source, "session": f"hand/closer-S{k % 2 + 1}", "annotation": f"a{k}"}
    small = {**TINY_CFG, "all_actions": False, "plots": False, "network": {"hidden": 8, "ensemble": 1},
             "classifier": {"hidden": 8, "ensemble": 1}}
    metrics = run_models_stage(demos, "closer", "qual", small, tmp_path / "art", seed=0, progress_bar=False,
                               generalisation={"recordings": None, "styles": ["fast"], "takes": 1})
    rows = metrics["generalisation"]
    assert [f["held_out"] for f in rows["cross-session"]["folds"]] == ["hand/closer-S1", "hand/closer-S2"]
    assert rows["cross-session"]["actions"]["closer"]["n_own"] == 4  # both sessions' takes, each once
    style = rows["synthetic-style"]
    assert style["n"] == 5 and style["actions"]["closer"]["n_own"] == 1 and style["classifier"]["n"] == 5
    assert rows["cross-recording"].startswith("no 15-class recordings")
    held = rows["in-performer"]
    assert held["actions"]["closer"]["final_ge_0.8"] == metrics["progress"]["closer"]["final_ge_0.8_fraction"]
    table = (tmp_path / "art" / "generalisation.md").read_text()
    assert "| cross-session |" in table and "| synthetic-style | 5 |" in table


def test_negatives_that_perform_the_action_are_left_out_only_where_asked():
    """The next-to takes end closer too (closer's rule grades them 1): with clean_negatives=[closer]
    they are not closer's negatives; past's negatives and the positives stay as they were."""
    from lfo.evaluate.positives import clean_negatives
    from lfo.evaluate.rules import evaluate

    demos = make_demos(3, seed=4)
    performing = [d for d in demos if d.action != "closer" and evaluate(d, "closer") >= 1]
    assert any(d.action == "next_to" for d in performing)
    keep, dropped = clean_negatives(demos, "closer", ["closer"])
    assert len(dropped) == len(performing) and len(keep) == len(demos) - len(performing)
    assert all(d.action == "closer" or evaluate(d, "closer") < 1 for d in keep)
    assert clean_negatives(demos, "past", ["closer"]) == (demos, [])
    assert clean_negatives(demos, "closer", []) == (demos, [])
    with pytest.raises(InputError):
        clean_negatives(demos, "closer", ["sideways"])


def test_stage_counts_reach_copies_and_left_out_negatives(tmp_path):
    import dataclasses

    demos = [dataclasses.replace(d, source={**d.source, "annotation": f"a{i}"}) for i, d in enumerate(make_demos(4, seed=9))]
    cfg = {**TINY_CFG, "all_actions": False, "plots": False, "network": {"hidden": 8, "ensemble": 1},
           "classifier": {"hidden": 8, "ensemble": 1}, "clean_negatives": ["closer"], "features": {"next": "qual_rel"},
           "augmentation": {**TINY_CFG["augmentation"], "reach": 2}}
    metrics = run_models_stage(demos, "closer", "qual", cfg, tmp_path / "art", seed=0, progress_bar=False,
                               generalisation=NO_GENERALISATION)
    split = metrics["split"]
    assert split["reach_copies"] > 0 and split["train"] == split["reach_copies"] + len(demos) - split["test"]
    assert metrics["progress"]["closer"]["negatives_left_out"]
    assert not set(metrics["progress"]["closer"]["negatives_left_out"]) & set(split["test_demos"])
    assert metrics["progress"]["closer"]["feature_set"] == "qual"  # the run's set; next to would get qual_rel
    from lfo.models.config import model_config
    from lfo.pipeline.stages.models import features_of

    assert features_of(model_config(cfg), "next_to", "qual") == "qual_rel"
    with pytest.raises(InputError):
        features_of(model_config({"features": {"closer": "sparkly"}}), "closer", "qual")
