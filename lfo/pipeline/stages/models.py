"""The ``stage=models`` work of ``python -m lfo.train``: demonstrations -> progress + classifier.

Splits the demonstrations by demonstration (stratified by action) into training and held-out
sets, trains the progress model of the task's action (and, with ``all_actions``, of every
action, for the full matrix of mean final progress), trains the 6-way classifier, measures
everything on the held-out demonstrations only, and writes::

    out_dir/progress/            the task's progress model (lfo.progress/1, version v1)
    out_dir/classifier/          the classifier (lfo.classifier/1)
    out_dir/others/<action>/     the other actions' progress models (all_actions only)
    out_dir/metrics.json         all figures below, plus the targets and whether they are met
    out_dir/plots/*.png          learning curves, predicted vs true progress, confusion
                                 matrix, mean-final-progress matrix
    out_dir/tb/                  TensorBoard logs

The deployed models are the ones measured: they never saw the held-out demonstrations.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Mapping

from lfo.core.actions import ACTIONS, parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate import heldout
from lfo.evaluate.positives import clean_positives, min_grades
from lfo.models.classifier import train_classifier
from lfo.models.config import ModelConfig, model_config
from lfo.models.datasets import split_by_demo
from lfo.models.progress import ProgressModel, train_progress
from lfo.utils import atomic
from lfo.utils.errors import InputError
from lfo.utils.jsonable import jsonable


def run_models_stage(demos: list[Demonstration], action: str, feature_set: str, cfg_model: ModelConfig | Mapping | None,
                     out_dir: str | os.PathLike, seed: int = 0, progress_bar: bool = True) -> dict:
    """Train and measure the progress model(s) and the classifier; write models, metrics, plots.

    Args:
        demos: captured demonstrations of (ideally) all five actions, with their spans.
        action: the task's action (aliases accepted).
        feature_set: ``qual``, ``quant`` or ``both``.
        cfg_model: the model settings (:class:`lfo.models.config.ModelConfig`, or a nested mapping
            of overrides of its defaults).
        out_dir: the artifacts folder (``artifacts/<action>/``).
        seed: seeds the split and the training.

    Returns:
        The metrics dict written to ``out_dir/metrics.json``.
    """
    action = parse_action(action)
    out_dir = Path(out_dir)
    cfg = model_config(cfg_model)
    if not demos:
        raise InputError("no demonstrations to train on")
    tr_idx, te_idx = split_by_demo(demos, float(cfg.test_fraction), seed)
    train = [demos[i] for i in tr_idx]
    test = [demos[i] for i in te_idx]
    val_fraction = float(cfg.val_fraction)
    actions = list(ACTIONS) if cfg.all_actions else [action]
    actions = [action] + [a for a in actions if a != action]
    present = {d.action for d in demos}
    actions = [a for a in actions if a in present]
    models: dict[str, ProgressModel] = {}
    metrics: dict = {"format": "lfo.model_metrics/1", "action": action, "feature_set": feature_set, "seed": seed,
                     "split": {"by": "demonstration", "train": len(train), "test": len(test),
                               "test_demos": [heldout.demo_id(d) for d in test]},
                     "progress": {}, "histories": {}}
    for a in actions:
        t0 = time.perf_counter()
        own, dropped = clean_positives(train, a, min_grades(cfg.clean_positives))
        model, hist = train_progress(own, a, feature_set, cfg.network, cfg.training, cfg.augmentation, seed, val_fraction,
                                     str(out_dir / "tb" / f"progress-{a}"), progress_bar=progress_bar)
        seconds = time.perf_counter() - t0
        models[a] = model
        m = heldout.progress_metrics(model, test)
        m.update({"train_seconds": seconds, "epochs": hist["epochs"], "best_epoch": hist["best_epoch"],
                  "positives_left_out": dropped,
                  "stopped": hist["stopped"], "sequences": hist["sequences"]})
        metrics["progress"][a] = m
        metrics["histories"][f"progress-{a}"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
        model.save(out_dir / "progress" if a == action else out_dir / "others" / a / "progress")
    metrics["progress_matrix"] = heldout.progress_matrix(models, test)
    t0 = time.perf_counter()
    clf, hist = train_classifier(train, feature_set, cfg.classifier, cfg.training, cfg.augmentation, seed, val_fraction,
                                 str(out_dir / "tb" / "classifier"), progress_bar=progress_bar)
    clf_seconds = time.perf_counter() - t0
    clf.save(out_dir / "classifier")
    metrics["classifier"] = {**heldout.classifier_metrics(clf, test), "train_seconds": clf_seconds,
                             "epochs": hist["epochs"], "stopped": hist["stopped"]}
    metrics["histories"]["classifier"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
    metrics["targets"] = heldout.targets(metrics, action)
    if cfg.plots:
        from lfo.evaluate import model_plots as plots

        metrics["plots"] = plots.write_all(out_dir / "plots", metrics, models[action], test)
    metrics = jsonable(metrics)
    atomic.write_json(out_dir / "metrics.json", metrics)
    return metrics


