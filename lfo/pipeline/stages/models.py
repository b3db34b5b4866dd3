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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from lfo.core.actions import ACTIONS, parse_action
from lfo.core.demonstration import Demonstration
from lfo.evaluate import generalisation as gen
from lfo.evaluate import heldout
from lfo.evaluate.positives import clean_negatives, clean_positives, min_grades
from lfo.evaluate.reach import reach_copies
from lfo.models.classifier import train_classifier
from lfo.models.config import ModelConfig, model_config
from lfo.models.datasets import split_by_demo
from lfo.models.progress import ProgressModel, train_progress
from lfo.synth.performer import STYLES
from lfo.utils import atomic
from lfo.utils.config import section
from lfo.utils.errors import InputError
from lfo.utils.jsonable import jsonable


@dataclass
class GeneralisationConfig:
    """The sets beyond the in-performer split that the models are measured on (:mod:`lfo.evaluate.generalisation`)."""

    #: the 15-class recordings (cross-recording): auto = ecat_learning beside the data folder, if
    #: there is one; null = none
    recordings: Optional[str] = "auto"
    styles: list = field(default_factory=lambda: sorted(STYLES))  # synthetic-style performers (lfo.synth.performer.STYLES)
    takes: int = 4  # takes per action and style
    cross_session: bool = True  # retrain per held-out session where an action was captured in two or more
    #: people's grades (lfo.ratings/1) the progress models are ranked against: auto = human_grades/ratings.json
    #: beside the data folder, if there is one; null = none
    ratings: Optional[str] = "auto"


def run_models_stage(demos: list[Demonstration], action: str, feature_set: str, cfg_model: ModelConfig | Mapping | None,
                     out_dir: str | os.PathLike, seed: int = 0, progress_bar: bool = True,
                     generalisation: GeneralisationConfig | Mapping | None = None,
                     data_path: str | os.PathLike | None = None) -> dict:
    """Train and measure the progress model(s) and the classifier; write models, metrics, plots.

    Args:
        demos: captured demonstrations of (ideally) all five actions, with their spans.
        action: the task's action (aliases accepted).
        feature_set: the classifier's set, and each progress model's where ``model.features`` leaves
            it null (:data:`lfo.features.FEATURE_SETS`).
        cfg_model: the model settings (:class:`lfo.models.config.ModelConfig`, or a nested mapping
            of overrides of its defaults).
        out_dir: the artifacts folder (``artifacts/<action>/``).
        seed: seeds the split and the training.
        generalisation: which sets beyond the held-out split to measure on (:class:`GeneralisationConfig`;
            None = the defaults), written as ``metrics["generalisation"]`` and ``generalisation.md``.
        data_path: where ``demos`` came from (to find the recordings beside them).

    Returns:
        The metrics dict written to ``out_dir/metrics.json``.
    """
    action = parse_action(action)
    out_dir = Path(out_dir)
    cfg = model_config(cfg_model)
    if not demos:
        raise InputError("no demonstrations to train on")
    tr_idx, te_idx = split_by_demo(demos, float(cfg.test_fraction), seed)
    train = with_reach([demos[i] for i in tr_idx], cfg, seed)
    test = [demos[i] for i in te_idx]
    val_fraction = float(cfg.val_fraction)
    actions = list(ACTIONS) if cfg.all_actions else [action]
    actions = [action] + [a for a in actions if a != action]
    present = {d.action for d in demos}
    actions = [a for a in actions if a in present]
    models: dict[str, ProgressModel] = {}
    metrics: dict = {"format": "lfo.model_metrics/1", "action": action, "feature_set": feature_set, "seed": seed,
                     "split": {"by": "demonstration", "train": len(train), "test": len(test),
                               "reach_copies": sum("reach" in (d.source or {}) for d in train),
                               "test_demos": [heldout.demo_id(d) for d in test]},
                     "progress": {}, "histories": {}}
    for a in actions:
        t0 = time.perf_counter()
        own, dropped = clean_positives(train, a, min_grades(cfg.clean_positives))
        own, not_negatives = clean_negatives(own, a, cfg.clean_negatives)
        model, hist = train_progress(own, a, features_of(cfg, a, feature_set), cfg.network, cfg.training, cfg.augmentation, seed, val_fraction,
                                     str(out_dir / "tb" / f"progress-{a}"), progress_bar=progress_bar)
        seconds = time.perf_counter() - t0
        models[a] = model
        m = heldout.progress_metrics(model, test)
        m.update({"train_seconds": seconds, "epochs": hist["epochs"], "best_epoch": hist["best_epoch"],
                  "positives_left_out": dropped, "negatives_left_out": not_negatives, "feature_set": model.feature_set,
                  "stopped": hist["stopped"], "sequences": hist["sequences"]})
        metrics["progress"][a] = m
        metrics["histories"][f"progress-{a}"] = {"train_loss": hist["train_loss"], "val_loss": hist["val_loss"]}
        model.save(progress_dir(out_dir, a, action))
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
    gcfg = section(GeneralisationConfig, generalisation, "generalisation")
    rows = generalisation_rows(models, clf, train, test, feature_set, cfg, gcfg, seed, data_path, progress_bar)
    metrics["generalisation"] = rows
    sets = ", ".join(f"{a} {m['feature_set']}" for a, m in metrics["progress"].items())
    atomic.write_text(out_dir / "generalisation.md",
                      generalisation_markdown(rows, action, f"classifier {feature_set}; {sets}"))
    ratings = beside_data(gcfg.ratings, data_path, "human_grades/ratings.json", "generalisation.ratings")
    if ratings is not None:
        from lfo.core.ratings import load_ratings
        from lfo.evaluate.grades import versus_ratings

        metrics["grades"] = {"ratings": str(ratings), **versus_ratings(models, load_ratings(ratings), seed)}
    if cfg.plots:
        from lfo.evaluate import model_plots as plots

        metrics["plots"] = plots.write_all(out_dir / "plots", metrics, models[action], test)
    metrics = jsonable(metrics)
    atomic.write_json(out_dir / "metrics.json", metrics)
    return metrics


def progress_dir(out_dir: Path, action: str, task: str | None) -> Path:
    """Where the stage saves ``action``'s progress model: ``progress/`` for the task's own,
    ``others/<action>/progress/`` for the rest (``all_actions``; ``task=None``: not the task's)."""
    return out_dir / "progress" if action == task else out_dir / "others" / action / "progress"


def saved_progress_dir(out_dir: Path, action: str) -> Path:
    """``action``'s model in a folder the stage wrote, not knowing its task: ``others/<action>/progress/``
    if it is there, else ``progress/`` (the task's own)."""
    other = progress_dir(out_dir, action, None)
    return other if other.is_dir() else out_dir / "progress"


def features_of(cfg: ModelConfig, action: str, feature_set: str) -> str:
    """The feature set of ``action``'s progress model: ``model.features[action]`` unless null, else the run's;
    ``a+b`` reads the take through both sets and keeps the larger progress (:mod:`lfo.models.views`)."""
    from lfo.models.views import SEP, view_sets

    chosen = {parse_action(a): v for a, v in (cfg.features or {}).items()}
    own = chosen.get(action)
    return SEP.join(view_sets(str(feature_set if own is None else own)))


def with_reach(train: list[Demonstration], cfg: ModelConfig, seed: int) -> list[Demonstration]:
    """The training takes and their reach copies (:mod:`lfo.evaluate.reach`; none unless ``augmentation.reach``)."""
    aug = cfg.augmentation
    if int(aug.reach) <= 0:
        return train
    lo, hi = (float(v) for v in aug.reach_range)
    return train + reach_copies(train, aug.reach_actions, int(aug.reach), lo, hi, np.random.default_rng([seed, 77]))


def generalisation_rows(models: dict, clf, train: list[Demonstration], test: list[Demonstration], feature_set: str,
                        cfg: ModelConfig, gcfg: GeneralisationConfig, seed: int, data_path, progress_bar: bool) -> dict:
    """The protocol's rows for these models (a string where a set cannot be measured, saying why)."""
    rows: dict = {"in-performer": gen.figures(models, clf, test)}
    rows["cross-session"] = cross_session(models, train, test, feature_set, cfg, seed, progress_bar) \
        if gcfg.cross_session else "off (generalisation.cross_session=false)"
    recordings = recordings_path(gcfg.recordings, data_path)
    from lfo.capture.demos import load_captures

    if recordings is None:
        rows["cross-recording"] = "no 15-class recordings (generalisation.recordings=DIR)"
    else:
        rows["cross-recording"] = gen.figures(models, clf, load_captures(recordings).demos)
    if gcfg.styles:
        from lfo.synth.default_data import style_demos

        rows["synthetic-style"] = gen.figures(models, clf, style_demos(gcfg.styles, gcfg.takes, seed))
    else:
        rows["synthetic-style"] = "no styles (generalisation.styles=[])"
    return rows


def recordings_path(setting: str | None, data_path) -> Path | None:
    """The recordings folder: the setting, or (``auto``) ``ecat_learning`` beside the data folder."""
    return beside_data(setting, data_path, "ecat_learning", "generalisation.recordings")


def beside_data(setting: str | None, data_path, name: str, key: str) -> Path | None:
    """``setting`` as a path (it must exist); ``auto``: ``name`` beside the data folder, if it is there; else None."""
    if not setting:
        return None
    if setting != "auto":
        path = Path(setting).expanduser()
        if not path.exists():
            raise InputError(f"no such file or folder ({key})", path)
        return path
    if data_path is None:
        return None
    beside = Path(data_path).resolve().parent / name
    return beside if beside.exists() else None


def cross_session(models: dict, train: list[Demonstration], test: list[Demonstration], feature_set: str,
                  cfg: ModelConfig, seed: int, progress_bar: bool):
    """Each trained action's takes of one session held out, its model and the classifier retrained on
    its other session (and every other action's training takes); tested against the other actions'
    held-out takes. A string where no trained action was captured in two sessions."""
    every = [d for d in train if "reach" not in (d.source or {})] + test
    folds = [(a, held, kept) for a in models for held, kept in gen.session_folds(every, a)]
    if not folds:
        return "every trained action was captured in one session"
    rows = []
    for a, held, kept in folds:
        fold_train = [d for d in train if d.action != a] + with_reach(
            [d for d in every if d.action == a and d.source.get("session") == kept], cfg, seed)
        fold_test = [d for d in test if d.action != a] + [d for d in every if d.action == a
                                                         and d.source.get("session") == held]
        own, _ = clean_positives(fold_train, a, min_grades(cfg.clean_positives))
        own, _ = clean_negatives(own, a, cfg.clean_negatives)
        model, _ = train_progress(own, a, features_of(cfg, a, feature_set), cfg.network, cfg.training, cfg.augmentation, seed,
                                  float(cfg.val_fraction), None, progress_bar=progress_bar)
        fold_clf, _ = train_classifier(fold_train, feature_set, cfg.classifier, cfg.training, cfg.augmentation, seed,
                                       float(cfg.val_fraction), None, progress_bar=progress_bar)
        row = gen.figures({a: model}, fold_clf, fold_test)
        row["fold"] = {"action": a, "held_out": held, "trained_on": kept}
        rows.append(row)
    merged = gen.merge(rows)
    merged["folds"] = [r["fold"] for r in rows]
    return merged


def generalisation_markdown(rows: dict, action: str, feature_set: str) -> str:
    """``generalisation.md``: the protocol's table for this run."""
    return (f"# Generalisation: {action} ({feature_set})\n\n"
            "Held-out takes of the performer trained on (in-performer), of another session (cross-session), "
            "of other people in other manners (cross-recording: the 15-class to / from / past takes as closer / away / "
            "past) and of scripted performers far from the trained one (synthetic-style).\n\n" + gen.table(rows))
