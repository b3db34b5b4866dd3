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

from lfo.core.actions import ACTIONS, parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate import heldout
from lfo.evaluate.positives import clean_positives, min_grades
from lfo.models.classifier import train_classifier
from lfo.models.datasets import VAL_FRACTION, split_by_demo
from lfo.models.progress import ProgressModel, train_progress
from lfo.utils import atomic
from lfo.utils.errors import InputError
from lfo.utils.jsonable import jsonable

_TRAIN_KEYS = ("lr", "weight_decay", "batch_size", "max_epochs", "patience", "min_delta", "monitor", "max_seconds",
               "grad_clip", "batches_per_epoch", "lr_drops", "lr_factor")
_DATA_KEYS = ("rigid", "warps", "sparse", "stopped", "stopped_max", "reversed", "wrong_direction", "other", "other_weight", "other_floor", "none",
              "end_weight", "rest_extra", "rest_actions", "scale", "scale_range", "scale_actions", "departures")
#: ``classifier_<key>`` in the config -> the classifier's hyper-parameter ``<key>``.
_CLASSIFIER_KEYS = ("pool", "label_smoothing", "ensemble")


def split_config(cfg_model: dict) -> tuple[dict, dict, dict]:
    """(hyper, train_cfg, data_cfg) from the flat ``tasks/model/lstm.yaml`` mapping."""
    cfg = dict(cfg_model or {})
    hyper = {k: cfg[k] for k in ("hidden", "layers", "sweep", "ensemble") if k in cfg}
    train_cfg = {k: cfg[k] for k in _TRAIN_KEYS if k in cfg}
    data_cfg = {k: (list(cfg[k]) if k in ("warps", "scale_range", "scale_actions", "rest_actions", "departures") else cfg[k]) for k in _DATA_KEYS if k in cfg}
    return hyper, train_cfg, data_cfg


def classifier_hyper(hyper: dict, cfg_model: dict) -> dict:
    """The classifier's hyper-parameters: the shared ones from ``hyper`` (not the progress-only
    ``sweep`` and ``ensemble``), ``classifier_hidden`` and the ``classifier_<key>`` settings."""
    progress_only = ("sweep", "ensemble")
    return {**{k: v for k, v in hyper.items() if k not in progress_only},
            "hidden": int(cfg_model.get("classifier_hidden", hyper.get("hidden", 32))),
            **{k: cfg_model[f"classifier_{k}"] for k in _CLASSIFIER_KEYS if f"classifier_{k}" in cfg_model}}


def run_models_stage(demos: list[Demonstration], action: str, feature_set: str, cfg_model: dict,
                     out_dir: str | os.PathLike, seed: int = 0, progress_bar: bool = True) -> dict:
    """Train and measure the progress model(s) and the classifier; write models, metrics, plots.

    Args:
        demos: captured demonstrations of (ideally) all five actions, with their spans.
        action: the task's action (aliases accepted).
        feature_set: ``qual``, ``quant`` or ``both``.
        cfg_model: the ``model`` config (``tasks/model/lstm.yaml``) as a plain dict.
        out_dir: the artifacts folder (``artifacts/<action>/``).
        seed: seeds the split and the training.

    Returns:
        The metrics dict written to ``out_dir/metrics.json``.
    """
    action = parse_action(action)
    out_dir = Path(out_dir)
    cfg = dict(cfg_model or {})
    if not demos:
        raise InputError("no demonstrations to train on")
    hyper, train_cfg, data_cfg = split_config(cfg)
    tr_idx, te_idx = split_by_demo(demos, float(cfg.get("test_fraction", 0.25)), seed)
    train = [demos[i] for i in tr_idx]
    test = [demos[i] for i in te_idx]
    val_fraction = float(cfg.get("val_fraction", VAL_FRACTION))
    actions = list(ACTIONS) if cfg.get("all_actions", False) else [action]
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
        own, dropped = clean_positives(train, a, min_grades(cfg.get("clean_positives")))
        model, hist = train_progress(own, a, feature_set, hyper, train_cfg, data_cfg, seed, val_fraction,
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
    clf, hist = train_classifier(train, feature_set, classifier_hyper(hyper, cfg), train_cfg, data_cfg, seed, val_fraction,
                                 str(out_dir / "tb" / "classifier"), progress_bar=progress_bar)
    clf_seconds = time.perf_counter() - t0
    clf.save(out_dir / "classifier")
    metrics["classifier"] = {**heldout.classifier_metrics(clf, test), "train_seconds": clf_seconds,
                             "epochs": hist["epochs"], "stopped": hist["stopped"]}
    metrics["histories"]["classifier"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
    metrics["targets"] = heldout.targets(metrics, action)
    if cfg.get("plots", True):
        from lfo.evaluate import model_plots as plots

        metrics["plots"] = plots.write_all(out_dir / "plots", metrics, models[action], test)
    metrics = jsonable(metrics)
    atomic.write_json(out_dir / "metrics.json", metrics)
    return metrics


