"""One progress model read through several feature views, the larger progress kept.

Why: two feature sets miss different takes of one action. The ``qual`` model of away misses the
takes that end nearer the other cube than the shared performer's (it learned his ~7 block sizes),
the ``qual_reld`` model (distance over the start distance) the takes that start far off and end
only half as far again; each one's misses are the other's hits. Scored take by take over split
seeds 0-3, the larger of the two final progresses raised away's final >= 0.8 from 0.45 / 0.82 /
0.80 (in-performer / recordings / styles) to 0.75 / 0.88 / 0.93 (2 + 1 members), the AUC unchanged
(docs/models-results.md, "Two views built"); past's (``qual_start+qual``) rose as much but ranked
people's grades worse, so past keeps one view. The max, not the mean: a view that has not seen
this kind of take reads it low, and a mean would pull the one that knows it down.

A views model is a feature set ``"a+b"`` (``model.features.away=qual_reld+qual``):

- :class:`ViewsEncoder`: each view's own normalised columns side by side; a set whose columns
  another view's set holds (:func:`lfo.features.encode.shared_columns`) is not extracted again.
- :class:`ViewMax`: each view's network (one net or an ensemble, trained as that view's model
  alone would be) reads its own columns; the output is the logit of the largest view progress.
  The recurrent state is the views' states side by side (a view's h / c widths), with the
  swept bearing of each view that sums it as one column of an (n, views) tensor.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from lfo.models.encoding import FeatureEncoder
from lfo.models.members import mean_of, member_states
from lfo.utils.errors import InputError

#: Joins the views' feature sets in a feature-set name: ``qual+qual_reld``.
SEP = "+"


def view_sets(feature_set: str) -> list[str]:
    """The feature sets of ``feature_set`` (``"qual+qual_reld"`` -> both; a plain set -> itself), each
    checked; InputError for an unknown set or one named twice."""
    from lfo.features.encode import check_set

    sets = [check_set(s.strip()) for s in str(feature_set).split(SEP)]
    if len(set(sets)) != len(sets):
        raise InputError(f"feature set {feature_set!r}: a view named twice")
    return sets


class ViewsEncoder:
    """Poses -> the views' normalised feature columns side by side (the interface of FeatureEncoder
    that the progress model uses: encode, encode_distinct, dim, names, block_size, JSON)."""

    def __init__(self, views: list[FeatureEncoder]):
        if len(views) < 2:
            raise InputError("a views encoder needs two views or more")
        if len({float(v.block_size) for v in views}) != 1 or any(v.params != views[0].params for v in views):
            raise InputError("views: the encoders use different block sizes or QSR parameters")
        self.views = list(views)
        self._sources = _sources(self.views)

    @property
    def feature_set(self) -> str:
        return SEP.join(v.feature_set for v in self.views)

    @property
    def params(self) -> dict | None:
        return self.views[0].params

    @property
    def block_size(self) -> float:
        return self.views[0].block_size

    @property
    def widths(self) -> list[int]:
        return [v.dim for v in self.views]

    @property
    def names(self) -> list[str]:
        return [f"{v.feature_set}:{n}" for v in self.views for n in v.names]

    @property
    def dim(self) -> int:
        return sum(self.widths)

    def encode(self, poses: np.ndarray, moving: int, prev: np.ndarray | None = None,
               start: np.ndarray | None = None) -> np.ndarray:
        """Each view's :meth:`FeatureEncoder.encode` side by side (..., T, sum of widths)."""
        raw = {j: self.views[j].raw(poses, moving, prev, start) for j in {j for j, _ in self._sources}}
        # every view's columns taken (copies) before any is normalised: normalise may work in place
        parts = [raw[j] if cols is None else raw[j][..., cols] for j, cols in self._sources]
        return np.concatenate([view.normalise(x) for view, x in zip(self.views, parts)], axis=-1)

    def encode_distinct(self, poses: np.ndarray, moving: int, prev: np.ndarray | None = None,
                        start: np.ndarray | None = None):
        """(distinct rows (U, D), every frame's row (..., T)) with ``rows[index] == encode(...)``, or None
        when a view's set has continuous columns."""
        from lfo import features

        if any(v.feature_set not in features.encode.DISTINCT_SETS for v in self.views):
            return None
        bases = sorted({j for j, _ in self._sources})
        found = dict(zip(bases, features.encode.extract_distinct_sets(
            poses, moving, [self.views[j].feature_set for j in bases], self.block_size, self.views[0]._qp, prev, start)))
        index, picks = found[bases[0]][1].reshape(-1), {bases[0]: None}
        for j in bases[1:]:  # the distinct pairs (rows so far, this base's row)
            width = len(found[j][0])
            keys, index = np.unique(index * width + found[j][1].reshape(-1), return_inverse=True)
            picks = {k: (keys // width if v is None else v[keys // width]) for k, v in picks.items()}
            picks[j] = keys % width
            index = index.reshape(-1)
        parts = []  # taken (copies) before any is normalised, as in encode
        for j, cols in self._sources:
            base = found[j][0] if picks[j] is None else found[j][0][picks[j]]
            parts.append(base if cols is None else base[:, cols])
        rows = np.concatenate([view.normalise(x) for view, x in zip(self.views, parts)], axis=1)
        return np.ascontiguousarray(rows), index.reshape(found[bases[0]][1].shape)

    def to_json(self) -> dict:
        return {"feature_set": self.feature_set, "block_size": float(self.block_size), "names": self.names,
                "views": [v.to_json() for v in self.views]}

    @classmethod
    def from_json(cls, d: dict, where: str = "model") -> "ViewsEncoder":
        return cls([FeatureEncoder.from_json(v, where) for v in d["views"]])


def encoder_from_json(d: dict, where: str = "model"):
    """A saved encoder: a :class:`ViewsEncoder` where the JSON lists views, else a FeatureEncoder."""
    return ViewsEncoder.from_json(d, where) if "views" in d else FeatureEncoder.from_json(d, where)


def _sources(views: list[FeatureEncoder]) -> list[tuple[int, list[int] | None]]:
    """Per view: (the view whose extraction it reads, its columns there or None for all of them)."""
    from lfo.features.encode import shared_columns

    out = []
    for i, view in enumerate(views):
        found = (i, None)
        for j, other in enumerate(views):
            if j == i or other.dim <= view.dim:
                continue
            cols = shared_columns(view.feature_set, other.feature_set, view._qp)
            if cols is not None:
                found = (j, cols)
                break
        out.append(found)
    # a view read from another that itself reads from a third: read from the third directly
    for i, (j, cols) in enumerate(out):
        if cols is not None and out[j][1] is not None:
            k, outer = out[j]
            out[i] = (k, [outer[c] for c in cols])
    return out


class ViewMax(nn.Module):
    """The views' networks, each on its own columns; the output is the logit of the largest progress."""

    def __init__(self, views: list[nn.Module], widths: list[int]):
        super().__init__()
        if len(views) != len(widths):
            raise InputError(f"ViewMax: {len(views)} networks for {len(widths)} column groups")
        self.views = nn.ModuleList(views)
        self.widths = [int(w) for w in widths]
        self.bounds = np.cumsum([0] + self.widths).tolist()
        self.state_widths = [sum(m.lstm.hidden_size for m in _members(v)) for v in views]
        self.sums = [getattr(v, "sweep", None) is not None for v in views]
        self.sweep = True if any(self.sums) else None

    def forward(self, x: torch.Tensor, hc=None, last_only: bool = False, lengths: torch.Tensor | None = None):
        return self._join([view(x[..., a:b], state, last_only, lengths)
                           for view, (a, b), state in zip(self.views, self._columns(), self._states(hc))])

    def forward_rows(self, rows: torch.Tensor, index: np.ndarray, hc=None, last_only: bool = False):
        """:meth:`forward` of ``x = rows[index]``: every view's members through one gate table and one
        plan of distinct prefixes (:mod:`lfo.models.table_lstm`), else each view through its own path."""
        states = self._states(hc)
        joint = self._joint_rows(rows, index, states, last_only)
        if joint is not None:
            return self._join(joint)
        return self._join([view.forward_rows(rows[:, a:b], index, state, last_only)
                           for view, (a, b), state in zip(self.views, self._columns(), states)])

    def _joint_rows(self, rows: torch.Tensor, index: np.ndarray, states: list, last_only: bool) -> list | None:
        """Each view's (logit, state) of ``rows[index]`` with all members in one :func:`table_lstm.run`, or
        None where it does not apply. A view that sums the swept bearing reads it as one more column: the
        distinct rows are those of (the frame's row, each summing view's swept value)."""
        from lfo.models import table_lstm

        groups = [_members(v) for v in self.views]
        per_member = [member_states(st, len(g)) for st, g in zip(states, groups)]
        sweeps, keys, sizes, values = [], index.astype(np.int64), [], []
        for v, ((a, b), first) in enumerate(zip(self._columns(), (g[0] for g in groups))):
            if first.sweep is None:
                sweeps.append(None)
                continue
            s, found, which = first.swept_rows(rows[:, a:b], index, per_member[v][0])
            keys = keys * len(found) + which
            sweeps.append(s)
            sizes.append(len(found))
            values.append(found)
        distinct, joint_index = np.unique(keys, return_inverse=True)
        extra, rest = [], distinct
        for n, found in zip(sizes[::-1], values[::-1]):  # undo the mixed radix, last view first
            rest, which = np.divmod(rest, n)
            extra.insert(0, torch.from_numpy(found[which].astype(np.float32))[:, None])
        joined = torch.cat([rows[torch.from_numpy(rest)], *extra], dim=1)
        width, lstms, columns, flat_states, at = rows.shape[1], [], [], [], 0
        for v, ((a, b), group) in enumerate(zip(self._columns(), groups)):
            cols = list(range(a, b)) + ([width + at] if sweeps[v] is not None else [])
            at += sweeps[v] is not None
            for m, st in zip(group, per_member[v]):
                lstms.append(m.lstm)
                columns.append(torch.tensor(cols))
                flat_states.append(None if st is None else st[:2])
        fast = table_lstm.run(lstms, joined, joint_index.reshape(index.shape), flat_states,
                              outputs=not last_only, columns=columns)
        if fast is None:
            return None
        outs, j = [], 0
        for v, group in enumerate(groups):
            own = [m.finish(y if y is not None else h[0][:, None], (h, c), sweeps[v], None, last_only=False)
                   for m, (y, h, c) in zip(group, fast[j:j + len(group)])]
            j += len(group)
            outs.append(own[0] if len(own) == 1 else mean_of(own))
        return outs

    def _columns(self) -> list[tuple[int, int]]:
        return list(zip(self.bounds[:-1], self.bounds[1:]))

    def _states(self, hc) -> list:
        """Each view's recurrent state from the joined one (None stays None per view)."""
        if hc is None:
            return [None] * len(self.views)
        h, c = hc[0].split(self.state_widths, -1), hc[1].split(self.state_widths, -1)
        return [(h[v], c[v], hc[2][:, v]) if self.sums[v] else (h[v], c[v]) for v in range(len(self.views))]

    def _join(self, outs: list) -> tuple:
        """(logit of the largest view progress, the views' states joined)."""
        p = torch.stack([torch.sigmoid(logit) for logit, _ in outs]).amax(0).clamp(1e-6, 1 - 1e-6)
        h = torch.cat([state[0] for _, state in outs], -1)
        c = torch.cat([state[1] for _, state in outs], -1)
        if self.sweep is None:
            return torch.logit(p), (h, c)
        n = h.shape[1]
        sweep = torch.stack([state[2] if self.sums[v] else h.new_zeros(n) for v, (_, state) in enumerate(outs)], 1)
        return torch.logit(p), (h, c, sweep)


def _members(net: nn.Module) -> list[nn.Module]:
    """The LSTM nets of one view: an ensemble's members, or the net itself."""
    return list(net.members) if hasattr(net, "members") else [net]
