"""Candidate scoring of the search agents: settled reads, batches across episodes, exact commits."""


import numpy as np
import pytest
import torch

from lfo import agents
from lfo.agents.base import Episode, continuous_candidates
from lfo.agents.scoring import exact_many, length_buckets, score_many
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, random_layouts
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demos


@pytest.fixture(scope="module")
def model():
    """A tiny learned ensemble with the sweep input (seconds to train): the real scoring path."""
    from lfo.models.progress import train_progress

    torch.set_num_threads(1)
    m, _ = train_progress(make_demos(3, seed=5), "around", "qual", {"hidden": 16, "sweep": True, "ensemble": 2},
                          {"max_epochs": 2, "batches_per_epoch": 3, "patience": 2}, {"warps": [], "stopped": 1},
                          seed=0, progress_bar=False)
    return m


def _episodes(model, sim, n=2):
    """``n`` episodes, the second one move in (so their states differ)."""
    eps = [Episode.begin(layout, model, sim) for layout in random_layouts(n, 7, sim.table)]
    sc = eps[1].score(continuous_candidates(eps[1], np.random.default_rng(1), 20))
    eps[1].commit(sc.targets[0], *eps[1].exact(sc, 0))
    return eps


def test_settled_progress_is_read_that_many_frames_after_each_move(model):
    sim = Sim2D(speed=model.speed)
    ep = _episodes(model, sim)[1]
    targets = continuous_candidates(ep, np.random.default_rng(2), 300)
    sc = ep.score(targets, settle=5)
    assert len(length_buckets(sc.lengths, 5)) > 1  # several batches of similar length were run
    prefix = ep.sim.demonstration(ep.start, ep.moving, ep.steps).poses(speed=sim.speed)
    segs, n = sim.move_frames(ep.poses, ep.moving, sc.targets)
    for i in [0, int(np.argmin(n)), int(np.argmax(n)), len(n) // 2]:
        rest = np.repeat(segs[i, n[i] - 1 : n[i]], 5, 0)
        whole = np.concatenate([prefix, segs[i, : n[i]], rest])
        assert sc.progress[i] == pytest.approx(model.score_poses(whole, ep.moving)[-1], abs=1e-5)


@pytest.mark.parametrize("settle", [None, 4])
def test_one_batch_for_several_episodes_scores_as_each_alone(model, settle):
    sim = Sim2D(speed=model.speed)
    eps = _episodes(model, sim)
    rng = np.random.default_rng(3)
    targets = [continuous_candidates(ep, rng, 150) for ep in eps]
    together = score_many(eps, targets, settle)
    for ep, tg, got in zip(eps, targets, together):
        alone = ep.score(tg, settle)
        assert np.array_equal(got.targets, alone.targets) and len(got.progress) > 10
        assert np.allclose(got.progress, alone.progress, atol=1e-5)


@pytest.mark.parametrize("which", ["learned", "rules"])
def test_exact_commits_equal_moves_made_one_at_a_time(model, which):
    m = model if which == "learned" else RuleProgress("around")
    sim = Sim2D(speed=model.speed)
    eps = _episodes(m, sim)
    rng = np.random.default_rng(4)
    scored = score_many(eps, [continuous_candidates(ep, rng, 60) for ep in eps], settle=6)
    chosen = [(0, 0), (1, 3), (0, 5), (1, 1)]
    got = exact_many(eps, scored, chosen)
    for (e, i), (prog, state) in zip(chosen, got):
        segs, _ = sim.move_frames(eps[e].poses, eps[e].moving, scored[e].targets[i][None])
        alone, alone_state = m.extend(eps[e].state, segs)
        assert prog == pytest.approx(float(alone[0]), abs=1e-5)
        after = np.repeat(segs[:, -1:], 3, 1)
        assert m.extend(state, after)[0][0] == pytest.approx(m.extend(alone_state, after)[0][0], abs=1e-5)


def test_length_buckets_cover_every_move_once_shortest_first():
    lengths = np.random.default_rng(0).integers(1, 80, 300)
    groups = length_buckets(lengths)
    assert len(groups) > 2 and sorted(np.concatenate(groups).tolist()) == list(range(300))
    assert all(lengths[a].max() <= lengths[b].min() for a, b in zip(groups, groups[1:]))
    padded = sum(len(g) * lengths[g].max() for g in groups)
    assert padded < 0.7 * len(lengths) * lengths.max()  # far less padding than one batch
    assert len(length_buckets(np.full(300, 20))) == 1  # nothing to gain from splitting equal lengths
    assert len(length_buckets(lengths[:3])) == 1 and length_buckets(np.zeros(0, int)) == []


def test_settle_must_be_a_whole_number_of_frames():
    assert agents.make("lookahead_continuous", settle=None).settle is None
    assert agents.make("greedy_continuous").settle == 6
    for bad in (-1, 2.5, True, "12"):
        with pytest.raises(InputError, match="settle"):
            agents.make("greedy_continuous", settle=bad)


def test_the_start_is_valued_after_the_same_rest_as_the_moves(model):
    """Gains are measured against the start read as candidates are read: after ``settle`` frames."""
    sim = Sim2D(speed=model.speed)
    layout = random_layouts(1, 8, sim.table)[0]
    ep = Episode.begin(layout, model, sim, settle=5)
    still = np.repeat(np.asarray(layout.blocks, float)[None], 6, 0)  # the start frame and 5 of rest
    curve = model.score_poses(still, layout.moving)
    assert ep.progress == pytest.approx(curve[0], abs=1e-5) and ep.value == pytest.approx(curve[-1], abs=1e-5)
    assert Episode.begin(layout, model, sim).value == ep.progress  # without settle, the value is the progress
    sc = ep.score(continuous_candidates(ep, np.random.default_rng(5), 30), settle=5)
    ep.commit(sc.targets[0], *ep.exact(sc, 0), value=sc.progress[0])
    assert ep.value == sc.progress[0] and ep.steps[-1].progress == ep.progress != ep.value
