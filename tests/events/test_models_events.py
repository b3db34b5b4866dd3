"""The slot model: joint decoding stays inside the training label set; a tiny run learns a rule."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from lfo.capture.ecat_learning import read_sessions
from lfo.features.events import feature_names
from lfo.models.events import EventHParams, EventModel, WindowSet, make_windows
from lfo.utils.errors import InputError

TINY = EventHParams(hidden=16, epochs=30, batch=32, lr=5e-3, context=5, steps=12, session_steps=8)


def _random_windows(n: int, labels: list[tuple[str, ...]], seed: int, fs: str = "quant") -> WindowSet:
    rng = np.random.default_rng(seed)
    d = len(feature_names(fs))
    lab = np.array([labels[i] for i in rng.integers(0, len(labels), n)], dtype=object)
    return WindowSet(rng.normal(size=(n, TINY.steps, d)).astype(np.float32), lab,
                     rng.normal(size=(n, TINY.session_steps, d)).astype(np.float32),
                     rng.uniform(size=(n, 2)).astype(np.float32), np.zeros((n, TINY.session_steps), np.float32),
                     ["s"] * n, ["f.xml"] * n, ["s"] * n, [0] * n, [20] * n)


SEEN = [("Subject", "Theme", "Object", "pushes", "To"), ("None", "Subject", "Theme", "rolls", "Past"),
        ("Subject", "Object", "None", "pulls", "None"), ("None", "None", "None", "None", "None")]


def test_joint_decoder_never_leaves_the_training_label_set():
    hp = EventHParams(**{**vars(TINY), "epochs": 2})
    model = EventModel.fit(_random_windows(64, SEEN, 0), "quant", hp, "crf", seed=0)
    assert model.allowed == set(SEEN)
    probe = _random_windows(400, SEEN, 1)
    probe.x *= 5  # far outside the training distribution
    joint = {tuple(r) for r in model.predict(probe)}
    assert joint and joint <= set(SEEN)


def test_joint_decoder_overrides_an_impossible_slotwise_argmax():
    model = EventModel([["A", "B"], ["x", "y"], ["p"], ["v"], ["q"]], np.array([[0, 0, 0, 0, 0], [1, 1, 0, 0, 0]]),
                       "quant", TINY)
    logits = [torch.tensor([[2.0, 0.0]]), torch.tensor([[0.0, 1.0]]), torch.zeros(1, 1), torch.zeros(1, 1),
              torch.zeros(1, 1)]
    # slot-wise argmax = (A, y), never seen; the joint MAP over {(A,x), (B,y)} must pick (A, x)
    scores = model.net.members[0].joint_scores(logits, torch.from_numpy(model.combos))
    assert model.combos[int(scores.argmax())].tolist() == [0, 0, 0, 0, 0]


@pytest.mark.slow
def test_tiny_training_learns_push_to_versus_from(synthetic_dirs):
    train_dir, test_dir = synthetic_dirs
    train = make_windows(read_sessions(train_dir), "both", TINY.context, TINY.steps, session_steps=TINY.session_steps)
    test = make_windows(read_sessions(test_dir), "both", TINY.context, TINY.steps, session_steps=TINY.session_steps)
    model = EventModel.fit(train, "both", TINY, "crf", seed=0)
    pred = model.predict(test)
    acc = (pred == test.labels).all(1).mean()
    assert acc >= 0.9, f"whole-event accuracy {acc:.2f} on held-out synthetic sessions"
    assert model.history[-1] < model.history[0]


def test_save_load_round_trip(tmp_path):
    w = _random_windows(40, SEEN, 2)
    model = EventModel.fit(w, "quant", EventHParams(**{**vars(TINY), "epochs": 1}), "independent", seed=0)
    model.save(tmp_path / "m")
    again = EventModel.load(tmp_path / "m")
    assert again.decoder == "independent" and again.allowed == model.allowed
    first = [m.heads[0].weight for m in again.net.members]
    assert len(first) == TINY.ensemble == 3 and not torch.equal(first[0], first[1])  # independently seeded members
    np.testing.assert_array_equal(again.predict(w), model.predict(w))
    with pytest.raises(InputError, match="no event model"):
        EventModel.load(tmp_path / "absent")
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    (tmp_path / "m" / "model.json").write_text(json.dumps({**meta, "hparams": {**meta["hparams"], "ensemble": 2}}))
    with pytest.raises(InputError, match="unexpected"):
        EventModel.load(tmp_path / "m")  # the weights hold 3 networks


def test_bad_hyper_parameters_listed():
    with pytest.raises(InputError, match="unknown event hyper-parameter"):
        EventHParams.from_dict({"hiddn": 3})
    with pytest.raises(InputError, match="crf, crf_seq, independent"):
        EventModel([["a"]] * 5, np.zeros((1, 5)), "quant", TINY, decoder="viterbi")


def test_sequence_decoder_follows_only_seen_transitions():
    from lfo.models.events import sequence_decode

    n = 6
    w = _random_windows(n, SEEN[:2], 3)
    w.session, w.start = ["a"] * n, [5 * i for i in range(n)]
    counts = np.array([[5.0, 2.0], [0.0, 5.0]])  # 0 -> 1 seen, 1 -> 0 never
    # per-window preference flip-flops 0 1 0 1 1 1; 1 -> 0 is forbidden, so the path must be 0* 1*
    joint = np.log(np.array([[0.9, 0.1], [0.4, 0.6], [0.6, 0.4], [0.2, 0.8], [0.1, 0.9], [0.1, 0.9]]))
    path = sequence_decode(w, joint, counts)
    assert path.tolist() in ([0, 0, 0, 1, 1, 1], [0, 1, 1, 1, 1, 1])
    assert all(not (a == 1 and b == 0) for a, b in zip(path[:-1], path[1:]))
    shuffled = w.subset(np.array([3, 0, 5, 1, 4, 2]))  # order in the set must not matter
    np.testing.assert_array_equal(sequence_decode(shuffled, joint[[3, 0, 5, 1, 4, 2]], counts), path[[3, 0, 5, 1, 4, 2]])
