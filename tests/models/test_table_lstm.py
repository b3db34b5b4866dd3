"""The gate-table LSTM (lfo.models.table_lstm) against nn.LSTM, and extend through it against the dense path."""

import numpy as np
import pytest
import torch
from torch import nn

from lfo.models import table_lstm
from lfo.models.encoding import FeatureEncoder
from lfo.models.progress import ProgressModel, build_net
from tests.helpers.handmade import make_demo


def _lstms(k: int, n_in: int, hidden: int, seed: int = 0) -> list[nn.LSTM]:
    torch.manual_seed(seed)
    return [nn.LSTM(n_in, hidden, batch_first=True).eval() for _ in range(k)]


def _batch(rng, n: int, t: int, n_in: int, distinct: int):
    """One-hot-like rows (distinct, n_in) and which row each frame is (n, t)."""
    rows = (rng.random((distinct, n_in)) < 0.3).astype(np.float32)
    return rows, rng.integers(0, distinct, (n, t))


@pytest.mark.parametrize("outputs", [False, True])
@pytest.mark.parametrize("start", ["zeros", "own", "shared"])
def test_run_equals_nn_lstm(outputs, start):
    rng = np.random.default_rng(0)
    k, n, t, n_in, hidden = 3, 60, 12, 9, 16
    lstms = _lstms(k, n_in, hidden)
    rows, index = _batch(rng, n, t, n_in, 7)
    index[:20] = index[0]  # some sequences share every input, some only their first frames
    index[20:30, :4] = index[20, :4]
    if start == "zeros":
        states = [None] * k
    else:
        states = [(torch.randn(1, n, hidden) * 0.5, torch.randn(1, n, hidden)) for _ in range(k)]
        if start == "shared":  # a few distinct start states, as after gathering beams
            pick = torch.from_numpy(rng.integers(0, 3, n))
            states = [(h[:, pick], c[:, pick]) for h, c in states]
    with torch.inference_mode():
        got = table_lstm.run(lstms, torch.from_numpy(rows), index, states, outputs)
        x = torch.from_numpy(rows[index])
        for lstm, state, (y, h, c) in zip(lstms, states, got):
            want_y, (want_h, want_c) = lstm(x, state)
            assert torch.allclose(h, want_h, atol=1e-5) and torch.allclose(c, want_c, atol=1e-5)
            if outputs:
                assert y.shape == want_y.shape and torch.allclose(y, want_y, atol=1e-5)
            else:
                assert y is None


def test_each_distinct_prefix_is_computed_once():
    """The plan's work is the number of distinct (start state, inputs so far) per frame, counted by hand."""
    rng = np.random.default_rng(1)
    n, t, hidden = 40, 8, 4
    rows, index = _batch(rng, n, t, 5, 3)
    index[:10] = index[0]
    start = rng.integers(0, 2, n)
    h = torch.randn(2, hidden)[torch.from_numpy(start)][None]
    states = [(h, h * 2)]
    with torch.inference_mode():
        p = table_lstm.plan(torch.from_numpy(rows), index, states)
    by_hand = sum(len({(start[i], *index[i, :f + 1]) for i in range(n)}) for f in range(t))
    assert p.work == by_hand < n * t
    assert len(p.starts) == 2
    # After the last frame every sequence points at the prefix that is its own inputs.
    ends = p.ids[-1].numpy()
    for i in range(n):
        for j in range(n):
            same = start[i] == start[j] and np.array_equal(index[i], index[j])
            assert (ends[i] == ends[j]) == same


def test_distinct_rows_maps_every_row_exactly():
    rng = np.random.default_rng(2)
    rows = torch.from_numpy((rng.random((500, 11)) < 0.2).astype(np.float32))
    first, inverse = table_lstm.distinct_rows(rows)
    assert torch.equal(rows[first][inverse], rows)
    assert len(first) == len(np.unique(rows.numpy(), axis=0))


def test_it_steps_aside_where_it_would_not_be_exact():
    rng = np.random.default_rng(3)
    rows, index = _batch(rng, 8, 5, 6, 4)
    rows_t = torch.from_numpy(rows)
    lstms = _lstms(1, 6, 8)
    assert table_lstm.run(lstms, rows_t, index, [None], False) is None  # autograd on: training
    with torch.inference_mode():
        assert table_lstm.run(lstms, rows_t, index, [None], False) is not None
        assert table_lstm.run(lstms, rows_t.double(), index, [None], False) is None
        assert table_lstm.run([nn.LSTM(6, 8, num_layers=2, batch_first=True).eval()], rows_t, index, [None], False) is None
        assert table_lstm.run([nn.LSTM(6, 8, batch_first=True).train()], rows_t, index, [None], False) is None


def _random_model(hyper: dict, seed: int = 0) -> ProgressModel:
    torch.manual_seed(seed)
    enc = FeatureEncoder("qual")
    return ProgressModel(build_net(enc, {"hidden": 16, "layers": 1, "sweep": False, "ensemble": 1, **hyper}), enc, "around")


@pytest.mark.parametrize("hyper", [{}, {"sweep": True}, {"sweep": True, "ensemble": 3}], ids=["plain", "sweep", "ensemble"])
def test_extend_through_the_table_equals_the_dense_path(hyper, monkeypatch):
    model = _random_model(hyper)
    d = make_demo("around", np.random.default_rng(11), moving=1)
    rng = np.random.default_rng(4)
    n = 150  # 150 x 20 frames: above MIN_FRAMES
    heading = rng.uniform(0, 2 * np.pi, n)
    direction = np.stack([np.cos(heading), np.sin(heading), np.zeros(n)], -1)
    segs = d.frames[40][None, None] + np.zeros((n, 20, 2, 3))
    segs[:, :, 1] += direction[:, None] * 0.01 * np.arange(1, 21)[None, :, None]  # straight out, every direction
    segs[n // 2:, :, 1, :2] += rng.normal(0, 0.004, (n - n // 2, 20, 2)).cumsum(1)  # half of them wander
    calls = []
    real_run = table_lstm.run
    monkeypatch.setattr(table_lstm, "run", lambda *a, **k: calls.append(1) or real_run(*a, **k))
    state = model.begin(d.frames[:40], 1)
    at = rng.integers(0, 20, n)
    fast, fast_states = model.extend(state, segs)
    fast_at, _ = model.extend(state, segs, at=at)
    assert len(calls) == 2
    monkeypatch.setattr(table_lstm, "MIN_FRAMES", 10**9)
    dense, dense_states = model.extend(state, segs)
    dense_at, _ = model.extend(state, segs, at=at)
    assert len(calls) == 2  # the dense path does not use the table
    assert np.allclose(fast, dense, atol=1e-5) and np.allclose(fast_at, dense_at, atol=1e-5)
    assert torch.allclose(fast_states.h, dense_states.h, atol=1e-5)
    assert torch.allclose(fast_states.c, dense_states.c, atol=1e-4)
    if model.net.sweep is not None:
        assert torch.equal(fast_states.sweep, dense_states.sweep)
    # Extending the table's states equals scoring the whole sequences.
    more = np.repeat(segs[:, -1:], 3, axis=1)
    again, _ = model.extend(fast_states, more)
    whole = model.score_poses(np.concatenate([np.repeat(d.frames[None, :40], n, 0), segs, more], 1), 1)
    assert np.allclose(again, whole[:, -1], atol=1e-5)
