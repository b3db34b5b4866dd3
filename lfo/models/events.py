"""Event slot model: a shared sequence encoder, one head per slot, and a joint decoder.

An event window (``Subject,Theme,Object,Verb,Prep``) is read by a temporal encoder (dilated
convolutions or a bidirectional GRU), and its whole session by a second one with an
"inside the window" channel; each slot has a linear head over the shared summary. Decoders:

- ``crf``: a fully connected pairwise CRF over the five slots whose support is *the set of label
  combinations seen in training*: ``score(y) = sum_s u_s(y_s) + sum_{s<t} W_st[y_s, y_t]``,
  normalised over that set only. Training maximises the exact joint likelihood (the set has a
  few dozen members, so the partition function is an exact sum), and MAP decoding is an exact
  argmax over the set, so a combination never seen in training is never output.
- ``crf_seq``: the same per-window joint scores, decoded jointly over the windows of a session by
  exact Viterbi (a linear-chain CRF in time whose transitions are the training frequencies of
  consecutive-window label changes; unseen changes are forbidden), since a session's labels change
  at most a couple of times (e.g. ``...,None`` then ``...,To``).
- ``independent``: each head trained with its own cross-entropy and decoded by its own argmax
  (the dissertation's "no CRF" baseline); it can output impossible combinations.

A model is an ensemble of ``hp.ensemble`` independently seeded networks trained side by side;
decoding uses their mean log-probabilities (joint or per slot). On the shared recordings three
members raised whole-event accuracy from 80 to 84 % (5 folds, two split seeds), mostly at the
label changes inside a session, where single networks disagree.

Saved as a folder: ``model.pt`` (state dict, ``torch.load(weights_only=True)``) and ``model.json``
(format ``lfo.events/2``: vocabularies, allowed combinations, feature set, normalisation,
hyper-parameters).
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from lfo.capture.ecat_learning import SLOTS, LearningSession
from lfo.features.events import feature_names, session_features
from lfo.models import persistence
from lfo.utils.errors import InputError

FORMAT = "lfo.events/2"  # 2: an ensemble of networks (state dict keys members.<i>.*)
DECODERS = ("crf", "crf_seq", "independent")
#: Normalised features are clipped to +-CLIP standard deviations.
CLIP = 5.0
#: Ensemble member j trains from seed + MEMBER_SEED_STEP * j.
MEMBER_SEED_STEP = 7919


@dataclass
class EventHParams:
    """Hyper-parameters of the slot model (``events.hparams.<key>=`` of ``python -m lfo.train pipeline=events``)."""

    hidden: int = 32  # GRU units per direction
    layers: int = 1
    dropout: float = 0.2
    encoder: str = "conv"  # conv (dilated temporal convolutions) | gru (bidirectional)
    context: int = 10  # frames of context either side of the window
    steps: int = 20  # the window (+ context) is resampled to this many time steps
    session_steps: int = 32  # the whole session is resampled to this many steps (0 = no session stream)
    epochs: int = 25
    batch: int = 64
    lr: float = 3e-3
    weight_decay: float = 1e-4
    aux_weight: float = 0.5  # per-slot cross-entropy added to the CRF's joint likelihood
    threads: int = 1
    pool_ends: bool = True  # also pool the first and last encoder step (order: where a stream starts and ends)
    ensemble: int = 3  # independently seeded networks whose log-probabilities are averaged

    @classmethod
    def from_dict(cls, d: dict | None) -> "EventHParams":
        d = dict(d or {})
        names = set(cls.__dataclass_fields__)
        unknown = set(d) - names
        if unknown:
            raise InputError(f"unknown event hyper-parameter(s) {sorted(unknown)}; expected some of {sorted(names)}")
        return cls(**d)


# ----------------------------------------------------------------------------- windows
@dataclass
class WindowSet:
    """Labelled windows as arrays: ``x`` (N, steps, D) float32, ``labels`` (N, 5) str, and where they are from."""

    x: np.ndarray
    labels: np.ndarray
    xs: np.ndarray | None = None  # (N, session_steps, D) the window's whole session, resampled
    pos: np.ndarray | None = None  # (N, 2) window start and end as fractions of the session
    mask: np.ndarray | None = None  # (N, session_steps) 1 where the session stream is inside the window
    session: list[str] = field(default_factory=list)  # LearningSession.key
    file: list[str] = field(default_factory=list)
    name: list[str] = field(default_factory=list)
    start: list[int] = field(default_factory=list)
    end: list[int] = field(default_factory=list)

    def subset(self, idx: np.ndarray) -> "WindowSet":
        pick = lambda v: [v[i] for i in idx]  # noqa: E731
        return WindowSet(self.x[idx], self.labels[idx], self.xs[idx], self.pos[idx], self.mask[idx],
                         pick(self.session), pick(self.file), pick(self.name), pick(self.start), pick(self.end))


def window_indices(start: int, end: int, length: int, context: int, steps: int) -> np.ndarray:
    """Frame indices (steps,) covering ``[start - context, end + context)`` resampled, clipped to the session."""
    lo, hi = start - context, end + context - 1
    return np.clip(np.round(np.linspace(lo, hi, steps)).astype(int), 0, length - 1)


def make_windows(sessions: list[LearningSession], feature_set: str = "both", context: int = 10, steps: int = 20,
                 features: dict[str, np.ndarray] | None = None, session_steps: int = 32) -> WindowSet:
    """Every labelled window of ``sessions`` as a :class:`WindowSet`.

    Args:
        sessions: read by :mod:`lfo.capture.ecat_learning`.
        feature_set: qual | quant | both.
        context: frames of context either side.
        steps: time steps per window after resampling.
        features: optional precomputed per-session features (key -> (T, D)) for ``feature_set``.
        session_steps: time steps of the whole-session stream (at least 1).
    """
    xs, xss, pos, masks, labels, ws = [], [], [], [], [], WindowSet(np.zeros(0), np.zeros(0))
    n_s = max(1, session_steps)
    for s in sessions:
        f = features[s.key] if features is not None else session_features(s, feature_set)
        at = np.round(np.linspace(0, len(f) - 1, n_s)).astype(int)
        whole = f[at]
        for ev in s.events:
            xs.append(f[window_indices(ev.start, ev.end, len(f), context, steps)])
            xss.append(whole)
            pos.append((ev.start / len(f), ev.end / len(f)))
            masks.append((at >= ev.start) & (at < ev.end))
            labels.append(ev.slots)
            ws.session.append(s.key), ws.file.append(s.file.name), ws.name.append(s.name)
            ws.start.append(ev.start), ws.end.append(ev.end)
    d = len(feature_names(feature_set))
    ws.x = np.stack(xs).astype(np.float32) if xs else np.zeros((0, steps, d), np.float32)
    ws.xs = np.stack(xss).astype(np.float32) if xss else np.zeros((0, n_s, d), np.float32)
    ws.pos = np.asarray(pos, np.float32).reshape(-1, 2)
    ws.mask = np.asarray(masks, np.float32).reshape(-1, n_s)
    ws.labels = np.array(labels, dtype=object).reshape(-1, len(SLOTS))
    return ws


# ----------------------------------------------------------------------------- network
class _Encoder(nn.Module):
    """(N, L, D) -> (N, 2H or 4H): a temporal encoder pooled by mean and max (and first/last step) over time."""

    def __init__(self, n_in: int, hp: EventHParams):
        super().__init__()
        h = hp.hidden
        self.kind, self.ends = hp.encoder, hp.pool_ends
        self.inp = nn.Sequential(nn.Linear(n_in, h), nn.ReLU())
        if hp.encoder == "gru":
            self.body = nn.GRU(h, h // 2, num_layers=hp.layers, batch_first=True, bidirectional=True,
                               dropout=hp.dropout if hp.layers > 1 else 0.0)
        elif hp.encoder == "conv":
            layers: list[nn.Module] = []
            for i in range(max(1, hp.layers) + 1):
                layers += [nn.Conv1d(h, h, 5, padding=2 * 2**i, dilation=2**i), nn.ReLU()]
            self.body = nn.Sequential(*layers)
        else:
            raise InputError(f"unknown encoder {hp.encoder!r}; expected conv or gru")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        z = self.inp(x)
        if self.kind == "gru":
            h, _ = self.body(z)
        else:
            h = self.body(z.transpose(1, 2)).transpose(1, 2)
        parts = [h.mean(1), h.max(1).values] + ([h[:, 0], h[:, -1]] if self.ends else [])
        return torch.cat(parts, dim=-1)


class SlotNet(nn.Module):
    """Window encoder (+ whole-session encoder + window position) -> one head per slot, plus pairwise potentials."""

    def __init__(self, n_in: int, n_classes: list[int], hp: EventHParams):
        super().__init__()
        self.window = _Encoder(n_in, hp)
        self.session = _Encoder(n_in + 1, hp) if hp.session_steps > 0 else None  # + the in-window channel
        n_z = (4 if hp.pool_ends else 2) * hp.hidden * (2 if self.session is not None else 1) + 2
        self.drop = nn.Dropout(hp.dropout)
        self.trunk = nn.Sequential(nn.Linear(n_z, 2 * hp.hidden), nn.ReLU())
        self.heads = nn.ModuleList(nn.Linear(2 * hp.hidden, c) for c in n_classes)
        self.pairs = [(s, t) for s in range(len(n_classes)) for t in range(s + 1, len(n_classes))]
        self.pairwise = nn.ParameterList(nn.Parameter(torch.zeros(n_classes[s], n_classes[t])) for s, t in self.pairs)

    def forward(self, x: torch.Tensor, xs: torch.Tensor, pos: torch.Tensor, mask: torch.Tensor) -> list[torch.Tensor]:
        """Window (N, L, D), session (N, S, D), position (N, 2), in-window mask (N, S) -> logits [(N, C_s)]."""
        parts = [self.window(x)]
        if self.session is not None:
            parts.append(self.session(torch.cat([xs, mask[..., None]], dim=-1)))
        z = self.trunk(self.drop(torch.cat(parts + [pos], dim=-1)))
        return [head(self.drop(z)) for head in self.heads]

    def joint_scores(self, logits: list[torch.Tensor], combos: torch.Tensor) -> torch.Tensor:
        """Scores (N, K) of the K allowed combinations ``combos`` (K, 5) of label indices."""
        score = sum(lg.log_softmax(-1)[:, combos[:, s]] for s, lg in enumerate(logits))
        for (s, t), w in zip(self.pairs, self.pairwise):
            score = score + w[combos[:, s], combos[:, t]][None, :]
        return score


class SlotEnsemble(nn.Module):
    """Independently seeded :class:`SlotNet` members; decoding averages their log-probabilities."""

    def __init__(self, members: list[SlotNet]):
        super().__init__()
        self.members = nn.ModuleList(members)

    def log_probs(self, inputs: tuple[torch.Tensor, ...], combos: torch.Tensor | None) -> list[np.ndarray] | np.ndarray:
        """Mean joint log-probabilities (N, K) over ``combos``, or with ``combos=None`` the mean per-slot ones.

        ``inputs``: the window stream, session stream, window position and in-window mask (:class:`SlotNet`).
        """
        outs = []
        for net in self.members:
            logits = net(*inputs)
            if combos is not None:
                outs.append(net.joint_scores(logits, combos).log_softmax(-1).numpy())
            else:
                outs.append([lg.log_softmax(-1).numpy() for lg in logits])
        if combos is not None:
            return np.mean(outs, axis=0)
        return [np.mean([o[s] for o in outs], axis=0) for s in range(len(outs[0]))]


# ----------------------------------------------------------------------------- sequence decoding
def _session_runs(windows: WindowSet) -> list[np.ndarray]:
    """Window indices per session, in time order."""
    by: dict[str, list[int]] = {}
    for i, key in enumerate(windows.session):
        by.setdefault(key, []).append(i)
    return [np.array(sorted(ix, key=lambda i: (windows.start[i], windows.end[i]))) for ix in by.values()]


def transition_counts(windows: WindowSet, combo_idx: np.ndarray, k: int) -> np.ndarray:
    """(K, K) counts of label combination a followed by b in consecutive windows of a session."""
    counts = np.zeros((k, k))
    for ix in _session_runs(windows):
        np.add.at(counts, (combo_idx[ix[:-1]], combo_idx[ix[1:]]), 1)
    return counts


def sequence_decode(windows: WindowSet, joint: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Exact Viterbi over each session's windows: a linear-chain CRF in time over the allowed combinations.

    Unary = the per-window joint log-probabilities (N, K); transition = log relative frequency of
    consecutive-window transitions in training, with every combination allowed to persist (a self
    transition always has count >= 1) and transitions never seen in training forbidden.
    """
    k = joint.shape[1]
    c = counts + np.eye(k)
    trans = np.where(c > 0, np.log(np.maximum(c, 1e-12) / c.sum(1, keepdims=True)), -np.inf)
    out = joint.argmax(-1)
    for ix in _session_runs(windows):
        score = joint[ix[0]].copy()
        back = np.zeros((len(ix), k), int)
        for t in range(1, len(ix)):
            cand = score[:, None] + trans  # from a to b
            back[t] = cand.argmax(0)
            score = cand.max(0) + joint[ix[t]]
        path = [int(score.argmax())]
        for t in range(len(ix) - 1, 0, -1):
            path.append(int(back[t, path[-1]]))
        out[ix] = path[::-1]
    return out


# ----------------------------------------------------------------------------- model
class EventModel:
    """Slot classifier over event windows (see the module docstring)."""

    def __init__(self, vocab: list[list[str]], combos: np.ndarray, feature_set: str, hp: EventHParams,
                 decoder: str = "crf", mean: np.ndarray | None = None, std: np.ndarray | None = None,
                 seed: int | None = None):
        if decoder not in DECODERS:
            raise InputError(f"unknown decoder {decoder!r}; expected one of {', '.join(DECODERS)}")
        self.vocab, self.feature_set, self.hp, self.decoder = vocab, feature_set, hp, decoder
        self.combos = np.asarray(combos, dtype=np.int64).reshape(-1, len(SLOTS))
        self.transitions = np.zeros((len(self.combos), len(self.combos)))  # counts between consecutive windows
        d = len(feature_names(feature_set))
        self.mean = np.zeros(d, np.float32) if mean is None else np.asarray(mean, np.float32)
        self.std = np.ones(d, np.float32) if std is None else np.asarray(std, np.float32)
        members = []
        for j in range(max(1, hp.ensemble)):  # member j's initial weights from seed + MEMBER_SEED_STEP * j
            if seed is not None:
                torch.manual_seed(seed + MEMBER_SEED_STEP * j)
            members.append(SlotNet(d, [len(v) for v in vocab], hp))
        self.net = SlotEnsemble(members)

    # -- labels <-> indices
    def encode(self, labels: np.ndarray) -> np.ndarray:
        """(N, 5) label strings -> (N, 5) indices; -1 where a label is not in the vocabulary."""
        out = np.full(labels.shape, -1, np.int64)
        for s, voc in enumerate(self.vocab):
            lut = {v: i for i, v in enumerate(voc)}
            out[:, s] = [lut.get(v, -1) for v in labels[:, s]]
        return out

    def decode_labels(self, idx: np.ndarray) -> np.ndarray:
        return np.array([[self.vocab[s][i] for s, i in enumerate(row)] for row in idx], dtype=object).reshape(-1, 5)

    @property
    def allowed(self) -> set[tuple[str, ...]]:
        """The label combinations the joint decoder may output (those seen in training)."""
        return {tuple(r) for r in self.decode_labels(self.combos)}

    # -- training
    @classmethod
    def fit(cls, windows: WindowSet, feature_set: str, hp: EventHParams, decoder: str = "crf", seed: int = 0,
            progress: bool = False, callback=None) -> "EventModel":
        """Train on labelled windows; the allowed combinations are exactly the training label set.

        Args:
            windows: the training windows.
            feature_set: qual | quant | both (must match the windows' columns).
            hp: hyper-parameters.
            decoder: crf (joint likelihood over the seen combinations) | independent (per-slot).
            seed: torch and shuffling seed.
            progress: show a tqdm bar over epochs.
            callback: optional ``callback(epoch, model)`` after every epoch (benchmarks, curves).
        """
        if len(windows.x) == 0:
            raise InputError("no labelled windows to train on")
        torch.set_num_threads(max(1, hp.threads))
        vocab = [sorted(set(windows.labels[:, s])) for s in range(len(SLOTS))]
        flat = windows.x.reshape(-1, windows.x.shape[-1])
        # a floor on the spread and a clip keep a rare (or, in training, absent) one-hot from exploding
        model = cls(vocab, np.zeros((0, 5)), feature_set, hp, decoder, flat.mean(0), np.maximum(flat.std(0), 0.1),
                    seed=seed)
        y = model.encode(windows.labels)
        combos, combo_idx = np.unique(y, axis=0, return_inverse=True)
        model.combos = combos.astype(np.int64)
        model.transitions = transition_counts(windows, combo_idx.reshape(-1), len(combos))
        data = model._tensors(windows)
        yt, ct = torch.from_numpy(y), torch.from_numpy(combo_idx.reshape(-1).astype(np.int64))
        comb = torch.from_numpy(model.combos)
        n = len(yt)
        # members train side by side (one epoch each in turn), each with its own seed, shuffling and optimiser
        members = []
        for j, net in enumerate(model.net.members):
            opt = torch.optim.AdamW(net.parameters(), lr=hp.lr, weight_decay=hp.weight_decay)
            sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=hp.lr, total_steps=hp.epochs * (-(-n // hp.batch)))
            members.append((net, opt, sched, np.random.default_rng(seed + MEMBER_SEED_STEP * j)))
        ce = nn.CrossEntropyLoss()
        model.net.train()
        it = range(hp.epochs)
        if progress:
            from tqdm import tqdm

            it = tqdm(it, desc=f"events {feature_set}/{decoder} x{len(members)}", leave=False)
        model.history = []
        for _ in it:
            total = 0.0
            for net, opt, sched, rng in members:
                perm = rng.permutation(n)
                for i in range(0, n, hp.batch):
                    b = torch.from_numpy(perm[i:i + hp.batch])
                    logits = net(*(t[b] for t in data))
                    slot_loss = sum(ce(lg, yt[b, s]) for s, lg in enumerate(logits))
                    if decoder != "independent":
                        loss = ce(net.joint_scores(logits, comb), ct[b]) + hp.aux_weight * slot_loss
                    else:
                        loss = slot_loss
                    opt.zero_grad()
                    loss.backward()
                    opt.step()
                    sched.step()
                    total += float(loss.detach()) * len(b)
            model.history.append(total / (n * len(members)))
            if callback is not None:
                model.net.eval()
                callback(len(model.history), model)
                model.net.train()
        model.net.eval()
        return model

    def _normalise(self, x: np.ndarray) -> np.ndarray:
        return np.clip((x - self.mean) / self.std, -CLIP, CLIP).astype(np.float32)

    def _tensors(self, windows: WindowSet) -> tuple[torch.Tensor, ...]:
        """The network's inputs: normalised window and session streams, window position, in-window mask."""
        return (torch.from_numpy(self._normalise(windows.x)), torch.from_numpy(self._normalise(windows.xs)),
                torch.from_numpy(windows.pos), torch.from_numpy(windows.mask))

    # -- inference
    @torch.no_grad()
    def predict_indices(self, windows: WindowSet, decoder: str | None = None) -> np.ndarray:
        """Windows -> (N, 5) label indices with this model's (or the given) decoder."""
        decoder = decoder or self.decoder
        if decoder not in DECODERS:
            raise InputError(f"unknown decoder {decoder!r}; expected one of {', '.join(DECODERS)}")
        self.net.eval()
        if decoder != "independent":
            joint = self.net.log_probs(self._tensors(windows), torch.from_numpy(self.combos))
            if decoder == "crf_seq":
                return self.combos[sequence_decode(windows, joint, self.transitions)]
            return self.combos[joint.argmax(-1)]
        return np.stack([lp.argmax(-1) for lp in self.net.log_probs(self._tensors(windows), None)], axis=1)

    def predict(self, windows: WindowSet, decoder: str | None = None) -> np.ndarray:
        """Windows -> (N, 5) labels in the data's vocabulary."""
        if len(windows.x) == 0:
            return np.zeros((0, 5), dtype=object)
        return self.decode_labels(self.predict_indices(windows, decoder))

    # -- persistence
    def save(self, folder: str | os.PathLike) -> Path:
        """Write ``model.pt`` and ``model.json`` into ``folder`` (atomically each)."""
        return persistence.save_model(folder, self.net.state_dict(), {
            "format": FORMAT, "slots": list(SLOTS), "vocab": self.vocab, "combos": self.combos.tolist(),
            "feature_set": self.feature_set, "feature_names": feature_names(self.feature_set),
            "mean": self.mean.tolist(), "std": self.std.tolist(), "decoder": self.decoder, "hparams": asdict(self.hp),
            "transitions": self.transitions.tolist(),
        })

    @classmethod
    def load(cls, folder: str | os.PathLike) -> "EventModel":
        """Load a model folder written by :meth:`save`."""
        folder = Path(folder)
        meta_path = folder / persistence.CONFIG
        if not meta_path.exists() or not (folder / persistence.WEIGHTS).exists():
            raise InputError("no event model here (model.json + model.pt); train one with "
                             "`python -m lfo.train pipeline=events`", folder)
        state, meta = persistence.load_model(folder, FORMAT)
        if meta["feature_names"] != feature_names(meta["feature_set"]):
            raise InputError("the model's feature names differ from this version's features; retrain it", meta_path)
        model = cls(meta["vocab"], np.asarray(meta["combos"]), meta["feature_set"],
                    EventHParams.from_dict(meta["hparams"]), meta["decoder"], np.asarray(meta["mean"]),
                    np.asarray(meta["std"]))
        model.transitions = np.asarray(meta.get("transitions", np.zeros((len(model.combos),) * 2)), float)
        persistence.load_state_checked(model.net, state, folder / persistence.WEIGHTS)
        model.net.eval()
        return model
