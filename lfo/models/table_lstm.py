"""Inference fast path for LSTMs whose input rows repeat: a table of gates, computed once per prefix.

Why: the qualitative features are one-hot groups, so the 20,000 frames of the agents' batch of
1,000 continuations x 20 frames hold a few dozen distinct input rows (34 in ``bench.py
models``), which :func:`lfo.features.extract_distinct` gives without writing every frame's
row. ``nn.LSTM`` still multiplies every frame's row by ``W_ih``, a third of its arithmetic,
and computes every sequence even where several share their start state and inputs so far
(the first frames of continuations from one prefix). Here the distinct rows are projected
once, and each frame is computed once per distinct prefix (:class:`Plan`); the recurrence is a
short torch loop, one ``addmm`` and one sigmoid per frame (``tanh(a) = 2 sigmoid(2a) - 1``, with
the cell-gate rows of the weights doubled: torch's tanh took 3.4x its sigmoid's time on the
project's AMD machine).

It runs only where it is exact: no autograd (inference), one unidirectional layer with biases,
float32, no packed lengths. Anything else returns ``None`` and the caller runs ``nn.LSTM``.
The outputs equal ``nn.LSTM``'s to float rounding (tests/models/test_table_lstm.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

#: Smallest batch (sequences x frames) worth the table: below it nn.LSTM is as fast.
MIN_FRAMES = 2048
#: Fixed random weights that hash a row to one float64 (collisions are caught, see distinct_rows).
_HASH_SEED = 20261217


def distinct_rows(rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor] | None:
    """(index of each distinct row's first occurrence (U,), the distinct row of every row (M,)) of ``rows``
    (M, I); None when two distinct rows hash alike.

    The hash is a torch product, not numpy's: numpy's BLAS threads spin after a call and took a
    core from torch's for the whole recurrence that followed (2.5x slower on 2 cores).
    """
    weights = torch.from_numpy(np.random.default_rng(_HASH_SEED).standard_normal(rows.shape[1]))
    keys = torch.mv(rows.double(), weights).numpy()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    first, inverse = torch.from_numpy(first), torch.from_numpy(inverse.reshape(-1))
    if not torch.equal(rows.index_select(0, first).index_select(0, inverse), rows):  # a hash collision: never guess
        return None
    return first, inverse


def applies(lstm: nn.LSTM) -> bool:
    """Whether :func:`run` can stand in for this ``nn.LSTM`` (one plain layer, batch first)."""
    return (lstm.num_layers == 1 and not lstm.bidirectional and lstm.bias and lstm.batch_first
            and getattr(lstm, "proj_size", 0) == 0 and not lstm.training)


@dataclass
class Plan:
    """Which distinct prefixes a batch holds, frame by frame (shared by every member).

    Two sequences with the same start state and the same input rows so far have the same LSTM
    state, so each frame is computed once per distinct prefix: ``steps[t]`` = (the prefix each
    of frame t's distinct prefixes extends, its table row, whether that is every prefix once
    in order), ``ids[t]`` (N,) = the distinct prefix of each sequence after frame t.
    """

    rows: torch.Tensor  # (U, I) the distinct input rows
    starts: torch.Tensor | None  # (S,) the first sequence with each distinct start state; None = all zero
    steps: list[tuple[torch.Tensor, torch.Tensor, bool]]
    ids: list[torch.Tensor]

    @property
    def work(self) -> int:
        """Frames computed: at most the batch's N x T, fewer where prefixes are shared."""
        return sum(len(row) for _, row, _ in self.steps)


def plan(rows: torch.Tensor, index: np.ndarray, states) -> Plan:
    """The :class:`Plan` of a batch whose frame ``t`` of sequence ``i`` is ``rows[index[i, t]]``, from
    ``states`` (per member (h0, c0), or None for zeros)."""
    n, t = index.shape
    if all(s is None for s in states):
        starts, ids = None, np.zeros(n, np.int64)
    elif any(s is None for s in states):
        raise ValueError("plan: give every member a start state, or none")
    else:
        joined = torch.cat([part[0] for state in states for part in state], dim=1)  # (N, 2 k H)
        found = distinct_rows(joined)
        starts, ids = (torch.arange(n), np.arange(n)) if found is None else (found[0], found[1].numpy())
    u, count = len(rows), int(ids.max()) + 1
    steps, seen = [], []
    for k in range(t):
        keys, ids = np.unique(ids * u + index[:, k], return_inverse=True)
        steps.append((torch.from_numpy(keys // u), torch.from_numpy(keys % u), len(keys) == count))
        seen.append(torch.from_numpy(ids.reshape(-1)))
        count = len(keys)
    return Plan(rows, starts, steps, seen)


def run(lstms: Sequence[nn.LSTM], rows: torch.Tensor, index: np.ndarray,
        states: Sequence[tuple[torch.Tensor, torch.Tensor] | None],
        outputs: bool, columns: Sequence[torch.Tensor | None] | None = None,
        ) -> list[tuple[torch.Tensor | None, torch.Tensor, torch.Tensor]] | None:
    """Run every LSTM of ``lstms`` from its own state on the batch whose frame ``t`` of sequence ``i``
    is ``rows[index[i, t]]`` (rows (U, I) float32, index (N, T) ints).

    ``states[j]``: member ``j``'s ``(h0, c0)``, each (1, N, H), or None for zeros. ``columns[j]``:
    the columns of ``rows`` member ``j`` reads (None: all), so that networks on different inputs
    (the views of :mod:`lfo.models.views`) share one plan. Returns, per member, (its outputs
    (N, T, H) if ``outputs`` else None, h (1, N, H), c (1, N, H)) -- what ``nn.LSTM`` returns --
    or None where the fast path does not apply (the caller then runs ``nn.LSTM`` itself).
    """
    if (torch.is_grad_enabled() or rows.dtype != torch.float32 or not all(map(applies, lstms))
            or len({m.hidden_size for m in lstms}) != 1):
        return None
    p = plan(rows, np.asarray(index, np.int64), states)
    return _recur(lstms, p, states, len(index), outputs, columns or [None] * len(lstms))


def _recur(lstms: Sequence[nn.LSTM], p: Plan, states, n: int, outputs: bool, columns: Sequence):
    """Every member's recurrence over the plan's distinct prefixes, in lockstep (one call per operation
    for all members; gate order i, f, g, o as in nn.LSTM)."""
    k, hidden = len(lstms), lstms[0].hidden_size
    double = torch.ones(4 * hidden)
    double[2 * hidden:3 * hidden] = 2.0  # sigmoid(2a) gives tanh(a) = 2 sigmoid(2a) - 1 for the cell gate
    table = torch.stack([torch.addmm((m.bias_ih_l0 + m.bias_hh_l0) * double,
                                     p.rows if cols is None else p.rows.index_select(1, cols),
                                     (m.weight_ih_l0 * double[:, None]).T)
                         for m, cols in zip(lstms, columns)])  # (k, U, 4H)
    w_hh = torch.stack([(m.weight_hh_l0 * double[:, None]).T for m in lstms]).contiguous()  # (k, H, 4H)
    most = max([n] + [len(row) for _, row, _ in p.steps])
    # Flat buffers made once and viewed (k, d, width) for the d prefixes of each frame: fresh
    # megabyte tensors every frame cost page faults. Two state sets: a frame gathers its parents'
    # states from one into the other.
    h_buf = [torch.empty(k * most * hidden) for _ in range(2)]
    c_buf = [torch.empty(k * most * hidden) for _ in range(2)]
    z_buf, squash_buf = torch.empty(k * most * 4 * hidden), torch.empty(k * most * hidden)

    def view(buf, d, width):
        return buf[:k * d * width].view(k, d, width)

    if p.starts is None:
        h, c = view(h_buf[0], 1, hidden).zero_(), view(c_buf[0], 1, hidden).zero_()
    else:
        s = len(p.starts)
        h = torch.index_select(torch.stack([st[0][0] for st in states]), 1, p.starts, out=view(h_buf[0], s, hidden))
        c = torch.index_select(torch.stack([st[1][0] for st in states]), 1, p.starts, out=view(c_buf[0], s, hidden))
        c.mul_(2.0)  # the loop carries 2c (below)
    which = 0
    ys = torch.empty(k, n, len(p.steps), hidden) if outputs else None
    for t, (parent, row, in_order) in enumerate(p.steps):
        d = len(row)
        if not in_order:  # gather each new prefix's parent state
            which = 1 - which
            h = torch.index_select(h, 1, parent, out=view(h_buf[which], d, hidden))
            c = torch.index_select(c, 1, parent, out=view(c_buf[which], d, hidden))
        z, squash = view(z_buf, d, 4 * hidden), view(squash_buf, d, hidden)
        torch.index_select(table, 1, row, out=z)
        z.baddbmm_(h, w_hh).sigmoid_()
        in_gate, forget, cell, out = z.split(hidden, 2)
        # c2 = 2c: c2' = f c2 + 2 i tanh(g) = f c2 + 4 i s_g - 2 i, and tanh(c) = 2 sigmoid(c2) - 1
        c.mul_(forget).addcmul_(in_gate, cell, value=4.0).sub_(in_gate, alpha=2.0)
        torch.sigmoid(c, out=squash).mul_(2.0).sub_(1.0)
        torch.mul(out, squash, out=h)
        if outputs:
            ys[:, :, t] = h.index_select(1, p.ids[t])
    h, c = h.index_select(1, p.ids[-1]), c.index_select(1, p.ids[-1]).mul_(0.5)
    return [(None if ys is None else ys[j], h[j][None], c[j][None]) for j in range(k)]
