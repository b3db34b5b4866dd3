"""Action classifier: which of the five actions (or "none of these") a trajectory shows.

The same feature encoding as the progress model, one LSTM layer over the whole sequence and a
linear layer on its output at every frame, together with the running maximum of those outputs
so far (``pool: max``: the decision at the end also sees what happened along the way, e.g. the
closest approach or the bearing swept) -> 6 logits (``CLASSES`` = ACTIONS + ("none",)), trained
with label smoothing 0.1 (softer targets; the LSTM memorises ~80 demonstrations otherwise). "none" is
learned from idle stretches (before and after a demonstration's span, and its first 10%), so an
untouched or barely started trajectory is not forced into an action.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping

import numpy as np
import torch
from torch import nn

from lfo.core.actions import ACTIONS
from lfo.core.constants import DEFAULT_SPEED, FPS
from lfo.core.demonstration import Demonstration
from lfo.models import persistence
from lfo.models.config import AugmentationConfig, ClassifierConfig, TrainingConfig
from lfo.models.datasets import (
    CLASSES,
    VAL_FRACTION,
    classifier_sequences,
    demo_poses,
    mean_speed,
    rigid_copies,
    split_by_demo,
)
from lfo.models.encoding import FeatureEncoder
from lfo.models.progress import MEMBER_SEED_STEP, featurize, fit_and_featurize
from lfo.models.training import Batch, fit
from lfo.utils.config import section
from lfo.utils.errors import InputError

FORMAT = "lfo.classifier/1"
#: What a model.json's ``hyper`` lacking a key means (written before the key existed: one net,
#: no pooling, no smoothing, no rule gate). The settings to train with are :class:`lfo.models.config.ClassifierConfig`.
FILE_DEFAULTS = {"hidden": 32, "layers": 1, "pool": "none", "ensemble": 1, "label_smoothing": 0.0,
                 "rule_gate": False}


class ClassifierNet(nn.Module):
    """LSTM over frames -> per-frame logits (B, T, 6); a trajectory's class is its last frame's.

    ``pool="max"``: the head also sees the running (causal) maximum of the LSTM outputs over
    the frames so far, so the decision at the end can use what happened along the way (the
    closest approach, the bearing swept) and not only the last state.
    """

    def __init__(self, n_in: int, hidden: int = 64, layers: int = 1, n_classes: int = len(CLASSES), pool: str = "none"):
        super().__init__()
        if pool not in ("none", "max"):
            raise InputError(f"classifier pool {pool!r} unknown; expected 'none' or 'max'")
        self.pool = pool
        self.lstm = nn.LSTM(n_in, hidden, num_layers=layers, batch_first=True)
        self.head = nn.Linear(hidden * (2 if pool == "max" else 1), n_classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y, _ = self.lstm(x)
        if self.pool == "max":
            y = torch.cat([y, torch.cummax(y, dim=1).values], -1)
        return self.head(y)


class ClassifierEnsemble(nn.Module):
    """``k`` independently seeded :class:`ClassifierNet` members; per-frame log of the mean
    probability (so softmax of the output = the members' average distribution)."""

    def __init__(self, members: list[ClassifierNet]):
        super().__init__()
        self.members = nn.ModuleList(members)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        probs = torch.stack([torch.softmax(m(x), -1) for m in self.members]).mean(0)
        return torch.log(probs.clamp(min=1e-12))


def build_net(n_in: int, hyper: dict) -> nn.Module:
    """The network a classifier's hyper-parameters describe (one net, or an ensemble)."""
    def one() -> ClassifierNet:
        return ClassifierNet(n_in, int(hyper["hidden"]), int(hyper["layers"]), pool=str(hyper.get("pool", "none")))

    k = int(hyper.get("ensemble", 1))
    return one() if k <= 1 else ClassifierEnsemble([one() for _ in range(k)])


def make_classifier_loss(label_smoothing: float = 0.0):
    """Per-frame cross-entropy against :func:`frame_labels`, per-sequence mean, with optional
    label smoothing (softer targets, less over-confident memorising). Dense supervision
    generalises far better than one label per sequence, which the LSTM memorises."""
    def loss(net: nn.Module, b: Batch) -> torch.Tensor:
        logits = net(b.x)
        cls, w = b.frame_class, b.frame_weight * b.mask
        ce = nn.functional.cross_entropy(logits.reshape(-1, logits.shape[-1]), cls.reshape(-1), reduction="none",
                                         label_smoothing=float(label_smoothing))
        ce = (ce.reshape(cls.shape) * w).sum(1) / w.sum(1).clamp(min=1)
        return ce.mean()

    return loss


class ActionClassifier:
    """A trained classifier; ``predict_proba(demos) -> (N, 6)`` over ``CLASSES``: the network's own
    probabilities. Where ``hyper["rule_gate"]`` is set, readers take them through
    :func:`lfo.evaluate.rule_gate.posterior` (the rules live above the models)."""

    def __init__(self, net: nn.Module, encoder: FeatureEncoder, version: str = "v1", speed: float = DEFAULT_SPEED,
                 hyper: dict | None = None, info: dict | None = None):
        self.net = net.eval()
        self.encoder = encoder
        self.version = version
        self.speed = float(speed)
        self.hyper = {**FILE_DEFAULTS, **(hyper or {})}
        self.info = dict(info or {})
        self.classes = CLASSES

    @property
    def block_size(self) -> float:
        return self.encoder.block_size

    def predict_proba(self, demos: list[Demonstration]) -> np.ndarray:
        """Class probabilities (N, 6) over ACTIONS + ("none",)."""
        out = np.zeros((len(demos), len(CLASSES)))
        with torch.inference_mode():
            for i, d in enumerate(demos):
                poses = demo_poses(d, self.speed, f"trajectory {i}")
                x = torch.from_numpy(self.encoder.encode(poses[None], d.moving))
                out[i] = torch.softmax(self.net(x)[0, -1], -1).numpy()
        return out

    def predict(self, demos: list[Demonstration]) -> list[str]:
        """The most probable class name per demonstration, by the network alone (ungated)."""
        return [CLASSES[k] for k in self.predict_proba(demos).argmax(1)]

    def to_config(self) -> dict:
        return {"format": FORMAT, "version": self.version, "classes": list(CLASSES),
                "feature_set": self.encoder.feature_set, "features": self.encoder.to_json(),
                "hyper": self.hyper, "speed": self.speed, "fps": FPS, "block_size": self.block_size, "info": self.info}

    def save(self, folder: str | os.PathLike) -> Path:
        return persistence.save_model(folder, self.net.state_dict(), self.to_config())

    @classmethod
    def load(cls, folder: str | os.PathLike) -> "ActionClassifier":
        state, cfg = persistence.load_model(folder, FORMAT)
        if list(cfg.get("classes", [])) != list(CLASSES):
            raise InputError(f"classes {cfg.get('classes')} differ from this lfo's {list(CLASSES)}", folder)
        try:
            enc = FeatureEncoder.from_json(cfg["features"], where=str(folder))
        except KeyError as exc:
            raise InputError(f"model.json lacks {exc}", folder) from None
        hyper = {**FILE_DEFAULTS, **cfg.get("hyper", {})}
        net = build_net(enc.dim, hyper)
        persistence.load_state_checked(net, state, folder)
        return cls(net, enc, cfg.get("version", "v1"), cfg.get("speed", DEFAULT_SPEED), hyper, cfg.get("info"))


def confusion_matrix(true: list[int] | np.ndarray, pred: list[int] | np.ndarray, n: int = len(CLASSES)) -> np.ndarray:
    """Counts (n, n): rows true class, columns predicted class."""
    m = np.zeros((n, n), dtype=int)
    for t, p in zip(true, pred):
        m[int(t), int(p)] += 1
    return m


def train_classifier(demos: list[Demonstration], feature_set: str = "both",
                     hyper: ClassifierConfig | Mapping | None = None, train_cfg: TrainingConfig | Mapping | None = None,
                     data_cfg: AugmentationConfig | Mapping | None = None, seed: int = 0,
                     val_fraction: float = VAL_FRACTION, log_dir: str | None = None, params: dict | None = None,
                     progress_bar: bool = True) -> tuple[ActionClassifier, dict]:
    """Train the 6-way classifier on ``demos`` (those with a known action); return (model, history).

    ``hyper``, ``train_cfg``, ``data_cfg``: the classifier, training and augmentation settings
    (:mod:`lfo.models.config`; a mapping overrides the defaults).
    """
    known = [d for d in demos if d.action in ACTIONS]
    if len({d.action for d in known}) < 2:
        raise InputError(f"the classifier needs demonstrations of at least two actions, got {sorted({d.action for d in known})}")
    clf = section(ClassifierConfig, hyper, "classifier")
    data_cfg = section(AugmentationConfig, data_cfg, "augmentation")
    hyper = {"hidden": int(clf.hidden), "layers": int(clf.layers), "pool": str(clf.pool), "ensemble": int(clf.ensemble),
             "label_smoothing": float(clf.label_smoothing), "rule_gate": bool(clf.rule_gate)}
    enc = FeatureEncoder(feature_set, params)
    loss = make_classifier_loss(hyper["label_smoothing"])
    members, hist = [], {}
    for k in range(max(1, hyper["ensemble"])):
        # Members trained apart, as the progress ensembles: own seed, validation split and sampled sequences.
        member_seed = seed + MEMBER_SEED_STEP * k
        rng = np.random.default_rng(member_seed)
        tr_idx, va_idx = split_by_demo(known, val_fraction, member_seed + 2)
        train = classifier_sequences([known[i] for i in tr_idx], rng, data_cfg)
        train += rigid_copies(train, int(data_cfg.rigid), rng)
        val = classifier_sequences([known[i] for i in va_idx], rng, data_cfg)
        if k == 0:  # one normalisation for every member: the first member's training sequences
            fit_and_featurize(enc, train, val)
            n_train, n_val = len(tr_idx), len(va_idx)
        else:
            featurize(train, enc)
            featurize(val, enc)
        torch.manual_seed(member_seed)
        member = build_net(enc.dim, {**hyper, "ensemble": 1})
        hk = fit(member, train, val, loss, train_cfg, member_seed, log_dir if k == 0 else None,
                 desc="classifier" if k == 0 else f"classifier-{k}", progress_bar=progress_bar)
        members.append(member)
        if not hist:
            hist = hk
        else:
            hist["epochs"] += hk["epochs"]
    net = members[0] if len(members) == 1 else ClassifierEnsemble(members)
    speeds = [s for s in (mean_speed(d) for d in known) if s > 0]
    info = {"seed": seed, "train_demos": n_train, "val_demos": n_val, "epochs": hist["epochs"]}
    return ActionClassifier(net, enc, "v1", float(np.median(speeds)) if speeds else DEFAULT_SPEED, hyper, info), hist
