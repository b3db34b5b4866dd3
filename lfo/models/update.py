"""Incremental update of a progress model from rated trajectories (the feedback loop).

``update(model_dir, positives, negatives, out_root)`` fine-tunes a copy of the model and
saves it as a *new* version folder ``out_root/v<N+1>``; the old folder is never touched.

Targets: a positive (rated as performing the action) gets the ramp over its annotated span,
or, for a performed trajectory without one, a ramp from its first to its last frame (it ends
performed); a negative gets 0 on every frame. The feature layout and normalisation are kept
(the model must stay comparable to its parent). Optional ``replay`` demonstrations (e.g. the
original training set) are mixed in so that a few ratings do not make the model forget.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from lfo.core.demonstration import Demonstration
from lfo.models import persistence
from lfo.models.config import TrainingConfig
from lfo.models.datasets import Sequence, demo_poses, progress_sequences, ramp, span_frames
from lfo.models.progress import ProgressModel, featurize, progress_loss
from lfo.models.training import fit
from lfo.utils.errors import InputError


def rated_sequences(positives: list[Demonstration], negatives: list[Demonstration], speed: float) -> list[Sequence]:
    """Training sequences for rated trajectories (see the module docstring for the targets)."""
    out = []
    for kind, demos in (("positive", positives), ("negative", negatives)):
        for i, d in enumerate(demos):
            poses = demo_poses(d, speed, f"{kind}s[{i}]")
            n = len(poses)
            s0, s1 = span_frames(d, n)  # the frames at the model's speed, not the default one
            target = ramp(n, s0, s1) if kind == "positive" else np.zeros(n, np.float32)
            out.append(Sequence(poses, d.moving, target, kind, i, weight=1.0))
    return out


def update(model_dir: str | os.PathLike, positives: list[Demonstration], negatives: list[Demonstration],
           out_root: str | os.PathLike, *, replay: list[Demonstration] | None = None, epochs: int = 8,
           lr: float = 1e-3, seed: int = 0, progress_bar: bool = False) -> Path:
    """Fine-tune the progress model in ``model_dir`` and save it as the next version under ``out_root``.

    Args:
        model_dir: a progress model folder (``model.json`` + ``model.pt``).
        positives: trajectories rated as performing the model's action.
        negatives: trajectories rated as not performing it.
        out_root: where version folders live; the new one is ``v<N>`` with N above the model's
            version and every ``v*`` already there.
        replay: optional demonstrations of all actions, mixed in (with their usual negatives).
        epochs, lr, seed: fine-tuning budget (a few short epochs, a small learning rate).

    Returns:
        The new version folder.
    """
    model = ProgressModel.load(model_dir)
    if not positives and not negatives:
        raise InputError("update needs at least one rated trajectory (positives or negatives)")
    seqs = rated_sequences(list(positives), list(negatives), model.speed)
    if replay:
        seqs += progress_sequences(list(replay), model.action, np.random.default_rng(seed))
    featurize(seqs, model.encoder)
    model.net.train()
    hist = fit(model.net, seqs, [], progress_loss, fine_tune_budget(lr, epochs), seed, None,
               desc=f"update-{model.action}", progress_bar=progress_bar)
    return save_next_version(model, model_dir, out_root, hist, positives=len(positives), negatives=len(negatives),
                             replay=len(replay or []))


def fine_tune_budget(lr: float, epochs: int) -> TrainingConfig:
    """A few short epochs of 4 mini-batches of 16, no early stop: what every update trains for."""
    return TrainingConfig(lr=lr, max_epochs=epochs, patience=epochs + 1, batches_per_epoch=4, batch_size=16)


def save_next_version(model: ProgressModel, model_dir: str | os.PathLike, out_root: str | os.PathLike, hist: dict,
                      **info) -> Path:
    """Save the updated ``model`` as the next ``v<N>`` under ``out_root`` (its parent named in its
    info, with ``info`` and the update's epochs and last loss); return the new folder."""
    folder, tag = persistence.next_version_dir(out_root, model.version)
    parent = model.version
    model.version = tag
    model.info = {**model.info, "parent": parent, "parent_dir": str(Path(model_dir).resolve()), **info,
                  "update_epochs": hist["epochs"], "update_loss": hist["train_loss"][-1] if hist["train_loss"] else None}
    model.save(folder)
    return folder


def checked_knot(values, full_at: float = 10.0) -> tuple[float, float]:
    """``values`` as a ``(grade, progress)`` knot for :func:`grade_levels`: two numbers, the grade
    inside 0..full_at and the progress inside 0..1 (ValueError saying which is wrong)."""
    try:
        grade, progress = (float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError("expected GRADE,PROGRESS, e.g. 7,0.8") from None
    if not (0.0 < grade < full_at and 0.0 < progress < 1.0):
        raise ValueError(f"the grade must lie inside 0..{full_at:g} and the progress inside 0..1")
    return grade, progress


def grade_levels(means, full_at: float = 10.0, success: tuple[float, float] | None = None) -> list[float]:
    """The final progress each mean grade (0..10) is pulled to: linear up to ``full_at`` (= 1),
    or, with ``success = (grade, progress)``, piecewise linear through that knot, so that the grade
    people call a success lands on the progress the takes count as done (7 -> 0.8)."""
    xs, ys = [0.0, full_at], [0.0, 1.0]
    if success:
        xs.insert(1, float(success[0]))
        ys.insert(1, float(success[1]))
    return [float(np.interp(m, xs, ys)) for m in means]


def fine_tune_with_grades(model: ProgressModel, graded: list, replay: list[Demonstration], *,
                          negatives: list[Demonstration] = (), epochs: int = 8, lr: float = 1e-3,
                          rank_weight: float = 1.0, point_weight: float = 0.0, full_at: float = 10.0,
                          success: tuple[float, float] | None = None, seed: int = 0,
                          progress_bar: bool = False) -> dict:
    """Fine-tune ``model`` in place: the pairwise grade objective (:mod:`lfo.models.ranking`) on
    ``graded`` (:class:`~lfo.models.ranking.Graded`) plus, weighted 1, the ordinary objective on
    the ``replay`` demonstrations' sequences and on ``negatives`` (e.g. "went wrong at step k"
    parts, target 0), and, weighted ``point_weight``, final progress against the mean grade
    (grades on 0..10, mapped by :func:`grade_levels`). Returns the training history."""
    from lfo.models.ranking import PairwiseLoss

    rng = np.random.default_rng(seed)
    seqs = progress_sequences(list(replay), model.action, rng) if replay else []
    seqs += rated_sequences([], list(negatives), model.speed)
    if not seqs:
        raise InputError("a grade update needs replayed demonstrations (the model's training data) or negatives")
    featurize(seqs, model.encoder)
    pairwise = PairwiseLoss(list(graded), model.encoder, model.speed)
    import torch

    # the level final progress is pulled to: a demonstration graded ``full_at`` or more counts as performed
    # in full (as the captures' takes do); below, linear, or through the ``success`` knot
    level = torch.tensor(grade_levels([g.mean for g in graded], full_at, success), dtype=torch.float32)

    def loss(net, batch):
        out = progress_loss(net, batch) + rank_weight * pairwise(net)
        return out + point_weight * pairwise.pointwise(net, level) if point_weight else out

    model.net.train()
    return fit(model.net, seqs, [], loss, fine_tune_budget(lr, epochs), seed, None,
               desc=f"grades-{model.action}", progress_bar=progress_bar)
