"""Training loop shared by the progress model and the classifier.

One seeded loop: epochs of a fixed number of length-bucketed mini-batches of padded sequences, Adam, gradient clipping,
validation after every epoch, early stopping when the monitored loss has not improved by a
relative ``min_delta`` for ``patience`` epochs (the plateau; the first ``lr_drops`` plateaus
only lower the learning rate), a wall-clock cap, the best
weights (of the monitored loss) restored at the end, tqdm progress, and TensorBoard scalars (``torch.utils.tensorboard``).
"""

from __future__ import annotations

import copy
import dataclasses
import time
from dataclasses import dataclass
from typing import Callable, Mapping
from typing import Sequence as Seq

import numpy as np
import torch
from tqdm import tqdm

from lfo.models.config import TrainingConfig
from lfo.models.datasets import NONE, Sequence, frame_labels
from lfo.utils.config import section


@dataclass
class Batch:
    """Padded sequences: x (B, T, D); target, mask, frame_class, frame_weight (classifier) and
    progress_weight (B, T); weight, label, length (B,)."""

    x: torch.Tensor
    target: torch.Tensor
    mask: torch.Tensor
    weight: torch.Tensor
    label: torch.Tensor
    length: torch.Tensor
    frame_class: torch.Tensor
    frame_weight: torch.Tensor
    progress_weight: torch.Tensor


def make_batch(items: Seq[Sequence]) -> Batch:
    """Pad ``items`` (with ``features`` set) to the longest one."""
    t_max = max(len(s.features) for s in items)
    d = items[0].features.shape[1]
    x = np.zeros((len(items), t_max, d), np.float32)
    target = np.zeros((len(items), t_max), np.float32)
    mask = np.zeros((len(items), t_max), np.float32)
    fcls = np.full((len(items), t_max), NONE, np.int64)
    fw = np.zeros((len(items), t_max), np.float32)
    pw = np.zeros((len(items), t_max), np.float32)
    for i, s in enumerate(items):
        n = len(s.features)
        x[i, :n] = s.features
        target[i, :n] = s.target
        mask[i, :n] = 1.0
        fcls[i, :n], fw[i, :n] = frame_labels(s.target, s.label)
        pw[i, :n] = 1.0 if s.frame_weight is None else s.frame_weight
    return Batch(
        torch.from_numpy(x), torch.from_numpy(target), torch.from_numpy(mask),
        torch.tensor([s.weight for s in items], dtype=torch.float32),
        torch.tensor([s.label for s in items], dtype=torch.long),
        torch.tensor([len(s.features) for s in items], dtype=torch.long),
        torch.from_numpy(fcls), torch.from_numpy(fw), torch.from_numpy(pw),
    )


def batch_groups(items: Seq[Sequence], batch_size: int, rng: np.random.Generator | None) -> list[list[int]]:
    """Indices of mini-batches of similar lengths (less padding); shuffled when ``rng`` is given."""
    order = np.arange(len(items)) if rng is None else rng.permutation(len(items))
    chunk = batch_size * 8
    out = []
    for c in range(0, len(order), chunk):
        part = sorted(order[c : c + chunk], key=lambda i: len(items[i].features))
        groups = [part[k : k + batch_size] for k in range(0, len(part), batch_size)]
        if rng is not None:
            rng.shuffle(groups)
        out.extend(groups)
    return out


def batches(items: Seq[Sequence], batch_size: int, rng: np.random.Generator | None) -> list[Batch]:
    """The padded mini-batches of :func:`batch_groups`."""
    return [make_batch([items[i] for i in g]) for g in batch_groups(items, batch_size, rng)]


def fit(
    net: torch.nn.Module,
    train: Seq[Sequence],
    val: Seq[Sequence],
    loss_fn: Callable[[torch.nn.Module, Batch], torch.Tensor],
    cfg: TrainingConfig | Mapping | None = None,
    seed: int = 0,
    log_dir: str | None = None,
    desc: str = "train",
    progress_bar: bool = True,
) -> dict:
    """Train ``net`` in place to its validation plateau; return the history (plain data).

    Args:
        net: the module; its best-validation weights are loaded back at the end.
        train, val: sequences with ``features``; ``val`` may be empty (then the training loss
            decides the plateau).
        loss_fn: ``(net, batch) -> scalar loss``.
        cfg: :class:`~lfo.models.config.TrainingConfig` (a mapping overrides its defaults): lr,
            weight_decay, batch_size, max_epochs, patience, min_delta (relative), lr_drops/lr_factor
            (at a plateau, multiply the learning rate by lr_factor and go on, up to lr_drops
            times, before stopping), monitor ("train" or "val": which loss defines the plateau),
            max_seconds, grad_clip, batches_per_epoch (an epoch is this many mini-batches of
            freshly shuffled data -- a fixed amount of work whatever the data set's size, so the
            plateau means the same thing for small and large sets).
        seed: seeds torch and the batch order.
        log_dir: TensorBoard folder, or None for no logs.
    """
    c = dataclasses.asdict(section(TrainingConfig, cfg, "training"))
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    opt = torch.optim.Adam(net.parameters(), lr=float(c["lr"]), weight_decay=float(c["weight_decay"]))
    writer = None
    if log_dir:
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(log_dir=str(log_dir))
    val_batches = batches(val, int(c["batch_size"]) * 2, None) if val else []
    hist = {"train_loss": [], "val_loss": [], "epochs": 0, "best_epoch": 0, "seconds": 0.0, "stopped": "max_epochs"}
    best, best_state, bad, drops = float("inf"), copy.deepcopy(net.state_dict()), 0, 0
    hist["lr_drops"] = []
    t0 = time.perf_counter()
    bar = tqdm(range(int(c["max_epochs"])), desc=desc, disable=not progress_bar, leave=False)
    for epoch in bar:
        net.train()
        total, count = 0.0, 0
        groups = []  # indices first: only the batches this epoch uses get padded
        while len(groups) < int(c["batches_per_epoch"]):
            groups += batch_groups(train, int(c["batch_size"]), rng)
        for b in (make_batch([train[i] for i in g]) for g in groups[: int(c["batches_per_epoch"])]):
            opt.zero_grad()
            loss = loss_fn(net, b)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), float(c["grad_clip"]))
            opt.step()
            total += float(loss.detach()) * len(b.length)
            count += len(b.length)
        tr = total / max(count, 1)
        net.eval()
        if val_batches:
            with torch.no_grad():
                vl = sum(float(loss_fn(net, b)) * len(b.length) for b in val_batches) / sum(len(b.length) for b in val_batches)
        else:
            vl = tr
        hist["train_loss"].append(tr)
        hist["val_loss"].append(vl)
        hist["epochs"] = epoch + 1
        if writer:
            writer.add_scalar(f"{desc}/train_loss", tr, epoch)
            writer.add_scalar(f"{desc}/val_loss", vl, epoch)
        bar.set_postfix(train=f"{tr:.4f}", val=f"{vl:.4f}")
        watched = vl if c["monitor"] == "val" else tr
        if watched < best * (1 - float(c["min_delta"])):
            best, best_state, bad = watched, copy.deepcopy(net.state_dict()), 0
            hist["best_epoch"] = epoch + 1
        else:
            bad += 1
        if bad >= int(c["patience"]):
            if drops < int(c["lr_drops"]):  # a plateau: go on with a smaller step first
                drops, bad = drops + 1, 0
                for g in opt.param_groups:
                    g["lr"] *= float(c["lr_factor"])
                hist["lr_drops"].append(epoch + 1)
                continue
            hist["stopped"] = "plateau"
            break
        if time.perf_counter() - t0 > float(c["max_seconds"]):
            hist["stopped"] = "time"
            break
    bar.close()
    net.load_state_dict(best_state)
    net.eval()
    hist["seconds"] = time.perf_counter() - t0
    hist["best_loss"] = best
    hist["monitor"] = c["monitor"]
    if writer:
        writer.flush()
        writer.close()
    return hist
