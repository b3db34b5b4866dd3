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

import numpy as np

from lfo.core.actions import ACTIONS, parse_action
from lfo.core.demonstration import Demonstration
from lfo.models.classifier import confusion_matrix, train_classifier
from lfo.models.datasets import CLASSES, VAL_FRACTION, ramp, span_frames, split_by_demo
from lfo.models.metrics import roc_auc, spearman
from lfo.models.progress import ProgressModel, train_progress
from lfo.utils import atomic
from lfo.utils.errors import InputError

#: The issue's targets on held-out demonstrations.
TARGETS = {"spearman_median": 0.9, "final_ge_0.8_fraction": 0.9, "auc_other": 0.95, "auc_reversed": 0.95,
           "classifier_accuracy": 0.95, "train_seconds": 120.0}

_TRAIN_KEYS = ("lr", "weight_decay", "batch_size", "max_epochs", "patience", "min_delta", "monitor", "max_seconds",
               "grad_clip", "batches_per_epoch", "lr_drops", "lr_factor")
_DATA_KEYS = ("rigid", "warps", "sparse", "stopped", "stopped_max", "reversed", "wrong_direction", "other", "other_weight", "other_floor", "none",
              "end_weight", "rest_extra", "rest_actions", "scale", "scale_range", "scale_actions", "departures")
#: ``classifier_<key>`` in the config -> the classifier's hyper-parameter ``<key>``.
_CLASSIFIER_KEYS = ("pool", "label_smoothing", "ensemble")


def min_grades(cfg: dict) -> dict:
    """``clean_positives`` of the model config: {action: lowest own-rule grade of a positive}."""
    raw = dict(cfg.get("clean_positives") or {})
    try:
        return {parse_action(a): float(v) for a, v in raw.items()}
    except (TypeError, ValueError):
        raise InputError(f"clean_positives: expected a mapping of action to a grade in [0, 1], got {raw!r}") from None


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


def reversed_demo(d: Demonstration) -> Demonstration:
    """The demonstration played backwards (its span mirrored), for the separation metric."""
    poses = d.poses()[::-1].copy()
    return Demonstration(start=poses[0].copy(), action=d.action, block_size=d.block_size, table=d.table,
                         moving=d.moving, frames=poses, fps=d.fps, names=d.names)


def progress_metrics(model: ProgressModel, test: list[Demonstration]) -> dict:
    """Held-out figures of one progress model (own-action demos vs others and reversed)."""
    own = [d for d in test if d.action == model.action]
    other = [d for d in test if d.action != model.action]
    if not own:
        raise InputError(f"no held-out demonstrations of {model.action!r}: need at least two of each action")
    curves = model.progress(own)
    rhos = [spearman(p, ramp(len(p), *span_frames(d, len(p)))) for p, d in zip(curves, own)]
    f_own = np.array([p[-1] for p in curves])
    f_other = model.final_progress(other) if other else np.zeros(0)
    f_rev = model.final_progress([reversed_demo(d) for d in own])
    grades = np.array(rule_grades(own))
    return {
        "n_own": len(own), "n_other": len(other),
        "spearman_median": float(np.median(rhos)), "spearman": [round(r, 4) for r in rhos],
        "final_ge_0.8_fraction": float(np.mean(f_own >= 0.8)),
        "final_ge_0.8_fraction_rule_1": float(np.mean(f_own[grades >= 1] >= 0.8)) if np.any(grades >= 1) else None,
        "own_ids": [_demo_id(d) for d in own], "own_rule_grades": grades.tolist(),
        "final_own": f_own.round(4).tolist(), "final_other_mean": float(f_other.mean()) if len(f_other) else None,
        "final_reversed": f_rev.round(4).tolist(),
        "auc_other": roc_auc(f_own, f_other), "auc_reversed": roc_auc(f_own, f_rev),
    }


def rule_grades(demos: list[Demonstration]) -> list[float]:
    """Each demonstration's grade for its own action by the project's rule (0, 0.5 or 1).

    Why: some captures do not show their labelled action in full (a mover that does not move,
    footprints that overlap); metrics.json keeps the grade beside each held-out figure so that
    a miss can be told apart from a capture that a right model should score low.
    """
    from lfo.evaluate.rules import evaluate

    return [float(evaluate(d, d.action)) for d in demos]


def clean_positives(demos: list[Demonstration], action: str, min_grades: dict | None) -> tuple[list, list[str]]:
    """The training demonstrations for ``action``'s progress model, and the ids of those left out.

    ``min_grades`` maps an action to the lowest grade its own rule (:func:`lfo.evaluate.rules.evaluate`)
    must give a demonstration of it for it to be a positive; demonstrations of other actions are
    all kept (they are negatives). Why: 5 of the 19 captured "around" demonstrations sweep less
    than 130 degrees round the other block; as positives they taught the model that a short arc
    is a complete "around", and the agents stopped there. Held-out demonstrations are never filtered.
    """
    floor = (min_grades or {}).get(action)
    if floor is None:
        return list(demos), []
    from lfo.evaluate.rules import evaluate

    keep, dropped = [], []
    for d in demos:
        if d.action == action and evaluate(d, action) < float(floor):
            dropped.append(_demo_id(d))
        else:
            keep.append(d)
    return keep, dropped


def _demo_id(d: Demonstration) -> str:
    src = d.source or {}
    return f"{src.get('session', '?')}#{src.get('annotation', '?')}"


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
                               "test_demos": [_demo_id(d) for d in test]},
                     "progress": {}, "histories": {}}
    for a in actions:
        t0 = time.perf_counter()
        own, dropped = clean_positives(train, a, min_grades(cfg))
        model, hist = train_progress(own, a, feature_set, hyper, train_cfg, data_cfg, seed, val_fraction,
                                     str(out_dir / "tb" / f"progress-{a}"), progress_bar=progress_bar)
        seconds = time.perf_counter() - t0
        models[a] = model
        m = progress_metrics(model, test)
        m.update({"train_seconds": seconds, "epochs": hist["epochs"], "best_epoch": hist["best_epoch"],
                  "positives_left_out": dropped,
                  "stopped": hist["stopped"], "sequences": hist["sequences"]})
        metrics["progress"][a] = m
        metrics["histories"][f"progress-{a}"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
        model.save(out_dir / "progress" if a == action else out_dir / "others" / a / "progress")
    # Mean final progress: rows = true action of the held-out demo, columns = progress model.
    rows = [a for a in ACTIONS if any(d.action == a for d in test)]
    matrix = [[float(models[c].final_progress([d for d in test if d.action == r]).mean()) for c in models] for r in rows]
    metrics["progress_matrix"] = {"rows": rows, "columns": list(models), "mean_final_progress": matrix}
    t0 = time.perf_counter()
    clf, hist = train_classifier(train, feature_set, classifier_hyper(hyper, cfg), train_cfg, data_cfg, seed, val_fraction,
                                 str(out_dir / "tb" / "classifier"), progress_bar=progress_bar)
    clf_seconds = time.perf_counter() - t0
    clf.save(out_dir / "classifier")
    known = [d for d in test if d.action in ACTIONS]
    proba = clf.predict_proba(known)
    true = [ACTIONS.index(d.action) for d in known]
    pred = proba.argmax(1)
    pred5 = proba[:, : len(ACTIONS)].argmax(1)
    right = pred == np.array(true)
    grades = np.array(rule_grades(known))
    metrics["classifier"] = {
        "classes": list(CLASSES), "n_test": len(known),
        "accuracy": float(np.mean(right)) if known else None,
        "accuracy_5way": float(np.mean(pred5 == np.array(true))) if known else None,
        "accuracy_rule_1": float(np.mean(right[grades >= 1])) if np.any(grades >= 1) else None,
        "errors": [{"id": _demo_id(d), "true": d.action, "predicted": CLASSES[k], "probability": round(float(p[k]), 4),
                    "rule_grade": g} for d, k, p, g, ok in zip(known, pred, proba, grades.tolist(), right) if not ok],
        "confusion": confusion_matrix(true, pred).tolist(), "train_seconds": clf_seconds,
        "epochs": hist["epochs"], "stopped": hist["stopped"],
    }
    metrics["histories"]["classifier"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
    metrics["targets"] = _targets(metrics, action)
    if cfg.get("plots", True):
        from lfo.models import plots

        metrics["plots"] = plots.write_all(out_dir / "plots", metrics, models[action], test)
    metrics = _json_safe(metrics)
    atomic.write_json(out_dir / "metrics.json", metrics)
    return metrics


def _json_safe(obj):
    """NaN (an AUC without negatives, say) becomes None: JSON has no NaN."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, float) and obj != obj:
        return None
    return obj


def _targets(metrics: dict, action: str) -> dict:
    """Each issue target for the task's action: {name: {"value", "target", "met"}}."""
    p = metrics["progress"][action]
    vals = {"spearman_median": p["spearman_median"], "final_ge_0.8_fraction": p["final_ge_0.8_fraction"],
            "auc_other": p["auc_other"], "auc_reversed": p["auc_reversed"],
            "classifier_accuracy": metrics["classifier"]["accuracy"], "train_seconds": p["train_seconds"]}
    out = {}
    for k, v in vals.items():
        t = TARGETS[k]
        met = None if v is None or v != v else (v <= t if k == "train_seconds" else v >= t)
        out[k] = {"value": v, "target": t, "met": met}
    return out
