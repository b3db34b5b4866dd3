"""The progress function f(S, i, action) in [0, 1]: a small causal LSTM over the feature sequence.

Design (why):

- One LSTM layer (hidden 64 by default) over the *whole prefix*, frame by frame at the capture
  rate, with a sigmoid output per frame. Causal, so the value at frame i depends only on frames
  0..i, and an agent can score a continuation from the LSTM state at the end of the prefix
  (:meth:`ProgressModel.begin` / :meth:`ProgressModel.extend`) instead of re-running the prefix.
- ``ensemble`` networks (3 in the config) trained apart, progress averaged
  (:class:`ProgressEnsemble`): one network trained on ~15 demonstrations is easy for a search
  agent to exploit, and which mistakes it has changes from seed to seed.
- Progress is **not** monotone-ised: undoing an action (sliding back) must lower the value,
  otherwise a reward of "progress gain" could never punish it. The final progress of a
  trajectory is the value at its last frame.
- Trained with negatives (:mod:`lfo.models.datasets`), so a trajectory that does not perform
  the action does not reach high progress.
- Performed trajectories (``steps`` only) are scored on :meth:`Demonstration.poses`
  interpolated at ``speed`` (the performers' median speed measured at training, stored in the
  model), the same frames a camera would have seen; dense captures are scored as they are.
- Features come from :mod:`lfo.features` through :class:`lfo.models.encoding.FeatureEncoder`
  with the block size saved in the model (the same for every scorer: dense, sparse, batched).
- ``extend`` scores the agents' large ``qual`` batches through :mod:`lfo.models.table_lstm`
  (distinct feature rows projected once, shared prefixes computed once); equal to ``nn.LSTM``
  to float rounding, 1.5x faster on the 1,000 x 20 benchmark.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import torch
from torch import nn

from lfo.core.actions import parse_action
from lfo.core.constants import DEFAULT_SPEED, FPS
from lfo.core.demonstration import Demonstration
from lfo.models import persistence, table_lstm
from lfo.models.config import AugmentationConfig, NetworkConfig, TrainingConfig
from lfo.models.datasets import (
    VAL_FRACTION,
    Sequence,
    check_poses,
    demo_poses,
    mean_speed,
    progress_sequences,
    rigid_copies,
    split_by_demo,
)
from lfo.models.encoding import FeatureEncoder
from lfo.models.members import mean_of, member_states
from lfo.models.training import Batch, fit
from lfo.models.views import ViewMax, ViewsEncoder, encoder_from_json, view_sets
from lfo.utils.config import section
from lfo.utils.errors import InputError

FORMAT = "lfo.progress/1"

#: What a model.json's ``hyper`` lacking a key means (the settings to train with are
#: :class:`lfo.models.config.NetworkConfig`): one net, no sweep input.
FILE_DEFAULTS = {"hidden": 64, "layers": 1, "sweep": False, "ensemble": 1}
#: Seed step between ensemble members (their negatives, validation split and initial weights).
MEMBER_SEED_STEP = 7919


class ProgressNet(nn.Module):
    """LSTM -> linear -> logit per frame, optionally fed the bearing swept so far.

    ``sweep`` = the input columns of the clockwise and counter-clockwise cardinal-direction
    changes (``d.cardir=cw``, ``d.cardir=ccw``): their running difference is the signed number of
    sectors the mover has gone round the static block, and ``|sum| / 8`` (turns, either sense) is
    an extra LSTM input. Why: an LSTM trained on ~15 "around" demonstrations counted sector
    changes rather than summing them with their sign, so two swings to one side and back (net
    sweep ~0) scored as a full "around". The running sum is carried in the recurrent state
    ``(h, c, sweep)``, so continuations still extend a prefix exactly.
    """

    def __init__(self, n_in: int, hidden: int = 64, layers: int = 1, sweep: tuple[int, int] | None = None):
        super().__init__()
        self.sweep = tuple(sweep) if sweep is not None else None
        self.lstm = nn.LSTM(n_in + (1 if self.sweep else 0), hidden, num_layers=layers, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x: torch.Tensor, hc=None, last_only: bool = False, lengths: torch.Tensor | None = None):
        """Logits (N, T) (or (N, 1) with ``last_only``) and the recurrent state after the last frame.

        ``lengths`` (N,): sequence ``i`` is only its first ``lengths[i]`` frames (the rest is
        padding): the state, and the ``last_only`` logit, are those after its own last frame
        (packed sequences).
        """
        inp, sweep = self.inputs(x, hc)
        h0 = None if hc is None else (hc[0], hc[1])
        if lengths is None:
            y, (h, c) = self.lstm(inp, h0)
        else:
            packed = nn.utils.rnn.pack_padded_sequence(inp, lengths, batch_first=True, enforce_sorted=False)
            y, (h, c) = self.lstm(packed, h0)
            y, _ = nn.utils.rnn.pad_packed_sequence(y, batch_first=True, total_length=x.shape[1])
        return self.finish(y, (h, c), sweep, lengths, last_only)

    def forward_rows(self, rows: torch.Tensor, index: np.ndarray, hc=None, last_only: bool = False):
        """:meth:`forward` of ``x = rows[index]`` (rows (U, D), index (N, T)), through the gate table
        of :mod:`lfo.models.table_lstm` where it applies."""
        return _forward_rows(self, [self], rows, index, hc, last_only)

    def rows_inputs(self, rows: torch.Tensor, index: np.ndarray, hc=None):
        """:meth:`inputs` for ``x = rows[index]``, as (distinct input rows, index, swept sum per frame or None)."""
        if self.sweep is None:
            return rows, index, None
        s, swept, which = self.swept_rows(rows, index, hc)
        pairs, index = np.unique(index * len(swept) + which, return_inverse=True)
        base, extra = np.divmod(pairs, len(swept))
        joined = torch.cat([rows[torch.from_numpy(base)], torch.from_numpy(swept[extra])[:, None]], dim=1)
        return joined, index.reshape(s.shape), s

    def swept_rows(self, rows: torch.Tensor, index: np.ndarray, hc=None) -> tuple[torch.Tensor, np.ndarray, np.ndarray]:
        """For ``x = rows[index]`` of a net that sums the sweep: (the sectors swept per frame (N, T), the
        distinct values of the extra input ``|sweep| / 8``, which of them each frame has (N, T))."""
        turns = rows[:, self.sweep[0]] - rows[:, self.sweep[1]]
        s = self.swept(turns[torch.from_numpy(index)], hc)
        values, which = np.unique((s.abs() / 8.0).numpy(), return_inverse=True)
        return s, values, which.reshape(index.shape)

    def inputs(self, x: torch.Tensor, hc=None) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The LSTM's input (the features, plus the swept bearing if the net sums it) and that sum per frame."""
        if self.sweep is None:
            return x, None
        s = self.swept(x[..., self.sweep[0]] - x[..., self.sweep[1]], hc)
        return torch.cat([x, (s.abs() / 8.0)[..., None]], dim=-1), s

    @staticmethod
    def swept(turns: torch.Tensor, hc=None) -> torch.Tensor:
        """The sectors swept so far (N, T): the state's sum (``hc[2]``, 0 without a state) plus the
        running sum of each frame's cw - ccw change ``turns`` (N, T)."""
        s0 = hc[2] if hc is not None else turns.new_zeros(turns.shape[0])
        return s0[:, None] + torch.cumsum(turns, dim=1)

    def finish(self, y: torch.Tensor, hc: tuple, sweep: torch.Tensor | None, lengths: torch.Tensor | None,
               last_only: bool):
        """Logits from the LSTM outputs ``y`` (N, T, H), and the state with the sweep at each sequence's end."""
        rows = torch.arange(len(y))
        end = torch.full((len(y),), y.shape[1] - 1) if lengths is None else lengths - 1
        if sweep is not None:
            hc = (*hc, sweep[rows, -1 if lengths is None else end])
        if last_only:
            y = y[rows, end][:, None]
        return self.head(y).squeeze(-1), hc


class ProgressEnsemble(nn.Module):
    """``k`` :class:`ProgressNet` members trained apart; the output is the logit of their mean progress.

    Why: an agent searches for the trajectory its reward scores highest, and finds the places
    where one network, trained on ~15 demonstrations, is wrong (a slide *away* from the block
    that one "past" network scored 0.9). Members trained on different negatives and
    validation splits are rarely wrong in the same place, so their mean is much harder to
    exploit (look-ahead "around" 0.87 +- 0.04 -> 0.93 +- 0.02 over 3 splits x 2 trainings,
    docs/agents.md). The recurrent state is the members'
    ``h`` / ``c`` side by side on the last axis (one :class:`ProgressState` as for one net);
    the swept bearing is the same for every member and is carried once.
    """

    def __init__(self, members: list[ProgressNet]):
        super().__init__()
        self.members = nn.ModuleList(members)
        self.sweep = members[0].sweep

    def forward(self, x: torch.Tensor, hc=None, last_only: bool = False, lengths: torch.Tensor | None = None):
        states = member_states(hc, len(self.members))
        return mean_of([member(x, state, last_only, lengths) for member, state in zip(self.members, states)])

    def forward_rows(self, rows: torch.Tensor, index: np.ndarray, hc=None, last_only: bool = False):
        """:meth:`forward` of ``x = rows[index]``; the members share one :class:`~lfo.models.table_lstm.Plan`."""
        return _forward_rows(self, list(self.members), rows, index, hc, last_only)


def _forward_rows(net: nn.Module, members: list["ProgressNet"], rows: torch.Tensor, index: np.ndarray, hc,
                  last_only: bool):
    """``net.forward(rows[index])`` for one net (``members`` = [net]) or an ensemble, through the gate
    table where it applies, else through ``forward`` itself."""
    states = member_states(hc, len(members))
    inp, inp_index, sweep = members[0].rows_inputs(rows, index, hc)
    fast = table_lstm.run([m.lstm for m in members], inp, inp_index, [None if s is None else s[:2] for s in states],
                          outputs=not last_only)
    if fast is None:
        return net(rows[torch.from_numpy(index)], hc, last_only)
    outs = [m.finish(y if y is not None else h[0][:, None], (h, c), sweep, None, last_only=False)
            for m, (y, h, c) in zip(members, fast)]
    return outs[0] if len(members) == 1 else mean_of(outs)


def build_net(enc: FeatureEncoder | ViewsEncoder, hyper: dict) -> nn.Module:
    """The network ``hyper`` (a model.json's resolved settings, ``sweep`` a bool) describes for
    ``enc``'s columns: one :class:`ProgressNet`, a :class:`ProgressEnsemble` of ``ensemble``, or for a
    views encoder a :class:`~lfo.models.views.ViewMax` of one of those per view (``hyper["views"]``)."""
    if "views" in hyper:  # one network per view, each on its own columns (lfo.models.views)
        return ViewMax([build_net(e, {**FILE_DEFAULTS, **h}) for e, h in zip(enc.views, hyper["views"])], enc.widths)

    def one() -> ProgressNet:
        return ProgressNet(enc.dim, int(hyper["hidden"]), int(hyper["layers"]), sweep_columns(enc.names, bool(hyper["sweep"])))

    k = int(hyper.get("ensemble", 1))
    return one() if k <= 1 else ProgressEnsemble([one() for _ in range(k)])


def sweep_enabled(setting, action: str, feature_set: str = "qual") -> bool:
    """``sweep`` in the hyper-parameters: a bool, or the list of actions whose models get the input.

    A list (the default config) skips the ``quant`` feature set, which has no cardinal directions;
    an explicit ``true`` with it is an error (:func:`sweep_columns`).
    """
    if isinstance(setting, (bool, int)):
        return bool(setting)
    try:
        listed = action in {parse_action(a) for a in setting}
    except TypeError:
        raise InputError(f"sweep: expected true/false or a list of actions, got {setting!r}") from None
    return listed and feature_set != "quant"


def ensemble_size(setting, action: str, views: int = 1) -> int | list[int]:
    """``ensemble`` in the hyper-parameters: a count, or ``{action: count, default: count}``; for a model
    of ``views`` feature views (:mod:`lfo.models.views`) the members of each view, as a list: an action's
    list of counts, one per view, or one count for every view."""
    if isinstance(setting, (int, float)) and not isinstance(setting, bool):
        k = int(setting)
    elif isinstance(setting, dict) or hasattr(setting, "items"):
        table = {("default" if a == "default" else parse_action(a)): v for a, v in dict(setting).items()}
        k = table.get(action, table.get("default", 1))
    else:
        raise InputError(f"ensemble: expected a count or {{action: count}}, got {setting!r}")
    if isinstance(k, (list, tuple)) or (hasattr(k, "__len__") and not isinstance(k, str)):
        counts = list(k)
        if len(counts) != views or views == 1:
            raise InputError(f"ensemble of {action}: {len(counts)} counts for a feature set of {views} view(s); "
                             f"a list gives one count per view of a set like qual_reld+qual "
                             f"(one view: model.network.ensemble.{action}=3)")
    else:
        counts = [k] * views
    try:
        counts = [int(c) for c in counts]
    except (TypeError, ValueError):
        raise InputError(f"ensemble of {action}: expected counts, got {k!r}") from None
    if min(counts) < 1:
        raise InputError(f"ensemble: {min(counts)} members; expected >= 1")
    return counts[0] if views == 1 else counts


def sweep_columns(names: list[str], enabled: bool) -> tuple[int, int] | None:
    """The (cw, ccw) cardinal-change columns :class:`ProgressNet` sums, or None when ``enabled`` is off."""
    if not enabled:
        return None
    try:
        return names.index("d.cardir=cw"), names.index("d.cardir=ccw")
    except ValueError:
        raise InputError("sweep needs the qualitative columns d.cardir=cw/ccw (features qual or both)") from None


@dataclass
class ProgressState:
    """LSTM state after a prefix, for ``n`` trajectories at once (``n`` = 1 after ``begin``).

    ``h``/``c``: (layers, n, hidden), or (layers, n, k * hidden) for an ensemble of k; ``last``: (n, 2, 3) the last pose frame (the ``prev`` of a
    continuation's features); ``progress``: (n,) the value at that frame; ``frames``: (n,) frames seen;
    ``start``: (n, 2, 3) the first frame of each prefix (features measured from the take's start).
    """

    h: torch.Tensor
    c: torch.Tensor
    last: np.ndarray
    moving: int
    progress: np.ndarray
    frames: np.ndarray
    sweep: torch.Tensor | None = None  # (n,) sectors swept so far, for nets that sum them
    start: np.ndarray | None = None

    @classmethod
    def gather(cls, states: list["ProgressState"], which: np.ndarray) -> "ProgressState":
        """Entries ``which`` of ``states`` laid end to end: one batch that continues several prefixes
        (for example every beam of a look-ahead search) in a single :meth:`ProgressModel.extend` call."""
        if len({s.moving for s in states}) != 1:
            raise InputError("gather: the states move different blocks")
        idx = np.asarray(which, np.int64)
        t = torch.from_numpy(idx)
        sweep = None if states[0].sweep is None else torch.cat([s.sweep for s in states])[t]
        return cls(torch.cat([s.h for s in states], 1)[:, t], torch.cat([s.c for s in states], 1)[:, t],
                   np.concatenate([s.last for s in states])[idx], states[0].moving,
                   np.concatenate([s.progress for s in states])[idx],
                   np.concatenate([np.broadcast_to(s.frames, (len(s),)) for s in states])[idx], sweep,
                   None if states[0].start is None else np.concatenate([s.start for s in states])[idx])

    def __len__(self) -> int:
        return int(self.h.shape[1])

    @property
    def recurrent(self) -> tuple:
        """The network's recurrent state: (h, c) or (h, c, sweep)."""
        return (self.h, self.c) if self.sweep is None else (self.h, self.c, self.sweep)

    def select(self, i: int) -> "ProgressState":
        """The state of trajectory ``i`` alone (a copy)."""
        return ProgressState.gather([self], np.array([i]))


class ProgressModel:
    """A trained progress function for one action. See the module docstring for the design.

    Attributes:
        action: the canonical action name.
        version: ``"v1"``, ``"v2"``, ... (updates make new versions).
        block_size: block side (m) the features use.
        speed: m/s used to turn agent steps into frames.
    """

    def __init__(self, net: nn.Module, encoder: FeatureEncoder | ViewsEncoder, action: str, version: str = "v1",
                 speed: float = DEFAULT_SPEED, fps: float = FPS, hyper: dict | None = None, info: dict | None = None):
        self.net = net.eval()
        self.encoder = encoder
        self.action = parse_action(action)
        self.version = version
        self.speed = float(speed)
        self.fps = float(fps)
        self.hyper = {**FILE_DEFAULTS, **(hyper or {})}
        self.info = dict(info or {})

    @property
    def block_size(self) -> float:
        return self.encoder.block_size

    @property
    def feature_set(self) -> str:
        return self.encoder.feature_set

    # ---------------------------------------------------------------- scoring
    def _run(self, feats: np.ndarray, hc=None, last_only: bool = False, lengths: np.ndarray | None = None):
        with torch.inference_mode():
            lengths = None if lengths is None else torch.from_numpy(np.asarray(lengths, np.int64))
            logit, hc = self.net(torch.from_numpy(np.ascontiguousarray(feats, dtype=np.float32)), hc, last_only, lengths)
            return torch.sigmoid(logit).numpy(), hc

    def _run_rows(self, rows: np.ndarray, index: np.ndarray, hc=None, last_only: bool = False):
        """:meth:`_run` of the features ``rows[index]`` (distinct rows, every frame's row)."""
        with torch.inference_mode():
            logit, hc = self.net.forward_rows(torch.from_numpy(np.ascontiguousarray(rows, dtype=np.float32)), index, hc, last_only)
            return torch.sigmoid(logit).numpy(), hc

    def score_poses(self, poses: np.ndarray, moving: int) -> np.ndarray:
        """Per-frame progress for a batch ``(N, T, 2, 3)`` -> ``(N, T)`` (or ``(T, 2, 3)`` -> ``(T,)``)."""
        arr = np.asarray(poses, dtype=float)
        single = arr.ndim == 3
        if single:
            arr = arr[None]
        if arr.ndim != 4 or arr.shape[2:] != (2, 3):
            raise InputError(f"poses: expected shape (N, T, 2, 3) or (T, 2, 3), got {np.shape(poses)}")
        if arr.shape[1] == 0:
            raise InputError("poses: empty trajectory (no frames)")
        if not np.all(np.isfinite(arr)):
            n, t = np.argwhere(~np.isfinite(arr))[0][:2]
            raise InputError(f"poses[{n}]: NaN or infinite pose at frame {t}")
        _check_moving(moving)
        p, _ = self._run(self.encoder.encode(arr, moving))
        return p[0] if single else p

    def progress(self, demos: list[Demonstration]) -> list[np.ndarray]:
        """Per-frame progress (T,) of each demonstration (captured frames, or interpolated steps)."""
        out = []
        for i, d in enumerate(demos):
            poses = demo_poses(d, self.speed, f"trajectory {i}")
            p, _ = self._run(self.encoder.encode(poses[None], d.moving))
            out.append(p[0])
        return out

    def final_progress(self, demos: list[Demonstration]) -> np.ndarray:
        """Progress after the last frame of each demonstration, (N,)."""
        return np.array([p[-1] for p in self.progress(demos)], dtype=float)

    def begin(self, poses: np.ndarray, moving: int) -> ProgressState:
        """Run the prefix ``poses`` (T, 2, 3), T >= 1; return the state to extend from."""
        return self.begin_many(check_poses(poses, "begin poses")[None], moving)

    def begin_many(self, poses: np.ndarray, moving: int) -> ProgressState:
        """:meth:`begin` of ``N`` prefixes of equal length at once, ``poses`` (N, T, 2, 3): the
        starts of a vectorised env's episodes in one call (N calls of :meth:`begin` otherwise)."""
        arr = np.asarray(poses, dtype=float)
        if arr.ndim != 4 or arr.shape[2:] != (2, 3) or arr.shape[1] == 0 or not np.all(np.isfinite(arr)):
            raise InputError(f"begin_many poses: expected finite (N, T>=1, 2, 3), got shape {arr.shape}")
        _check_moving(moving)
        p, hc = self._run(self.encoder.encode(arr, moving))
        return ProgressState(hc[0], hc[1], arr[:, -1].copy(), moving, p[:, -1].astype(float),
                             np.full(len(arr), arr.shape[1]), *hc[2:], start=arr[:, 0].copy())

    def extend(self, state: ProgressState, segs: np.ndarray, at: np.ndarray | None = None,
               lengths: np.ndarray | None = None) -> tuple[np.ndarray, ProgressState]:
        """Score ``N`` continuations ``segs`` (N, t, 2, 3) of ``state`` (one prefix, or N prefixes).

        Returns (progress at each continuation's last frame (N,), or at its frame ``at[i]`` when
        ``at`` is given; the N new states, after the last frame). ``lengths`` (N,): continuation
        ``i`` is only its first ``lengths[i]`` frames; progress and state are those after its own
        last frame (several moves of different lengths made exactly, in one call). Equals scoring
        the concatenated sequences with :meth:`score_poses` (up to float rounding).
        """
        segs = np.asarray(segs, dtype=float)
        if segs.ndim == 3:
            segs = segs[None]
        if segs.ndim != 4 or segs.shape[2:] != (2, 3) or segs.shape[1] == 0:
            raise InputError(f"segs: expected shape (N, t>=1, 2, 3), got {segs.shape}")
        if not np.all(np.isfinite(segs)):
            raise InputError("segs: NaN or infinite pose")
        n = len(segs)
        if len(state) not in (1, n):
            raise InputError(f"extend: state holds {len(state)} prefixes, segs {n} continuations")
        prev = np.broadcast_to(state.last, (n, 2, 3)) if len(state) == 1 else state.last
        start = None if state.start is None else np.ascontiguousarray(np.broadcast_to(state.start, (n, 2, 3)))
        hc = state.recurrent
        if len(state) == 1 and n > 1:
            hc = (hc[0].expand(-1, n, -1).contiguous(), hc[1].expand(-1, n, -1).contiguous(),
                  *(s.expand(n, *s.shape[1:]).contiguous() for s in hc[2:]))
        at = _frame_indices(at, n, segs.shape[1])
        own = _frame_indices(None if lengths is None else np.asarray(lengths) - 1, n, segs.shape[1])
        if at is not None and own is not None:
            raise InputError("extend: give 'at' or 'lengths', not both")
        prev = np.ascontiguousarray(prev)
        table = None
        if own is None and n * segs.shape[1] >= table_lstm.MIN_FRAMES:  # the agents' batches: see table_lstm
            table = self.encoder.encode_distinct(segs, state.moving, prev=prev, start=start)
        if table is not None:
            p, hc2 = self._run_rows(*table, hc, last_only=at is None)
        else:
            feats = self.encoder.encode(segs, state.moving, prev=prev, start=start)
            p, hc2 = self._run(feats, hc, last_only=at is None, lengths=None if own is None else own + 1)
        end = p[:, -1].astype(float)
        read = end if at is None else p[np.arange(n), at].astype(float)
        last = segs[:, -1] if own is None else segs[np.arange(n), own]
        seen = segs.shape[1] if own is None else own + 1
        return read, ProgressState(hc2[0], hc2[1], last.copy(), state.moving, end,
                                   np.broadcast_to(state.frames, (n,)) + seen, *hc2[2:], start=start)

    # ------------------------------------------------------------ persistence
    def to_config(self) -> dict:
        return {
            "format": FORMAT, "version": self.version, "action": self.action,
            "feature_set": self.encoder.feature_set, "features": self.encoder.to_json(),
            "hyper": self.hyper, "speed": self.speed, "fps": self.fps, "block_size": self.block_size,
            "info": self.info,
        }

    def save(self, folder: str | os.PathLike) -> Path:
        """Write ``model.pt`` + ``model.json`` into ``folder`` (atomically)."""
        return persistence.save_model(folder, self.net.state_dict(), self.to_config())

    @classmethod
    def load(cls, folder: str | os.PathLike) -> "ProgressModel":
        """Load a model folder; InputError says what mismatched (format, feature layout, tensors)."""
        state, cfg = persistence.load_model(folder, FORMAT)
        try:
            enc = encoder_from_json(cfg["features"], where=str(folder))
            hyper = {**FILE_DEFAULTS, **cfg.get("hyper", {})}
            net = build_net(enc, hyper)
            action = cfg["action"]
        except KeyError as exc:
            raise InputError(f"model.json lacks {exc}", folder) from None
        persistence.load_state_checked(net, state, folder)
        return cls(net, enc, action, cfg.get("version", "v1"), cfg.get("speed", DEFAULT_SPEED),
                   cfg.get("fps", FPS), hyper, cfg.get("info"))


def _frame_indices(at, n: int, t: int) -> np.ndarray | None:
    """``at`` as (n,) frame indices into continuations of ``t`` frames (None stays None); InputError otherwise."""
    if at is None:
        return None
    idx = np.asarray(at)
    if idx.shape != (n,) or not np.issubdtype(idx.dtype, np.integer) or (n and (idx.min() < 0 or idx.max() >= t)):
        raise InputError(f"extend: 'at' must be {n} frame indices in 0..{t - 1}, got {np.asarray(at).tolist()!r:.80}")
    return idx.astype(np.int64)


def _check_moving(moving) -> None:
    if moving not in (0, 1):
        raise InputError(f"moving: {moving!r} is not 0 or 1")


def progress_loss(net: nn.Module, b: Batch) -> torch.Tensor:
    """Per-sequence weighted mean of BCE against the ramp target (per-frame weights), weighted per sequence."""
    logit, _ = net(b.x)
    w = b.mask * b.progress_weight
    bce = nn.functional.binary_cross_entropy_with_logits(logit, b.target, reduction="none") * w
    per_seq = bce.sum(1) / w.sum(1).clamp(min=1e-6)
    return (per_seq * b.weight).sum() / b.weight.sum().clamp(min=1e-6)


def featurize(seqs: list[Sequence], enc: FeatureEncoder) -> None:
    """Fill each sequence's ``features`` (normalised by ``enc``)."""
    for s in seqs:
        s.features = enc.encode(s.poses, s.moving)


def fit_and_featurize(enc: FeatureEncoder, train: list[Sequence], val: list[Sequence]) -> None:
    """Fit ``enc``'s normalisation on the training sequences, then fill ``features`` of both
    sets; the training sequences' raw features are extracted once, for both steps."""
    raws = [enc.raw(s.poses, s.moving) for s in train]
    enc.fit(raws)
    for s, r in zip(train, raws):
        s.features = enc.normalise(r)
    featurize(val, enc)


def train_progress(demos: list[Demonstration], action: str, feature_set: str = "both",
                   hyper: NetworkConfig | Mapping | None = None, train_cfg: TrainingConfig | Mapping | None = None,
                   data_cfg: AugmentationConfig | Mapping | None = None, seed: int = 0,
                   val_fraction: float = VAL_FRACTION, log_dir: str | None = None, params: dict | None = None,
                   progress_bar: bool = True) -> tuple[ProgressModel, dict]:
    """Train a progress model for ``action`` from ``demos`` (own action + others as negatives).

    ``hyper``, ``train_cfg``, ``data_cfg``: the network, training and augmentation settings
    (:mod:`lfo.models.config`; a mapping overrides the defaults). A ``val_fraction`` of the
    demonstrations (by demonstration) gives the logged validation curve (the plateau is on the
    training loss, see :func:`lfo.models.training.fit`). Returns (model, history); the history
    also lists the sequence kinds used.
    """
    action = parse_action(action)
    if not any(d.action == action for d in demos):
        raise InputError(f"no demonstrations of {action!r} to train on (got actions {sorted({str(d.action) for d in demos})})")
    network = section(NetworkConfig, hyper, "network")
    views = view_sets(feature_set)
    if len(views) > 1:  # each view trained as its model alone would be, with its own count of members
        counts = ensemble_size(network.ensemble, action, len(views))
        return _train_views([train_progress(demos, action, v, dataclasses.replace(network, ensemble=k), train_cfg,
                                            data_cfg, seed, val_fraction,
                                            None if log_dir is None else os.path.join(log_dir, v), params, progress_bar)
                             for v, k in zip(views, counts)])
    data_cfg = section(AugmentationConfig, data_cfg, "augmentation")
    train_cfg = section(TrainingConfig, train_cfg, "training")
    hyper = {"hidden": int(network.hidden), "layers": int(network.layers),
             "sweep": sweep_enabled(network.sweep, action, feature_set),
             "ensemble": ensemble_size(network.ensemble, action)}
    enc = FeatureEncoder(feature_set, params)
    members, hist = [], {}
    for j in range(hyper["ensemble"]):
        member_seed = seed + MEMBER_SEED_STEP * j
        rng = np.random.default_rng(member_seed)
        tr_idx, va_idx = split_by_demo(demos, val_fraction, member_seed + 1)
        tr_demos, va_demos = [demos[i] for i in tr_idx], [demos[i] for i in va_idx]
        train = progress_sequences(tr_demos, action, rng, data_cfg)
        train += rigid_copies(train, int(data_cfg.rigid), rng)
        val = progress_sequences(va_demos, action, rng, data_cfg)
        if j == 0:  # one normalisation for every member: the first member's training sequences
            fit_and_featurize(enc, train, val)
        else:
            featurize(train, enc)
            featurize(val, enc)
        torch.manual_seed(member_seed)
        net = build_net(enc, {**hyper, "ensemble": 1})
        hj = fit(net, train, val, progress_loss, train_cfg, member_seed, log_dir if j == 0 else None,
                 desc=f"progress-{action}" if j == 0 else f"progress-{action}-{j}", progress_bar=progress_bar)
        members.append(net)
        if j == 0:
            hist = hj
            hist["sequences"] = {k: sum(s.kind == k for s in train) for k in sorted({s.kind for s in train})}
            hist["members"] = []
            info = {"seed": seed, "train_demos": len(tr_demos), "val_demos": len(va_demos)}
        hist["members"].append({"seed": member_seed, "epochs": hj["epochs"], "best_loss": hj["best_loss"],
                                "seconds": hj["seconds"]})
    net = members[0] if len(members) == 1 else ProgressEnsemble(members)
    speeds = [mean_speed(d) for d in demos if d.action == action]
    speed = float(np.median([s for s in speeds if s > 0])) if any(s > 0 for s in speeds) else DEFAULT_SPEED
    info.update({"epochs": hist["epochs"], "best_loss": hist["best_loss"], "monitor": hist["monitor"]})
    if len(members) > 1:
        info["members"] = hist["members"]
    return ProgressModel(net, enc, action, "v1", speed, FPS, hyper, info), hist


def _train_views(parts: list[tuple[ProgressModel, dict]]) -> tuple[ProgressModel, dict]:
    """One :class:`ProgressModel` of the views' models (each trained as it would be alone), the larger
    progress kept (:mod:`lfo.models.views`); the history is the first view's, with every view's under ``views``."""
    models = [m for m, _ in parts]
    enc = ViewsEncoder([m.encoder for m in models])
    net = ViewMax([m.net for m in models], enc.widths)
    first = models[0].hyper
    hyper = {"hidden": first["hidden"], "layers": first["layers"], "sweep": any(m.hyper["sweep"] for m in models),
             "ensemble": sum(int(m.hyper["ensemble"]) for m in models),
             "views": [{k: m.hyper[k] for k in ("hidden", "layers", "sweep", "ensemble")} for m in models]}
    info = {**models[0].info, "views": [{"feature_set": m.feature_set, **m.info} for m in models]}
    hist = {**parts[0][1], "views": [{"feature_set": m.feature_set, **h} for m, (_, h) in zip(models, parts)]}
    return ProgressModel(net, enc, models[0].action, "v1", models[0].speed, models[0].fps, hyper, info), hist
