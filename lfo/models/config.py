"""The settings of the progress models and the classifier: one dataclass per section, one source of defaults.

``python -m lfo.train`` composes them with Hydra (``model.network.hidden=32``,
``model.augmentation.rigid=0``; the schema refuses unknown keys and wrong types), and the
training functions take them directly. A function given a plain mapping instead reads it as
overrides of these defaults (:func:`lfo.utils.config.section`), so a test can say ``{"hidden": 16}`` and nothing
more. The measured reasons for the values are in ``docs/models.md``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional

from lfo.utils.config import section
from lfo.utils.errors import InputError


@dataclass
class NetworkConfig:
    """The progress LSTM."""

    hidden: int = 64  # LSTM units; small keeps the agents' batched scoring fast
    layers: int = 1  # stacked LSTM layers
    #: networks per action, trained apart (own negatives, validation split, seed), progress averaged: a count,
    #: or {action: count} (every action listed, so one is set without ``+``; ``default`` for the unlisted).
    #: An action read through views (``model.features`` a+b, lfo.models.views) takes a list, one count per
    #: view (a single count applies to each). Away: 2 on ``qual_reld``, 1 on ``qual``: 3 LSTMs to score, as
    #: before, and a higher final >= 0.8 than 3 + 3 (docs/models-results.md, "Two views built")
    ensemble: Any = field(default_factory=lambda: {"closer": 3, "away": [2, 1], "next_to": 3, "past": 3, "around": 3})
    #: these actions' LSTMs also get the bearing swept round the static block (|sum of sector
    #: changes| / 8; qual/both); a list of actions, or true/false for every action
    sweep: Any = field(default_factory=lambda: ["around", "past"])


@dataclass
class TrainingConfig:
    """The optimiser and when training stops (:func:`lfo.models.training.fit`)."""

    lr: float = 0.003  # Adam learning rate
    weight_decay: float = 1.0e-05  # Adam L2 penalty
    batch_size: int = 32  # sequences per mini-batch (length-bucketed)
    max_epochs: int = 60  # upper bound on epochs; the plateau usually ends training sooner
    patience: int = 5  # epochs without improvement of the monitored loss that count as a plateau
    min_delta: float = 0.01  # smallest relative loss drop that counts as an improvement
    lr_drops: int = 1  # plateaus that first multiply the learning rate by lr_factor (then stop)
    lr_factor: float = 0.3  # learning-rate factor at such a plateau
    #: the loss that defines the plateau: train (a validation loss over ~15 demonstrations per
    #: action is too noisy to stop on; it is still computed and logged) | val
    monitor: str = "train"
    batches_per_epoch: int = 20  # an epoch = this many mini-batches of shuffled data (fixed work per epoch)
    max_seconds: float = 110.0  # wall-clock cap per network (each ensemble member)
    grad_clip: float = 1.0  # gradient norm clip


@dataclass
class AugmentationConfig:
    """Which sequences the models are trained on, beyond the demonstrations themselves
    (:func:`lfo.models.datasets.progress_sequences`, :func:`~lfo.models.datasets.classifier_sequences`)."""

    rigid: int = 3  # copies with the whole scene rotated/mirrored/shifted (actions are relations)
    scale: int = 2  # copies with the mover's path scaled about the static block (next to: about its end)
    scale_range: list = field(default_factory=lambda: [0.5, 1.5])  # scale factors drawn from this range
    #: actions that get the scaled copies (away, next to: no gain measured; past, around: people
    #: passed and circled 1-3.5 block sizes off B)
    scale_actions: list = field(default_factory=lambda: ["closer"])
    #: copies per take of these actions with the mover's path scaled about its own start, kept
    #: where the action's rule still grades them 1 (lfo.evaluate.reach): other end distances.
    #: 2 (with clean_negatives) raised closer cross-session final >= 0.8 from 0.70 to 0.88, past
    #: synthetic-style 0.77 -> 0.90 and the classifier's cross-session accuracy 0.90 -> 0.92
    #: (docs/models-results.md, 2026-12-19)
    reach: int = 2
    reach_range: list = field(default_factory=lambda: [0.4, 1.3])  # the scale factors drawn
    reach_actions: list = field(default_factory=lambda: ["closer", "away", "past"])
    warps: list = field(default_factory=lambda: [0.6, 1.6])  # time-warp factors of own-action copies
    sparse: int = 1  # agent-style sparse-step copies per own-action demonstration
    stopped: int = 2  # "stopped half-way" copies per own-action demonstration (target held at the cut)
    stopped_max: float = 0.6  # latest cut, as a fraction of the span (later cuts look complete)
    #: every sequence but the stopped copies also rests 0..rest_extra more frames at its end, as
    #: those do (else a long rest means "unfinished")
    rest_extra: int = 60
    #: the models that get rest_extra; around: the same held-out figures, worse agents with it
    rest_actions: list = field(default_factory=lambda: ["closer", "away", "next_to", "past"])
    reversed: Any = "auto"  # time-reversed copies: auto = negatives, positives for past/around; true/false
    wrong_direction: bool = True  # mover's displacement mirrored (moves the opposite way) as negatives
    #: these actions' demos from the closest approach on, and turned back there, as negatives
    departures: list = field(default_factory=lambda: ["past"])
    other: bool = True  # the other actions' demonstrations as negatives (target 0)
    other_weight: float = 1.0  # loss weight of those negatives
    other_floor: float = 0.1  # their per-frame weight before their own span (rises to 1 at its end)
    other_reversed: bool = False  # also those negatives played backwards
    #: loss weight of the completed frames of own-action sequences (where final progress is read):
    #: 2 raised held-out "final >= 0.8" (split seeds 0-2, qual) from 0.77 to 0.80 and AUC vs others
    #: from 0.947 to 0.953; 3 made one closer model collapse (rho 0.20)
    end_weight: float = 2.0
    #: loss weight of own-action frames where the mover was not seen but filled (captured takes;
    #: lfo.core.frame_runs; 0 masks them), in the models of filled_actions. Next to (its takes
    #: end in contact, the cube behind the hand): final >= 0.8 on the scripted styles 0.58 -> 0.92,
    #: in-performer 0.60 -> 1.00 (split seed 0); past and away fell with it (0.90 -> 0.79, 0.75 -> 0.54)
    filled_weight: float = 0.3
    filled_actions: list = field(default_factory=lambda: ["next_to"])  # the models filled_weight applies to
    none: bool = True  # classifier: idle starts of demonstrations as the "none" class


@dataclass
class ClassifierConfig:
    """The action classifier.

    ``pool: max`` and ``label_smoothing: 0.1`` raised held-out accuracy on the real captures from
    0.908 to 0.931 (split seeds 0-2, qual); members that differed only in initial weights did not
    help, members trained apart (own seed, validation split and sampled sequences) do: 3 members,
    0.908 -> 0.954.
    """

    hidden: int = 32  # LSTM units (more overfits the ~80 training demonstrations)
    layers: int = 1  # stacked LSTM layers
    pool: str = "max"  # the head also sees the running max of the LSTM outputs (causal): none | max
    label_smoothing: float = 0.1  # cross-entropy label smoothing
    ensemble: int = 3  # networks trained apart (own seed, validation split, sequences), probabilities averaged
    #: name no action its rule grades 0 (lfo.evaluate.rule_gate; recorded in model.json, applied where the
    #: classifier is read): the 15-class recordings 0.71 -> 0.74, the scripted styles 0.90 -> 0.96 (docs/models.md)
    rule_gate: bool = True


@dataclass
class ModelConfig:
    """Everything ``stage=models`` trains with (``tasks/model/lstm.yaml`` selects these defaults)."""

    network: NetworkConfig = field(default_factory=NetworkConfig)
    training: TrainingConfig = field(default_factory=TrainingConfig)
    augmentation: AugmentationConfig = field(default_factory=AugmentationConfig)
    classifier: ClassifierConfig = field(default_factory=ClassifierConfig)
    #: an action's training demos that its own rule grades below this are not its positives (held-out: never;
    #: null: every demo is): every action is listed, so ``model.clean_positives.away=1.0`` needs no ``+``
    clean_positives: Dict[str, Optional[float]] = field(default_factory=lambda: {
        "closer": None, "away": None, "next_to": None, "past": None, "around": 0.5})
    #: these actions' models do not take as negatives the other actions' training demos that the
    #: action's own rule grades 1 (next to ends closer too; lfo.evaluate.positives.clean_negatives):
    #: closer's final >= 0.8 on the 15-class "to" takes 0.19 -> 0.89; next to's on the scripted
    #: styles 0.60 -> 0.79 once the closer reach copies ending beside B stopped being its negatives
    clean_negatives: list = field(default_factory=lambda: ["closer", "next_to"])
    #: each action's progress model on its own feature set (null: the run's, ``features=``), chosen on the
    #: generalisation protocol over split seeds 0-3 (docs/models-results.md): closer keeps the table's
    #: compass without the start-relative distance (``qual``: cross-session 0.89, with ``reld`` 0.74);
    #: away without the yaw (``qual_reld``: the recordings 0.79 -> 0.82, the styles 0.76 -> 0.80); past
    #: reads the scene turned to its start (``qual_start``: the recordings 0.68 -> 0.80); away also through
    #: ``qual``, the larger progress kept (a+b, lfo.models.views: each view misses other takes). Past through
    #: both gained as much on the protocol but ranked people's grades of past worse (rho 0.82 -> 0.60)
    features: Dict[str, Optional[str]] = field(default_factory=lambda: {
        "closer": "qual", "away": "qual_reld+qual", "next_to": None, "past": "qual_start", "around": None})
    test_fraction: float = 0.25  # held-out demonstrations per action (split by demonstration)
    val_fraction: float = 0.1  # of the rest, held back for the validation curve (logged, not trained on)
    all_actions: bool = False  # also train the other four progress models (full mean-final-progress matrix)
    plots: bool = True  # write <artifacts>/plots/*.png


#: The keys of the flat model config of earlier releases (``model.hidden=...``) -> their section.
FLAT_KEYS: dict[str, str] = {
    **{f.name: "network" for f in dataclasses.fields(NetworkConfig)},
    **{f.name: "training" for f in dataclasses.fields(TrainingConfig)},
    **{f.name: "augmentation" for f in dataclasses.fields(AugmentationConfig)},
    **{f"classifier_{f.name}": "classifier" for f in dataclasses.fields(ClassifierConfig)},
}


_SECTIONS = {"network": NetworkConfig, "training": TrainingConfig, "augmentation": AugmentationConfig,
             "classifier": ClassifierConfig}


def model_config(value: ModelConfig | Mapping | None) -> ModelConfig:
    """``value`` as a :class:`ModelConfig`: itself, or a nested mapping of overrides
    (``{"network": {"hidden": 16}, "plots": False}``) of its defaults."""
    if isinstance(value, ModelConfig):
        return value
    if not isinstance(value, (Mapping, type(None))):
        raise InputError(f"model: expected a mapping of settings, got {value!r:.60}")
    raw = dict(value or {})
    names = {f.name for f in dataclasses.fields(ModelConfig)}
    unknown = sorted(set(raw) - names)
    if unknown:
        raise InputError(f"model: unknown settings {unknown}; expected some of {sorted(names)}")
    for key, cls in _SECTIONS.items():
        raw[key] = section(cls, raw.get(key), f"model.{key}")
    return ModelConfig(**raw)
